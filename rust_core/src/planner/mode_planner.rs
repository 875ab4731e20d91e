use nalgebra::Vector3;
use rand::Rng;

use super::escape_roadmap::{build_escape_roadmap, EscapeRoadmap};
use super::high_level_control::{high_level_reference, integrate_reference};
use super::params::PlannerParams;
use super::planning_space::PlanningSpace;
use crate::flight::bound_acceleration;

/// The escape subspace doubles in size after each escape that brought no measurement, up to
/// this many times.
const MAX_GROWTH_DOUBLINGS: u32 = 5;

/// Time (s) over which an escape waypoint approach slows down to arrive.
const APPROACH_TIME: f64 = 1.0;

/// Time constant (s) of the velocity tracking along an escape path.
const VELOCITY_LAG: f64 = 0.5;

/// The planner's modes, paper Sec. IV-A and Fig. 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlannerMode {
    /// Default: descend the potential's gradient (eq. (12)).
    GradientNavigation,
    /// Inside a C-target region: hold still until the measurement is taken.
    Measuring,
    /// Trapped in a local minimum: follow a roadmap path to a configuration of lower potential.
    MinimumEscaping,
}

impl PlannerMode {
    /// The mode's snake_case name.
    pub fn as_str(self) -> &'static str {
        match self {
            PlannerMode::GradientNavigation => "gradient_navigation",
            PlannerMode::Measuring => "measuring",
            PlannerMode::MinimumEscaping => "minimum_escaping",
        }
    }
}

/// The vehicle constants the high-level control needs (eq. (12)'s M and I, and the limits the
/// commanded acceleration must respect).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanningVehicle {
    /// Mass M (kg).
    pub mass: f64,
    /// Moment of inertia about the body z axis I (kg m²).
    pub yaw_inertia: f64,
    /// Largest acceleration the planner asks for (m/s²).
    pub max_accel: f64,
    /// Largest yaw acceleration the planner asks for (rad/s²).
    pub max_yaw_accel: f64,
    /// Cruise speed along escape paths (m/s).
    pub max_speed: f64,
}

/// What the UAV knows at a decision step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerInput {
    /// Configuration q = [x, y, z, θ].
    pub q: [f64; 4],
    /// Its rate q̇.
    pub q_dot: [f64; 4],
    /// Whether the FOV is in the C-target region of a target still worth measuring (V > 0):
    /// a measurement is coming.
    pub measurement_coming: bool,
    /// A point of the C-target region of the most attractive target worth escaping for (value
    /// at least `escape_min_value`), for the escape subspace; `None` when no target is worth it.
    pub c_target_point: Option<Vector3<f64>>,
    /// Decision period (s).
    pub dt: f64,
}

/// The planner's decision: the reference `q_r(t + dt)` and the acceleration it implies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannerOutput {
    /// The mode that produced the reference.
    pub mode: PlannerMode,
    /// `q_r(t + dt)`.
    pub reference: [f64; 4],
    /// Commanded acceleration over the period, bounded to the vehicle's limits.
    pub accel: [f64; 4],
}

/// The mode planner of one UAV: an explicit state machine over [`PlannerMode`] (Fig. 2).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModePlanner {
    mode: PlannerMode,
    stalled_for: f64,
    escaping_for: f64,
    waypoint: usize,
    roadmap: Option<EscapeRoadmap>,
    local_minima_detected: usize,
    idle_stalls: usize,
    escapes_without_measurement: u32,
    /// Where the UAV was when it last moved more than the trap radius, and for how long since.
    anchor: Option<Vector3<f64>>,
    anchored_for: f64,
}

impl Default for ModePlanner {
    fn default() -> Self {
        Self::new()
    }
}

impl ModePlanner {
    /// A planner in gradient-navigation mode.
    pub fn new() -> Self {
        ModePlanner {
            mode: PlannerMode::GradientNavigation,
            stalled_for: 0.0,
            escaping_for: 0.0,
            waypoint: 0,
            roadmap: None,
            local_minima_detected: 0,
            idle_stalls: 0,
            escapes_without_measurement: 0,
            anchor: None,
            anchored_for: 0.0,
        }
    }

    /// The current mode.
    pub fn mode(&self) -> PlannerMode {
        self.mode
    }

