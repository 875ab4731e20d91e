use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::na::{Point3, Vector3};

/// The bounded workspace: an axis-aligned box `[min, max]` in metres. Its lower z face is the
/// ground; a UAV whose body reaches below it has hit the ground, one whose centre leaves the box
/// otherwise has left the workspace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    /// The lowest corner, m (its z is the ground).
    pub min: Point3<f64>,
    /// The highest corner, m.
    pub max: Point3<f64>,
}

impl Workspace {
    /// The box from corner `min` to corner `max` (m; the scenario checks `min < max`).
    pub fn new(min: [f64; 3], max: [f64; 3]) -> Self {
        Workspace {
            min: Point3::from(min),
            max: Point3::from(max),
        }
    }

    /// Altitude of the ground (the lower z face), m.
    pub fn ground(&self) -> f64 {
        self.min.z
    }

    /// Whether a point lies inside the closed box, within [`Self::TOLERANCE`] (so a shape resting
    /// exactly on a face, whose rotated bounding box may overshoot by a rounding error, is inside).
    pub fn contains_point(&self, p: &Point3<f64>) -> bool {
        (0..3)
            .all(|k| p[k] >= self.min[k] - Self::TOLERANCE && p[k] <= self.max[k] + Self::TOLERANCE)
    }

    /// Slack of the containment tests, m.
    pub const TOLERANCE: f64 = 1e-9;

    /// Whether a box lies entirely inside the workspace.
    pub fn contains_aabb(&self, aabb: &Aabb) -> bool {
        self.contains_point(&aabb.mins) && self.contains_point(&aabb.maxs)
    }

    /// Extent of the box along each axis, m.
    pub fn size(&self) -> Vector3<f64> {
        self.max - self.min
    }
}
