//! Snapshots of per-UAV knowledge: a restored world continues exactly as the original, and
//! forged knowledge (re-encoded with a correct checksum) is refused naming the field, changing
//! nothing.
use super::*;
use crate::policies::{ApfTeam, TeamPolicy};
use crate::scenario::{CommunicationMode, GroundStationSpec, RelayMode};

#[test]
fn a_snapshot_carries_the_knowledge_and_forgeries_are_refused() {
    let (mut world, team, bytes) = forgeable_knowledge();
    assert!(world.records(0).unwrap().len() + world.records(1).unwrap().len() > 0);
    let mut copy = World::from_snapshot(&bytes).unwrap();
    let continue_both = |w: &mut World, mut t: ApfTeam| {
        let mut a = vec![[0.0; 4]; 3];
        let mut seen = Vec::new();
        for _ in 0..60 {
            if w.is_done() {
                break;
            }
            t.act(w, &mut a).unwrap();
            let outcome = w.step(&a).unwrap();
            seen.push((outcome, w.snapshot().unwrap()));
        }
        seen
    };
    assert_eq!(
        continue_both(&mut copy, team.clone()),
        continue_both(&mut world.clone(), team.clone())
    );
    // Forged knowledge, re-encoded with a correct checksum, is refused and changes nothing.
    let before = world.snapshot().unwrap();
    type Forgery = Box<dyn Fn(&mut super::knowledge::Knowledge)>;
    let forgeries: Vec<(&str, Forgery)> = vec![
        ("clock beyond the log", Box::new(|k| k.clocks[1] = 999)),
        (
            "a reading of a missing target",
            Box::new(|k| {
                k.logs[0].push(Record::Measurement {
                    target: 999,
                    reading: 0,
                })
            }),
        ),
        (
            "a copy dropped without holding everything",
            Box::new(|k| {
                k.own.iter_mut().for_each(|o| *o = None);
                k.clocks.iter_mut().for_each(|c| *c = 0);
            }),
        ),
        (
            "a message from the future",
            Box::new(|k| {
                k.in_flight.push_back(super::knowledge::Message {
                    receiver: 0,
                    deliver_at: u64::MAX,
                    clock: vec![0; 3],
                })
            }),
        ),
        (
            "more messages in flight than the latency allows",
            Box::new(|k| {
                let last = k.in_flight.back().cloned().expect("a message in flight");
                k.in_flight.extend(std::iter::repeat_n(last, 64));
            }),
        ),
    ];
    for (what, edit) in forgeries {
        let forged = forge_knowledge(&bytes, &*edit);
        assert!(
            matches!(world.restore(&forged), Err(crate::Error::Snapshot(_))),
            "{what}"
        );
        assert_eq!(
            world.snapshot().unwrap(),
            before,
            "{what}: the world changed"
        );
    }
}

/// A range world mid-episode with drops and latency (so that UAVs hold their own copies), the
/// APF team that flew it there, and its snapshot (`forge_knowledge` forges its knowledge).
fn forgeable_knowledge() -> (World, ApfTeam, Vec<u8>) {
    let scenario = with_radio(small_generated(11, 3), |c| {
        c.mode = CommunicationMode::Range;
        c.radius = 15.0;
        c.drop_probability = 0.2;
        c.latency_steps = 2;
    });
    let mut world = World::new(scenario).unwrap();
    world.reset(6);
    let mut team = ApfTeam::new(3, 6);
    let mut actions = vec![[0.0; 4]; 3];
    for _ in 0..80 {
        team.act(&world, &mut actions).unwrap();
        world.step(&actions).unwrap();
    }
    let bytes = world.snapshot().unwrap();
    (world, team, bytes)
}

type Parts = (
    (String, crate::world::WorldState),
    Option<crate::world::WorldExtras>,
    Option<crate::world::EpisodeTotals>,
);

/// `bytes` (a world snapshot) with its knowledge edited by `edit`, re-encoded with a correct
/// checksum.
fn forge_knowledge(bytes: &[u8], edit: &dyn Fn(&mut super::knowledge::Knowledge)) -> Vec<u8> {
    use crate::snapshot::{decode_with_tails, encode_with_tails, Kind};
    let ((toml, state), extras, totals): Parts = decode_with_tails(Kind::World, bytes).unwrap();
    let mut extras = extras.unwrap();
    edit(extras.knowledge_mut().unwrap());
    encode_with_tails(Kind::World, &(toml, state), &extras, &totals.unwrap()).unwrap()
}

