use super::contact::{environment_collision, uav_pairs, CollisionWith};
use super::events::{Event, StepOutcome};
use super::state::{obstacle_groups, World};

impl World {
    /// Sub-step phase (3): collisions, all detected against the same sub-step state, then applied.
    pub(super) fn detect_collisions(&mut self, substep: u32, outcome: &mut StepOutcome) {
        let fixed = &*self.fixed;
        let groups = obstacle_groups(fixed, &self.moving_poses, &self.moving_phase);
        let mut hits: Vec<(usize, CollisionWith)> = Vec::new();
        let pair_scratch = &mut self.pair_scratch;
        pair_scratch.bodies.clear();
        for (j, uav) in self.uavs.iter().enumerate() {
            if !uav.alive {
                continue;
            }
            if uav.vehicle.diverged() {
                hits.push((j, CollisionWith::Diverged));
                continue;
            }
            let pose = uav.pose;
            let body = &fixed.compiled.uav_bodies[j];
            if let Some(with) =
                environment_collision(body, &pose, &fixed.workspace, &groups, &mut self.scratch)
            {
                hits.push((j, with));
            }
            pair_scratch.bodies.push((j, pose));
        }
        uav_pairs(&fixed.compiled.uav_bodies, pair_scratch);
        for &(a, b) in &pair_scratch.pairs {
            hits.push((a, CollisionWith::Uav(b)));
            hits.push((b, CollisionWith::Uav(a)));
        }
        // One event per UAV: the first recorded (environment before other UAVs, lowest index).
        hits.sort_by_key(|(j, _)| *j);
        hits.dedup_by_key(|(j, _)| *j);
        for (j, with) in hits {
            let uav = &mut self.uavs[j];
            uav.alive = false;
            uav.collision = Some(with);
            uav.dwell.clear();
            outcome.collided[j] = true;
            outcome.events.push(Event::Collision {
                uav: j,
                with,
                substep,
            });
        }
    }
}
