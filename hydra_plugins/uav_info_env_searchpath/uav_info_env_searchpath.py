"""Hydra search-path plugin of uav_info_env: BenchMARL's command line finds the package's tasks.

Hydra imports every module of the ``hydra_plugins`` namespace package (which has no
``__init__.py``, so that several distributions share it) and calls each search-path plugin
while it composes a config. This one appends the package's config folder (``task/uav_info/*.yaml``)
and, when BenchMARL is loaded, enters the tasks in BenchMARL's task registry, which its runner
reads: ``python -m benchmarl.run algorithm=mappo task=uav_info/paper_heterogeneous``. In any other
Hydra app it only appends the folder; it imports nothing of the package until BenchMARL is there.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

from hydra.core.config_search_path import ConfigSearchPath
from hydra.plugins.search_path_plugin import SearchPathPlugin


class UavInfoEnvSearchPathPlugin(SearchPathPlugin):
    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        spec = importlib.util.find_spec("uav_info_env")
        if spec is None or not spec.submodule_search_locations:
            return
        folder = Path(next(iter(spec.submodule_search_locations))) / "train" / "benchmarl_conf"
        search_path.append(provider="uav_info_env", path=f"file://{folder}")
        if "benchmarl.environments" in sys.modules:
            from uav_info_env.train.benchmarl import register_tasks

            register_tasks()
