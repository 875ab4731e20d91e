//! Scenario errors that name the field at fault: the lowest layer of the scenario module (the
//! limits, the start regions, the reader and validation all report through it).
use crate::Error;

/// A scenario error at `path`.
pub(crate) fn at(path: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Scenario {
        path: path.into(),
        message: message.into(),
    }
}

/// Re-roots an engine error under the scenario path `prefix` (e.g. `sigma` → `uavs[1].sensor.sigma`).
pub(crate) fn under(prefix: &str, err: Error) -> Error {
    match err {
        Error::InvalidParameter { field, message } => at(format!("{prefix}.{field}"), message),
        Error::Scenario { path, message } => at(format!("{prefix}.{path}"), message),
        other => at(prefix, other.to_string()),
    }
}
