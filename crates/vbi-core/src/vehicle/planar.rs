//! The four planar vehicle models: moving loads, a sprung mass per axle, body bounce and pitch
//! (2 DOF), the seed's 3-DOF car generalised (see the parent module for the formulation).
use super::contact::ContactSpring;
use super::data::Suspensions;
use super::linear::LinearVehicle;
use super::model::{body_masses, series, validate, wheel_masses, Builder, VehicleBuilder};
use crate::error::Result;
use crate::train::Train;
use crate::G;

/// Moving loads.
#[derive(Debug, Clone, Copy)]
pub struct MovingLoad;
/// Sprung mass per axle.
#[derive(Debug, Clone, Copy)]
pub struct SprungMass;
/// Body bounce + pitch per vehicle.
#[derive(Debug, Clone, Copy)]
pub struct TwoDof;
/// The seed's 3-DOF car, generalised.
#[derive(Debug, Clone, Copy)]
pub struct ThreeDof;

impl VehicleBuilder for MovingLoad {
    fn name(&self) -> &'static str {
        "moving-load"
    }
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let b = Builder::new(train, |_| 0.0);
        let nv = train.vehicles.len();
        b.finish(self.name(), vec![None; nv])
    }
}

/// Per-axle series spring of primary and the axle's share of the secondary stage.
fn axle_series(train: &Train, susp: &Suspensions) -> Vec<(f64, f64)> {
    let mut out = vec![(0.0, 0.0); train.axles.len()];
    for b in train.bogies() {
        let s = susp.for_role(train.vehicles[b.vehicles[0]].role);
        let n = b.axles.len() as f64;
        for &i in &b.axles {
            out[i] = if b.is_lone_wheelset() { (s.kp, s.cp) } else { (series(s.kp, s.ks / n), series(s.cp, s.cs / n)) };
        }
    }
    out
}

impl VehicleBuilder for SprungMass {
    fn name(&self) -> &'static str {
        "sprung-mass"
    }
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let wm = wheel_masses(train, susp);
        let mut b = Builder::new(train, |i| wm[i]);
        let sp = axle_series(train, susp);
        for (i, a) in train.axles.iter().enumerate() {
            let d = b.dof(a.load / G - wm[i], format!("axle[{}].mass", i + 1));
            b.contacts[i].springs.push(ContactSpring::vertical(vec![(d, 1.0)], sp[i].0, sp[i].1));
        }
        b.finish(self.name(), vec![None; train.vehicles.len()])
    }
}

impl VehicleBuilder for TwoDof {
    fn name(&self) -> &'static str {
        "2dof"
    }
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let wm = wheel_masses(train, susp);
        let mut b = Builder::new(train, |i| wm[i]);
        let sp = axle_series(train, susp);
        let mut bodies = Vec::new();
        // body + bogie masses: the vehicle's static mass less its wheelsets
        let mut mass = train.vehicle_static_mass();
        for bg in train.bogies() {
            for &v in &bg.vehicles {
                mass[v] -= wm[bg.axles[0]] * bg.axles.len() as f64 / bg.vehicles.len() as f64;
            }
        }
        for v in 0..train.vehicles.len() {
            let s = susp.for_role(train.vehicles[v].role);
            let ax = train.vehicle_axles(v);
            let xc = ax.iter().map(|&i| train.axles[i].offset).sum::<f64>() / ax.len() as f64;
            let zb = b.dof(mass[v], format!("car[{}].body", v + 1));
            let pb = b.dof(mass[v] * s.pitch_gyration_sq, format!("car[{}].pitch", v + 1));
            bodies.push(Some(zb));
            // pitch θ positive when the rear end goes down: the point at offset a behind the
            // centre moves z + a·θ.
            for &i in &ax {
                let a = train.axles[i].offset - xc;
                b.contacts[i].springs.push(ContactSpring::vertical(vec![(zb, 1.0), (pb, a)], sp[i].0, sp[i].1));
            }
        }
        b.finish(self.name(), bodies)
    }
}

impl VehicleBuilder for ThreeDof {
    fn name(&self) -> &'static str {
        "3dof"
    }
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let wm = wheel_masses(train, susp);
        let mut b = Builder::new(train, |i| wm[i]);
        let body_m = body_masses(train, susp);
        let bodies: Vec<usize> = (0..train.vehicles.len()).map(|v| b.dof(body_m[v], format!("car[{}].body", v + 1))).collect();
        let mut count = vec![0usize; train.vehicles.len()];
        for bg in train.bogies() {
            let v0 = bg.vehicles[0];
            let s = *susp.for_role(train.vehicles[v0].role);
            if bg.is_lone_wheelset() {
                let i = bg.axles[0];
                b.contacts[i].springs.push(ContactSpring::vertical(vec![(bodies[v0], 1.0)], s.kp, s.cp));
                continue;
            }
            count[v0] += 1;
            let d = b.dof(s.bogie_mass, format!("car[{}].bogie[{}]", v0 + 1, count[v0]));
            for &i in &bg.axles {
                b.contacts[i].springs.push(ContactSpring::vertical(vec![(d, 1.0)], s.kp, s.cp));
            }
            let share = 1.0 / bg.vehicles.len() as f64;
            for &v in &bg.vehicles {
                b.k.push((vec![(d, 1.0), (bodies[v], -1.0)], s.ks * share, s.cs * share));
            }
        }
        b.finish(self.name(), bodies.into_iter().map(Some).collect())
    }
}
