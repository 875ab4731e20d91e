"""One factory for every framework's form of the env: `make_env`.

``make_env(scenario, num_envs=1, *, wrapper="pettingzoo", seed=None, **env_options)`` builds the
env that ``wrapper`` names from one set of arguments; each form is one of the package's own
classes, documented there, and the same arguments give the same worlds in every form (the
options every form takes are declared once, `EnvOptions`). The training stacks are imported only when their wrapper is asked for: a
missing one raises an ``ImportError`` that names the extra to install.
"""

from __future__ import annotations

import importlib
import os
from typing import Any

from gymnasium.utils import seeding

from ._core import ParameterError, Scenario
from .envs.env_args import EnvOptions, check_seed, form_options, with_env_options

__all__ = ["WRAPPERS", "make_env"]

WRAPPERS: dict[str, str] = {
    "pettingzoo": "PettingZoo ParallelEnv: UavParallelEnv (parallel_env)",
    "pettingzoo_aec": "PettingZoo AECEnv (env)",
    "gymnasium": "Gymnasium Env with one learning UAV: UavEnv (InfoSearch-v0)",
    "gymnasium_vector": "Gymnasium VectorEnv of num_envs worlds, one learning UAV each: UavVectorEnv",
    "batch": "the native vector env, every UAV of num_envs worlds in (N, agents, ...) arrays: UavBatchEnv",
    "sb3": "stable-baselines3 VecEnv of num_envs worlds x agents sub-envs: UavSb3VecEnv",
    "rllib": "RLlib MultiAgentEnv (UavMultiAgentEnv), or UavVectorMultiAgentEnv for num_envs > 1",
    "torchrl": "TorchRL PettingZooWrapper of the ParallelEnv, or a SerialEnv of num_envs of them",
    "benchmarl": "BenchMARL task: UavTaskClass",
}
"""The ``wrapper`` values of `make_env` and what each returns."""

# The extra that installs each optional stack (pyproject's optional-dependencies).
_EXTRAS = {"sb3": "train", "rllib": "rllib", "torchrl": "torchrl", "benchmarl": "benchmarl"}
_SINGLE_WORLD = ("pettingzoo", "pettingzoo_aec", "gymnasium", "benchmarl")


def _import(wrapper: str, module: str) -> Any:
    try:
        return importlib.import_module(module, __package__)
    except ImportError as error:
        missing = error.name or str(error)
        raise ImportError(
            f"make_env(wrapper={wrapper!r}) needs {missing}, which is not installed: "
            f"pip install uav_info_env[{_EXTRAS[wrapper]}]"
        ) from error


def _seeded(env: Any, seed: int | None) -> Any:
    """``env`` with its generator seeded by ``seed``: every ``reset()`` without a seed then draws
    its episode from that stream, as after a first ``reset(seed=seed)``."""
    if seed is not None:
        env._np_random, env._np_random_seed = seeding.np_random(seed)
    return env


