use nalgebra::Vector3;

/// What the APF planner needs to know of the world, from one UAV's point of view (its shared
/// knowledge of targets and obstacles). The world implements it; tests implement it with
/// closed-form shapes.
pub trait PlanningSpace {
    /// The potential of eq. (8) and its gradient, eq. (9), at configuration `q = [x, y, z, θ]`.
    fn potential(&self, q: &[f64; 4]) -> (f64, [f64; 4]);

    /// The gradient of the repulsive terms of eq. (8) alone (obstacles, other UAVs) at `q`:
    /// escape paths are followed with it added, so that they keep clear of moving obstacles
    /// and other UAVs, which the roadmap did not see, and of the controller's lag.
    fn repulsion(&self, q: &[f64; 4]) -> [f64; 4];

    /// Whether a UAV centred at `position` keeps `clearance` (m) from every known obstacle and
    /// stays inside the workspace.
    fn is_free(&self, position: &Vector3<f64>, clearance: f64) -> bool;

    /// Whether the straight flight from `from` to `to` keeps `clearance` (m) all along.
    fn segment_is_free(&self, from: &Vector3<f64>, to: &Vector3<f64>, clearance: f64) -> bool;
}

/// The position part [x, y, z] of a configuration q = [x, y, z, θ].
pub(super) fn position(q: &[f64; 4]) -> Vector3<f64> {
    Vector3::new(q[0], q[1], q[2])
}
