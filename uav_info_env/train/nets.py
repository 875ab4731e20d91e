"""Permutation-invariant entity encoders for SB3 policies: one network for every scenario layout.

An agent's flat observation is its own state followed by fixed-count slots of three entity kinds
(targets, obstacles, other UAVs; ``observation_layout``), each slot ending in a mask. An MLP over
the flat vector ties a network to one slot count and to slot order; [`EntityExtractor`][uav_info_env.train.nets.EntityExtractor]
instead embeds every slot with one small network per kind and pools the embeddings of the
unmasked slots (deep sets: masked mean and max), so its parameters do not depend on the slot
counts and its output does not depend on slot order. A checkpoint trained on one layout plays
any other (any team size, target and obstacle count) by rebuilding the policy for the new
layout and loading the same weights ([`policy_for_layout`][uav_info_env.train.nets.policy_for_layout]).

[`CentralisedCriticPolicy`][uav_info_env.train.nets.CentralisedCriticPolicy] is the MAPPO-style variant (centralised training,
decentralised execution): observations are ``Dict(obs=..., state=...)``; the actor encodes
``obs`` only, the critic encodes ``obs`` and the world's global ``state()`` (as entity sets
too, [`state_entity_layout`][uav_info_env.train.entity_layout.state_entity_layout]), so acting needs no global information.

Pooling is deep sets by default (``pooling="deepset"``: the pooled sums are the simplest
invariant encoder, one small MLP per slot). ``pooling="attention"`` lets the agent's own state
query the slots (one head): a soft choice of one target among many, which means and maxima
express poorly; it runs the slot network on the unmasked slots only.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.policies import MultiInputActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from ..errors import ParameterError

# The layouts live in their own module (the normaliser takes them too). Checkpoints saved before
# name `EntityLayout` and `EntityKind` under this module, so both stay importable from here.
from .entity_layout import EntityKind as EntityKind
from .entity_layout import EntityLayout
from .normalize import ObservationNormalizer

__all__ = ["CentralisedCriticPolicy", "EntityExtractor", "policy_for_layout"]


class _DeepSet(nn.Module):
    """One entity kind: every slot through ``phi`` (mask excluded), then the masked mean and
    masked max of the embeddings (zeros when no slot is unmasked)."""

    def __init__(self, width: int, hidden: int) -> None:
        super().__init__()
        self.phi = nn.Sequential(nn.Linear(width - 1, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU())
        self.out_dim = 2 * hidden

    def forward(self, slots: torch.Tensor, own: torch.Tensor | None = None) -> torch.Tensor:
        if slots.shape[1] == 0:
            return slots.new_zeros(slots.shape[0], self.out_dim)
        mask = slots[..., -1:]
        embedded = self.phi(slots[..., :-1]) * mask  # ReLU output ≥ 0, so a masked slot never wins the max
        count = mask.sum(dim=1).clamp(min=1.0)
        return torch.cat([embedded.sum(dim=1) / count, embedded.amax(dim=1)], dim=1)


class _AttentionPool(nn.Module):
    """One entity kind pooled by attention: the agent's own-state embedding asks, every
    unmasked slot answers (scaled dot-product, one head), and the output is the attention-
    weighted sum of the slots' values (a soft choice of the best slot) beside the masked max of
    the slot embeddings. ``phi`` runs on the unmasked slots only (padding costs no compute and
    cannot change the output); zeros when no slot is unmasked."""

    def __init__(self, width: int, hidden: int) -> None:
        super().__init__()
        self.phi = nn.Sequential(nn.Linear(width - 1, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU())
        self.query = nn.Linear(hidden, hidden)
        self.key = nn.Linear(hidden, hidden)
        self.value = nn.Linear(hidden, hidden)
        self.hidden = hidden
        self.out_dim = 2 * hidden

    def forward(self, slots: torch.Tensor, own: torch.Tensor | None = None) -> torch.Tensor:
        batch, count = slots.shape[:2]
        if count == 0:
            return slots.new_zeros(batch, self.out_dim)
        present = slots[..., -1] > 0.5
        embedded = slots.new_zeros(batch, count, self.hidden)
        embedded[present] = self.phi(slots[present][:, :-1])
        if own is None:
            own = slots.new_zeros(batch, self.hidden)
        scores = torch.einsum("bh,bsh->bs", self.query(own), self.key(embedded)) / self.hidden**0.5
        scores = scores.masked_fill(~present, float("-inf"))
        weights = torch.softmax(scores, dim=1).nan_to_num(0.0)  # a row of -inf only: no slot, zeros
        pooled = torch.einsum("bs,bsh->bh", weights, self.value(embedded))
        return torch.cat([pooled, embedded.amax(dim=1)], dim=1)  # masked slots are 0 ≤ any ReLU output


POOLINGS = {"deepset": _DeepSet, "attention": _AttentionPool}


class _EntityEncoder(nn.Module):
    def __init__(self, layout: EntityLayout, hidden: int, pooling: str = "deepset", normalize: bool = False) -> None:
        super().__init__()
        if pooling not in POOLINGS:
            raise ParameterError(f"pooling: expected one of {sorted(POOLINGS)}, got {pooling!r}")
        self.layout = layout
        self.normalizer = ObservationNormalizer(layout) if normalize else None
        self.own = nn.Sequential(nn.Linear(layout.own, hidden), nn.ReLU()) if layout.own else None
        self.sets = nn.ModuleList(POOLINGS[pooling](k.width, hidden) for k in layout.kinds)
        self.out_dim = (hidden if layout.own else 0) + sum(s.out_dim for s in self.sets)

    def forward(self, values: torch.Tensor) -> torch.Tensor:
        if self.normalizer is not None:
            values = self.normalizer(values)
        own, entities = self.layout.split(values)
        own_embedded = self.own(own) if self.own is not None else None
        parts = [s(e, own_embedded) for s, e in zip(self.sets, entities)]
        if own_embedded is not None:
            parts.insert(0, own_embedded)
        return torch.cat(parts, dim=1)


def _obs_part(observations: torch.Tensor | dict[str, torch.Tensor]) -> torch.Tensor:
    return observations["obs"] if isinstance(observations, dict) else observations


class EntityExtractor(BaseFeaturesExtractor):
    """SB3 features extractor: own state and the pooled target/obstacle/UAV slot sets of the
    agent's observation (a Box, or the ``obs`` entry of a Dict). ``layout``:
    `EntityLayout.of_observation`; ``hidden``: embedding width per part; ``pooling``:
    ``"deepset"`` (default: masked mean and max) or ``"attention"`` (the own state's query over
    the unmasked slots, and the masked max; padded slots skipped); ``normalize``: an
    `ObservationNormalizer` (``uav_info_env.train.normalize``) in front, whose running
    statistics are saved with the weights (default ``False``: raw observations, as every
    checkpoint trained before it)."""

    def __init__(
        self,
        observation_space: gym.Space,
        layout: EntityLayout,
        hidden: int = 64,
        pooling: str = "deepset",
        normalize: bool = False,
    ) -> None:
        space = observation_space["obs"] if isinstance(observation_space, gym.spaces.Dict) else observation_space
        if space.shape != (layout.size,):
            raise ParameterError(f"layout: describes {layout.size} values, the observations have {space.shape}")
        encoder = _EntityEncoder(layout, hidden, pooling, normalize)
        super().__init__(observation_space, encoder.out_dim)
        self.encoder = encoder

    def forward(self, observations: torch.Tensor | dict[str, torch.Tensor]) -> torch.Tensor:
        return self.encoder(_obs_part(observations))


class CentralCriticExtractor(BaseFeaturesExtractor):
    """The centralised critic's features: the agent's own observation (as [`EntityExtractor`][uav_info_env.train.nets.EntityExtractor])
    and the global state's entity sets, projected to the actor's feature width so that SB3's
    shared ``MlpExtractor`` sizing holds."""

    def __init__(
        self,
        observation_space: gym.spaces.Dict,
        layout: EntityLayout,
        state_layout: EntityLayout,
        hidden: int = 64,
        pooling: str = "deepset",
        normalize: bool = False,
    ) -> None:
        actor = EntityExtractor(observation_space, layout, hidden, pooling, normalize)
        super().__init__(observation_space, actor.features_dim)
        self.obs_encoder = actor.encoder
        self.state_encoder = _EntityEncoder(state_layout, hidden, pooling)
        self.project = nn.Sequential(
            nn.Linear(actor.features_dim + self.state_encoder.out_dim, actor.features_dim), nn.ReLU()
        )

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        return self.project(
            torch.cat([self.obs_encoder(observations["obs"]), self.state_encoder(observations["state"])], dim=1)
        )


class CentralisedCriticPolicy(MultiInputActorCriticPolicy):
    """MAPPO-style actor-critic over ``Dict(obs, state)`` observations: the actor's features are
    [`EntityExtractor`][uav_info_env.train.nets.EntityExtractor] over ``obs``, the critic's [`CentralCriticExtractor`][uav_info_env.train.nets.CentralCriticExtractor] over both.
    ``features_extractor_kwargs`` must hold ``layout`` and ``state_layout``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs["share_features_extractor"] = False
        kwargs["features_extractor_class"] = EntityExtractor
        super().__init__(*args, **kwargs)

    def make_features_extractor(self) -> BaseFeaturesExtractor:
        kwargs = dict(self.features_extractor_kwargs)
        kwargs.pop("state_layout", None)
        return EntityExtractor(self.observation_space, **kwargs)

    def _build(self, lr_schedule: Any) -> None:
        # Called by ActorCriticPolicy.__init__ once both extractors exist: swap in the critic's
        # before the heads, the initialisation and the optimiser are built over the modules.
        assert isinstance(self.observation_space, gym.spaces.Dict)  # {"obs", "state"}
        self.vf_features_extractor = CentralCriticExtractor(self.observation_space, **self.features_extractor_kwargs)
        super()._build(lr_schedule)


def policy_for_layout(model: Any, layout: EntityLayout) -> Any:
    """``model``'s (an SB3 PPO with an [`EntityExtractor`][uav_info_env.train.nets.EntityExtractor] or [`CentralisedCriticPolicy`][uav_info_env.train.nets.CentralisedCriticPolicy]
    policy) policy rebuilt for observations of ``layout`` (another scenario's slot counts), with
    the trained weights: the encoders' parameters do not depend on slot counts. Returns an SB3
    policy (``predict``) on the CPU, in evaluation mode."""
    kwargs = dict(model.policy_kwargs)
    extractor_kwargs = dict(kwargs.get("features_extractor_kwargs", {}))
    extractor_kwargs["layout"] = layout
    kwargs["features_extractor_kwargs"] = extractor_kwargs
    box = gym.spaces.Box(-1.0, 1.0, shape=(layout.size,), dtype=np.float32)
    space: gym.Space = box
    if isinstance(model.observation_space, gym.spaces.Dict):
        space = gym.spaces.Dict({"obs": box, "state": model.observation_space["state"]})
    policy = model.policy_class(space, model.action_space, lambda _: 0.0, **kwargs)
    policy.load_state_dict(model.policy.state_dict())
    policy.set_training_mode(False)
    return policy
