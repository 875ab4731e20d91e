use serde::{Deserialize, Serialize};

use super::switch_network::SwitchNetwork;
use crate::policies::grid::BaselineParams;
use crate::{Error, Result};

/// The parameters of the learned switch rule ([`LearnedSwitchTeam`](super::LearnedSwitchTeam)).
/// A plain struct with documented defaults, like rapier's `IntegrationParameters`; from Python a
/// dict of the fields to change (`network` a dict of [`SwitchNetwork`] fields, `base` of
/// [`BaselineParams`] fields), unknown fields refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnedSwitchParams {
    /// Candidate goals per UAV and choice, k: the informative greedy's k best goals for it (its
    /// own goal first). 1 leaves no choice (the informative greedy). Default 2; valid 1..=32.
    pub candidates: usize,
    /// How much (bits) a candidate's predicted gain must exceed for the UAV to leave the
    /// greedy's goal for it. Default 0; valid [-100, 100].
    pub margin: f64,
    /// Distance budget per UAV the budget feature counts against, m; 0: the scenario's
    /// `budget.distance` (none when that is 0 too). Default 0; valid [0, 1e7].
    pub distance_budget: f64,
    /// The gain predictor. Default: predicts no gain (the rule is the informative greedy).
    pub network: SwitchNetwork,
    /// The informative greedy's parameters (the base policy). Default `BaselineParams::default()`.
    pub base: BaselineParams,
}

impl Default for LearnedSwitchParams {
    fn default() -> Self {
        LearnedSwitchParams {
            candidates: 2,
            margin: 0.0,
            distance_budget: 0.0,
            network: SwitchNetwork::default(),
            base: BaselineParams::default(),
        }
    }
}

impl LearnedSwitchParams {
    /// Every field within its documented range; the error names the field (`base.cell_size`,
    /// `network.hidden_bias[3]`).
    pub fn validate(&self) -> Result<()> {
        if !(1..=32).contains(&self.candidates) {
            return Err(Error::param(
                "candidates",
                format!("must be in 1..=32, got {}", self.candidates),
            ));
        }
        if !(self.margin.is_finite() && (-100.0..=100.0).contains(&self.margin)) {
            return Err(Error::param(
                "margin",
                format!("must be in [-100, 100], got {}", self.margin),
            ));
        }
        if !(self.distance_budget.is_finite() && (0.0..=1e7).contains(&self.distance_budget)) {
            return Err(Error::param(
                "distance_budget",
                format!("must be in [0, 1e7], got {}", self.distance_budget),
            ));
        }
        self.network.validate()?;
        self.base.validate().map_err(|e| match e {
            Error::InvalidParameter { field, message } => {
                Error::param(format!("base.{field}"), message)
            }
            other => other,
        })
    }
}
