//! The reference problems shared by the commands, the studies, the benchmarks and the tests (one
//! home, like diffsol's test models), with their sources.
use crate::spec::{BeamSpec, DampingSpec, SupportSpec};

/// The seed's Pontelagoscuro equivalent beam (§7.2): a simply supported span of
/// [`PONTELAGOSCURO_SPAN`] = 59.4 m, m = 3790.81 kg/m, EI = 2e11 · 1.3645 N·m², 25 elements,
/// Rayleigh 2 % at the first and last FE frequency, 10 modes kept.
pub fn pontelagoscuro() -> BeamSpec {
    BeamSpec {
        span: PONTELAGOSCURO_SPAN,
        ei: 2e11 * 1.3645,
        mass_per_length: 3790.81,
        elements: 25,
        modes: 10,
        left: SupportSpec::Hinge,
        right: SupportSpec::Roller,
        kv: 0.0,
        kr: 0.0,
        damping: DampingSpec::default(),
    }
}

/// Span of the Pontelagoscuro side span (m).
pub const PONTELAGOSCURO_SPAN: f64 = 59.4;

/// Its midspan abscissa (m), where the seed reports deflections.
pub const PONTELAGOSCURO_MIDSPAN: f64 = 0.5 * PONTELAGOSCURO_SPAN;

/// The seed's 34 m comparison beam (§7.4): EI = 9.92e10 N·m², m = 11 400 kg/m, otherwise as
/// [`pontelagoscuro`].
pub fn beam_34m() -> BeamSpec {
    BeamSpec { span: 34.0, ei: 9.92e10, mass_per_length: 11400.0, ..pontelagoscuro() }
}
