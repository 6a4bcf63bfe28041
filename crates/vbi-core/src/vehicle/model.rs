//! What a vehicle model builds ([`VehicleBuilder`]: a train and its data to a [`LinearVehicle`]) and
//! the builder the models share (masses, internal springs, contacts).
use super::contact::Contact;
use super::data::Suspensions;
use super::linear::LinearVehicle;
use crate::error::{invalid, Result};
use crate::train::Train;
use nalgebra::DMatrix;

/// A vehicle model: turns a train (geometry, loads) and suspension data into a [`LinearVehicle`].
pub trait VehicleBuilder {
    /// Short name (`moving-load`, `sprung-mass`, `2dof`, `3dof`).
    fn name(&self) -> &'static str;
    /// Build the linear system for a whole train.
    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle>;
}

/// An internal spring–damper: the relative displacement `Σ wᵢ u_dofᵢ`, stiffness, damping.
pub(crate) type InternalSpring = (Vec<(usize, f64)>, f64, f64);

pub(crate) struct Builder {
    pub(crate) mass: Vec<f64>,
    pub(crate) names: Vec<String>,
    pub(crate) k: Vec<InternalSpring>,
    pub(crate) contacts: Vec<Contact>,
}

impl Builder {
    pub(crate) fn new(train: &Train, wheel_mass: impl Fn(usize) -> f64) -> Self {
        let first = train.axles[0].offset;
        let contacts = train.axles.iter().enumerate().map(|(i, a)| Contact::vertical(a.offset - first, a.load, wheel_mass(i))).collect();
        Self { mass: vec![], names: vec![], k: vec![], contacts }
    }
    pub(crate) fn dof(&mut self, m: f64, name: String) -> usize {
        self.mass.push(m);
        self.names.push(name);
        self.mass.len() - 1
    }
    pub(crate) fn finish(self, model: &str, body_dofs: Vec<Option<usize>>) -> Result<LinearVehicle> {
        let n = self.mass.len();
        for (i, m) in self.mass.iter().enumerate() {
            if !(m.is_finite() && *m > 0.0) {
                return Err(invalid(
                    format!("mass of {}", self.names[i]),
                    m,
                    "must be > 0 (axle loads too small for the bogie and wheelset masses?)",
                ));
            }
        }
        let mut km = DMatrix::zeros(n, n);
        let mut cm = DMatrix::zeros(n, n);
        for (g, k, c) in &self.k {
            for &(a, wa) in g {
                for &(b, wb) in g {
                    km[(a, b)] += k * wa * wb;
                    cm[(a, b)] += c * wa * wb;
                }
            }
        }
        for ct in &self.contacts {
            for s in &ct.springs {
                for &(a, wa) in &s.g {
                    for &(b, wb) in &s.g {
                        km[(a, b)] += s.k * wa * wb;
                        cm[(a, b)] += s.c * wa * wb;
                    }
                }
            }
        }
        Ok(LinearVehicle {
            model: model.into(),
            m: DMatrix::from_diagonal(&nalgebra::DVector::from_vec(self.mass)),
            c: cm,
            k: km,
            dof_names: self.names,
            contacts: self.contacts,
            body_dofs,
            components: 1,
            body_lateral: vec![],
        })
    }
}

pub(crate) fn validate(train: &Train, susp: &Suspensions) -> Result<()> {
    if train.axles.is_empty() {
        return Err(invalid("train.axles", 0, "a train needs at least one axle"));
    }
    susp.locomotive.validate("suspension.locomotive")?;
    susp.car.validate("suspension.car")?;
    susp.wagon.validate("suspension.wagon")
}

/// The wheelset mass of every axle, by its vehicle's kind.
pub(crate) fn wheel_masses(train: &Train, susp: &Suspensions) -> Vec<f64> {
    train.axles.iter().map(|a| susp.for_role(train.vehicles[a.vehicle].role).wheel_mass).collect()
}

/// Body masses per vehicle (see module docs).
pub(crate) fn body_masses(train: &Train, susp: &Suspensions) -> Vec<f64> {
    let mut m = train.vehicle_static_mass();
    for b in train.bogies() {
        for &v in &b.vehicles {
            let s = susp.for_role(train.vehicles[v].role);
            let share = 1.0 / b.vehicles.len() as f64;
            if !b.is_lone_wheelset() {
                m[v] -= s.bogie_mass * share;
            }
            m[v] -= s.wheel_mass * b.axles.len() as f64 * share;
        }
    }
    if let Some(b) = &train.body_mass {
        for (v, mv) in m.iter_mut().enumerate() {
            if let Some(x) = b.get(v).filter(|x| x.is_finite()) {
                *mv = *x;
            }
        }
    }
    m
}

pub(crate) fn series(a: f64, b: f64) -> f64 {
    if a == 0.0 || b == 0.0 {
        0.0
    } else {
        a * b / (a + b)
    }
}

/// Convenience for tests and examples.
pub trait BuildDefault {
    /// Build with the default (ETR500Y) suspension data, panicking on error.
    fn build_default(&self, train: &Train) -> LinearVehicle;
}

impl<T: VehicleBuilder> BuildDefault for T {
    fn build_default(&self, train: &Train) -> LinearVehicle {
        self.build(train, &Suspensions::default()).expect("catalogue train builds")
    }
}