#[test]
fn knowledge_that_contradicts_the_world_is_refused_naming_the_field() {
    let (mut world, _, bytes) = forgeable_knowledge();
    let knowledge = world.knowledge.as_deref().unwrap();
    let readings = |log: &[Record]| {
        log.iter()
            .filter(|r| matches!(r, Record::Measurement { .. }))
            .count()
    };
    let origin = (0..3).find(|&j| readings(&knowledge.logs[j]) > 0).unwrap();
    let reader_of = move |k: &super::knowledge::Knowledge| {
        k.logs[origin]
            .iter()
            .find_map(|r| match *r {
                Record::Measurement { target, reading } => Some((target, reading)),
                _ => None,
            })
            .unwrap()
    };
    let owner = (0..3)
        .find(|&j| knowledge.own[j].is_some())
        .expect("a UAV with its own copy");
    let unread = (0..world.num_targets())
        .find(|&t| (0..3).all(|j| !world.measured_by[j * world.num_targets() + t]))
        .expect("a target nobody read");
    type Forgery = Box<dyn Fn(&mut super::knowledge::Knowledge)>;
    let forgeries: Vec<(&str, &str, Forgery)> = vec![
        (
            "500 more readings, the clocks raised to match",
            "readings, the world counted",
            Box::new(move |k| {
                let (target, reading) = reader_of(k);
                let record = Record::Measurement { target, reading };
                k.logs[origin].extend(std::iter::repeat_n(record, 500));
                let r = k.num_uavs();
                for node in 0..k.num_nodes() {
                    k.clocks[node * r + origin] = k.logs[origin].len() as u32;
                }
            }),
        ),
        (
            "200,000 discoveries of one target",
            "discovers an object known a priori or already discovered",
            Box::new(move |k| {
                k.logs[origin].extend(std::iter::repeat_n(Record::TargetFound(0), 200_000));
                let r = k.num_uavs();
                k.clocks[origin * r + origin] = k.logs[origin].len() as u32;
            }),
        ),
        (
            "an own belief certain of a class nobody measured",
            "own beliefs: target",
            Box::new(move |k| {
                let own = k.own[owner].as_deref_mut().unwrap();
                let classes = own.beliefs.belief(unread).num_classes();
                let mut certain = vec![0.0; classes];
                certain[classes - 1] = 1.0;
                *own.beliefs.belief_mut(unread) =
                    crate::info::Belief::from_prior(&certain).unwrap();
                // Its cached values too: a certain belief has nothing left to give.
                let n = own.beliefs.len();
                let (_, values) = own.beliefs.caches_mut();
                values
                    .iter_mut()
                    .skip(unread)
                    .step_by(n)
                    .for_each(|v| *v = 0.0);
            }),
        ),
        (
            "messages at 2^64 - 1",
            "radio counter messages",
            Box::new(|k| k.stats.messages = u64::MAX),
        ),
        (
            "records sent at 2^64 - 1",
            "radio counter records_sent",
            Box::new(|k| k.stats.records_sent = u64::MAX),
        ),
        (
            "syncs beyond the records sent",
            "radio counter syncs",
            Box::new(|k| k.stats.syncs = k.stats.records_sent + 1),
        ),
        (
            "links dropped at 2^64 - 1",
            "radio counter",
            Box::new(|k| k.stats.links_dropped = u64::MAX),
        ),
        (
            "records lost at 2^64 - 1",
            "radio counter records_lost",
            Box::new(|k| k.stats.records_lost = u64::MAX),
        ),
    ];
    let before = world.snapshot().unwrap();
    for (what, message, edit) in forgeries {
        let forged = forge_knowledge(&bytes, &*edit);
        match world.restore(&forged) {
            Err(crate::Error::Snapshot(m)) => assert!(m.contains(message), "{what}: {m}"),
            other => panic!("{what}: {other:?}"),
        }
        assert!(World::from_snapshot(&forged).is_err(), "{what}");
        assert_eq!(
            world.snapshot().unwrap(),
            before,
            "{what}: the world changed"
        );
    }
}

