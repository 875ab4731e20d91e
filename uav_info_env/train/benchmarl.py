"""BenchMARL tasks: the envs (built-in scenarios and the benchmark suite's entries) as BenchMARL
``TaskClass`` objects, so that BenchMARL's ``Experiment`` trains its algorithms (MAPPO, IPPO,
MASAC, ...) on them. Needs the ``benchmarl`` extra, in a virtualenv of its own: BenchMARL 1.5.2
pins ``torchrl<0.12`` (``make benchmarl-test``; docs: training and learned policies).

The env is the ParallelEnv through TorchRL's ``PettingZooWrapper`` on its defaults (the agents
one group ``"uav"``, the global ``state()`` for centralised critics), with the default
``dead_uavs="stay"``: a collided UAV stays in the group until the episode ends.

    from benchmarl.algorithms import MappoConfig
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models import MlpConfig
    from uav_info_env.train.benchmarl import suite_task

    experiment = Experiment(
        task=suite_task("paper_heterogeneous", max_steps=100),
        algorithm_config=MappoConfig.get_from_yaml(),
        model_config=MlpConfig.get_from_yaml(),
        seed=0,
        config=ExperimentConfig.get_from_yaml(),
    )
    experiment.run()
"""

from __future__ import annotations

import copy
import sys
from pathlib import Path
from typing import Any, Callable

from benchmarl.environments.common import Task, TaskClass
from torchrl.envs import EnvBase
from torchrl.envs.libs.pettingzoo import PettingZooWrapper

from ..envs.parallel import parallel_env
from ..scenario import generate_scenario

if sys.version_info >= (3, 11):
    import tomllib
else:  # the benchmarl extra brings tomli there
    import tomli as tomllib

__all__ = ["UavTask", "UavTaskClass", "suite_task"]

SUITE = Path(__file__).resolve().parents[2] / "baselines" / "suite_v1.toml"


class UavTaskClass(TaskClass):
    """One env configuration: ``config`` holds ``scenario`` (a built-in name or TOML path) or
    ``generate`` (``generate_scenario`` arguments), and optionally ``max_steps``, ``dynamics``
    and ``action_kind`` (``parallel_env``'s)."""

    def get_env_fun(self, num_envs: int, continuous_actions: bool, seed: int | None, device: Any) -> Callable[[], EnvBase]:
        config = copy.deepcopy(self.config)

        def make() -> EnvBase:
            generate = config.get("generate")
            scenario = generate_scenario(**generate) if generate else config["scenario"]
            env = parallel_env(
                scenario,
                max_steps=config.get("max_steps"),
                dynamics=config.get("dynamics"),
                action_kind=config.get("action_kind"),
            )
            return PettingZooWrapper(env=env, return_state=True, seed=seed, device=device)

        return make

    def supports_continuous_actions(self) -> bool:
        return True

    def supports_discrete_actions(self) -> bool:
        return False

    def has_render(self, env: EnvBase) -> bool:
        return False

    def max_steps(self, env: EnvBase) -> int:
        return int(env._env.scenario.max_steps)

    def group_map(self, env: EnvBase) -> dict[str, list[str]]:
        return env.group_map

    def _group_keys(self, env: EnvBase, keep: str):
        spec = env.observation_spec.clone()
        for group in self.group_map(env):
            for key in list(spec[group].keys()):
                if key != keep:
                    del spec[group][key]
        if "state" in spec.keys():
            del spec["state"]
        return spec

    def observation_spec(self, env: EnvBase):
        return self._group_keys(env, "observation")

    def info_spec(self, env: EnvBase):
        return self._group_keys(env, "info")

    def state_spec(self, env: EnvBase):
        from torchrl.data import Composite

        return Composite({"state": env.observation_spec["state"].clone()})

    def action_mask_spec(self, env: EnvBase):
        return None

    def action_spec(self, env: EnvBase):
        return env.full_action_spec

    @staticmethod
    def env_name() -> str:
        return "uav_info_env"


class UavTask(Task):
    """The built-in scenarios as BenchMARL tasks: ``UavTask.PAPER_HETEROGENEOUS.get_task({"max_steps": 100})``."""

    PAPER_SINGLE = None
    PAPER_HETEROGENEOUS = None
    PAPER_WALL = None

    @staticmethod
    def associated_class():
        return UavTaskClass

    def get_task(self, config: dict[str, Any] | None = None) -> TaskClass:
        return UavTaskClass(name=self.name, config={"scenario": self.name.lower(), **(config or {})})


def suite_task(entry: str, suite: str | Path = SUITE, **config: Any) -> UavTaskClass:
    """The benchmark suite's entry ``entry`` (by default of a checkout's ``uav_info_env/benchmark/suites/v1.toml``) as a task;
    ``config`` adds ``max_steps`` (default: the entry's), ``dynamics``, ``action_kind``."""
    with open(suite, "rb") as f:
        entries = {e["name"]: e for e in tomllib.load(f)["entries"]}
    if entry not in entries:
        raise KeyError(f"entry: {entry!r} is not in {suite}; entries: {sorted(entries)}")
    spec = entries[entry]
    source = {"generate": spec["generate"]} if "generate" in spec else {"scenario": spec["scenario"]}
    return UavTaskClass(name=entry.upper(), config={**source, "max_steps": spec["max_steps"], **config})
