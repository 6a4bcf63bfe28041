//! The 27-DOF three-dimensional rail vehicle (seed §4.2, Fig. 4.2), derived from its energy.
//!
//! ## Axes, degrees of freedom
//! Right-handed, **x forward, y to the right, z down** (so vertical is positive downward, as in the
//! 2D models and the interface contract). Car body and two bogies: lateral y, vertical z, roll φ
//! (about x), pitch θ (about y), yaw ψ (about z) — 15 DOFs; four wheelsets: lateral, vertical, roll —
//! 12 DOFs; 27 in all. Displacements from the static equilibrium.
//!
//! ## Derivation (Lagrange)
//! A point at offset r = (a, b, h) from a body's centre of gravity (a forward, b right, h down)
//! moves by δ = ω × r with ω = (φ, θ, ψ) for small rotations:
//! `δy = y + aψ − hφ`, `δz = z + bφ − aθ` (δx is not a DOF: no longitudinal motion).
//! Every spring joins a point P of one body to a point Q of another along y or z; its elongation is
//! the linear form `e = gᵀq` with g = (row of δ at P) − (row of δ at Q), its energy `½k e²` and its
//! dissipation `½c ė²`. Lagrange's equations then give `M q̈ + C q̇ + K q = 0` with
//! `K = Σ k g gᵀ`, `C = Σ c g gᵀ` — symmetric positive semi-definite by construction, which is
//! why the seed's printed blocks (eq. 4.11–4.12, with typos) are not needed — and `M` diagonal
//! (masses and the principal inertias about the centres of gravity).
//!
//! Springs, per side s = ±1 (Table 8.1 gives per-side values):
//! * primary, between wheelset w (at a = ±l_b from its bogie's centre) and the bogie: vertical
//!   K_V, C_V and lateral K_H, C_H at (0, s·d₁, 0) on the wheelset (its centre, axle height) and at
//!   (±l_b, s·d₁, z_axle − z_bogie) on the bogie;
//! * secondary, between bogie j (at a = ±l_c from the body's centre) and the body: vertical
//!   K_VV, C_VV and lateral K_HH, C_HH at (0, s·d₂, z_sec − z_bogie) on the bogie and at
//!   (±l_c, s·d₂, z_sec − z_body) on the body.
//!
//! ## On the rail
//! The wheelsets follow the rails (seed eq. 8.5): their DOFs w are prescribed by the rail's lateral
//! displacement, vertical displacement and roll under the axle. Partitioning q = (u, w), u the 15
//! body DOFs: `M_uu ü + C_uu u̇ + K_uu u = −K_uw w − C_uw ẇ`, and the forces of the wheelset on the
//! rail (lateral, vertical, roll moment; z down) are
//! `F_w = F_static − M_ww ẅ − (K_wu u + K_ww w) − (C_wu u̇ + C_ww ẇ)`, F_static = the weight on the
//! wheelset (vertical only).
//!
//! ## Data (seed Table 8.1, per side; what is taken where it is suspect)
//! Table 8.1's values are per side (half of Table 7.2's per-axle/per-bogie values); its labels
//! mix "K_HH" (lateral secondary, given as "vertical") and "H_V" (= K_V). Taken as printed except:
//! the car's primary lateral stiffness K_H = 3750 N/m (it repeats the car's C_V) is replaced by the
//! locomotive's 82 821 N/m scaled by the vertical ratio, 82 821 · 404 370/896 100 = 37 373 N/m; the
//! locomotive bogie's pitch inertia I_y1 = 2059 kg m² (it repeats the wheelset mass) by the car's
//! 2504 kg m² scaled by the bogie masses, 2504 · 3896/2760 = 3535 kg m²; primary lateral damping
//! C_H = 0 as printed (no primary lateral dampers). Geometry is not in the table; taken for the
//! ETR500Y: wheel radius 0.45 m, bogie centre of gravity 0.60 m and secondary springs 0.90 m above
//! the rail, body centre of gravity 1.60 m (locomotive) and 1.80 m (car) above the rail, primary
//! springs ±1.00 m and secondary ±1.00 m from the centreline; bogie-centre and axle spacings from
//! the train's axle positions.
//!
//! ## A whole train ([`Spatial`], the `27dof` vehicle model)
//! [`Spatial`] builds the same energy for any train from the vehicle data per kind
//! ([`crate::vehicle::Suspensions`]: the planar fields plus [`LateralData`]): every vehicle a body
//! with 5 DOFs, every bogie 5 DOFs (any number of axles), every axle a wheelset on the rail.
//! Per side, stiffness and damping are half the per-axle / per-bogie values of the planar data
//! (Table 8.1 = half of Table 7.2), so that the vertical plane is the planar data exactly. A lone
//! wheelset (two-axle wagon) hangs from its body by the primary stage; an articulation bogie
//! carries two bodies, each through half its secondary stage. Bogie centres are the mean of their
//! axles, a body's centre the mean of the centres of the bogies (or lone wheelsets) it rests on.
//! The result is a [`LinearVehicle`] with three rail components per axle: its wheelsets follow
//! the track's (z, y, φ) at rail level (the contract's; the wheelset's centre, H above the rail,
//! then moves laterally by y + Hφ), each spring's wheelset end given by its rail weights
//! ([`crate::vehicle::ContactSpring::rail`]: (0, 1, H) for a lateral spring at the axle centre,
//! (1, 0, ±d₁) for a vertical one at ±d₁) and the wheelset's inertia transformed likewise
//! ([`crate::vehicle::Contact::rail_mass`]). The contact forces are then those of
//! [`crate::test_models::Car3d::rail_forces`] moved from the axle centre to rail level (same F_y, F_z;
//! M_x = M + H·F_y; tested for the ETR500Y car).
use crate::error::{invalid, Result};
use crate::train::Train;
use crate::vehicle::contact::ContactSpring;
pub use crate::vehicle::data::LateralData;
use crate::vehicle::data::{SuspensionData, Suspensions};
use crate::vehicle::linear::LinearVehicle;
use crate::vehicle::model::{body_masses, validate, wheel_masses, Builder, VehicleBuilder};

