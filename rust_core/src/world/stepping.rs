//! One decision step: its action checks and its physics sub-steps, in the module doc's order.
use parry3d_f64::na::Translation3;

use super::events::StepOutcome;
use super::state::{rebuild_moving_phase, World};
use crate::{interrupt, Error, Result};

/// The engine's one finiteness check of an action: UAV `uav`'s `action` has no NaN or infinite
/// entry, else [`Error::InvalidAction`] naming the agent (`uav_3`) and the index.
pub fn check_action_finite(uav: usize, action: &[f64; 4]) -> Result<()> {
    match action.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(Error::InvalidAction {
            agent: format!("uav_{uav}"),
            message: format!("action[{k}] is not finite ({})", action[k]),
        }),
        None => Ok(()),
    }
}

impl World {
    /// One decision step: `actions[j]` is UAV j's normalised action in [-1, 1]^4 (values outside
    /// are clipped; the flight module's action head of the UAV turns it into a physical command
    /// of the UAV's command kind).
    /// Actions of disabled UAVs are ignored. Runs `decision_period / physics_dt` sub-steps (see
    /// the module doc for their order).
    ///
    /// Errors, before anything changes: a finished episode → [`Error::InvalidState`]; a wrong
    /// number of actions or a non-finite entry → [`Error::InvalidAction`] naming the agent
    /// (`uav_3`) and the index.
    ///
    /// ```
    /// use rust_core::scenario::Scenario;
    /// use rust_core::world::World;
    ///
    /// let mut world = World::new(Scenario::builtin("paper_single")?)?;
    /// let start = world.uav_pose(0)?.translation.vector;
    /// let outcome = world.step(&[[1.0, 0.0, 0.0, 0.0]])?;
    /// let moved = (world.uav_pose(0)?.translation.vector - start).norm();
    /// // One decision period of 20 sub-steps has passed; the path flown is at least the chord.
    /// assert_eq!((world.steps(), world.substeps_per_step()), (1, 20));
    /// assert!(moved > 0.0 && outcome.distance_flown[0] >= moved - 1e-12);
    /// // One action per UAV, or nothing happens.
    /// assert!(world.step(&[]).is_err());
    /// assert_eq!(world.steps(), 1);
    /// # Ok::<(), rust_core::Error>(())
    /// ```
    pub fn step(&mut self, actions: &[[f64; 4]]) -> Result<StepOutcome> {
        let mut outcome = StepOutcome::default();
        self.step_into(actions, &mut outcome)?;
        Ok(outcome)
    }

    /// [`step`](Self::step), writing the outcome into `outcome` (its vectors are reused: no
    /// allocation once they have grown to size). On error `outcome` is left as it was.
    pub fn step_into(&mut self, actions: &[[f64; 4]], outcome: &mut StepOutcome) -> Result<()> {
        self.step_into_interruptible(actions, outcome, &mut interrupt::never)
    }

    /// [`step_into`](Self::step_into), asking `interrupted` every
    /// [`WORK_PER_POLL`](interrupt::WORK_PER_POLL) UAV sub-steps whether to stop. Stopped, it
    /// returns [`Error::Interrupted`] with the world as it was before the call (a step long
    /// enough to be polled keeps a copy of the world to go back to).
    pub fn step_into_interruptible(
        &mut self,
        actions: &[[f64; 4]],
        outcome: &mut StepOutcome,
        interrupted: &mut dyn FnMut() -> bool,
    ) -> Result<()> {
        if self.is_done() {
            return Err(Error::InvalidState(
                "the episode is over (terminated or truncated); call reset() first".into(),
            ));
        }
        let r = self.uavs.len();
        if actions.len() != r {
            return Err(Error::InvalidAction {
                agent: "actions".into(),
                message: format!("expected {r} actions (one per UAV), got {}", actions.len()),
            });
        }
        for (j, (uav, action)) in self.uavs.iter().zip(actions).enumerate() {
            if uav.alive {
                check_action_finite(j, action)?;
            }
        }
        let substeps = self.fixed.compiled.substeps as usize;
        let every = (interrupt::WORK_PER_POLL / r.max(1)).max(1);
        let mut before = (substeps > every).then(|| self.clone());
        for (j, (uav, action)) in self.uavs.iter_mut().zip(actions).enumerate() {
            if !uav.alive {
                continue;
            }
            let clipped = action.map(|v| v.clamp(-1.0, 1.0));
            let spec = &self.scenario.uavs[j];
            let command = spec
                .action
                .command(
                    uav.command,
                    &clipped,
                    || uav.vehicle.configuration_rate(),
                    &spec.limits,
                    self.scenario.decision_period,
                )
                .map_err(|e| Error::InvalidAction {
                    agent: format!("uav_{j}"),
                    message: e.to_string(),
                })?;
            uav.vehicle
                .set_command(command)
                .map_err(|e| Error::InvalidAction {
                    agent: format!("uav_{j}"),
                    message: e.to_string(),
                })?;
        }
        outcome.clear(r);
        for substep in 0..self.fixed.compiled.substeps {
            if before.is_some() && (substep as usize + 1) % every == 0 && interrupted() {
                if let Some(before) = before.take() {
                    *self = before;
                }
                return Err(Error::Interrupted);
            }
            self.substep(substep, outcome)?;
            if self.uavs.iter().all(|u| !u.alive) {
                break;
            }
        }
        self.beliefs.refresh(&self.fixed.compiled.sensors)?;
        self.steps += 1;
        self.exchange(Some(outcome))?;
        self.update_episode_end();
        outcome.terminated = self.terminated;
        outcome.truncated = self.truncated;
        self.add_step_totals(outcome);
        Ok(())
    }

    /// One physics sub-step: its five phases in the order of the module doc. Each phase borrows
    /// `fixed` plainly (`&*self.fixed`), not as an Arc clone: every world of a batch shares
    /// `fixed`, and its reference count would be a cache line all threads write to.
    fn substep(&mut self, substep: u32, outcome: &mut StepOutcome) -> Result<()> {
        self.advance_moving_obstacles();
        self.integrate_physics(outcome);
        self.spend_budgets(outcome);
        self.detect_collisions(substep, outcome);
        self.discover_nearby(substep, outcome);
        self.sense(substep, outcome)
    }

    /// Sub-step phase (1): moving obstacles.
    fn advance_moving_obstacles(&mut self) {
        let fixed = &*self.fixed;
        let dt = self.scenario.physics_dt;
        if !self.moving_poses.is_empty() {
            for (m, pose) in self.moving_poses.iter_mut().enumerate() {
                let mut position = pose.translation.vector;
                self.moving_motion[m].advance(
                    &mut position,
                    dt,
                    &fixed.moving_half[m],
                    &fixed.workspace,
                );
                pose.translation = Translation3::from(position);
            }
            rebuild_moving_phase(fixed, &self.moving_poses, &mut self.moving_phase);
        }
    }

    /// Sub-step phase (2): physics.
    fn integrate_physics(&mut self, outcome: &mut StepOutcome) {
        let dt = self.scenario.physics_dt;
        for (j, uav) in self.uavs.iter_mut().enumerate() {
            if !uav.alive {
                continue;
            }
            let before = uav.pose.translation.vector;
            uav.vehicle.substep(&mut self.rng);
            uav.refresh_pose();
            let travelled = (uav.pose.translation.vector - before).norm();
            uav.distance_flown += travelled;
            outcome.distance_flown[j] += travelled;
            outcome.thrust_impulse[j] += uav.vehicle.last_thrust_torque().0 * dt;
        }
    }
}
