"""BenchMARL tasks: the envs (built-in scenarios and the benchmark suite's entries) as BenchMARL
``TaskClass`` objects, so that BenchMARL's ``Experiment`` trains its algorithms (MAPPO, IPPO,
MASAC, ...) on them. Needs the ``benchmarl`` extra, in a virtualenv of its own: BenchMARL 1.5.2
pins ``torchrl<0.12`` (``make benchmarl-test``; docs: training and learned policies).

From BenchMARL's own command line every suite-v2 entry (the built-in scenarios among them) is
the task ``uav_info/<entry>``:

    python -m benchmarl.run algorithm=mappo task=uav_info/paper_heterogeneous task.max_steps=100

The wheel ships the tasks' configs (``benchmarl_conf/task/uav_info/*.yaml``) and a Hydra
search-path plugin (``hydra_plugins/uav_info_env_searchpath``) that adds them to Hydra's search
path and, BenchMARL being loaded, enters the tasks in its task registry (`register_tasks`).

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
from collections.abc import Callable
from pathlib import Path
from typing import Any

from benchmarl.environments.common import Task, TaskClass
from torchrl.envs import EnvBase
from torchrl.envs.libs.pettingzoo import PettingZooWrapper

from .._core import ParameterError
from ..envs.parallel import parallel_env
from ..scenario import generate_scenario

__all__ = ["ENV_NAME", "UavTask", "UavTaskClass", "register_tasks", "suite_task", "task_names"]

ENV_NAME = "uav_info"
"""The tasks' group on BenchMARL's command line: ``task=uav_info/<entry>``."""
SUITE = "v2"
"""The benchmark suite whose entries are the tasks (``uav_info_env.suite``)."""
CONFIG_DIR = Path(__file__).resolve().parent / "benchmarl_conf"
"""Hydra config folder of the tasks: ``task/uav_info/<entry>.yaml``."""


class UavTaskClass(TaskClass):
    """One env configuration: ``config`` holds ``scenario`` (a built-in name or TOML path) or
    ``generate`` (``generate_scenario`` arguments), and optionally the arguments of
    ``parallel_env`` (``max_steps``, ``dynamics``, ``action_kind``, scenario overrides, ...).
    ``uav_info_env.make_env(scenario, wrapper="benchmarl", **options)`` builds one."""

    def get_env_fun(
        self, num_envs: int, continuous_actions: bool, seed: int | None, device: Any
    ) -> Callable[[], EnvBase]:
        config = copy.deepcopy(dict(self.config))

        def make() -> EnvBase:
            options = {k: v for k, v in config.items() if v is not None}  # None (YAML null): the scenario's
            generate = options.pop("generate", None)
            entry, suite = options.pop("entry", None), options.pop("suite", SUITE)
            if entry is not None:
                from .. import suite as suites  # the benchmark's modules only when asked for

                spec = _suite_entry(suites.load_suite(suite), entry, suite)
                # A per-seed entry's map follows the experiment's seed, as on the board.
                layout = None if seed is None else suites.layout_seed(spec, seed)
                scenario = suites.scenario_of(spec, layout)
            else:
                scenario = generate_scenario(**generate) if generate else options.pop("scenario")
            options.pop("scenario", None)
            env = parallel_env(scenario, **options)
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
        return ENV_NAME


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


def _suite_entry(suite: dict[str, Any], entry: str, label: str | Path) -> dict[str, Any]:
    entries = {e["name"]: e for e in suite["entries"]}
    if entry not in entries:
        raise ParameterError(f"entry: {entry!r} is not an entry of suite {str(label)!r}; entries: {sorted(entries)}")
    return entries[entry]


def suite_task(entry: str, suite: str | Path = SUITE, **config: Any) -> UavTaskClass:
    """The benchmark suite's entry ``entry`` as a task (suite ``v2`` by default: a name of
    ``uav_info_env.suite.suite_names()`` or a suite TOML file); ``config`` adds
    ``parallel_env``'s arguments (``max_steps``, default the entry's; ``dynamics``,
    ``action_kind``, ...). The entry's scenario is built in each env (a per-seed map at the
    experiment's seed). An unknown entry raises `ParameterError` listing the suite's."""
    from ..suite import load_suite

    spec = _suite_entry(load_suite(suite), entry, suite)
    return UavTaskClass(
        name=entry.upper(),
        config={"suite": str(suite), "entry": entry, "max_steps": spec["max_steps"], **config},
    )


class _RegisteredTask:
    """A task of BenchMARL's registry (what its Hydra runner looks ``uav_info/<entry>`` up in):
    ``get_task(config)`` with the config Hydra composed from the entry's YAML."""

    def __init__(self, entry: str) -> None:
        self.name = entry.upper()
        self.entry = entry

    def get_task(self, config: dict[str, Any] | None = None) -> UavTaskClass:
        config = dict(config or {})
        entry = config.pop("entry", self.entry)
        return suite_task(entry, config.pop("suite", SUITE), **config)

    @staticmethod
    def associated_class() -> type[UavTaskClass]:
        return UavTaskClass

    @staticmethod
    def env_name() -> str:
        return ENV_NAME


def task_names() -> list[str]:
    """Every task's name on BenchMARL's command line, ``uav_info/<entry>``: one per config file
    the package ships (each suite-v2 entry)."""
    return sorted(f"{ENV_NAME}/{path.stem}" for path in (CONFIG_DIR / "task" / ENV_NAME).glob("*.yaml"))


def register_tasks() -> None:
    """Enters every task in BenchMARL's ``task_config_registry`` (``benchmarl.environments``; an
    internal registry, hence the extra's pin of BenchMARL's version), where its Hydra runner
    looks up ``task=uav_info/<entry>``. The Hydra plugin calls this once BenchMARL is loaded."""
    from benchmarl.environments import task_config_registry

    for name in task_names():
        task_config_registry.setdefault(name, _RegisteredTask(name.split("/", 1)[1]))