/// The 27-DOF model for a whole train (see module docs).
#[derive(Debug, Clone, Copy)]
pub struct Spatial;

/// The primary springs of the axles `axles` (lateral at the axle centre, vertical at ±d₁), hung
/// from `frame` = (first DOF, centre x, height z) of a bogie or, for a lone wheelset, its body.
fn primary_springs(b: &mut Builder, axles: &[usize], frame: (usize, f64, f64), d: SuspensionData, l: LateralData, offsets: &[f64]) {
    let (o, c_frame, z_frame) = frame;
    let z_axle = -l.axle_height;
    for &i in axles {
        let a = c_frame - offsets[i];
        for s in [-1.0, 1.0] {
            let [lat, vert] = body_point(o, a, s * l.primary_half_gauge, z_axle - z_frame);
            // at the axle centre, H above the rail: it moves laterally by y + Hφ
            b.contacts[i].springs.push(ContactSpring { g: lat, k: 0.5 * l.kpy, c: 0.5 * l.cpy, rail: [0.0, 1.0, l.axle_height] });
            b.contacts[i].springs.push(ContactSpring { g: vert, k: 0.5 * d.kp, c: 0.5 * d.cp, rail: [1.0, 0.0, s * l.primary_half_gauge] });
        }
        b.contacts[i].roll_inertia = l.wheel_roll_inertia;
        b.contacts[i].axle_height = l.axle_height;
    }
}

/// `a·p + b·q` of two sparse rows.
fn combine(p: &[(usize, f64)], q: &[(usize, f64)], b: f64) -> Vec<(usize, f64)> {
    let mut out: Vec<(usize, f64)> = p.to_vec();
    for &(i, w) in q {
        match out.iter_mut().find(|(j, _)| *j == i) {
            Some(e) => e.1 += b * w,
            None => out.push((i, b * w)),
        }
    }
    out
}

