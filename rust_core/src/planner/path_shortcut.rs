use super::planning_space::{position, PlanningSpace};

/// Shortens a roadmap path by cutting corners (the usual PRM post-processing): from each point
/// reached, fly straight to the farthest later waypoint whose segment keeps `clearance` (m), so
/// the path keeps only the milestones an obstacle makes necessary. Random milestones zig-zag;
/// the straight cuts remove that detour from the distance flown. `path` excludes `start`; the
/// result also ends at the path's last waypoint, and each of its segments was checked free.
pub fn shortcut_path<S: PlanningSpace + ?Sized>(
    space: &S,
    start: &[f64; 4],
    path: &[[f64; 4]],
    clearance: f64,
) -> Vec<[f64; 4]> {
    let mut shortcut = Vec::new();
    let mut from = position(start);
    let mut next = 0;
    while next < path.len() {
        // The roadmap edge to `path[next]` is free, so the search stops there at the latest.
        let reach = (next + 1..path.len())
            .rev()
            .find(|&j| space.segment_is_free(&from, &position(&path[j]), clearance))
            .unwrap_or(next);
        shortcut.push(path[reach]);
        from = position(&path[reach]);
        next = reach + 1;
    }
    shortcut
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::wall_space::WallSpace;
    use nalgebra::Vector3;

    /// The wall of [`WallSpace`]; the goal does not matter to path shortcuts.
    const WALL: WallSpace = WallSpace {
        goal: Vector3::new(0.0, 0.0, 0.0),
    };

    fn length(start: &[f64; 4], path: &[[f64; 4]]) -> f64 {
        let mut from = position(start);
        let mut total = 0.0_f64;
        for w in path {
            let to = position(w);
            total += (to - from).norm();
            from = to;
        }
        total
    }

    #[test]
    fn a_zig_zag_in_free_space_becomes_one_straight_segment() {
        // Both ends on the same side of the wall: nothing blocks the straight line.
        let start = [-9.0, -5.0, 2.0, 0.0];
        let zig_zag: Vec<[f64; 4]> = (1..=8)
            .map(|i| [-9.0 + i as f64 * 0.5, -5.0 + 2.0 * (i % 2) as f64, 2.0, 0.0])
            .collect();
        let cut = shortcut_path(&WALL, &start, &zig_zag, 0.5);
        assert_eq!(cut, vec![*zig_zag.last().unwrap()]);
        // From (-9, -5) straight to (-5, -5): 4 m.
        assert!((length(&start, &cut) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn cuts_keep_the_passage_and_never_lengthen_the_path() {
        // Through the passage: (-5, 0) → (-2, 3) → (-0.5, 7) → (0.5, 7) → (2, 3) → (5, 0).
        let start = [-5.0, 0.0, 2.0, 0.0];
        let path = [
            [-2.0, 3.0, 2.0, 0.0],
            [-0.5, 7.0, 2.0, 0.0],
            [0.5, 7.0, 2.0, 0.0],
            [2.0, 3.0, 2.0, 0.0],
            [5.0, 0.0, 2.0, 0.0],
        ];
        let clearance = 0.2;
        let cut = shortcut_path(&WALL, &start, &path, clearance);
        assert_eq!(cut.last(), path.last());
        assert!(cut.len() < path.len(), "{cut:?}");
        assert!(length(&start, &cut) <= length(&start, &path) + 1e-12);
        // Every segment clears the wall, so the path still goes through the passage.
        let mut from = position(&start);
        for w in &cut {
            let to = position(w);
            assert!(
                WALL.segment_is_free(&from, &to, clearance),
                "{from:?} → {to:?}"
            );
            from = to;
        }
        assert!(cut.iter().any(|w| (6.0..=8.0).contains(&w[1])), "{cut:?}");
    }

    #[test]
    fn an_empty_path_stays_empty() {
        assert!(shortcut_path(&WALL, &[0.0, 20.0, 2.0, 0.0], &[], 0.5).is_empty());
    }
}
