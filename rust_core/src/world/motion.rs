use parry3d_f64::na::Vector3;

use crate::geometry::Workspace;
use crate::scenario::MotionSpec;

/// The runtime state of an obstacle's motion (see [`MotionSpec`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ObstacleMotion {
    /// Never moves.
    Static,
    /// Constant velocity (m/s), reflected off the workspace faces.
    Bounce {
        /// m/s, world frame.
        velocity: Vector3<f64>,
    },
    /// Loop `points` at `speed` m/s; `next` indexes the point being headed for.
    Waypoints {
        /// The points, m.
        points: Vec<Vector3<f64>>,
        /// m/s.
        speed: f64,
        /// Index of the point headed for.
        next: usize,
    },
}

impl ObstacleMotion {
    /// The motion at the start of an episode for an obstacle starting at `start`; a waypoint loop
    /// runs start → `points[0]` → … → start.
    pub fn new(spec: &MotionSpec, start: Vector3<f64>) -> Self {
        match spec {
            MotionSpec::Static => ObstacleMotion::Static,
            MotionSpec::Bounce { velocity } => ObstacleMotion::Bounce {
                velocity: Vector3::from(*velocity),
            },
            MotionSpec::Waypoints { points, speed } => {
                let mut loop_points: Vec<Vector3<f64>> =
                    points.iter().map(|p| Vector3::from(*p)).collect();
                loop_points.push(start);
                ObstacleMotion::Waypoints {
                    points: loop_points,
                    speed: *speed,
                    next: 0,
                }
            }
        }
    }

    /// Snapshot validation: `self` must be a state `fresh` (the motion at the episode start) can
    /// reach: the same kind, the same loop and speed, a finite velocity, a waypoint in the loop.
    pub(crate) fn check_restorable(&self, fresh: &ObstacleMotion) -> crate::Result<()> {
        let fits = match (self, fresh) {
            (ObstacleMotion::Static, ObstacleMotion::Static) => true,
            (ObstacleMotion::Bounce { velocity }, ObstacleMotion::Bounce { velocity: fresh }) => {
                // A bounce only turns components inwards: their sizes are the scenario's.
                velocity
                    .iter()
                    .zip(fresh.iter())
                    .all(|(v, f)| v.abs() == f.abs())
            }
            (
                ObstacleMotion::Waypoints {
                    points,
                    speed,
                    next,
                },
                ObstacleMotion::Waypoints {
                    points: fresh_points,
                    speed: fresh_speed,
                    ..
                },
            ) => points == fresh_points && speed == fresh_speed && *next < points.len(),
            _ => false,
        };
        if !fits {
            return Err(crate::Error::Snapshot(
                "an obstacle's motion does not fit the scenario's".into(),
            ));
        }
        Ok(())
    }

    /// The box (per-axis low and high corners, m) the centre of an obstacle whose motion is
    /// `self`, started at `start` with box half-sizes `half`, stays in: the hull of the start and
    /// the loop's points for waypoints; of the start and the workspace shrunk by the half-sizes
    /// for a bounce (a reflection puts the centre back between those faces). A margin of 1e-6
    /// of the coordinates' scale covers the rounding of the steps.
    pub(crate) fn reachable_box(
        &self,
        start: &Vector3<f64>,
        half: &Vector3<f64>,
        workspace: &Workspace,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (mut low, mut high) = (*start, *start);
        let mut include = |p: &Vector3<f64>| {
            low = low.inf(p);
            high = high.sup(p);
        };
        match self {
            ObstacleMotion::Static => {}
            ObstacleMotion::Bounce { .. } => {
                include(&(workspace.min.coords + half));
                include(&(workspace.max.coords - half));
            }
            ObstacleMotion::Waypoints { points, .. } => points.iter().for_each(include),
        }
        let margin = 1e-6 * (1.0 + low.abs().max().max(high.abs().max()));
        (low.add_scalar(-margin), high.add_scalar(margin))
    }

    /// Whether the obstacle ever moves.
    pub fn is_moving(&self) -> bool {
        !matches!(self, ObstacleMotion::Static)
    }

    /// Advances the centre `position` by `dt` s. `half_extents` is the half-size of the obstacle's
    /// bounding box (centred on `position`), used to bounce off the workspace faces.
    pub fn advance(
        &mut self,
        position: &mut Vector3<f64>,
        dt: f64,
        half_extents: &Vector3<f64>,
        workspace: &Workspace,
    ) {
        match self {
            ObstacleMotion::Static => {}
            ObstacleMotion::Bounce { velocity } => {
                *position += *velocity * dt;
                for k in 0..3 {
                    let lo = workspace.min[k] + half_extents[k];
                    let hi = workspace.max[k] - half_extents[k];
                    // Mirror the overshoot back inside and turn the velocity component inwards.
                    if position[k] < lo {
                        position[k] = (2.0 * lo - position[k]).min(hi);
                        velocity[k] = velocity[k].abs();
                    } else if position[k] > hi {
                        position[k] = (2.0 * hi - position[k]).max(lo);
                        velocity[k] = -velocity[k].abs();
                    }
                }
            }
            ObstacleMotion::Waypoints {
                points,
                speed,
                next,
            } => {
                let mut travel = *speed * dt;
                // A long step may pass several waypoints; every loop turn visits at least one.
                for _ in 0..=points.len() {
                    let to_next = points[*next] - *position;
                    let gap = to_next.norm();
                    if gap > travel {
                        *position += to_next * (travel / gap);
                        return;
                    }
                    *position = points[*next];
                    travel -= gap;
                    *next = (*next + 1) % points.len();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn workspace() -> Workspace {
        Workspace::new([0.0; 3], [10.0, 10.0, 10.0])
    }

    #[test]
    fn bounce_reflects_off_a_face() {
        let mut motion = ObstacleMotion::new(
            &MotionSpec::Bounce {
                velocity: [2.0, 0.0, 0.0],
            },
            Vector3::zeros(),
        );
        let mut position = Vector3::new(8.0, 5.0, 5.0);
        // Half-size 1: the centre may go up to 9. After 1 s it would be at 10, mirrored to 8.
        motion.advance(&mut position, 1.0, &Vector3::repeat(1.0), &workspace());
        assert!((position - Vector3::new(8.0, 5.0, 5.0)).norm() < 1e-12);
        assert_eq!(
            motion,
            ObstacleMotion::Bounce {
                velocity: Vector3::new(-2.0, 0.0, 0.0)
            }
        );
    }

    #[test]
    fn waypoints_loop_back_to_the_start() {
        let start = Vector3::new(1.0, 1.0, 1.0);
        let spec = MotionSpec::Waypoints {
            points: vec![[4.0, 1.0, 1.0], [4.0, 5.0, 1.0]],
            speed: 1.0,
        };
        let mut motion = ObstacleMotion::new(&spec, start);
        let mut position = start;
        // 3 m to the first point, 4 m to the second, 5 m back: 12 m per loop. After 5 s: 2 m past
        // the first point towards the second.
        motion.advance(&mut position, 5.0, &Vector3::repeat(0.5), &workspace());
        assert!((position - Vector3::new(4.0, 3.0, 1.0)).norm() < 1e-12);
        motion.advance(&mut position, 7.0, &Vector3::repeat(0.5), &workspace());
        assert!((position - start).norm() < 1e-12);
    }
}
