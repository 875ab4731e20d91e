//! The number checks every spec's validation shares; errors name the field path.
use super::field_error::at;
use crate::Result;

/// `value` finite and > 0.
pub(crate) fn finite_positive(path: &str, value: f64) -> Result<()> {
    if !(value.is_finite() && value > 0.0) {
        return Err(at(path, format!("must be finite and > 0, got {value}")));
    }
    Ok(())
}

/// `value` finite and >= 0.
pub(crate) fn finite_non_negative(path: &str, value: f64) -> Result<()> {
    if !(value.is_finite() && value >= 0.0) {
        return Err(at(path, format!("must be finite and >= 0, got {value}")));
    }
    Ok(())
}

/// Every entry of `values` finite (the error names the first other entry, `path[k]`).
pub(crate) fn finite_vector(path: &str, values: &[f64]) -> Result<()> {
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(at(format!("{path}[{k}]"), "must be finite"));
    }
    Ok(())
}
