"""Critic warm-up for a PPO fine-tune: the first updates train the value function only, while
everything that moves the actor is frozen, so a policy loaded from elsewhere (imitation,
``baselines/ppo.py --init-from``) flies unchanged while its critic learns the returns of that
policy. Needs the ``train`` extra.

A policy initialised from imitation has an actor that flies well and a value head that was
never trained; PPO's first updates then follow advantages computed from that untrained critic,
which are noise, and can undo what imitation taught before the critic is any good. Warming the
critic up first (as fine-tuning set-ups in the field do) makes the first policy updates use
advantages from a critic fitted to the policy's own returns.

What moves the actor of an SB3 ``ActorCriticPolicy`` (`actor_parameters`): the actor's features
extractor (``pi_features_extractor``, which *is* the critic's too when
``share_features_extractor`` is true, SB3's default and the entity encoder's set-up), the actor
branch of the ``mlp_extractor`` (``policy_net``), ``action_net`` and ``log_std``. With a shared
extractor the warm-up critic therefore learns on frozen features, through its own branch
(``mlp_extractor.value_net``) and ``value_net``; with a separate critic extractor (the
centralised critic) that extractor learns too. The freeze is ``requires_grad = False``: SB3's
PPO update then leaves those tensors without gradients, so Adam and the gradient clipping skip
them and the actor's weights stay bit-identical (PPO's policy and entropy terms are constants
while they are frozen). An observation normaliser inside the network is part of the actor too:
`uav_info_env.train.normalize.NormalizerUpdate` holds its statistics for the same updates
(``hold_until``).
"""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Any

import torch
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.utils import ConstantSchedule

from .._core import ParameterError

__all__ = ["CriticWarmup", "actor_parameters", "check_warmup_learning_rate", "check_warmup_steps"]


def actor_parameters(policy: Any) -> list[torch.nn.Parameter]:
    """Every parameter of an SB3 actor-critic ``policy`` that changes its actions: the actor's
    features extractor (shared with the critic or not), ``mlp_extractor.policy_net``,
    ``action_net`` and ``log_std``; each once."""
    modules = [policy.pi_features_extractor, policy.mlp_extractor.policy_net, policy.action_net]
    found: dict[int, torch.nn.Parameter] = {}
    for module in modules:
        for parameter in module.parameters():
            found[id(parameter)] = parameter
    log_std = getattr(policy, "log_std", None)
    if isinstance(log_std, torch.nn.Parameter):
        found[id(log_std)] = log_std
    return list(found.values())


def check_warmup_steps(steps: Any, name: str = "critic_warmup_steps") -> int:
    """``steps`` as agent-steps of warm-up: an integer ≥ 0 (anything else, a bool or a float
    included, is refused with a `ParameterError` naming ``name``)."""
    if isinstance(steps, bool) or not isinstance(steps, Integral) or steps < 0:
        raise ParameterError(f"{name}: must be an integer >= 0 (agent-steps), got {steps!r}")
    return int(steps)


def check_warmup_learning_rate(rate: Any, name: str = "critic_warmup_learning_rate") -> float | None:
    """``rate`` as the warm-up's step size: None (the run's own) or a finite number > 0 (else a
    `ParameterError` naming ``name``)."""
    if rate is None:
        return None
    try:
        value = float(rate) if isinstance(rate, Real) and not isinstance(rate, bool) else math.nan
    except OverflowError:  # an int beyond float's range
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise ParameterError(f"{name}: must be a finite number > 0, got {rate!r}")
    return value


class CriticWarmup(BaseCallback):
    """An SB3 callback: every PPO update that follows a rollout ending at or before ``steps``
    agent-steps (the model's ``num_timesteps``; a warm-up rounds up to whole rollouts) trains
    the value function only (`actor_parameters` frozen, see the module docstring); later
    updates train everything as usual. ``steps`` 0: no warm-up.

    ``learning_rate`` (default None: the run's schedule) is Adam's step size during the warm-up
    updates: only the critic learns then, so a step size above the fine-tune's low one lets a
    value head that starts untrained reach the scale of the returns in a few updates. After the
    warm-up the run's own schedule is back. Works on a resumed run (the freeze follows
    ``num_timesteps``)."""

    def __init__(self, steps: int, learning_rate: float | None = None) -> None:
        super().__init__()
        self.steps = check_warmup_steps(steps)
        self.learning_rate = check_warmup_learning_rate(learning_rate)
        self.frozen = False
        self._schedule: Any = None

    def in_warmup(self) -> bool:
        """Whether the next update is a warm-up one (critic only)."""
        return self.model.num_timesteps <= self.steps and self.steps > 0

    def _set(self, frozen: bool) -> None:
        for parameter in actor_parameters(self.model.policy):
            parameter.requires_grad_(not frozen)
        if self.learning_rate is not None and frozen != self.frozen:
            if frozen:
                self._schedule = self.model.lr_schedule
                self.model.lr_schedule = ConstantSchedule(self.learning_rate)
            else:
                self.model.lr_schedule = self._schedule
        self.frozen = frozen

    def _on_rollout_end(self) -> None:  # the update follows
        self._set(self.in_warmup())

    def _on_training_end(self) -> None:
        self._set(False)  # a model saved or trained on afterwards is whole again

    def _on_step(self) -> bool:
        return True