    /// Snapshot validation: finite timers and anchor, a consistent roadmap, its waypoint index
    /// within its path.
    pub(crate) fn check_restorable(&self) -> crate::Result<()> {
        let anchor = self.anchor.iter().flat_map(|a| a.iter().copied());
        let timers = [self.stalled_for, self.escaping_for, self.anchored_for];
        crate::snapshot::check_finite("planner timers", timers.into_iter().chain(anchor))?;
        let path_len = match &self.roadmap {
            Some(roadmap) => {
                roadmap.check_restorable()?;
                roadmap.path.len()
            }
            None => 0,
        };
        if self.waypoint > path_len {
            return Err(crate::Error::Snapshot(format!(
                "planner waypoint {} is beyond its path of {path_len}",
                self.waypoint
            )));
        }
        Ok(())
    }

    /// The last escape roadmap built (for plots), if any.
    pub fn roadmap(&self) -> Option<&EscapeRoadmap> {
        self.roadmap.as_ref()
    }

    /// How many times a local minimum was detected (stall with a vanishing gradient, no
    /// measurement coming and a target worth escaping for), whether or not an escape followed.
    pub fn local_minima_detected(&self) -> usize {
        self.local_minima_detected
    }

    /// How many stalls came with no target worth escaping for (see
    /// `PlannerParams::escape_min_value`): the UAV held instead of escaping.
    pub fn idle_stalls(&self) -> usize {
        self.idle_stalls
    }

    /// One decision: picks the mode (Fig. 2) and the reference for the next period.
    pub fn plan<S: PlanningSpace + ?Sized, R: Rng + ?Sized>(
        &mut self,
        input: &PlannerInput,
        space: &S,
        params: &PlannerParams,
        vehicle: &PlanningVehicle,
        rng: &mut R,
    ) -> PlannerOutput {
        if input.measurement_coming {
            self.leave_escape();
            self.escapes_without_measurement = 0;
            self.mode = PlannerMode::Measuring;
            return self.hold(input, vehicle);
        }
        if self.mode == PlannerMode::MinimumEscaping {
            // An escape goes on only while some target is still worth it.
            if input.c_target_point.is_some() {
                if let Some(output) = self.follow_roadmap(input, space, params, vehicle) {
                    return output;
                }
            }
            self.leave_escape();
        }
        self.mode = PlannerMode::GradientNavigation;
        let (_, gradient) = space.potential(&input.q);
        let (_, accel) = high_level_reference(
            &input.q,
            &input.q_dot,
            &gradient,
            vehicle.mass,
            vehicle.yaw_inertia,
            params.damping,
            vehicle.max_accel,
            vehicle.max_yaw_accel,
            input.dt,
        );
        self.watch_for_local_minimum(input, &gradient, space, params, rng);
        bounded_output(PlannerMode::GradientNavigation, input, accel, vehicle)
    }

    fn watch_for_local_minimum<S: PlanningSpace + ?Sized, R: Rng + ?Sized>(
        &mut self,
        input: &PlannerInput,
        gradient: &[f64; 4],
        space: &S,
        params: &PlannerParams,
        rng: &mut R,
    ) {
        let force = Vector3::new(gradient[0], gradient[1], gradient[2]).norm();
        let speed = Vector3::new(input.q_dot[0], input.q_dot[1], input.q_dot[2]).norm();
        let here = Vector3::new(input.q[0], input.q[1], input.q[2]);
        // Stalled: the paper's criterion, a vanishing gradient (and no speed to speak of).
        if force > params.gradient_threshold || speed > params.stall_speed {
            self.stalled_for = 0.0;
        } else {
            self.stalled_for += input.dt;
        }
        // Trapped: circling a minimum without settling (the controller's lag against stiff
        // repulsion can keep a UAV oscillating where the gradient never quite vanishes).
        match self.anchor {
            Some(anchor) if (here - anchor).norm() <= params.trap_radius => {
                self.anchored_for += input.dt
            }
            _ => {
                self.anchor = Some(here);
                self.anchored_for = 0.0;
            }
        }
        if self.stalled_for < params.stall_time && self.anchored_for < params.trap_time {
            return;
        }
        self.stalled_for = 0.0;
        self.anchor = None;
        // Nothing worth going for is not a trap: no local minimum, no escape.
        let Some(point) = input.c_target_point else {
            self.idle_stalls += 1;
            return;
        };
        self.local_minima_detected += 1;
        if !params.escape_enabled {
            return;
        }
        let growth = f64::from(1u32 << self.escapes_without_measurement.min(MAX_GROWTH_DOUBLINGS));
        self.escapes_without_measurement += 1;
        let roadmap = build_escape_roadmap(space, input.q, &point, params, growth, rng);
        let found = !roadmap.path.is_empty();
        self.roadmap = Some(roadmap);
        if found {
            self.mode = PlannerMode::MinimumEscaping;
            self.waypoint = 0;
            self.escaping_for = 0.0;
        }
    }

