use serde::{Deserialize, Serialize};

use crate::policies::goal_features::GOAL_FEATURES;
use crate::{Error, Result};

/// The inputs of a [`SwitchNetwork`]: the greedy's own goal's features, then the candidate's.
pub const SWITCH_INPUTS: usize = 2 * GOAL_FEATURES;

/// The most hidden units a [`SwitchNetwork`] may have (bounds what a parameter file allocates).
pub const MAX_HIDDEN: usize = 1024;

/// A one-hidden-layer network predicting a candidate goal's gain over the informative greedy's
/// own (bits of entropy removed within the budget) from the two goals'
/// [`goal_features`](crate::policies::goal_features): `x = (features − input_mean) ×
/// input_scale`, `gain = output_weights · tanh(hidden_weights x + hidden_bias) + output_bias`.
/// The default has no hidden unit and a zero bias: it predicts no gain anywhere, so the switch
/// rule never leaves the greedy's goal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwitchNetwork {
    /// Subtracted from the inputs; [`SWITCH_INPUTS`] finite values. Default zeros.
    pub input_mean: Vec<f64>,
    /// Multiplies the centred inputs; [`SWITCH_INPUTS`] finite values. Default ones.
    pub input_scale: Vec<f64>,
    /// One row of [`SWITCH_INPUTS`] finite weights per hidden unit, at most [`MAX_HIDDEN`] rows.
    /// Default none.
    pub hidden_weights: Vec<Vec<f64>>,
    /// One finite bias per hidden unit. Default none.
    pub hidden_bias: Vec<f64>,
    /// One finite weight per hidden unit. Default none.
    pub output_weights: Vec<f64>,
    /// The output's bias, bits; finite. Default 0.
    pub output_bias: f64,
}

impl Default for SwitchNetwork {
    fn default() -> Self {
        SwitchNetwork {
            input_mean: vec![0.0; SWITCH_INPUTS],
            input_scale: vec![1.0; SWITCH_INPUTS],
            hidden_weights: Vec::new(),
            hidden_bias: Vec::new(),
            output_weights: Vec::new(),
            output_bias: 0.0,
        }
    }
}

impl SwitchNetwork {
    /// Every size and value as documented; the error names the field (`network.hidden_bias`)
    /// and the index at fault.
    pub fn validate(&self) -> Result<()> {
        let hidden = self.hidden_weights.len();
        if hidden > MAX_HIDDEN {
            return Err(Error::param(
                "network.hidden_weights",
                format!("at most {MAX_HIDDEN} hidden units, got {hidden}"),
            ));
        }
        // `why` says where a size comes from when it is another field's.
        let sized = |name: &str, values: &[f64], len: usize, why: &str| -> Result<()> {
            if values.len() != len {
                return Err(Error::param(
                    format!("network.{name}"),
                    format!("must have {len} values{why}, got {}", values.len()),
                ));
            }
            match values.iter().position(|v| !v.is_finite()) {
                Some(i) => Err(Error::param(
                    format!("network.{name}[{i}]"),
                    format!("must be finite, got {}", values[i]),
                )),
                None => Ok(()),
            }
        };
        let per_unit = " (one per row of network.hidden_weights)";
        sized("input_mean", &self.input_mean, SWITCH_INPUTS, "")?;
        sized("input_scale", &self.input_scale, SWITCH_INPUTS, "")?;
        for (j, row) in self.hidden_weights.iter().enumerate() {
            sized(&format!("hidden_weights[{j}]"), row, SWITCH_INPUTS, "")?;
        }
        sized("hidden_bias", &self.hidden_bias, hidden, per_unit)?;
        sized("output_weights", &self.output_weights, hidden, per_unit)?;
        sized("output_bias", &[self.output_bias], 1, "")
    }

    /// The predicted gain (bits) of the candidate whose features follow the greedy goal's in
    /// `inputs`. Needs a validated network.
    pub fn predict(&self, inputs: &[f64; SWITCH_INPUTS]) -> f64 {
        let mut x = [0.0; SWITCH_INPUTS];
        for (i, value) in x.iter_mut().enumerate() {
            *value = (inputs[i] - self.input_mean[i]) * self.input_scale[i];
        }
        let hidden = self
            .hidden_weights
            .iter()
            .zip(&self.hidden_bias)
            .map(|(row, b)| (row.iter().zip(&x).map(|(w, v)| w * v).sum::<f64>() + b).tanh());
        hidden
            .zip(&self.output_weights)
            .map(|(h, w)| h * w)
            .sum::<f64>()
            + self.output_bias
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn predicts_the_formula_of_its_doc() {
        // One hidden unit reading input 3 (scaled by 2 after centring on 1) and input 10.
        let mut weights = vec![0.0; SWITCH_INPUTS];
        (weights[3], weights[10]) = (0.5, -1.0);
        let mut network = SwitchNetwork {
            hidden_weights: vec![weights],
            hidden_bias: vec![0.25],
            output_weights: vec![3.0],
            output_bias: -0.5,
            ..SwitchNetwork::default()
        };
        (network.input_mean[3], network.input_scale[3]) = (1.0, 2.0);
        network.validate().unwrap();
        let mut inputs = [0.0; SWITCH_INPUTS];
        (inputs[3], inputs[10]) = (2.0, 0.75);
        let expected = 3.0 * (0.5 * (2.0 - 1.0) * 2.0 - 0.75 + 0.25f64).tanh() - 0.5;
        assert!((network.predict(&inputs) - expected).abs() < 1e-15);
        assert_eq!(SwitchNetwork::default().predict(&inputs), 0.0);
    }

    #[test]
    fn refuses_bad_sizes_and_values_naming_the_field() {
        let message = |network: SwitchNetwork| network.validate().unwrap_err().to_string();
        let short = SwitchNetwork {
            input_mean: vec![0.0; 3],
            ..SwitchNetwork::default()
        };
        assert!(message(short).contains("network.input_mean"));
        let mut nan = SwitchNetwork {
            hidden_weights: vec![vec![0.0; SWITCH_INPUTS]],
            hidden_bias: vec![0.0],
            output_weights: vec![1.0],
            ..SwitchNetwork::default()
        };
        nan.hidden_weights[0][5] = f64::NAN;
        assert!(message(nan).contains("network.hidden_weights[0][5]"));
        let unpaired = SwitchNetwork {
            hidden_weights: vec![vec![0.0; SWITCH_INPUTS]],
            ..SwitchNetwork::default()
        };
        assert!(message(unpaired).contains("network.hidden_bias"));
        let huge = SwitchNetwork {
            hidden_weights: vec![Vec::new(); MAX_HIDDEN + 1],
            ..SwitchNetwork::default()
        };
        assert!(message(huge).contains("at most"));
    }
}
