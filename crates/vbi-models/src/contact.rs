//! The contact variables of the interface contract (`docs/interface.md`): `contact[i].x`, `.Fz`,
//! `.z`, `.vz`, `.az`, declared field by field so that each field is one block of consecutive
//! value references.
use vbi_fmi_export::{Causality, ModelDescription};

/// Field index: abscissa.
pub(crate) const X: usize = 0;
/// Field index: contact force.
pub(crate) const FZ: usize = 1;
/// Field index: rail displacement.
pub(crate) const Z: usize = 2;
/// Field index: rail velocity.
pub(crate) const VZ: usize = 3;
/// Field index: rail acceleration.
pub(crate) const AZ: usize = 4;
/// Field index: lateral contact force (3D contract).
pub(crate) const FY: usize = 5;
/// Field index: roll moment (3D contract).
pub(crate) const MX: usize = 6;
/// Field index: rail lateral displacement, velocity, acceleration; roll angle, rate, acceleration.
pub(crate) const Y: usize = 7;
pub(crate) const VY: usize = 8;
pub(crate) const AY: usize = 9;
pub(crate) const RX: usize = 10;
pub(crate) const VRX: usize = 11;
pub(crate) const ARX: usize = 12;
/// Number of fields.
pub(crate) const N_FIELDS: usize = 13;
const NAMES: [&str; N_FIELDS] = ["x", "Fz", "z", "vz", "az", "Fy", "Mx", "y", "vy", "ay", "rx", "vrx", "arx"];
/// The force field of each rail component (vertical, lateral, roll).
pub(crate) const FORCE: [usize; 3] = [FZ, FY, MX];
/// The motion fields (displacement, velocity, acceleration) of each rail component.
pub(crate) const MOTION: [[usize; 3]; 3] = [[Z, VZ, AZ], [Y, VY, AY], [RX, VRX, ARX]];
/// Units of the force and of the motion fields per component.
pub(crate) const FORCE_UNIT: [&str; 3] = ["N", "N", "N.m"];
pub(crate) const MOTION_UNIT: [[&str; 3]; 3] = [["m", "m/s", "m/s2"], ["m", "m/s", "m/s2"], ["rad", "rad/s", "rad/s2"]];
/// What the motion fields are, per component.
pub(crate) const MOTION_TEXT: [&str; 3] = [
    "rail vertical motion (positive downward)",
    "rail lateral motion (positive to the right, looking in +x)",
    "track roll (about +x: the right rail goes down)",
];
/// What the force fields are, per component.
pub(crate) const FORCE_TEXT: [&str; 3] = [
    "contact force on the rail, positive downward",
    "lateral force on the rail, positive to the right",
    "roll moment on the track about +x",
];

/// Declare `contact[1..=n].<field>`; returns the value reference of `contact[1]`.
pub(crate) fn add_field(
    d: &mut ModelDescription,
    n: usize,
    field: usize,
    causality: Causality,
    start: Option<f64>,
    unit: &'static str,
    description: impl Fn(usize) -> String,
) -> usize {
    let first = d.variables.len();
    for i in 1..=n {
        d.add(format!("contact[{i}].{}", NAMES[field]), causality, start, Some(unit), &description(i));
    }
    first
}
