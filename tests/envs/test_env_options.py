"""The env options are declared once (`EnvOptions`): every env class and factory takes each of
them, with the declaration's default, and hands them on unchanged, so no form's keywords drift
from the declaration; a keyword that is neither an option nor a scenario field is refused by
name in every form."""

from __future__ import annotations

import copy
import dataclasses
import inspect
import pickle
from collections.abc import Callable
from typing import Any

import pytest

import uav_info_env as uie
from uav_info_env.envs.aec import env as aec_env
from uav_info_env.envs.env_args import EnvOptions, form_options
from uav_info_env.envs.gym_env import UavEnv, make_vector_env
from uav_info_env.envs.parallel import UavParallelEnv, parallel_env
from uav_info_env.envs.vector import UavBatchEnv, UavVectorEnv
from uav_info_env.train.sb3 import UavSb3VecEnv

# One value per option, none its default (every form can take them all).
SAMPLE: dict[str, Any] = dict(
    max_steps=5,
    max_cycles=5,
    action_kind="velocity",
    dynamics="kinematic",
    observation="dict",
    render_mode="rgb_array",
)
OVERRIDE = {"reward__collision_penalty": 2.5}
EXPECTED = EnvOptions(**SAMPLE, overrides=OVERRIDE)

# Each form, and how to reach the options of what it built.
FORMS: dict[str, tuple[Callable[..., Any], Callable[[Any], EnvOptions]]] = {
    "UavParallelEnv": (UavParallelEnv, lambda e: e.options),
    "parallel_env": (parallel_env, lambda e: e.options),
    "env": (aec_env, lambda e: e.unwrapped.options),
    "UavEnv": (UavEnv, lambda e: e.parallel.options),
    "make_vector_env": (lambda s, **k: make_vector_env(2, s, **k), lambda e: e.env.options),
    "UavBatchEnv": (lambda s, **k: UavBatchEnv(s, 2, **k), lambda e: e.options),
    "UavVectorEnv": (lambda s, **k: UavVectorEnv(s, 2, **k), lambda e: e.env.options),
    "UavSb3VecEnv": (lambda s, **k: UavSb3VecEnv(s, 2, **k), lambda e: e.env.options),
    "make_env(batch)": (lambda s, **k: uie.make_env(s, 2, wrapper="batch", **k), lambda e: e.options),
    "make_env(pettingzoo)": (lambda s, **k: uie.make_env(s, wrapper="pettingzoo", **k), lambda e: e.options),
}
# The callables whose signatures are checked against the declaration.
SIGNATURES: list[Callable[..., Any]] = [
    UavParallelEnv, parallel_env, aec_env, UavEnv, make_vector_env, UavBatchEnv,
    UavVectorEnv, UavSb3VecEnv, uie.make_env,
]  # fmt: skip
# PettingZoo's envs keep ``render_mode`` as their second positional parameter.
POSITIONAL_RENDER_MODE = {UavParallelEnv, parallel_env, aec_env}


def test_the_sample_sets_every_declared_option() -> None:
    assert set(SAMPLE) == set(EnvOptions.FIELDS)
    defaults = {f.name: f.default for f in dataclasses.fields(EnvOptions) if f.name != "overrides"}
    assert all(SAMPLE[name] != default for name, default in defaults.items())


@pytest.mark.parametrize("form", SIGNATURES, ids=lambda f: f.__name__)
def test_no_form_redeclares_an_option_and_each_shows_them_all(form: Callable[..., Any]) -> None:
    target = form.__init__ if isinstance(form, type) else form  # type: ignore[misc]
    written = inspect.signature(target, follow_wrapped=False)
    # What the source declares (the resolved signature is in __signature__).
    code = target.__code__
    declared = set(code.co_varnames[: code.co_argcount + code.co_kwonlyargcount])
    allowed = {"render_mode"} if form in POSITIONAL_RENDER_MODE else set()
    assert declared & set(EnvOptions.FIELDS) == allowed
    assert code.co_flags & inspect.CO_VARKEYWORDS, "takes the options as **env_options"
    # The resolved signature lists every option with the declaration's default.
    defaults = {f.name: f.default for f in dataclasses.fields(EnvOptions)}
    for name in EnvOptions.FIELDS:
        assert written.parameters[name].default == defaults[name], name
    assert not set(form_options(form)) & set(EnvOptions.FIELDS)


@pytest.mark.parametrize("name", list(FORMS))
def test_every_form_hands_every_option_on_unchanged(name: str) -> None:
    make, options_of = FORMS[name]
    env = make("paper_heterogeneous", **SAMPLE, **OVERRIDE)
    assert options_of(env) == EXPECTED
    scenario = EXPECTED.resolve("paper_heterogeneous")
    assert scenario.max_steps == 5 and scenario.to_dict()["reward"]["collision_penalty"] == 2.5


@pytest.mark.parametrize("name", list(FORMS))
def test_a_stray_keyword_is_named_in_every_form(name: str) -> None:
    make, _ = FORMS[name]
    with pytest.raises(uie.ParameterError, match=r"^max_step: not an option of"):
        make("paper_single", max_step=5)
    with pytest.raises(uie.ScenarioError, match=r"reward\.foo"):
        make("paper_single", reward__foo=1.0)


def test_the_rllib_envs_take_the_options_from_env_config() -> None:
    pytest.importorskip("ray.rllib")
    from uav_info_env.train.rllib import UavMultiAgentEnv, UavVectorMultiAgentEnv

    config = {"scenario": "paper_heterogeneous", "seed": 1, **SAMPLE, **OVERRIDE}
    assert UavVectorMultiAgentEnv(config, num_envs=2).batch.options == EXPECTED
    single = UavMultiAgentEnv(config)
    single.reset(seed=0)
    assert single._worlds is not None and single._worlds.batch.options == EXPECTED
    with pytest.raises(uie.ParameterError, match="max_step"):
        UavVectorMultiAgentEnv({"max_step": 5})


def test_options_round_trip_through_keywords_and_check_their_values() -> None:
    assert EnvOptions.from_kwargs(EXPECTED.as_kwargs()) == EXPECTED
    assert EnvOptions().as_kwargs() == {}
    assert pickle.loads(pickle.dumps(EXPECTED)) == EXPECTED == copy.deepcopy(EXPECTED)
    with pytest.raises(dataclasses.FrozenInstanceError):
        EXPECTED.dynamics = "full"  # type: ignore[misc]
    with pytest.raises(TypeError):
        EXPECTED.overrides["reward__team_share"] = 1.0  # type: ignore[index]
    for bad, field in [
        (dict(dynamics="warp"), "dynamics"),
        (dict(action_kind="jump"), "action_kind"),
        (dict(observation="image"), "observation"),
        (dict(render_mode="ascii"), "render_mode"),
        (dict(max_steps=-1), "max_steps"),
        (dict(max_steps=3, max_cycles=4), "max_cycles"),
    ]:
        with pytest.raises(uie.ParameterError, match=f"^{field}:"):
            EnvOptions(**bad)
