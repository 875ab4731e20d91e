"""``make_env``: every wrapper the docs list passes its framework's own checker (PettingZoo's
API tests, Gymnasium's ``check_env``, RLlib's multi-agent pre-check, TorchRL's
``check_env_specs``, SB3's NaN checker under a PPO update), takes the same keyword arguments (a
step limit ends every form's episode at that step), and is seeded by ``seed``; an unknown wrapper
raises one error listing the valid ones, and a missing framework names its extra."""

from __future__ import annotations

import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test

import uav_info_env as uie
from uav_info_env.factory import WRAPPERS

ROOT = Path(__file__).resolve().parents[2]
LIMIT = 7
OPTIONS = dict(max_steps=LIMIT, dynamics="kinematic", action_kind="velocity")


def documented_wrappers() -> list[str]:
    """The wrapper names in docs/environments.md's make_env table."""
    page = (ROOT / "docs" / "environments.md").read_text()
    section = page.split("## One factory: `make_env`", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^\| `\"([a-z0-9_]+)\"` \|", section, re.M)


def test_the_docs_list_every_wrapper_and_only_those() -> None:
    assert documented_wrappers() == list(WRAPPERS)


def test_an_unknown_wrapper_lists_the_valid_ones() -> None:
    with pytest.raises(uie.ParameterError, match="wrapper: expected one of") as error:
        uie.make_env("paper_single", wrapper="vmas")
    assert all(name in str(error.value) for name in WRAPPERS) and "'vmas'" in str(error.value)
    assert isinstance(error.value, ValueError)


@pytest.mark.parametrize("wrapper", ["pettingzoo", "pettingzoo_aec", "gymnasium", "benchmarl"])
def test_single_world_wrappers_refuse_several_envs(wrapper: str) -> None:
    with pytest.raises(uie.ParameterError, match="num_envs"):
        uie.make_env("paper_single", 2, wrapper=wrapper)


@pytest.mark.parametrize("num_envs", [0, -1, 1.5, True])
def test_bad_num_envs_is_refused(num_envs) -> None:
    with pytest.raises(uie.ParameterError, match="num_envs"):
        uie.make_env("paper_single", num_envs, wrapper="batch")


def test_a_bad_env_option_names_itself_in_every_form() -> None:
    for wrapper in ("pettingzoo", "gymnasium", "batch"):
        with pytest.raises(uie.ParameterError, match="dynamics"):
            uie.make_env("paper_single", wrapper=wrapper, dynamics="warp")


def test_pettingzoo_forms_pass_the_pettingzoo_api_tests() -> None:
    env = uie.make_env("paper_heterogeneous", wrapper="pettingzoo", seed=0, **OPTIONS)
    assert isinstance(env, uie.UavParallelEnv)
    parallel_api_test(env, num_cycles=3 * LIMIT)
    api_test(uie.make_env("paper_heterogeneous", wrapper="pettingzoo_aec", seed=0, **OPTIONS), num_cycles=3 * LIMIT)


def test_gymnasium_form_passes_check_env_with_warnings_as_errors() -> None:
    env = uie.make_env("paper_heterogeneous", wrapper="gymnasium", seed=0, other_policy="random", **OPTIONS)
    assert isinstance(env, uie.UavEnv)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)  # headless: the human window warns by design


def zero_step_episode(env, wrapper: str) -> int:
    """Steps of zero actions until the (first world's) episode ends."""
    if wrapper == "pettingzoo":
        env.reset()
        steps = 0
        while env.agents:
            env.step({a: np.zeros(4, np.float32) for a in env.agents})
            steps += 1
        return steps
    if wrapper == "pettingzoo_aec":
        env.reset()
        for _agent in env.agent_iter():
            _, _, terminated, truncated, _ = env.last()
            env.step(None if terminated or truncated else np.zeros(4, np.float32))
        return env.unwrapped.world.steps
    if wrapper == "gymnasium":
        env.reset()
        for steps in range(1, 100):
            if any(env.step(np.zeros(4, np.float32))[2:4]):
                return steps
    if wrapper in ("gymnasium_vector", "batch"):
        env.reset()
        shape = env.action_space.shape if wrapper == "gymnasium_vector" else (env.num_envs, env.num_agents, 4)
        for steps in range(1, 100):
            _, _, terminated, truncated, _ = env.step(np.zeros(shape, np.float32))
            if np.any(terminated) or np.any(truncated):
                assert np.all(truncated), "every world is truncated at the same step limit"
                return steps
    if wrapper == "sb3":
        env.reset()
        for steps in range(1, 100):
            _, _, dones, infos = env.step(np.zeros((env.num_envs, 4), np.float32))
            if dones.any():
                assert dones.all() and all(i["TimeLimit.truncated"] for i in infos)
                return steps
    if wrapper == "rllib":
        env.reset()
        for steps in range(1, 100):
            _, _, terminateds, truncateds, _ = env.step({a: np.zeros(4, np.float32) for a in env.agents})
            if terminateds["__all__"] or truncateds["__all__"]:
                assert truncateds["__all__"]
                return steps
    if wrapper == "torchrl":
        zero = env.full_action_spec.zero()
        return int(env.rollout(100, policy=lambda td: td.update(zero), break_when_any_done=True).shape[-1])
    raise AssertionError(f"{wrapper}: no end within 100 steps")


@pytest.mark.parametrize("wrapper", [w for w in WRAPPERS if w != "benchmarl"])
def test_every_form_takes_the_same_options(wrapper: str) -> None:
    if wrapper in ("sb3", "rllib", "torchrl"):
        pytest.importorskip({"sb3": "stable_baselines3", "rllib": "ray.rllib", "torchrl": "torchrl"}[wrapper])
    env = uie.make_env("paper_single", wrapper=wrapper, seed=3, **OPTIONS)
    assert zero_step_episode(env, wrapper) == LIMIT


