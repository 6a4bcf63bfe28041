//! The contact variables of the interface contract (`docs/interface.md`): `contact[i].x`, `.Fz`,
//! `.z`, `.vz`, `.az`, declared field by field so that each field is one block of consecutive
//! value references.
use fmi_export::{Causality, ModelDescription};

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
const NAMES: [&str; 5] = ["x", "Fz", "z", "vz", "az"];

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
