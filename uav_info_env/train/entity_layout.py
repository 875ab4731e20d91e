"""Where an entity encoder finds the parts of a flat vector: the own-state values, then
fixed-count slots of each entity kind, each slot ending in a mask (1: the slot holds an entity).

[`EntityLayout.of_observation`][uav_info_env.train.entity_layout.EntityLayout.of_observation]
reads an agent's observation layout from the engine;
[`state_entity_layout`][uav_info_env.train.entity_layout.state_entity_layout] builds the
critic's layout of the world's global ``state()``. The networks (``train.nets``) and the
observation normaliser (``train.normalize``) both take these layouts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from .._core import STATE_ENTITY_WIDTHS, Scenario, observation_entities

if TYPE_CHECKING:
    import torch

__all__ = ["STATE_WIDTHS", "EntityKind", "EntityLayout", "state_entity_layout"]


@dataclass(frozen=True)
class EntityKind:
    """``slots`` consecutive slots of ``width`` values each, from ``offset``; a slot's last value
    is its mask (1: the slot holds an entity)."""

    name: str
    offset: int
    slots: int
    width: int

    @property
    def stop(self) -> int:
        return self.offset + self.slots * self.width


@dataclass(frozen=True)
class EntityLayout:
    """A flat vector as ``own`` leading values followed by entity kinds (``kinds``)."""

    own: int
    kinds: tuple[EntityKind, ...]

    @property
    def size(self) -> int:
        return self.kinds[-1].stop if self.kinds else self.own

    @classmethod
    def of_observation(cls, scenario: Scenario) -> EntityLayout:
        """The layout of an agent's observation in ``scenario`` (the engine's entity slots)."""
        own, kinds = observation_entities(scenario)
        return cls(own, tuple(EntityKind(*kind) for kind in kinds))

    def split(self, values: torch.Tensor) -> tuple[torch.Tensor, list[torch.Tensor]]:
        """``values`` (B, size) as the own part (B, own) and per kind (B, slots, width)."""
        own = values[:, : self.own]
        entities = [values[:, k.offset : k.stop].reshape(values.shape[0], k.slots, k.width) for k in self.kinds]
        return own, entities


# Values per entity of the engine's state_layout, in its order; the critic's state slots append
# a mask value to each.
STATE_WIDTHS = dict(STATE_ENTITY_WIDTHS)


def state_entity_layout(counts: dict[str, int]) -> EntityLayout:
    """The critic's state layout: ``counts[kind]`` slots per kind (the largest count among the
    training scenarios), each an entity's ``state()`` block plus a mask value (1: present,
    0: padding), in `STATE_WIDTHS` order."""
    kinds, offset = [], 0
    for kind, width in STATE_WIDTHS.items():
        kinds.append(EntityKind(kind, offset, counts[kind], width + 1))
        offset += counts[kind] * (width + 1)
    return EntityLayout(0, tuple(kinds))
