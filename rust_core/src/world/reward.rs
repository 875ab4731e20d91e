use super::events::StepOutcome;
use crate::scenario::RewardSpec;

/// Per-agent rewards of one decision step (docs/environments.md), the one definition shared by every env
/// front end (single, vector, batch):
/// `(1 − team_share) · own_bits + team_share · team_bits / r − distance_penalty · metres −
/// energy_penalty · thrust_impulse − collision_penalty · [collided this step]`,
/// where `own_bits` is the entropy the agent's own measurements removed, `team_bits` the sum
/// over all `r` UAVs. An agent disabled before the step has all its own terms at zero but still
/// receives its team share; front ends drop the rewards of agents that are no longer playing.
pub fn step_rewards(spec: &RewardSpec, outcome: &StepOutcome, out: &mut [f64]) {
    let r = outcome.information_gain.len();
    let team_bits: f64 = outcome.information_gain.iter().sum();
    let team = if r > 0 { team_bits / r as f64 } else { 0.0 };
    for (j, reward) in out.iter_mut().enumerate().take(r) {
        *reward = (1.0 - spec.team_share) * outcome.information_gain[j] + spec.team_share * team
            - spec.distance_penalty * outcome.distance_flown[j]
            - spec.energy_penalty * outcome.thrust_impulse[j]
            - spec.collision_penalty * f64::from(u8::from(outcome.collided[j]));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_combine_as_documented() {
        let spec = RewardSpec {
            team_share: 0.25,
            distance_penalty: 0.1,
            energy_penalty: 0.01,
            collision_penalty: 10.0,
        };
        let outcome = StepOutcome {
            information_gain: vec![2.0, 0.0],
            distance_flown: vec![1.0, 3.0],
            thrust_impulse: vec![5.0, 0.0],
            collided: vec![false, true],
            ..StepOutcome::default()
        };
        let mut out = [0.0; 2];
        step_rewards(&spec, &outcome, &mut out);
        // team share: 0.25 · (2 + 0) / 2 = 0.25 each.
        assert!((out[0] - (0.75 * 2.0 + 0.25 - 0.1 - 0.05)).abs() < 1e-12);
        assert!((out[1] - (0.25 - 0.3 - 10.0)).abs() < 1e-12);
    }
}
