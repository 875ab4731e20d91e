use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::commands::action_from_plan;
use super::team_policy::{check_team, TeamPolicy};
use crate::interrupt::Poll;
use crate::planner::{
    attractive_potential, EscapeRoadmap, ModePlanner, PlannerInput, PlannerMode, PlannerParams,
    PlanningVehicle,
};
use crate::world::World;
use crate::Result;

/// Stream of the planner's generator, apart from the world's own streams (env indices).
const PLANNER_STREAM: u64 = 0x4150_465f_504c_414e; // "APF_PLAN"

/// The APF planners of every UAV of one world (paper Sec. IV): one [`ModePlanner`] per UAV, each
/// reading only the team's shared knowledge through [`World::planning_view`]. As a
/// [`TeamPolicy`] it batches like the grid baselines
/// ([`BatchTeams`](crate::batch::BatchTeams)).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ApfTeam {
    planners: Vec<ModePlanner>,
    rng: ChaCha8Rng,
}

impl ApfTeam {
    /// Planners for the `num_uavs` UAVs of a world; `seed` seeds the roadmap sampler (ChaCha8,
    /// its own stream), so the same seed gives the same escapes.
    pub fn new(num_uavs: usize, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(PLANNER_STREAM);
        ApfTeam {
            planners: vec![ModePlanner::new(); num_uavs],
            rng,
        }
    }

    /// Every planner's state (mode, timers, escape roadmap and path) and the roadmap sampler's
    /// generator as versioned bytes ([`crate::snapshot`]).
    pub fn snapshot(&self) -> Result<Vec<u8>> {
        crate::snapshot::encode(crate::snapshot::Kind::ApfTeam, self)
    }

    /// The team of `bytes` (from [`snapshot`](Self::snapshot)): it plans bit-identically to the
    /// team the bytes were taken from. Errors: [`crate::Error::Snapshot`].
    pub fn from_snapshot(bytes: &[u8]) -> Result<ApfTeam> {
        let team: ApfTeam = crate::snapshot::decode(crate::snapshot::Kind::ApfTeam, bytes)?;
        team.check_restorable(None)?;
        Ok(team)
    }

    /// Snapshot validation: every planner consistent, `num_uavs` of them when given.
    pub(crate) fn check_restorable(&self, num_uavs: Option<usize>) -> Result<()> {
        if let Some(n) = num_uavs {
            crate::snapshot::check_len("planners", self.planners.len(), n)?;
        }
        self.planners
            .iter()
            .try_for_each(ModePlanner::check_restorable)
    }

    /// Each UAV's current mode.
    pub fn modes(&self) -> Vec<PlannerMode> {
        self.planners.iter().map(ModePlanner::mode).collect()
    }

    /// UAV `uav`'s planner (its last roadmap, local-minimum count, …).
    pub fn planner(&self, uav: usize) -> Option<&ModePlanner> {
        self.planners.get(uav)
    }

    /// The last escape roadmap of UAV `uav`, if it built one.
    pub fn roadmap(&self, uav: usize) -> Option<&EscapeRoadmap> {
        self.planners.get(uav).and_then(ModePlanner::roadmap)
    }
}

impl TeamPolicy for ApfTeam {
    /// The whole team: its planners' modes, timers and roadmaps and the sampler's generator all
    /// change in a decision.
    type Progress = ApfTeam;

    /// Back to gradient navigation for every UAV, with the sampler reseeded.
    fn reset(&mut self, seed: u64) {
        *self = ApfTeam::new(self.planners.len(), seed);
    }

    /// One decision for every UAV of `world`: writes each live UAV's env action (normalised to
    /// `[-1, 1]⁴` for its action head: its command kind, or its desired velocity) into
    /// `actions`; disabled UAVs get zeros. A decision is not split by polls (an escape roadmap
    /// is built in one go), so an interrupted batch stops between worlds.
    fn decide(&mut self, world: &World, actions: &mut [[f64; 4]], _poll: &mut Poll) -> Result<()> {
        check_team(world, self.planners.len(), actions)?;
        let scenario = world.scenario();
        let params = &scenario.planner;
        let alive = world.alive();
        for (uav, action) in actions.iter_mut().enumerate().take(world.num_uavs()) {
            *action = [0.0; 4];
            if !alive[uav] {
                continue;
            }
            let spec = &scenario.uavs[uav];
            let input = PlannerInput {
                q: world.configuration(uav)?,
                q_dot: world.configuration_rate(uav)?,
                measurement_coming: measurement_coming(world, uav, params)?,
                c_target_point: most_attractive_target_point(world, uav)?,
                dt: scenario.decision_period,
            };
            // The potential is specific (per kg, see `PlannerParams`): unit mass, and the yaw
            // inertia per kg of mass.
            let vehicle = PlanningVehicle {
                mass: 1.0,
                yaw_inertia: spec.airframe.inertia[2] / spec.airframe.mass,
                max_accel: spec.limits.max_accel,
                max_yaw_accel: spec.limits.max_yaw_accel,
                max_speed: spec.limits.max_speed,
            };
            let space = world.planning_view(uav, None)?;
            let output = self.planners[uav].plan(&input, &space, params, &vehicle, &mut self.rng);
            *action = action_from_plan(world, uav, &input, &output)?;
        }
        Ok(())
    }

    fn progress(&self) -> ApfTeam {
        self.clone()
    }

    fn set_progress(&mut self, progress: ApfTeam) {
        *self = progress;
    }
}

/// A measurement is coming when the UAV's dwell timer runs for a target it still values
/// ([`World::attracting_value`] > 0 under `params`).
pub(super) fn measurement_coming(
    world: &World,
    uav: usize,
    params: &PlannerParams,
) -> Result<bool> {
    for t in 0..world.num_targets() {
        if world.dwell_count(uav, t)? > 0 && world.attracting_value(uav, t, params)? > 0.0 {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Among the targets worth escaping for (value at least `escape_min_value`), the one whose
/// attraction (eq. (11)) is strongest where the UAV is, and a point of its C-target region for
/// the escape subspace: straight above it at the UAV's altitude (inside the region for
/// downward-looking FOVs that reach the target from there).
pub(super) fn most_attractive_target_point(
    world: &World,
    uav: usize,
) -> Result<Option<Vector3<f64>>> {
    let params = &world.scenario().planner;
    let q = world.configuration(uav)?;
    let mut best: Option<(f64, usize)> = None;
    for t in 0..world.num_targets() {
        let value = world.planner_value(uav, t, params)?;
        if value <= 0.0 || value < params.escape_min_value || !world.uav_knows_target(uav, t)? {
            continue;
        }
        let rho = world.target_distance(uav, t, &q)?.distance;
        let u = attractive_potential(rho, value, params.sigma, params.a, params.eta2);
        if best.is_none_or(|(b, _)| u < b) {
            best = Some((u, t));
        }
    }
    let Some((_, t)) = best else {
        return Ok(None);
    };
    let target = world.target_pose(t)?.translation.vector;
    Ok(Some(Vector3::new(target.x, target.y, q[2])))
}