impl VehicleBuilder for Spatial {
    fn name(&self) -> &'static str {
        "27dof"
    }

    fn build(&self, train: &Train, susp: &Suspensions) -> Result<LinearVehicle> {
        validate(train, susp)?;
        let kind = |v: usize| {
            let role = train.vehicles[v].role;
            let d = susp.for_role(role);
            d.lateral.map(|l| (*d, l)).ok_or_else(|| -> crate::CoreError {
                invalid(
                    format!("vehicle data of {:?} (vehicle {} of '{}')", role, v + 1, train.name),
                    "no lateral table",
                    "the 27dof model needs [<kind>.lateral] in the vehicle data",
                )
            })
        };
        let wm = wheel_masses(train, susp);
        let mut b = Builder::new(train, |i| wm[i]);
        let body_m = body_masses(train, susp);
        let bogies = train.bogies();
        let offsets: Vec<f64> = b.contacts.iter().map(|c| c.offset).collect();
        let centre = |axles: &[usize]| axles.iter().map(|&i| offsets[i]).sum::<f64>() / axles.len() as f64;
        let nv = train.vehicles.len();
        let mut xc = vec![(0.0, 0usize); nv];
        for bg in &bogies {
            let c = centre(&bg.axles);
            for &v in &bg.vehicles {
                xc[v].0 += c;
                xc[v].1 += 1;
            }
        }
        // a body's centre: the mean of its bogies' (or lone wheelsets')
        let xc: Vec<f64> = xc.iter().map(|(s, n)| s / (*n).max(1) as f64).collect();
        let mut bodies = Vec::with_capacity(nv);
        for (v, m) in body_m.iter().enumerate() {
            let (d, l) = kind(v)?;
            let o = b.mass.len();
            let inertia = [*m, *m, m * l.roll_gyration_sq, m * d.pitch_gyration_sq, m * l.yaw_gyration_sq];
            for (j, x) in inertia.iter().enumerate() {
                b.dof(*x, format!("car[{}].body.{}", v + 1, BODY_DOFS[j]));
            }
            bodies.push(o);
        }
        let mut count = vec![0usize; nv];
        for bg in &bogies {
            let v0 = bg.vehicles[0];
            let (d, l) = kind(v0)?;
            let (z_bogie, z_sec) = (-l.bogie_height, -l.secondary_height);
            // the frame the primary springs hang from: a bogie, or the body for a lone wheelset
            let (frame, c_frame, z_frame) = if bg.is_lone_wheelset() {
                (bodies[v0], xc[v0], -kind(v0)?.1.body_height)
            } else {
                count[v0] += 1;
                let o = b.mass.len();
                let inertia = [d.bogie_mass, d.bogie_mass, l.bogie_inertia[0], l.bogie_inertia[1], l.bogie_inertia[2]];
                for (j, x) in inertia.iter().enumerate() {
                    b.dof(*x, format!("car[{}].bogie[{}].{}", v0 + 1, count[v0], BODY_DOFS[j]));
                }
                (o, centre(&bg.axles), z_bogie)
            };
            primary_springs(&mut b, &bg.axles, (frame, c_frame, z_frame), d, l, &offsets);
            if bg.is_lone_wheelset() {
                continue;
            }
            let share = 1.0 / bg.vehicles.len() as f64;
            for &v in &bg.vehicles {
                let z_body = -kind(v)?.1.body_height;
                let a = xc[v] - c_frame;
                for s in [-1.0, 1.0] {
                    let pb = body_point(frame, 0.0, s * l.secondary_half_gauge, z_sec - z_bogie);
                    let pc = body_point(bodies[v], a, s * l.secondary_half_gauge, z_sec - z_body);
                    b.k.push((combine(&pb[0], &pc[0], -1.0), 0.5 * l.ksy * share, 0.5 * l.csy * share));
                    b.k.push((combine(&pb[1], &pc[1], -1.0), 0.5 * d.ks * share, 0.5 * d.cs * share));
                }
            }
        }
        let mut veh = b.finish(self.name(), bodies.iter().map(|o| Some(o + 1)).collect())?;
        veh.components = 3;
        veh.body_lateral = bodies.into_iter().map(Some).collect();
        Ok(veh)
    }
}

/// DOFs of a rigid body (car body or bogie), in this order.
pub const BODY_DOFS: [&str; 5] = ["y", "z", "roll", "pitch", "yaw"];
/// DOFs of a wheelset, in this order.
pub const WHEEL_DOFS: [&str; 3] = ["y", "z", "roll"];

/// Rows (lateral, vertical) of the displacement of the point (a, b, h) of a rigid body whose DOFs
/// start at `o` (y, z, φ, θ, ψ).
pub(crate) fn body_point(o: usize, a: f64, b: f64, h: f64) -> [Vec<(usize, f64)>; 2] {
    [vec![(o, 1.0), (o + 4, a), (o + 2, -h)], vec![(o + 1, 1.0), (o + 2, b), (o + 3, -a)]]
}

/// The same for a wheelset (y, z, φ) at `o`, point (0, b, h).
pub(crate) fn wheel_point(o: usize, b: f64, h: f64) -> [Vec<(usize, f64)>; 2] {
    [vec![(o, 1.0), (o + 2, -h)], vec![(o + 1, 1.0), (o + 2, b)]]
}
