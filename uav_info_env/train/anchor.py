"""PPO with a KL anchor to a reference policy (for a fine-tune, the policy it starts from).
Needs the ``train`` extra.

A fine-tune from imitation (``baselines/ppo.py --init-from``) can drift away from what the
imitation learned while PPO improves the stochastic policy's return, which is not what the
leaderboard measures (it plays the deterministic mean). `AnchoredPPO` adds one term to PPO's
loss,

    loss = PPO's loss + anchor_coef * mean over the minibatch of KL(pi_ref(.|o) || pi(.|o)),

the KL of the frozen reference policy's action distribution to the current one, summed over
the action dimensions: the behaviour-cloning direction (for diagonal Gaussians of equal sd it
is the squared distance of the means over 2 sd^2), so the policy moves away from the reference
only where the advantages pay for it.

SB3's ``PPO.train`` builds its loss inside the method and has no hook for an extra term, and
this project does not copy that method. The term is added around it instead: during ``train``
the policy's ``evaluate_actions`` and its action distribution are observed (the minibatch's
observations and the distribution SB3 computes from them, in the same autograd graph), and the
optimizer's ``zero_grad``, which SB3 calls after computing the loss and before
``loss.backward()``, then back-propagates ``anchor_coef * KL`` (keeping the graph for SB3's
own backward pass). The gradients add up, so SB3's gradient clipping and Adam step see the
gradient of the sum, as if the term were in the loss. Everything SB3 logs is unchanged; the
anchor's mean KL is logged as ``train/anchor_kl``. An actor frozen by the critic warm-up
(`uav_info_env.train.warmup`) gets no anchor gradient.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import torch
from stable_baselines3.common.policies import ActorCriticPolicy

from .._core import ParameterError
from .sb3 import LivePPO

__all__ = ["AnchoredPPO", "check_anchor_coef"]


def check_anchor_coef(coef: Any, name: str = "anchor_kl") -> float:
    """``coef`` as the anchor's weight: a finite number >= 0 (else a `ParameterError` naming ``name``)."""
    value = float(coef) if isinstance(coef, (int, float)) and not isinstance(coef, bool) else math.nan
    if not (math.isfinite(value) and value >= 0):
        raise ParameterError(f"{name}: must be a finite number >= 0, got {coef!r}")
    return value


class AnchoredPPO(LivePPO):
    """`LivePPO` whose loss also holds ``anchor_coef`` times the KL of a frozen reference policy
    to the current one (see the module docstring); call `set_anchor` before ``learn``. Without
    a reference (or with ``anchor_coef`` 0) it trains exactly as `LivePPO`. Saves as PPO does:
    neither the reference nor the coefficient is in the checkpoint, which ``PPO.load`` reads."""

    anchor_coef: float = 0.0
    _anchor_policy: ActorCriticPolicy | None = None

    def set_anchor(self, reference: ActorCriticPolicy, coef: float) -> None:
        """Anchor to a frozen copy of ``reference`` (an SB3 actor-critic policy with the same
        observation and action spaces), weighted by ``coef`` (>= 0)."""
        self.anchor_coef = check_anchor_coef(coef)
        if type(reference).evaluate_actions is not ActorCriticPolicy.evaluate_actions:
            raise ParameterError(
                "anchor_kl: the policy must compute its action distribution as SB3's ActorCriticPolicy"
            )
        frozen = copy.deepcopy(reference).to(self.device)
        frozen.set_training_mode(False)
        for parameter in frozen.parameters():
            parameter.requires_grad_(False)
        self._anchor_policy = frozen

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_anchor_policy", "anchor_coef"]

    def _anchor_kl(self, observations: Any, distribution: Any) -> torch.Tensor:
        assert self._anchor_policy is not None
        with torch.no_grad():
            reference = self._anchor_policy.get_distribution(observations).distribution
        kl = torch.distributions.kl_divergence(reference, distribution.distribution)
        return kl.sum(dim=-1).mean() if kl.dim() > 1 else kl.mean()

    def train(self) -> None:
        if self._anchor_policy is None or self.anchor_coef == 0.0:
            super().train()
            return
        policy, optimizer = self.policy, self.policy.optimizer
        seen: dict[str, Any] = {}
        kls: list[float] = []
        evaluate_actions, dist_from_latent, zero_grad = (
            policy.evaluate_actions, policy._get_action_dist_from_latent, optimizer.zero_grad
        )  # fmt: skip

        def observed_evaluate_actions(obs: Any, actions: torch.Tensor) -> Any:
            seen["obs"] = obs
            return evaluate_actions(obs, actions)

        def observed_distribution(latent_pi: torch.Tensor) -> Any:
            seen["distribution"] = distribution = dist_from_latent(latent_pi)
            return distribution

        def zero_grad_then_anchor(set_to_none: bool = True) -> None:
            zero_grad(set_to_none=set_to_none)
            if "distribution" not in seen:
                return
            kl = self._anchor_kl(seen.pop("obs"), seen.pop("distribution"))
            kls.append(float(kl.detach()))
            if kl.requires_grad:  # not while the critic warm-up freezes the actor
                (self.anchor_coef * kl).backward(retain_graph=True)

        policy.evaluate_actions = observed_evaluate_actions  # type: ignore[method-assign]
        policy._get_action_dist_from_latent = observed_distribution  # type: ignore[method-assign]
        optimizer.zero_grad = zero_grad_then_anchor
        try:
            super().train()
        finally:
            del policy.evaluate_actions, policy._get_action_dist_from_latent, optimizer.zero_grad
        if kls:
            self.logger.record("train/anchor_kl", sum(kls) / len(kls))