#[test]
fn genuine_snapshots_of_every_radio_are_accepted_and_counters_saturate() {
    type Radio = Box<dyn Fn(&mut CommunicationSpec)>;
    let radios: Vec<Radio> = vec![
        // Every pair in range, most links dropped: drops from the reset's link graph on.
        Box::new(|c| {
            range(1e6)(c);
            c.drop_probability = 0.9;
        }),
        Box::new(|c| c.mode = CommunicationMode::Local),
        Box::new(|c| range(12.0)(c)),
        Box::new(|c| {
            range(20.0)(c);
            c.relay = RelayMode::Hop;
            c.drop_probability = 0.3;
            c.latency_steps = 3;
            c.ground_station = Some(GroundStationSpec {
                position: [20.0, 20.0, 5.0],
                radius: 25.0,
            });
        }),
    ];
    for (i, radio) in radios.iter().enumerate() {
        for seed in 0..3 {
            let mut world = World::new(with_radio(small_generated(seed, 4), radio)).unwrap();
            world.reset(seed + 40);
            // Links are formed (and may be dropped) at the reset already.
            if i == 0 {
                assert!(world.communication_stats().links_dropped > 0);
            }
            let bytes = world.snapshot().unwrap();
            assert_eq!(
                World::from_snapshot(&bytes).unwrap().snapshot().unwrap(),
                bytes
            );
            let mut team = ApfTeam::new(4, seed);
            let mut actions = vec![[0.0; 4]; 4];
            let mut steps = 0;
            while steps < 150 && !world.is_done() {
                team.act(&world, &mut actions).unwrap();
                world.step(&actions).unwrap();
                steps += 1;
                if steps % 10 == 0 {
                    let bytes = world.snapshot().unwrap();
                    let copy = World::from_snapshot(&bytes)
                        .unwrap_or_else(|e| panic!("radio {i}, seed {seed}, step {steps}: {e}"));
                    assert_eq!(copy.snapshot().unwrap(), bytes);
                }
            }
        }
    }
    // A counter at its top stays there instead of wrapping.
    let mut world = World::new(with_radio(small_generated(3, 3), range(1e6))).unwrap();
    world.reset(1);
    world.knowledge.as_deref_mut().unwrap().stats.messages = u64::MAX - 1;
    world.step(&[[0.0; 4]; 3]).unwrap();
    assert_eq!(world.communication_stats().messages, u64::MAX);
}

#[test]
fn a_maximally_wrong_uav_disagrees_by_the_documented_cap() {
    // A UAV with its own copy is made certain, for every target, of the class the union finds
    // least likely; each target then adds D_KL(union ‖ own) with the own belief's zeros counted
    // as 2^-1074 (not 0 bits, as if the UAV agreed).
    let (mut world, _, _) = forgeable_knowledge();
    let knowledge = world.knowledge.as_deref_mut().unwrap();
    let owner = (0..3).find(|&j| knowledge.own[j].is_some()).unwrap();
    let own = knowledge.own[owner].as_deref_mut().unwrap();
    let n = own.beliefs.len();
    let classes = own.beliefs.belief(0).num_classes();
    for t in 0..n {
        let union = world.beliefs.belief(t).probabilities();
        let wrong = (0..classes)
            .min_by(|&a, &b| union[a].total_cmp(&union[b]))
            .unwrap();
        let mut certain = vec![0.0; classes];
        certain[wrong] = 1.0;
        *own.beliefs.belief_mut(t) = crate::info::Belief::from_prior(&certain).unwrap();
    }
    // Independent of the engine's function: Σ p (log2 p − log2 q), q = 2^-1074 where it is 0.
    let knowledge = world.knowledge.as_deref().unwrap();
    let mut expected = 0.0;
    let mut wrong_uav = 0.0;
    for (j, own) in knowledge.own.iter().enumerate() {
        let Some(own) = own.as_deref() else { continue };
        for t in 0..n {
            let q = own.beliefs.belief(t).probabilities();
            let bits: f64 = world
                .beliefs
                .belief(t)
                .probabilities()
                .iter()
                .zip(q)
                .filter(|(&p, _)| p > 0.0)
                .map(|(&p, &q)| {
                    // 2^-1074, the least subnormal (`powi(-1074)` overflows on the way unoptimised).
                    let q = if q == 0.0 { f64::from_bits(1) } else { q };
                    p * (p.log2() - q.log2())
                })
                .sum();
            expected += bits.max(0.0);
            if j == owner {
                wrong_uav += bits;
            }
        }
    }
    let got = world.disagreement();
    let want = expected / 3.0;
    assert!(got.is_finite());
    assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
    assert!(wrong_uav > 1000.0 * n as f64 - 1e-6, "{wrong_uav}");
}