    /// Waypoint following towards the next milestone. `None` when the path is done or the
    /// escape timed out.
    fn follow_roadmap<S: PlanningSpace + ?Sized>(
        &mut self,
        input: &PlannerInput,
        space: &S,
        params: &PlannerParams,
        vehicle: &PlanningVehicle,
    ) -> Option<PlannerOutput> {
        self.escaping_for += input.dt;
        let path = &self.roadmap.as_ref()?.path;
        let here = Vector3::new(input.q[0], input.q[1], input.q[2]);
        while self.waypoint < path.len() {
            let w = &path[self.waypoint];
            if (Vector3::new(w[0], w[1], w[2]) - here).norm() > params.waypoint_tolerance {
                break;
            }
            self.waypoint += 1;
        }
        if self.waypoint >= path.len() || self.escaping_for > params.escape_timeout {
            return None;
        }
        let w = path[self.waypoint];
        // Fly at the vehicle's cruise speed towards the waypoint, slowing down over the last
        // APPROACH_TIME seconds of the way; track that velocity with time constant VELOCITY_LAG.
        let to_go = Vector3::new(w[0] - input.q[0], w[1] - input.q[1], w[2] - input.q[2]);
        let distance = to_go.norm();
        let speed = vehicle.max_speed.min(distance / APPROACH_TIME);
        let desired = if distance > 0.0 {
            to_go * (speed / distance)
        } else {
            Vector3::zeros()
        };
        let mut accel = [0.0; 4];
        for i in 0..3 {
            accel[i] = (desired[i] - input.q_dot[i]) / VELOCITY_LAG;
        }
        accel[3] = -input.q_dot[3] / VELOCITY_LAG;
        let push = space.repulsion(&input.q);
        for i in 0..4 {
            accel[i] -= push[i];
        }
        let output = bounded_output(PlannerMode::MinimumEscaping, input, accel, vehicle);
        Some(output)
    }

    fn hold(&self, input: &PlannerInput, vehicle: &PlanningVehicle) -> PlannerOutput {
        let mut accel = [0.0; 4];
        for (a, v) in accel.iter_mut().zip(input.q_dot) {
            *a = -v / input.dt;
        }
        bounded_output(PlannerMode::Measuring, input, accel, vehicle)
    }

    fn leave_escape(&mut self) {
        self.waypoint = 0;
        self.escaping_for = 0.0;
        self.stalled_for = 0.0;
        self.anchor = None;
    }
}

