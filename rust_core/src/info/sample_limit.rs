//! The bound on readings drawn in one sampling call, checked before the readings are allocated.
use crate::{Error, Result};

/// Most readings drawn in one `SensorModel` sampling call (128 MiB of int64).
pub const MAX_SAMPLES: usize = 1 << 24;

/// Checks a count `n` of readings to draw against [`MAX_SAMPLES`].
pub fn check_sample_count(field: &str, n: usize) -> Result<()> {
    if n > MAX_SAMPLES {
        return Err(Error::param(
            field,
            format!("must be at most {MAX_SAMPLES}, got {n}"),
        ));
    }
    Ok(())
}
