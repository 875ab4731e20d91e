"""The AEC form of the env (``env()``): PettingZoo's ``parallel_to_aec`` of the ParallelEnv,
order-enforced, with the package's errors where the converter would raise a bare assertion, and
an episode over from its reset starting with no agents (as the ParallelEnv does)."""

from __future__ import annotations

from typing import Any

from pettingzoo import AECEnv
from pettingzoo.utils import wrappers
from pettingzoo.utils.conversions import parallel_to_aec_wrapper

from .._core import ActionError, StateError
from .env_args import ScenarioLike, signature_of
from .parallel import UavParallelEnv, parallel_env


@signature_of(UavParallelEnv, returns="AECEnv")
def env(scenario: ScenarioLike = "paper_heterogeneous", render_mode: str | None = None, **kwargs: Any) -> AECEnv:
    """The AEC form: PettingZoo's ``parallel_to_aec`` of the ParallelEnv, order-enforced (the
    arguments are ``parallel_env``'s)."""
    return aec_from_parallel(parallel_env(scenario, render_mode, **kwargs))


def aec_from_parallel(parallel: UavParallelEnv) -> AECEnv:
    """The AEC form of an existing ParallelEnv (``env()`` builds one and converts it)."""
    return _AecEnv(_ParallelToAec(parallel))


class _AecEnv(wrappers.OrderEnforcingWrapper):
    """PettingZoo's order enforcing, plus the package's errors where the converter has a bare
    ``AssertionError``: a `StateError` for a step once the episode has ended, an
    `ActionError` for an action (not None) of a done agent."""

    def step(self, action: Any) -> None:
        if self._has_reset and not self.agents:
            raise StateError("step(): the episode has ended (every agent is done); call reset()")
        agent = self.agent_selection if self._has_reset else None
        done = agent is not None and (self.terminations[agent] or self.truncations[agent])
        if done and action is not None:
            raise ActionError(f"{agent}: this agent is done (terminated or truncated) and takes None")
        super().step(action)


class _ParallelToAec(parallel_to_aec_wrapper):
    """PettingZoo's converter, which cannot start an agent cycle on no agents: a world over from
    its reset starts with no agents, nothing selected and empty per-agent dicts."""

    def reset(self, seed: int | None = None, options: dict | None = None) -> None:
        try:
            super().reset(seed=seed, options=options)
        except ZeroDivisionError:
            if self.env.agents:
                raise
            # The converter's agent selector divides by the number of agents.
            self.agent_selection = None
            self.terminations, self.truncations = dict[str, bool](), dict[str, bool]()
            self.rewards, self._cumulative_rewards = dict[str, float](), dict[str, float]()
            self.infos = dict[str, dict[str, Any]]()
