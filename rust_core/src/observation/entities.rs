//! The entity kinds of the observation and state layouts and their widths: what entity encoders
//! (permutation-invariant networks, one per kind) read the flat vectors by.
use crate::scenario::target_slot_count;
use crate::scenario::Scenario;

/// One kind of entity: its name and the values per entity (an observation slot's mask
/// included).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EntityKind {
    /// `targets`, `obstacles` or `uavs`.
    pub name: &'static str,
    /// Values per entity.
    pub width: usize,
}

/// Values of an agent's own block, before its entity slots (`own.*` in `agent_layout`).
pub const OWN_OBSERVATION_WIDTH: usize = 10;

/// The slot kinds of an agent's observation (`agent_layout`) with the default
/// `[observation]` table, in layout order; each slot ends in its mask. A scenario's own widths:
/// [`observation_entity_kinds`].
pub const OBSERVATION_ENTITIES: [EntityKind; 3] = [
    EntityKind {
        name: "targets",
        width: 8,
    },
    EntityKind {
        name: "obstacles",
        width: 5,
    },
    EntityKind {
        name: "uavs",
        width: 7,
    },
];

/// The entity kinds of the global state (`state_layout`), in layout order (no masks: the state
/// has one block per entity of the scenario).
pub const STATE_ENTITIES: [EntityKind; 3] = [
    EntityKind {
        name: "uavs",
        width: 9,
    },
    EntityKind {
        name: "targets",
        width: 5,
    },
    EntityKind {
        name: "obstacles",
        width: 4,
    },
];

/// The slot kinds of `scenario`'s agent observation: [`OBSERVATION_ENTITIES`], a target slot one
/// value wider with `observation.target_line_of_sight`.
pub fn observation_entity_kinds(scenario: &Scenario) -> [EntityKind; 3] {
    let mut kinds = OBSERVATION_ENTITIES;
    kinds[0].width += usize::from(scenario.observation.target_line_of_sight);
    kinds
}

/// Slots per kind of [`observation_entity_kinds`] in `scenario`'s agent observation.
pub fn observation_entity_slots(scenario: &Scenario) -> [usize; 3] {
    let config = &scenario.observation;
    [
        target_slot_count(scenario),
        config.obstacle_slots,
        config.uav_slots,
    ]
}

/// Entities per kind of [`STATE_ENTITIES`] in `scenario`'s global state.
pub fn state_entity_counts(scenario: &Scenario) -> [usize; 3] {
    [
        scenario.uavs.len(),
        scenario.targets.len(),
        scenario.obstacles.len(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::{agent_layout, state_layout, ObservationLayout};
    use crate::scenario::{generate, GeneratorSpec, BUILTIN_SCENARIOS};

    /// The kind's share of `layout` from `offset`: every field of its `slots` entities is named
    /// `{prefix}{k}.…` for its entity k, and they take `slots × width` values.
    fn check_kind(layout: &ObservationLayout, offset: usize, prefix: &str, slots: usize) -> usize {
        let fields: Vec<_> = (layout.fields().iter())
            .filter(|f| f.offset >= offset)
            .take_while(|f| f.name.starts_with(prefix))
            .collect();
        for f in &fields {
            let k: usize = f.name[prefix.len()..]
                .split(['.', ']'])
                .next()
                .and_then(|k| k.parse().ok())
                .expect("entity index");
            assert!(k < slots, "{} beyond {slots} entities", f.name);
        }
        fields.last().map_or(offset, |f| f.offset + f.len)
    }

    #[test]
    fn the_kinds_describe_the_layouts_of_every_builtin_and_a_generated_scenario() {
        let generated = generate(&GeneratorSpec {
            num_uavs: 3,
            num_targets: 4,
            num_static_obstacles: 5,
            seed: 1,
            ..GeneratorSpec::default()
        })
        .expect("generated");
        let builtin = BUILTIN_SCENARIOS.map(|(name, _)| Scenario::builtin(name).expect("builtin"));
        let mut sighted = generated.clone();
        sighted.observation.target_line_of_sight = true;
        let all = builtin.iter().chain([&generated, &sighted]);
        for (name, scenario) in all.enumerate() {
            let layout = agent_layout(scenario);
            let own = layout
                .fields()
                .iter()
                .take_while(|f| f.name.starts_with("own."));
            assert_eq!(own.map(|f| f.len).sum::<usize>(), OWN_OBSERVATION_WIDTH);
            let mut offset = OWN_OBSERVATION_WIDTH;
            let slots = observation_entity_slots(scenario);
            for (kind, slots) in observation_entity_kinds(scenario).iter().zip(slots) {
                let end = check_kind(&layout, offset, &format!("{}[", kind.name), slots);
                assert_eq!(
                    end - offset,
                    slots * kind.width,
                    "scenario {name}: {}",
                    kind.name
                );
                offset = end;
            }
            assert_eq!(offset, layout.size(), "scenario {name}");

            let layout = state_layout(scenario);
            let mut offset = 0;
            let counts = state_entity_counts(scenario);
            for (kind, count) in STATE_ENTITIES.iter().zip(counts) {
                // `uavs` → `uav_0.…`
                let prefix = format!("{}_", kind.name.trim_end_matches('s'));
                let end = check_kind(&layout, offset, &prefix, count);
                assert_eq!(
                    end - offset,
                    count * kind.width,
                    "scenario {name}: {}",
                    kind.name
                );
                offset = end;
            }
            assert_eq!(offset, layout.size(), "scenario {name}");
        }
    }
}
