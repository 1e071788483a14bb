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

impl SimError {
    /// The same error with a configuration error's field renamed by `f` (to name what the
    /// user set: an FMU parameter, a study case); other errors pass unchanged.
    pub fn renamed(self, f: impl FnOnce(&str) -> String) -> Self {
        match self {
            SimError::Config(c) => SimError::Config(ConfigError { field: f(&c.field), ..c }),
            other => other,
        }
    }
}

/// Everything the library's upper layers (the co-simulation glue, the FMI host, the bridge,
/// the jobs and studies) can fail with: the physics' [`SimError`], each layer's own error, and
/// what the glue adds (variables, call order, files).
#[derive(Debug, Error)]
pub enum Error {
    /// The physics refused or failed: configuration, step input, divergence, saved state.
    #[error(transparent)]
    Sim(#[from] SimError),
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
    /// An FMU loaded by the host failed a call.
    #[cfg(feature = "host")]
    #[error(transparent)]
    Fmi(#[from] crate::host::FmiError),
    /// The zenoh bridge or its client.
    #[cfg(feature = "bridge")]
    #[error(transparent)]
    Bridge(#[from] crate::bridge::BridgeError),
    /// A call that the object's state does not allow (step before initialisation, ...).
    #[error("{0}")]
    State(String),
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

impl From<ConfigError> for Error {
    fn from(e: ConfigError) -> Self {
        Error::Sim(SimError::Config(e))
    }
}

impl Error {
    /// An input at the step boundary that cannot be used.
    pub fn input(name: &'static str, value: f64, allowed: &'static str) -> Self {
        Error::Sim(SimError::Input { name, value, allowed })
    }

    /// The simulation left the physically meaningful range at `time_s`.
    pub fn diverged(time_s: f64, detail: impl Into<String>) -> Self {
        Error::Sim(SimError::Diverged {
            time_s,
            detail: detail.into(),
        })
    }

    /// The configuration error inside, if this is one.
    pub fn as_config(&self) -> Option<&ConfigError> {
        match self {
            Error::Sim(SimError::Config(c)) => Some(c),
            _ => None,
        }
    }

    /// The same error with a configuration error's field renamed by `f`; others unchanged.
    pub fn renamed(self, f: impl FnOnce(&str) -> String) -> Self {
        match self {
            Error::Sim(e) => Error::Sim(e.renamed(f)),
            other => other,
        }
    }

    /// Whether the call was refused before it changed anything (a bad step input or a call
    /// out of order), so the caller may retry with correct arguments: FMI's fmi2Discard /
    /// fmi2Error-and-go-on, the bridge's refused reply, as against a failed model.
    pub fn is_refusal(&self) -> bool {
        matches!(self, Error::Sim(SimError::Input { .. }) | Error::State(_))
    }
}

/// Result with the library's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
