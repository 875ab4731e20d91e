//! Which model advances a vehicle: the full dynamics of eq. (1) or the planning model of eq. (2).
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Which model advances a vehicle (docs/environments.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DynamicsMode {
    /// Reference smoother + geometric controller + the rigid body of eq. (1).
    Full,
    /// The planning model of eq. (2), a double integrator on q = [x, y, z, θ].
    Kinematic,
}

impl FromStr for DynamicsMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "full" => Ok(DynamicsMode::Full),
            "kinematic" => Ok(DynamicsMode::Kinematic),
            _ => Err(Error::param(
                "dynamics_mode",
                format!("unknown dynamics mode {s:?}; expected \"full\" or \"kinematic\""),
            )),
        }
    }
}
