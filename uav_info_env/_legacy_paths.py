"""Old flat module paths (``uav_info_env.sb3``, ``uav_info_env.vector``, …) kept importable.

The package used to be one folder of modules; it is now split by concern (``envs``, ``policies``,
``render``, ``train``). Scripts, notebooks and saved SB3 checkpoints (which record the module of
their policy class) name the old paths, so each old path resolves, lazily and with a
``DeprecationWarning`` naming the new one, to the very module object at the new path.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import warnings
from types import ModuleType

# Old submodule name -> its module now (relative to the package).
MOVED = {
    "parallel": "envs.parallel",
    "gym_env": "envs.gym_env",
    "vector": "envs.vector",
    "env_args": "envs.env_args",
    "info_search_v0": "envs.info_search_v0",
    "baseline_policies": "policies",
    "batch_apf": "policies.apf",
    "rendering": "render.top_down",
    "scene": "render.scene",
    "video": "render.video",
    "video_wrappers": "render.video_wrappers",
    "window": "render.window",
    "replay3d": "render.replay3d",
    "recording": "render.recording",
    "episode_recording": "render.episode_recording",
    "plotting": "render.plotting",
    "headless_chromium": "render.headless_chromium",
    "sb3": "train.sb3",
    "sb3_mixture": "train.sb3_mixture",
    "rllib": "train.rllib",
    "nets": "train.nets",
}


class _AliasLoader(importlib.abc.Loader):
    def __init__(self, target: str) -> None:
        self.target = target

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        warnings.warn(
            f"{spec.name} moved to {self.target}; the old path still works but will be removed",
            DeprecationWarning,
            stacklevel=2,
        )
        module = importlib.import_module(self.target)
        self.spec = module.__spec__
        return module

    def exec_module(self, module: ModuleType) -> None:
        """The target module is already executed; importlib has just given it the old path's
        spec, which would make its relative imports warn (``__package__ != __spec__.parent``):
        its own spec goes back."""
        module.__spec__ = self.spec


class _AliasFinder(importlib.abc.MetaPathFinder):
    def __init__(self, package: str) -> None:
        self.prefix = package + "."
        self.package = package

    def find_spec(self, fullname, path=None, target=None):
        if not fullname.startswith(self.prefix):
            return None
        new = MOVED.get(fullname[len(self.prefix) :])
        if new is None:
            return None
        return importlib.machinery.ModuleSpec(fullname, _AliasLoader(f"{self.package}.{new}"))


def install(package: str) -> None:
    """Makes every old path of ``package`` importable (idempotent)."""
    if not any(isinstance(finder, _AliasFinder) for finder in sys.meta_path):
        sys.meta_path.append(_AliasFinder(package))
