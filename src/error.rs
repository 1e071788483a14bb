//! Typed errors of the library. The binary wraps them with anyhow; the FMU maps them to fmi2Error.

use thiserror::Error;

/// A configuration value outside what the model can run.
#[derive(Debug, Clone, Error, PartialEq)]
#[error("invalid configuration: `{field}` = {value}: {allowed}")]
pub struct ConfigError {
    /// Dotted key of the offending field, e.g. `container.inner_radius_m`.
    pub field: String,
    /// The value given, as text.
    pub value: String,
    /// What is allowed, e.g. "must be in (0, container.outer_radius_m)".
    pub allowed: String,
}

impl ConfigError {
    /// Error for `field` holding `value`, with the allowed range in words.
    pub fn new(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        ConfigError {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// What the physics (`dem`, `absorber`, `structure`, `coupling`) fails with. It knows nothing
/// of FMI, zenoh or files; the layers above meet it as [`Error`] (each variant becomes the one
/// of the same name there).
#[derive(Debug, Clone, Error, PartialEq)]
pub enum SimError {
    /// Invalid configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// An input at the step boundary that cannot be used (NaN, infinite, absurd, bad step).
    #[error("invalid input `{name}` = {value}: {allowed}")]
    Input {
        /// Input name, e.g. `a_x`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The simulation left the physically meaningful range (non-finite state, escaped grain).
    #[error("simulation diverged at t = {time_s} s: {detail}")]
    Diverged {
        /// Simulated time (s).
        time_s: f64,
        /// What went wrong.
        detail: String,
    },
    /// Saved state bytes that do not decode.
    #[error("saved state: {0}")]
    State(String),
}

/// Result of the physics layers.
pub type SimResult<T> = std::result::Result<T, SimError>;

impl From<SimError> for Error {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Config(c) => Error::Config(c),
            SimError::Input { name, value, allowed } => Error::Input { name, value, allowed },
            SimError::Diverged { time_s, detail } => Error::Diverged { time_s, detail },
            SimError::State(m) => Error::Parse {
                path: "snapshot".into(),
                message: m,
            },
        }
    }
}

/// Everything the library's upper layers (the co-simulation glue, the FMI host, the bridge,
/// the jobs and studies) can fail with: the physics' [`SimError`] and [`ConfigError`] merged in,
/// and what those layers add (FMI calls and variables, the bridge, files).
#[derive(Debug, Error)]
pub enum Error {
    /// Invalid configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// An input at the step boundary that cannot be used (NaN, infinite, absurd, bad step).
    #[error("invalid input `{name}` = {value}: {allowed}")]
    Input {
        /// Input name, e.g. `a_x`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A co-simulation variable set outside its type or range.
    #[error("variable `{name}` = {value}: must be {allowed}")]
    Variable {
        /// Variable name.
        name: String,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: String,
    },
    /// An FMI call that returned fmi2Discard, fmi2Error or fmi2Fatal, with what the FMU logged.
    #[error("{call} returned status {status}: {}", if log.is_empty() { "(nothing logged)".to_string() } else { log.join(" | ") })]
    Fmi {
        /// The function.
        call: String,
        /// Its fmi2Status (2 Discard, 3 Error, 4 Fatal).
        status: i32,
        /// Messages logged during the call.
        log: Vec<String>,
    },
    /// The zenoh bridge or its client: transport, timeout or a refused request.
    #[error("bridge: {0}")]
    Bridge(String),
    /// A call that the object's state does not allow (step before initialisation, ...).
    #[error("{0}")]
    State(String),
    /// The simulation left the physically meaningful range (non-finite state, escaped grain).
    #[error("simulation diverged at t = {time_s} s: {detail}")]
    Diverged {
        /// Simulated time (s).
        time_s: f64,
        /// What went wrong.
        detail: String,
    },
    /// A configuration or data file could not be parsed.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
    /// File I/O.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

/// Result with the library's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
