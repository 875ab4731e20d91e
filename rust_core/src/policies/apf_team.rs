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

#[cfg(test)]
mod tests {
    // The `apf_plus` extensions and Sec. V-A's rule on small worlds: each threshold is checked on
    // both sides of its value (a mutation that zeroes it or halves it flips an assertion), and the
    // zeroing rule against the definition (same sensor model: worthless; other model: untouched).
    use super::*;
    use crate::planner::{PlannerMode, PlannerParams, ValueZeroing};
    use crate::scenario::Scenario;
    use crate::world::World;

    /// UAV 0 (wide, σ = 5) right above target 0, UAV 1 (wide) and UAV 2 (precise) far from it;
    /// target 1 right below UAV 2. Target 0's class is 15 (within the precise sensor's [5, 25]). `planner` is the scenario's `[planner]` table.
    fn world(planner: &str) -> World {
        let text = format!(
            r#"
dwell_time = 0.3
[workspace]
min = [0.0, 0.0, 0.0]
max = [80.0, 80.0, 20.0]
[planner]
{planner}
[[uavs]]
position = [10.0, 10.0, 8.0]
sensor = {{ kind = "gaussian", sigma = 5.0 }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[uavs]]
position = [70.0, 10.0, 8.0]
sensor = {{ kind = "gaussian", sigma = 5.0 }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[uavs]]
position = [40.0, 70.0, 8.0]
sensor = {{ kind = "range_limited", lo = 5, hi = 25, sigma = 0.1, outside = "confined" }}
fov = {{ shape = "cone", half_angle = 0.5, range = 20.0 }}
[[targets]]
position = [10.0, 10.0, 0.5]
true_class = 15
[[targets]]
position = [40.0, 70.0, 0.5]
"#
        );
        let mut world = World::new(Scenario::from_toml(&text).expect("valid")).expect("world");
        world.reset(3);
        world
    }

    /// Hovers every UAV (zero actions) until UAV 0 has measured target 0.
    fn until_uav0_measures(world: &mut World) {
        let hover = vec![[0.0; 4]; world.num_uavs()];
        for _ in 0..50 {
            if world.measured_by(0, 0).unwrap() {
                return;
            }
            world.step(&hover).expect("step");
        }
        panic!("UAV 0 never measured target 0");
    }

    #[test]
    fn paper_rule_zeroes_the_value_for_every_uav_with_the_measuring_sensor_only() {
        let mut world = world("");
        until_uav0_measures(&mut world);
        let paper = PlannerParams::paper();
        let plus = PlannerParams::plus();
        // UAV 1 carries UAV 0's sensor: worthless under Sec. V-A, its own expected bits per UAV.
        let own = world.information_value(1, 0).unwrap();
        assert!(own > 0.3, "a second σ = 5 reading is worth {own} bits");
        assert_eq!(world.planner_value(1, 0, &paper).unwrap(), 0.0);
        assert_eq!(world.planner_value(1, 0, &plus).unwrap(), own);
        assert_eq!(world.attracting_value(1, 0, &paper).unwrap(), 0.0);
        // UAV 2's sensor has not measured it: untouched by either rule.
        let precise = world.information_value(2, 0).unwrap();
        assert!(precise > 0.0);
        assert_eq!(world.planner_value(2, 0, &paper).unwrap(), precise);
        // The measuring UAV itself: zero under both.
        assert_eq!(world.planner_value(0, 0, &paper).unwrap(), 0.0);
        assert_eq!(world.planner_value(0, 0, &plus).unwrap(), 0.0);
        // An unmeasured target keeps its value under the paper's rule.
        assert!(world.planner_value(1, 1, &paper).unwrap() > 3.0);
        let per_uav = PlannerParams {
            value_zeroing: ValueZeroing::PerUav,
            ..paper
        };
        assert_eq!(world.planner_value(1, 0, &per_uav).unwrap(), own);
    }

    /// The precise UAV 2 above target 1 (uniform prior: 0.36 bits to it, 3.67 to the wide UAVs):
    /// with `attraction_min_value` above its value the target is left to the wide teammates, below
    /// it the precise UAV holds to measure. The threshold is set at 1.5 × and 0.9 × the value, so
    /// replacing it by 0 or halving it where the team reads it flips the first case.
    #[test]
    fn attraction_threshold_leaves_a_low_value_to_a_teammate_on_both_sides_of_it() {
        let probe = world("");
        let own = probe.information_value(2, 1).unwrap();
        let teammate = probe.information_value(0, 1).unwrap();
        assert!(own > 0.2 && own < 0.5 && teammate > 3.0, "{own} {teammate}");
        for (factor, held) in [(1.5, false), (0.9, true)] {
            let mut world = world(&format!("attraction_min_value = {}", factor * own));
            // One hovering step starts UAV 2's dwell timer on target 1.
            world.step(&[[0.0; 4]; 3]).unwrap();
            assert!(world.dwell_count(2, 1).unwrap() > 0);
            assert!(!world.measured_by(2, 1).unwrap());
            let params = world.scenario().planner.clone();
            assert_eq!(
                measurement_coming(&world, 2, &params).unwrap(),
                held,
                "× {factor}"
            );
            let expected = if held { own } else { 0.0 };
            assert_eq!(world.attracting_value(2, 1, &params).unwrap(), expected);
            // Through the team: measuring mode only when the target is held.
            let mut team = ApfTeam::new(3, 0);
            let mut actions = vec![[0.0; 4]; 3];
            team.act(&world, &mut actions).unwrap();
            let mode = team.modes()[2];
            assert_eq!(mode == PlannerMode::Measuring, held, "× {factor}: {mode:?}");
        }
    }

    /// `escape_min_value` at 1.5 × and 0.9 × the precise UAV 2's 0.36 bits (uniform priors: the
    /// same on both targets): no escape goal above it, a goal below it.
    #[test]
    fn escape_threshold_keeps_low_values_out_of_escapes_on_both_sides_of_it() {
        let probe = world("");
        let own = probe.information_value(2, 1).unwrap();
        assert_eq!(probe.information_value(2, 0).unwrap(), own);
        for (factor, goal) in [(1.5, false), (0.9, true)] {
            let world = world(&format!("escape_min_value = {}", factor * own));
            let point = most_attractive_target_point(&world, 2).unwrap();
            assert_eq!(point.is_some(), goal, "× {factor}: {point:?}");
        }
    }
}
