//! The master's errors: one enum whose variants carry the numbers that explain them, so that
//! callers (an optimiser that must penalise a failed trial, a test) can match on them.
use std::path::PathBuf;

/// Result with [`CosimError`].
pub type Result<T, E = CosimError> = std::result::Result<T, E>;

/// Everything that can go wrong while loading, connecting and running FMUs.
#[derive(Debug, thiserror::Error)]
pub enum CosimError {
    /// The FMU archive could not be imported (unzip, modelDescription.xml, binary).
    #[error("{path}: cannot import FMU: {reason}")]
    Import {
        /// The .fmu file.
        path: PathBuf,
        /// What the importer said.
        reason: String,
    },
    /// The FMU does not implement co-simulation.
    #[error("{path}: not a co-simulation FMU")]
    NotCoSimulation {
        /// The .fmu file.
        path: PathBuf,
    },
    /// An FMI call returned an error status.
    #[error("{instance}: {call} failed ({status}){}", fmt_messages(messages))]
    Fmi {
        /// Instance name.
        instance: String,
        /// The call, with its arguments where they explain the failure.
        call: String,
        /// Status as reported by the import crate.
        status: String,
        /// What the FMU logged meanwhile.
        messages: Vec<String>,
    },
    /// An FMU returned a NaN or an infinity.
    #[error("{instance}: output '{variable}' is {value} at t = {t} s")]
    NonFiniteOutput {
        /// Instance name.
        instance: String,
        /// Variable name.
        variable: String,
        /// The value.
        value: f64,
        /// Time (s).
        t: f64,
    },
    /// The strong scheme's iteration did not reach the tolerance.
    #[error(
        "strong coupling did not converge at t = {t:.6} s: after iteration {iteration} the residual is {residual:.3e} × tolerance on '{variable}' ({value} vs {previous})"
    )]
    NotConverged {
        /// End of the step (s).
        t: f64,
        /// Iterations done.
        iteration: usize,
        /// Normalised residual (≤ 1 would be converged).
        residual: f64,
        /// The coupled value with the largest residual (`<instance>.<variable>` of its source).
        variable: String,
        /// Its last output.
        value: f64,
        /// The input it was computed from.
        previous: f64,
    },
    /// The interface residual became NaN or infinite.
    #[error("interface residual is not finite at t = {t} s, iteration {iteration} ('{variable}')")]
    NonFiniteResidual {
        /// End of the step (s).
        t: f64,
        /// Iteration.
        iteration: usize,
        /// Coupled value.
        variable: String,
    },
    /// A coupled value has a zero tolerance (atol = 0 and rtol·|value| = 0).
    #[error("coupling tolerance is zero for '{variable}' (atol = 0 and rtol·|value| = 0): give coupling.atol or rtol")]
    ZeroTolerance {
        /// Coupled value.
        variable: String,
    },
    /// The coupled values grow geometrically: the coupling (or a slave) is unstable.
    #[error(
        "the run diverged at t = {t:.4} s: '{variable}' grew from {from:.3e} (max up to t = {since:.4} s) to {to:.3e}, \
         ×10 about every {steps_per_decade:.0} steps, which no stable response does; {advice}"
    )]
    Diverged {
        /// Time of detection (s).
        t: f64,
        /// The coupled value that grew (`<instance>.<variable>` of its source).
        variable: String,
        /// Largest magnitude of its group up to `since`.
        from: f64,
        /// Largest magnitude now.
        to: f64,
        /// Reference time (s).
        since: f64,
        /// Observed growth rate.
        steps_per_decade: f64,
        /// What to do.
        advice: String,
    },
    /// The initial exchange in initialization mode did not reach a fixed point.
    #[error("the initial exchange in initialization mode did not converge in {passes} passes")]
    InitNotConverged {
        /// Passes made.
        passes: usize,
    },
    /// `step` before `initialize`.
    #[error("Master::step before Master::initialize")]
    NotInitialized,
    /// A name refers to an instance that the scenario does not have.
    #[error("{context}: no FMU instance '{instance}' (instances: {known})")]
    UnknownInstance {
        /// Where the name was given.
        context: String,
        /// The name.
        instance: String,
        /// The instances there are.
        known: String,
    },
    /// A name refers to a variable that the FMU does not have (or not with the needed causality).
    #[error("{context}: FMU '{instance}' has no {wanted} '{variable}'")]
    UnknownVariable {
        /// Where the name was given.
        context: String,
        /// Instance.
        instance: String,
        /// Variable.
        variable: String,
        /// What was needed ("variable", "output", "input", "parameter").
        wanted: &'static str,
    },
    /// A connection from an FMU to itself: no scheme can order it.
    #[error("{context}: '{variable}' would feed FMU '{instance}' from itself; no coupling scheme can order a link from an FMU to itself")]
    SelfLink {
        /// Where it was given.
        context: String,
        /// Instance.
        instance: String,
        /// Variable.
        variable: String,
    },
    /// An input with more than one source.
    #[error("input '{input}' has more than one source ({sources}); connect it explicitly ([[connection]]) or set connect_by_name = false on all but one FMU")]
    AmbiguousSource {
        /// `<instance>.<variable>` of the input.
        input: String,
        /// The candidate sources.
        sources: String,
    },
    /// No connection at all.
    #[error("no connections: no output of one FMU has the name of an input of another, and no [[connection]] is given")]
    NoConnections,
    /// A scenario value is invalid.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// Field path (e.g. `time.step`).
        field: String,
        /// Value as given.
        value: String,
        /// Why it is wrong.
        reason: String,
    },
    /// A scenario file cannot be read, parsed or validated.
    #[error("{message}")]
    ScenarioFile {
        /// The file.
        path: PathBuf,
        /// The whole message: `file:line: field 'f': reason` (`vbi_io::located`).
        message: String,
    },
    /// A file system operation failed.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A run beyond its step budget, refused before it runs: why it is that long, what it costs.
    #[error("the run would be too long ({why}): {budget}")]
    TooLong {
        /// What makes it long, with the scenario's fields (`time.end = … s at time.step = … s`).
        why: String,
        /// The request, its cost and the limit.
        budget: vbi_io::BudgetError,
    },
    /// The train never left the bridge.
    #[error("the train has not left the bridge after {t_max} s; give time.end")]
    NeverClear {
        /// Time limit (s).
        t_max: f64,
    },
    /// An output to write already exists (nothing was written).
    #[error("{path} already exists; remove it or choose another path (nothing was written)")]
    Exists {
        /// The path.
        path: PathBuf,
    },
}

fn fmt_messages(m: &[String]) -> String {
    if m.is_empty() {
        String::new()
    } else {
        format!(": {}", m.join(" | "))
    }
}

impl CosimError {
    /// An [`CosimError::Invalid`] from displayable parts.
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        CosimError::Invalid { field: field.into(), value: value.to_string(), reason: reason.into() }
    }

    /// An [`CosimError::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        CosimError::Io { path: path.into(), source }
    }
}