/// Bounds an acceleration to the vehicle's limits and integrates it over the period (eq. (2)).
fn bounded_output(
    mode: PlannerMode,
    input: &PlannerInput,
    accel: [f64; 4],
    vehicle: &PlanningVehicle,
) -> PlannerOutput {
    let mut accel = bound_acceleration(accel, vehicle.max_accel, vehicle.max_yaw_accel);
    // Keep the planned speed within the vehicle's limit: the controller caps speed only
    // approximately, and a fast UAV cannot stop within the obstacles' influence distance.
    let dt = input.dt;
    let next = Vector3::new(
        input.q_dot[0] + accel[0] * dt,
        input.q_dot[1] + accel[1] * dt,
        input.q_dot[2] + accel[2] * dt,
    );
    if next.norm() > vehicle.max_speed {
        let capped = next * (vehicle.max_speed / next.norm());
        for i in 0..3 {
            accel[i] = (capped[i] - input.q_dot[i]) / dt;
        }
        accel = bound_acceleration(accel, vehicle.max_accel, vehicle.max_yaw_accel);
    }
    PlannerOutput {
        mode,
        reference: integrate_reference(&input.q, &input.q_dot, &accel, input.dt),
        accel,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// A flat bowl with its minimum at the origin: a local minimum with no target there.
    struct Bowl;

    impl PlanningSpace for Bowl {
        fn repulsion(&self, _: &[f64; 4]) -> [f64; 4] {
            [0.0; 4]
        }
        fn potential(&self, q: &[f64; 4]) -> (f64, [f64; 4]) {
            let r2 = q[0] * q[0] + q[1] * q[1];
            (1e-4 * r2, [2e-4 * q[0], 2e-4 * q[1], 0.0, 0.0])
        }
        fn is_free(&self, _: &Vector3<f64>, _: f64) -> bool {
            true
        }
        fn segment_is_free(&self, _: &Vector3<f64>, _: &Vector3<f64>, _: f64) -> bool {
            true
        }
    }

    const VEHICLE: PlanningVehicle = PlanningVehicle {
        mass: 1.0,
        yaw_inertia: 0.02,
        max_accel: 3.0,
        max_yaw_accel: 2.0,
        max_speed: 2.0,
    };

    /// Flies the planner on eq. (2) (the planning model) for `steps` periods.
    fn fly(
        planner: &mut ModePlanner,
        q: &mut [f64; 4],
        q_dot: &mut [f64; 4],
        steps: usize,
        coming: bool,
    ) {
        let params = PlannerParams::default();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..steps {
            let input = PlannerInput {
                q: *q,
                q_dot: *q_dot,
                measurement_coming: coming,
                c_target_point: Some(Vector3::new(0.0, 0.0, 5.0)),
                dt: 0.1,
            };
            let out = planner.plan(&input, &Bowl, &params, &VEHICLE, &mut rng);
            for i in 0..4 {
                q[i] += q_dot[i] * 0.1 + 0.5 * out.accel[i] * 0.01;
                q_dot[i] += out.accel[i] * 0.1;
            }
        }
    }

    #[test]
    fn a_stall_without_measurement_is_a_local_minimum_and_escapes_to_the_region() {
        let mut planner = ModePlanner::new();
        let (mut q, mut q_dot) = ([0.0, 0.0, 1.0, 0.0], [0.0; 4]);
        // At the bottom of the Bowl, far from the C-target point (0, 0, 5): stalled.
        fly(&mut planner, &mut q, &mut q_dot, 25, false);
        assert_eq!(planner.local_minima_detected(), 1);
        assert_eq!(planner.mode(), PlannerMode::MinimumEscaping);
        assert!(planner.roadmap().is_some_and(|r| !r.path.is_empty()));
        // Following the roadmap brings the UAV to the region, then navigation resumes.
        fly(&mut planner, &mut q, &mut q_dot, 150, false);
        let goal_distance = (q[0].powi(2) + q[1].powi(2) + (q[2] - 5.0).powi(2)).sqrt();
        assert!(goal_distance < 1.0, "ended at {q:?}");
        assert_ne!(planner.mode(), PlannerMode::MinimumEscaping);
    }

    #[test]
    fn a_stall_with_nothing_worth_going_for_is_not_a_trap_and_an_escape_stops_without_one() {
        let params = PlannerParams::default();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut planner = ModePlanner::new();
        let input = |c_target_point| PlannerInput {
            q: [0.0, 0.0, 1.0, 0.0],
            q_dot: [0.0; 4],
            measurement_coming: false,
            c_target_point,
            dt: 0.1,
        };
        for _ in 0..25 {
            planner.plan(&input(None), &Bowl, &params, &VEHICLE, &mut rng);
        }
        assert_eq!(planner.local_minima_detected(), 0);
        assert_eq!(planner.idle_stalls(), 1);
        assert_eq!(planner.mode(), PlannerMode::GradientNavigation);
        // With a target worth it the same stall escapes; once none is, the escape is abandoned.
        for _ in 0..25 {
            planner.plan(
                &input(Some(Vector3::new(0.0, 0.0, 5.0))),
                &Bowl,
                &params,
                &VEHICLE,
                &mut rng,
            );
        }
        assert_eq!(planner.mode(), PlannerMode::MinimumEscaping);
        planner.plan(&input(None), &Bowl, &params, &VEHICLE, &mut rng);
        assert_eq!(planner.mode(), PlannerMode::GradientNavigation);
    }

    #[test]
    fn measuring_holds_the_uav_still() {
        let mut planner = ModePlanner::new();
        let (mut q, mut q_dot) = ([3.0, 0.0, 1.0, 0.0], [0.2, -0.1, 0.0, 0.0]);
        fly(&mut planner, &mut q, &mut q_dot, 5, true);
        assert_eq!(planner.mode(), PlannerMode::Measuring);
        assert!(q_dot.iter().all(|v| v.abs() < 1e-12), "{q_dot:?}");
        assert_eq!(planner.local_minima_detected(), 0);
    }
}
