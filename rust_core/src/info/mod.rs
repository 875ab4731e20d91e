//! Sensor models, Bayesian beliefs and information (paper Sec. II-B and III-B, eq. (3)-(7)).
//!
//! Layering: the bottom of the engine with `geometry`: imports nothing of the crate but the
//! snapshot codec; everything above may use it.

mod belief;
mod entropy;
mod gaussian_sensor;
mod information;
mod sample_limit;
mod sampling;
mod sensor_model;

pub use belief::Belief;
pub use entropy::{divergence_bits, entropy_bits, DIVERGENCE_FLOOR};
pub use gaussian_sensor::OutsideRange;
pub use information::{
    conditional_entropy, expected_posterior_entropy_per_class, information_value,
    reading_distribution,
};
pub use sample_limit::{check_sample_count, MAX_SAMPLES};
pub use sampling::sample_pmf_index;
pub use sensor_model::{SensorModel, MAX_CLASSES, OUT_OF_RANGE_READING};
