"""The env classes' old names (before the ``Uav`` prefix) resolve to the new classes, from the
package and from their modules, with a ``DeprecationWarning`` naming the replacement."""

from __future__ import annotations

import importlib
import pickle
import warnings

import pytest

import uav_info_env as uie
from uav_info_env.envs.gym_env import UavEnv
from uav_info_env.envs.parallel import UavParallelEnv
from uav_info_env.envs.vector import UavBatchEnv

RENAMED = [
    ("uav_info_env", "InfoSearchParallelEnv", UavParallelEnv),
    ("uav_info_env", "InfoSearchEnv", UavEnv),
    ("uav_info_env.envs.parallel", "InfoSearchParallelEnv", UavParallelEnv),
    ("uav_info_env.envs.gym_env", "InfoSearchEnv", UavEnv),
    ("uav_info_env.envs.vector", "BatchEnv", UavBatchEnv),
]


@pytest.mark.parametrize(("module", "old", "new"), RENAMED, ids=[f"{m}.{o}" for m, o, _ in RENAMED])
def test_an_old_name_warns_and_is_the_new_class(module: str, old: str, new: type) -> None:
    with pytest.warns(
        DeprecationWarning, match=rf"{old} is deprecated and will be removed in 0\.3\.0: use {new.__name__}"
    ):
        assert getattr(importlib.import_module(module), old) is new
    with pytest.warns(DeprecationWarning):
        exec(f"from {module} import {old}", {})


def test_the_new_names_and_other_attributes_do_not_warn() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert uie.UavParallelEnv is UavParallelEnv and uie.UavEnv is UavEnv
        env = uie.parallel_env("paper_single")
        assert isinstance(pickle.loads(pickle.dumps(env)), UavParallelEnv)
        assert type(uie.make_env("paper_single", wrapper="gymnasium")) is UavEnv
    with pytest.raises(AttributeError, match="no attribute 'NoSuchEnv'"):
        uie.NoSuchEnv  # noqa: B018
