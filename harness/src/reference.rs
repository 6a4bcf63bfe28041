//! The reference problems the commands, the study, the benchmark and the tests share (one home,
//! like diffsol's test models): the 59.4 m Pontelagoscuro equivalent beam and the FMU defaults.

/// Span of the Pontelagoscuro side span (m).
pub const SPAN: f64 = 59.4;

/// Bridge FMU channels by default (enough for every catalogue train: EC1 type 5 has 96 axles).
pub const CHANNELS: usize = 128;

/// Largest internal step of the FMUs by default (s); longer communication steps are sub-stepped.
pub const MAX_STEP: f64 = 1e-3;

/// The modal model of the 59.4 m equivalent beam (10 modes, Rayleigh 2 %).
pub fn pontelagoscuro_modal() -> anyhow::Result<vbi_core::modal::ModalModel> {
    vbi_pack::BeamSpec::pontelagoscuro().modal()
}
