"""A running mean/variance observation normaliser that lives inside the policy network, so a
checkpoint carries its statistics and every place that plays it (``PPOPolicy``, the
leaderboard's single and batched play, evaluation during training) normalises as training did.
Needs the ``train`` extra.

Why not SB3's ``VecNormalize``: it normalises every value of the flat vector with its own
statistics and writes the result into the rollout. Here that would break three things:

- the slots' masks (1: an entity, 0: padding), which the entity encoder reads as masks, would be
  shifted and scaled;
- padded slots and dead UAVs' all-zero observations would become non-zero, so
  [`LivePPO`][uav_info_env.train.sb3.LivePPO] could no longer tell a dead UAV's sample (all zeros) from a flying one's, and
  padding would enter the statistics and the network;
- per-position statistics tie a checkpoint to one slot count, while the entity encoder plays
  any layout, and they would give slot k of a kind other statistics than slot k + 1 of the same
  kind, although the slots are interchangeable.

[`ObservationNormalizer`][uav_info_env.train.normalize.ObservationNormalizer] keeps one mean and variance per own-state value and one per
value of each entity kind (shared by the kind's slots, counted over the slots that hold an
entity), from flying UAVs' observations only. It maps ``x`` to ``clip((x − mean) /
sqrt(var + ε), ±clip)``; masks are passed through, padded slots and all-zero observations stay
zero. The statistics are buffers of the module, so they are in the checkpoint's weights and a
policy rebuilt for another layout (``nets.policy_for_layout``) loads them with the weights.

[`NormalizerUpdate`][uav_info_env.train.normalize.NormalizerUpdate] is the SB3 callback that updates them: every observation the env
returns (the first reset's and each step's) is counted, and the counts of a rollout take effect
when the next rollout starts. So the statistics are fixed while a rollout is collected and while
PPO trains on it (the stored log-probabilities and values stay those of the network that is
updated), and the saved checkpoint holds the statistics its network was trained with.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from ..errors import ParameterError

if TYPE_CHECKING:
    from .entity_layout import EntityLayout

__all__ = ["Moments", "NormalizedFlattenExtractor", "NormalizerUpdate", "ObservationNormalizer"]

# (count, mean, sum of squared deviations) of one part's values, float64.
Moments = tuple[float, npt.NDArray[np.float64], npt.NDArray[np.float64]]


def merge_moments(a: Moments, b: Moments) -> Moments:
    """The moments of the union of two samples (Chan et al.'s pairwise update)."""
    count = a[0] + b[0]
    if count == 0:
        return a
    delta = b[1] - a[1]
    mean = a[1] + delta * (b[0] / count)
    m2 = a[2] + b[2] + delta**2 * (a[0] * b[0] / count)
    return count, mean, m2


def sample_moments(sample: npt.NDArray[np.float64]) -> Moments:
    """The moments of the rows of ``sample`` (n, width); n may be 0."""
    if not len(sample):
        return 0.0, np.zeros(sample.shape[1]), np.zeros(sample.shape[1])
    mean = sample.mean(axis=0)
    return float(len(sample)), mean, ((sample - mean) ** 2).sum(axis=0)


class ObservationNormalizer(nn.Module):
    """Normalises flat observations of ``layout`` (see the module docstring) with running
    statistics: ``clip`` (default 10, as SB3's ``VecNormalize``) bounds the normalised values,
    ``epsilon`` (1e-8) keeps a constant value's scale finite. Before any update it is the
    identity on the values (mean 0, variance 1)."""

    def __init__(self, layout: EntityLayout, clip: float = 10.0, epsilon: float = 1e-8) -> None:
        super().__init__()
        self.layout, self.clip, self.epsilon = layout, clip, epsilon
        self.parts = [("own", layout.own)] + [(k.name, k.width - 1) for k in layout.kinds]
        for name, width in self.parts:
            self.register_buffer(f"{name}_count", torch.zeros((), dtype=torch.float64))
            self.register_buffer(f"{name}_mean", torch.zeros(width, dtype=torch.float64))
            self.register_buffer(f"{name}_var", torch.ones(width, dtype=torch.float64))

    def statistics(self, name: str) -> tuple[float, npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Part ``name``'s (``"own"`` or an entity kind) count, mean and variance."""
        return (
            float(getattr(self, f"{name}_count")),
            getattr(self, f"{name}_mean").numpy().copy(),
            getattr(self, f"{name}_var").numpy().copy(),
        )

    def moments(self, observations: npt.NDArray[np.floating[Any]]) -> list[Moments]:
        """Per part, the moments of a batch ``(B, size)``: own values of the non-zero rows
        (flying UAVs), each kind's values of its slots whose mask is set."""
        values = np.asarray(observations, dtype=np.float64).reshape(len(observations), -1)
        rows = values[values.any(axis=1)]
        samples = [rows[:, : self.layout.own]]
        for kind in self.layout.kinds:
            slots = rows[:, kind.offset : kind.stop].reshape(-1, kind.width)
            samples.append(slots[slots[:, -1] > 0.5, :-1])
        return [sample_moments(s) for s in samples]

    def merge(self, moments: list[Moments]) -> None:
        """Add a batch's `moments` to the running statistics."""
        for (name, _), batch in zip(self.parts, moments):
            count, mean, var = self.statistics(name)
            total, mean, m2 = merge_moments((count, mean, var * count), batch)
            if total == 0:
                continue
            getattr(self, f"{name}_count").fill_(total)
            getattr(self, f"{name}_mean").copy_(torch.from_numpy(mean))
            getattr(self, f"{name}_var").copy_(torch.from_numpy(m2 / total))

    def _scale(self, name: str, values: torch.Tensor) -> torch.Tensor:
        mean = getattr(self, f"{name}_mean").to(values.dtype)
        std = torch.sqrt(getattr(self, f"{name}_var").to(values.dtype) + self.epsilon)
        return ((values - mean) / std).clamp(-self.clip, self.clip)

    def forward(self, values: torch.Tensor) -> torch.Tensor:
        batch = values.shape[0]
        flying = (values != 0).any(dim=1, keepdim=True).to(values.dtype)
        own, entities = self.layout.split(values)
        parts = [self._scale("own", own) * flying]
        for kind, slots in zip(self.layout.kinds, entities):
            mask = slots[..., -1:]
            scaled = self._scale(kind.name, slots[..., :-1]) * mask
            parts.append(torch.cat([scaled, mask], dim=-1).reshape(batch, -1))
        return torch.cat(parts, dim=1)


class NormalizedFlattenExtractor(BaseFeaturesExtractor):
    """SB3's flatten extractor (the MLP policy's) behind an [`ObservationNormalizer`][uav_info_env.train.normalize.ObservationNormalizer]
    of ``layout`` (`EntityLayout.of_observation` of the training observations)."""

    def __init__(self, observation_space: gym.Space, layout: EntityLayout) -> None:
        if observation_space.shape != (layout.size,):
            raise ParameterError(
                f"layout: describes {layout.size} values, the observations have {observation_space.shape}"
            )
        super().__init__(observation_space, layout.size)
        self.normalizer = ObservationNormalizer(layout)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return self.normalizer(observations.reshape(observations.shape[0], -1))


def normalizers(policy: nn.Module) -> list[ObservationNormalizer]:
    """Every `ObservationNormalizer` of ``policy`` (a shared one once)."""
    return [m for m in policy.modules() if isinstance(m, ObservationNormalizer)]


class NormalizerUpdate(BaseCallback):
    """Updates every `ObservationNormalizer` of the model's policy (see the module docstring):
    the first reset's observations before the first rollout (unless the statistics already
    count some: a resumed or initialised run), then each rollout's step observations when the
    next rollout starts. With ``Dict`` observations, the ``"obs"`` entry.

    ``hold_until`` (agent-steps, default 0): the statistics are held while the model's
    ``num_timesteps`` is at most this (a critic warm-up, ``uav_info_env.train.warmup``, during
    which the actor, normaliser included, must not change); the counts gathered meanwhile take
    effect at the first rollout after it."""

    def __init__(self, hold_until: int = 0) -> None:
        super().__init__()
        self.pending: list[Moments] | None = None
        self.hold_until = hold_until
        self.normalizers: list[ObservationNormalizer] = []

    def _observations(self, observations: Any) -> npt.NDArray[np.floating[Any]]:
        return observations["obs"] if isinstance(observations, dict) else observations

    def _add(self, observations: Any) -> None:
        batch = self.normalizers[0].moments(self._observations(observations))
        self.pending = batch if self.pending is None else [merge_moments(a, b) for a, b in zip(self.pending, batch)]

    def _commit(self) -> None:
        if self.pending is not None:
            for normalizer in self.normalizers:
                normalizer.merge(self.pending)
        self.pending = None

    def _on_training_start(self) -> None:
        # Found once: the policy's modules do not change during training, and _add runs every step.
        self.normalizers = normalizers(self.model.policy)
        if not self.normalizers:
            raise ParameterError("NormalizerUpdate: the policy has no ObservationNormalizer (normalize=True)")
        if all(n.statistics("own")[0] == 0 for n in self.normalizers):
            self._add(self.model._last_obs)
            self._commit()

    def _on_rollout_start(self) -> None:
        if self.model.num_timesteps > self.hold_until:
            self._commit()

    def _on_step(self) -> bool:
        self._add(self.locals["new_obs"])
        return True
