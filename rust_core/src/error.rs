//! The engine's one error type. Every fallible call in `rust_core` returns [`Result`]; the
//! bindings map each variant to one Python exception class (see `bindings/src/errors.rs`).

/// Everything that can go wrong in the engine because of its input.
///
/// Messages name the field, argument, agent or index at fault so that a user can fix the input
/// without reading the engine's code.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A constructor or function argument is out of its domain (`field` names it).
    #[error("{field}: {message}")]
    InvalidParameter {
        /// The argument at fault.
        field: String,
        /// What is wrong with it.
        message: String,
    },

    /// A reading that has zero probability under the current belief and sensor model: Bayes'
    /// rule (eq. (4)) has no posterior for it.
    #[error("reading {reading}: impossible under the current belief and sensor model (p(z) = 0)")]
    ImpossibleReading {
        /// The reading (a sensor label).
        reading: i64,
    },

    /// A scenario file or override is malformed; `path` is the field path (e.g. `uavs[1].sensor.sigma`).
    #[error("{path}: {message}")]
    Scenario {
        /// The field path.
        path: String,
        /// What is wrong with the field.
        message: String,
    },

    /// An action for an agent is malformed (wrong length, not finite, unknown agent).
    #[error("{agent}: {message}")]
    InvalidAction {
        /// The agent whose action it is.
        agent: String,
        /// What is wrong with the action.
        message: String,
    },

    /// The call does not fit the environment's state (e.g. stepping before reset or after the end).
    #[error("{0}")]
    InvalidState(String),

    /// A long call stopped because its caller's interrupt hook asked it to (Ctrl-C in Python;
    /// see [`crate::interrupt`]). What the call had changed is said by the call's doc.
    #[error("interrupted")]
    Interrupted,

    /// Snapshot bytes that cannot be restored: another format version, another kind of object,
    /// truncated, corrupted, or a state that does not fit the object (see [`crate::snapshot`]).
    #[error("snapshot: {0}")]
    Snapshot(String),
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn param(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::InvalidParameter {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// `Result` with the engine's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
