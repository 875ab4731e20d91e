//! A closed-form planning space for the roadmap tests: a wall with one passage.
use nalgebra::Vector3;

use super::planning_space::PlanningSpace;

/// A wall in the plane x = 0 spanning |y| ≤ 10 except for a passage at 6 ≤ y ≤ 8 (clearance
/// thickens the wall and narrows the passage), and a potential that only falls with the
/// distance to a goal.
pub(super) struct WallSpace {
    pub goal: Vector3<f64>,
}

impl WallSpace {
    fn blocked(p: &Vector3<f64>, clearance: f64) -> bool {
        p.x.abs() < 0.25 + clearance
            && p.y.abs() <= 10.0
            && !(6.0 + clearance..=8.0 - clearance).contains(&p.y)
    }
}

impl PlanningSpace for WallSpace {
    fn repulsion(&self, _: &[f64; 4]) -> [f64; 4] {
        [0.0; 4]
    }
    fn potential(&self, q: &[f64; 4]) -> (f64, [f64; 4]) {
        let d = Vector3::new(q[0], q[1], q[2]) - self.goal;
        (d.norm(), [0.0; 4])
    }
    fn is_free(&self, p: &Vector3<f64>, clearance: f64) -> bool {
        !Self::blocked(p, clearance)
    }
    fn segment_is_free(&self, a: &Vector3<f64>, b: &Vector3<f64>, clearance: f64) -> bool {
        (0..=400).all(|i| !Self::blocked(&a.lerp(b, i as f64 / 400.0), clearance))
    }
}
