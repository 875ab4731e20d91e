//! Test helpers of the snapshot unit tests: a mid-episode world, forged snapshot states.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::knowledge_snapshot::WorldExtras;
use super::snapshot::WorldSnapshot;
use super::snapshot_state::WorldState;
use super::state::World;
use crate::policies::{ApfTeam, TeamPolicy};
use crate::scenario::Scenario;
use crate::snapshot::{decode_with_tails, encode_with_tail, Kind};
use crate::world::EpisodeTotals;
use crate::Error;

/// A world of the built-in `name` after 25 steps of the APF planners' actions plus noise (the
/// episode under way, with measurements).
pub(super) fn mid_episode(name: &str) -> World {
    let mut world = World::new(Scenario::builtin(name).unwrap()).unwrap();
    world.reset(11);
    let mut team = ApfTeam::new(world.num_uavs(), 11);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut actions = vec![[0.0; 4]; world.num_uavs()];
    for _ in 0..25 {
        if world.is_done() {
            break;
        }
        team.act(&world, &mut actions).unwrap();
        for a in actions.iter_mut().flatten() {
            *a += rng.random_range(-0.2..0.2);
        }
        world.step(&actions).unwrap();
    }
    assert!(!world.is_done());
    world
}

/// A central world's snapshot state (its tails, the extras and totals, left aside).
pub(super) fn decode_state(bytes: &[u8]) -> WorldSnapshot {
    decode_with_tails::<WorldSnapshot, WorldExtras, EpisodeTotals>(Kind::World, bytes)
        .unwrap()
        .0
}

/// `snapshot` as a central world's bytes (no redundant readings).
pub(super) fn encode_state(snapshot: &WorldSnapshot) -> Vec<u8> {
    encode_with_tail(Kind::World, snapshot, &WorldExtras::default()).unwrap()
}

/// `tamper` applied to a snapshot of `world`, re-encoded with a correct checksum.
pub(super) fn forged(world: &World, tamper: impl FnOnce(&mut WorldState)) -> Vec<u8> {
    let mut snapshot: WorldSnapshot = decode_state(&world.snapshot().unwrap());
    tamper(&mut snapshot.state);
    encode_state(&snapshot)
}

/// The error of restoring the refused `bytes` into `victim`, after checking that a new world is
/// refused them too and that `victim` still snapshots to `before` (a refused restore changes
/// nothing).
pub(super) fn refused_unchanged(
    victim: &mut World,
    bytes: &[u8],
    before: &[u8],
    what: &str,
) -> Error {
    let err = victim.restore(bytes).expect_err(what);
    assert!(World::from_snapshot(bytes).is_err(), "{what}");
    assert_eq!(
        victim.snapshot().unwrap(),
        before,
        "{what}: the world changed"
    );
    err
}
