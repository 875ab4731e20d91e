//! Turning Python's `rng_or_seed` arguments into the engine's named generator (ChaCha8).
use pyo3::prelude::*;
use pyo3::types::PyInt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::errors::parameter_error;

/// `rng_or_seed` may be a non-negative `int` (seeds ChaCha8 directly, reproducible across
/// platforms) or a `numpy.random.Generator`, from which one 63-bit seed is drawn (so the
/// generator advances and repeated calls differ, as numpy users expect).
pub fn rng_from_py(rng_or_seed: &Bound<'_, PyAny>) -> PyResult<ChaCha8Rng> {
    if rng_or_seed.is_instance_of::<PyInt>() {
        let seed: u64 = rng_or_seed
            .extract()
            .map_err(|_| parameter_error("rng_or_seed", "an int seed must be in 0..2**64"))?;
        return Ok(ChaCha8Rng::seed_from_u64(seed));
    }
    if rng_or_seed.hasattr("integers")? {
        let seed: u64 = rng_or_seed
            .call_method1("integers", (0u64, i64::MAX as u64))?
            .extract()?;
        return Ok(ChaCha8Rng::seed_from_u64(seed));
    }
    Err(parameter_error(
        "rng_or_seed",
        format!(
            "must be an int seed or a numpy.random.Generator, got {}",
            rng_or_seed.get_type().name()?
        ),
    ))
}