def first_observation(env, wrapper: str) -> np.ndarray:
    if wrapper == "pettingzoo":
        return env.reset()[0]["uav_0"]
    if wrapper == "pettingzoo_aec":
        env.reset()
        return env.observe("uav_0")
    if wrapper in ("gymnasium", "gymnasium_vector", "batch"):
        return np.asarray(env.reset()[0])
    if wrapper == "sb3":
        return env.reset()
    if wrapper == "rllib":
        return env.reset()[0]["uav_0"]
    return env.reset()["uav", "observation"].numpy()


@pytest.mark.parametrize("wrapper", [w for w in WRAPPERS if w != "benchmarl"])
def test_seed_fixes_the_episodes_and_other_seeds_vary_them(wrapper: str) -> None:
    if wrapper in ("sb3", "rllib", "torchrl"):
        pytest.importorskip({"sb3": "stable_baselines3", "rllib": "ray.rllib", "torchrl": "torchrl"}[wrapper])

    def start(seed: int) -> np.ndarray:
        return first_observation(uie.make_env("paper_heterogeneous", wrapper=wrapper, seed=seed, **OPTIONS), wrapper)

    assert np.array_equal(start(5), start(5))
    assert not np.array_equal(start(5), start(6))


def test_the_vector_forms_hold_num_envs_worlds() -> None:
    batch = uie.make_env("paper_heterogeneous", 3, wrapper="batch", seed=1, **OPTIONS)
    everyone = batch.reset()[0].copy()
    assert everyone.shape == (3, 2, batch.layout.size)
    vector = uie.make_env("paper_heterogeneous", 3, wrapper="gymnasium_vector", seed=1, **OPTIONS)
    observations, _ = vector.reset()
    assert observations.shape == (3, batch.layout.size) and vector.observation_space.contains(observations)
    # The same arguments give the same worlds: the vector env's learner is the batch's uav_0.
    assert np.array_equal(observations, everyone[:, 0])


def test_sb3_form_trains_under_sb3s_nan_checker() -> None:
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecCheckNan, VecEnv

    env = uie.make_env("paper_heterogeneous", 2, wrapper="sb3", seed=0, **OPTIONS)
    assert isinstance(env, VecEnv) and env.num_envs == 2 * 2
    checked = VecCheckNan(env, raise_exception=True, check_inf=True)
    model = PPO("MlpPolicy", checked, n_steps=LIMIT + 1, batch_size=4 * (LIMIT + 1), n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=4 * (LIMIT + 1))
    assert model.num_timesteps == 4 * (LIMIT + 1)


def test_rllib_form_passes_rllibs_multi_agent_check() -> None:
    pytest.importorskip("ray.rllib")
    from ray.rllib.utils.pre_checks.env import check_multiagent_environments

    from uav_info_env.train.rllib import UavMultiAgentEnv, UavVectorMultiAgentEnv

    env = uie.make_env("paper_heterogeneous", wrapper="rllib", seed=0, **OPTIONS)
    assert isinstance(env, UavMultiAgentEnv)
    check_multiagent_environments(env)
    vector = uie.make_env("paper_heterogeneous", 3, wrapper="rllib", seed=0, **OPTIONS)
    assert isinstance(vector, UavVectorMultiAgentEnv) and len(vector.reset()[0]) == 3


@pytest.mark.parametrize("num_envs", [1, 2])
def test_torchrl_form_passes_check_env_specs(num_envs: int) -> None:
    pytest.importorskip("torchrl")
    from torchrl.envs.utils import check_env_specs

    env = uie.make_env("paper_heterogeneous", num_envs, wrapper="torchrl", seed=0, **OPTIONS)
    check_env_specs(env)
    assert tuple(env.batch_size) == (() if num_envs == 1 else (num_envs,))
    assert "state" in env.observation_spec.keys()  # for centralised critics


def test_benchmarl_form_names_its_extra_when_benchmarl_is_missing(monkeypatch) -> None:
    try:
        import benchmarl  # noqa: F401
    except ImportError:
        pass
    else:
        pytest.skip("benchmarl is installed here (its virtualenv's tests build the task)")
    with pytest.raises(ImportError, match=re.escape("pip install uav_info_env[benchmarl]")):
        uie.make_env("paper_single", wrapper="benchmarl")


def hide(monkeypatch, package: str, user: str) -> None:
    """Imports of ``package`` (and its submodules, loaded or not) fail, as without it; ``user``
    (the package's module that imports it) is imported afresh."""
    for name in [n for n in sys.modules if n == package or n.startswith(package + ".")] + [package]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.delitem(sys.modules, user, raising=False)


def test_a_missing_framework_names_its_extra(monkeypatch) -> None:
    hide(monkeypatch, "stable_baselines3", "uav_info_env.train.sb3")
    with pytest.raises(
        ImportError, match=re.escape("needs stable_baselines3, which is not installed: pip install uav_info_env[train]")
    ):
        uie.make_env("paper_single", wrapper="sb3")
    hide(monkeypatch, "ray", "uav_info_env.train.rllib")
    with pytest.raises(ImportError, match=re.escape("pip install uav_info_env[rllib]")):
        uie.make_env("paper_single", wrapper="rllib")
    hide(monkeypatch, "torchrl", "uav_info_env.train.benchmarl")
    with pytest.raises(ImportError, match=re.escape("pip install uav_info_env[torchrl]")):
        uie.make_env("paper_single", wrapper="torchrl")