@with_env_options
def make_env(
    scenario: str | os.PathLike[str] | Scenario = "paper_heterogeneous",
    num_envs: int = 1,
    *,
    wrapper: str = "pettingzoo",
    seed: int | None = None,
    **env_options: Any,
) -> Any:
    """The env of ``scenario`` in the form ``wrapper`` names (`WRAPPERS`).

    Args:
        scenario: a built-in name, a TOML path or a `Scenario` (``generate_scenario``'s too).
        num_envs: worlds stepped together; more than 1 only for the vectorised wrappers
            (``gymnasium_vector``, ``batch``, ``sb3``, ``rllib``, ``torchrl``).
        wrapper: ``"pettingzoo"`` (the default), ``"pettingzoo_aec"``, ``"gymnasium"``,
            ``"gymnasium_vector"``, ``"batch"``, ``"sb3"``, ``"rllib"``, ``"torchrl"`` or
            ``"benchmarl"``.
        seed: fixes the episodes. The single-world envs draw the episodes of their
            ``reset()`` calls without a seed from it; the vectorised envs are built with it
            (world ``i`` on stream ``i``); TorchRL's wrapper and ``SerialEnv`` seed through
            ``set_seed``. ``None``: fresh entropy. BenchMARL sets its seeds in its experiment, so
            ``wrapper="benchmarl"`` takes none.
        **env_options: the env's arguments, the same in every form: the `EnvOptions`
            (``max_steps``/``max_cycles``, ``action_kind``, ``dynamics``, ``observation``,
            ``render_mode``) and scenario overrides (``reward__team_share=0.5``), plus what a
            form adds (``dead_uavs`` for the PettingZoo envs, ``other_policy`` for
            ``gymnasium``, ``other_actions`` and ``threads`` for the vector envs,
            ``critic_state`` for ``sb3``). A keyword that is none of these raises
            `ParameterError` naming it.

    Raises:
        ParameterError: an unknown ``wrapper`` (the message lists the valid ones), or
            ``num_envs``/``seed`` that the form cannot take; the env's own errors for its
            arguments.
        ImportError: the wrapper's framework is not installed (the message names the extra).
    """
    if not isinstance(wrapper, str) or wrapper not in WRAPPERS:
        raise ParameterError(f"wrapper: expected one of {', '.join(WRAPPERS)}; got {wrapper!r}")
    if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
        raise ParameterError(f"num_envs: expected an integer >= 1, got {num_envs!r}")
    if wrapper in _SINGLE_WORLD and num_envs != 1:
        hint = {
            "gymnasium": "; wrapper='gymnasium_vector' batches worlds with one learner each",
            "benchmarl": "; BenchMARL sets the number of envs in its ExperimentConfig",
        }.get(wrapper, "; wrapper='batch', 'sb3', 'rllib' or 'torchrl' batch worlds")
        raise ParameterError(f"num_envs: wrapper={wrapper!r} is one world, got num_envs={num_envs}{hint}")
    seed = check_seed(seed)

    if wrapper == "benchmarl":
        if seed is not None:
            raise ParameterError("seed: BenchMARL seeds its envs from the Experiment's seed; pass seed=None")
        # The task builds its envs later, in BenchMARL's experiment: its options are checked now.
        from .envs.parallel import UavParallelEnv

        own = {*form_options(UavParallelEnv), "generate", "entry", "suite"}
        EnvOptions.from_kwargs({k: v for k, v in env_options.items() if k not in own}, UavParallelEnv)
        benchmarl = _import(wrapper, ".train.benchmarl")
        return benchmarl.UavTaskClass(name=str(scenario).upper(), config={"scenario": scenario, **env_options})
    if wrapper in ("pettingzoo", "pettingzoo_aec"):
        from .envs.aec import aec_from_parallel
        from .envs.parallel import parallel_env

        parallel = _seeded(parallel_env(scenario, **env_options), seed)
        return parallel if wrapper == "pettingzoo" else aec_from_parallel(parallel)
    if wrapper == "gymnasium":
        from .envs.gym_env import UavEnv

        return _seeded(UavEnv(scenario, **env_options), seed)
    if wrapper == "torchrl":
        return _torchrl(scenario, num_envs, seed, env_options)

    # The vectorised envs take an integer seed: None draws one, as the single-world envs do.
    base_seed = seeding.np_random()[1] % 2**63 if seed is None else seed
    if wrapper == "gymnasium_vector":
        from .envs.vector import UavVectorEnv

        return UavVectorEnv(scenario, num_envs, seed=base_seed, **env_options)
    if wrapper == "batch":
        from .envs.vector import UavBatchEnv

        return UavBatchEnv(scenario, num_envs, seed=base_seed, **env_options)
    if wrapper == "sb3":
        sb3 = _import(wrapper, ".train.sb3")
        return sb3.UavSb3VecEnv(scenario, num_envs, seed=base_seed, **env_options)
    # rllib: the env_config of RLlib's own construction (config.environment(..., env_config=)).
    rllib = _import(wrapper, ".train.rllib")
    env_config = {"scenario": scenario, "seed": base_seed, **env_options}
    if num_envs == 1:
        return rllib.UavMultiAgentEnv(env_config)
    return rllib.UavVectorMultiAgentEnv(env_config, num_envs=num_envs)


def _torchrl(scenario: Any, num_envs: int, seed: int | None, env_options: dict[str, Any]) -> Any:
    _import("torchrl", "torchrl")
    from torchrl.envs import SerialEnv
    from torchrl.envs.libs.pettingzoo import PettingZooWrapper

    from .envs.parallel import parallel_env

    # TorchRL's defaults (one group "uav", done when any agent is) with the global state for
    # centralised critics; dead_uavs="stay" keeps the agent set fixed, as they need.
    first = parallel_env(scenario, **env_options)  # bad arguments raise here, not at a reset
    if num_envs == 1:
        env = PettingZooWrapper(env=first, return_state=True)
    else:
        env = SerialEnv(
            num_envs, lambda: PettingZooWrapper(env=parallel_env(scenario, **env_options), return_state=True)
        )
    if seed is not None:
        env.set_seed(seed)
    return env
