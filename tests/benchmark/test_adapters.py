"""The benchmark's framework adapters (``uav_info_env.benchmark.adapters``), each on a small
policy made here: the actions the board plays are the framework's own deterministic actions
(SB3's ``predict``, a numpy forward pass of fixed weights, TorchRL's exploration modes, RLlib's
action distribution), an entry's seeds played together give the episodes of each seed played
alone, saved policies play from the command line, and every checkpoint that cannot be opened is
a one-line ``PolicyError`` naming the file."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import uav_info_env as uie
from uav_info_env.benchmark import PolicyError, evaluate, open_policy
from uav_info_env.suite import load_suite, scenario_of

ROOT = Path(__file__).resolve().parents[2]
ENTRY = "paper_heterogeneous"
SEEDS = [0, 1, 2]
STEPS = 30


def entry_env_args(policy: Any) -> tuple[Any, dict[str, Any]]:
    """The scenario and env keyword arguments the board plays ``policy`` with on ENTRY."""
    entry = next(e for e in load_suite("v2")["entries"] if e["name"] == ENTRY)
    scenario = policy.scenario(scenario_of(entry, None))
    return scenario, policy.env_kwargs(scenario)


def board_actions(policy: Any, seeds: list[int] = SEEDS, steps: int = 3) -> list[tuple[dict[str, Any], dict[str, Any]]]:
    """(observations, actions) of one world per seed, as the board's actor gives them, over a
    few steps of lockstep play."""
    scenario, kwargs = entry_env_args(policy)
    envs = [uie.parallel_env(scenario=scenario, max_steps=STEPS, **kwargs) for _ in seeds]
    actor = policy.make_actor(envs)
    observations = [env.reset(seed=s)[0] for env, s in zip(envs, seeds)]
    actor.reset(list(seeds))
    pairs = []
    for _ in range(steps):
        actions = actor.act(list(range(len(envs))), observations)
        pairs.extend(zip(observations, actions))
        observations = [env.step(a)[0] for env, a in zip(envs, actions)]
    return pairs


def assert_plays(policy: Any, reference) -> None:
    """Every action the board's actor gives equals ``reference(observation row)``."""
    checked = 0
    for observations, actions in board_actions(policy):
        assert set(actions) == set(observations)
        for agent, obs in observations.items():
            expected = np.clip(np.asarray(reference(obs), dtype=np.float32).reshape(4), -1.0, 1.0)
            np.testing.assert_allclose(actions[agent], expected, rtol=1e-5, atol=1e-6, err_msg=agent)
            checked += 1
    assert checked >= 2 * len(SEEDS)


def numbers(episode: dict[str, Any]) -> dict[str, float]:
    """An episode's numeric metrics (nested lists and dicts flattened)."""
    out: dict[str, float] = {}

    def walk(key: str, value: Any) -> None:
        if isinstance(value, dict):
            for k, v in value.items():
                walk(f"{key}.{k}", v)
        elif isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                walk(f"{key}[{i}]", v)
        elif isinstance(value, (int, float)) and not isinstance(value, bool):
            out[key] = float(value)

    for key, value in episode.items():
        walk(key, value)
    return out


def assert_batched_equals_alone(spec: Any, **kwargs: Any) -> None:
    """The entry's seeds played together give, episode by episode, the metrics of each seed
    played alone."""
    together = evaluate(spec, entries=ENTRY, seeds=SEEDS, max_steps=STEPS, **kwargs)
    (row,) = together.rows.values()
    assert [e["seed"] for e in row.episodes] == SEEDS and not row.incompatible
    moved = 0
    for episode in row.episodes:
        (alone,) = evaluate(spec, entries=ENTRY, seeds=[episode["seed"]], max_steps=STEPS, **kwargs).rows.values()
        expected, actual = numbers(alone.episodes[0]), numbers(episode)
        assert sorted(actual) == sorted(expected)
        keys = sorted(expected)
        np.testing.assert_allclose(
            [actual[k] for k in keys], [expected[k] for k in keys], rtol=1e-6, err_msg=str(episode["seed"])
        )
        moved += actual["distance_m"] > 0
    assert moved == len(SEEDS)  # the policy flew: the episodes say something about its actions


def assert_cli_row(policy: Path, tmp_path: Path, name: str) -> list[dict[str, Any]]:
    """The benchmark's command line ranks ``policy`` as row ``name`` (2 seeds, 50 steps); its
    episodes from the JSON written."""
    out = tmp_path / "board"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    command = [sys.executable, "-m", "uav_info_env.benchmark", "--policy", str(policy), "--name", name,
               "--entries", ENTRY, "--seeds", "0-1", "--max-steps", "50", "--out", str(out), "--no-plots",
               "--no-progress"]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, env=env, cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert name in (out / "LEADERBOARD.md").read_text()
    board = json.loads((out / "leaderboard.json").read_text())
    assert list(board["rows"]) == [name] and policy.name in board["rows"][name]["source"]
    episodes = board["episodes"][name]
    assert [(e["entry"], e["seed"]) for e in episodes] == [(ENTRY, 0), (ENTRY, 1)]
    return episodes


# ----------------------------------------------------------------------------- stable-baselines3


def sb3_env():
    from uav_info_env.train.sb3 import UavSb3VecEnv

    return UavSb3VecEnv(ENTRY, 2, seed=0, max_steps=50)


@pytest.mark.slow
def test_sb3_ppo_checkpoint_plays_its_predict_and_batched_equals_alone(ppo_checkpoint: Path) -> None:
    from stable_baselines3 import PPO

    policy = open_policy(ppo_checkpoint)
    assert policy.kind == "sb3" and policy.name == "ppo:tiny" and str(ppo_checkpoint.name) in policy.source
    model = PPO.load(ppo_checkpoint, device="cpu")
    assert_plays(policy, lambda obs: model.predict(obs, deterministic=True)[0])
    assert_batched_equals_alone(str(ppo_checkpoint))


def test_sb3_live_a2c_model_plays_its_predict_and_batched_equals_alone() -> None:
    from stable_baselines3 import A2C

    model = A2C("MlpPolicy", sb3_env(), n_steps=8, seed=0, device="cpu", policy_kwargs={"net_arch": [16]})
    model.learn(32)
    policy = open_policy(model, "a2c")
    assert policy.kind == "sb3" and policy.name == "a2c"
    assert_plays(policy, lambda obs: model.predict(obs, deterministic=True)[0])
    assert_batched_equals_alone(model)


def test_sb3_saved_sac_model_is_opened_as_sac(tmp_path: Path) -> None:
    from stable_baselines3 import SAC

    model = SAC("MlpPolicy", sb3_env(), learning_starts=8, batch_size=8, train_freq=4, buffer_size=200,
                seed=0, device="cpu", policy_kwargs={"net_arch": [16]})  # fmt: skip
    model.learn(24)
    model.save(tmp_path / "sac.zip")
    policy = open_policy(tmp_path / "sac.zip")
    assert policy.name == "sac:sac" and "SAC" in policy.source
    loaded = SAC.load(tmp_path / "sac.zip", device="cpu")
    assert_plays(policy, lambda obs: loaded.predict(obs, deterministic=True)[0])


@pytest.mark.slow
def test_sb3_checkpoint_plays_from_the_command_line(ppo_checkpoint: Path, tmp_path: Path) -> None:
    assert_cli_row(ppo_checkpoint, tmp_path, "x")


# ----------------------------------------------------------------------------- torch


def obs_size() -> int:
    env = uie.parallel_env(ENTRY)
    return int(env.observation_space(env.possible_agents[0]).shape[0])


def fixed_linear(inputs: int, outputs: int, seed: int):
    """A linear layer of fixed weights, and the same weights as numpy arrays."""
    import torch

    rng = np.random.default_rng(seed)
    weight = rng.normal(0.0, 0.3, (outputs, inputs)).astype(np.float32)
    bias = rng.normal(0.0, 0.3, outputs).astype(np.float32)
    layer = torch.nn.Linear(inputs, outputs)
    with torch.no_grad():
        layer.weight.copy_(torch.from_numpy(weight))
        layer.bias.copy_(torch.from_numpy(bias))
    return layer, weight, bias


def tanh_mlp():
    """``tanh(W2 tanh(W1 x + b1) + b2)`` as a torch module and as a numpy function."""
    import torch

    first, w1, b1 = fixed_linear(obs_size(), 8, 1)
    second, w2, b2 = fixed_linear(8, 4, 2)
    module = torch.nn.Sequential(first, torch.nn.Tanh(), second, torch.nn.Tanh())
    return module, lambda x: np.tanh(w2 @ np.tanh(w1 @ x + b1) + b2)


def save_torchscript(module: Any, path: Path) -> None:
    """``torch.jit.save(torch.jit.script(module))``; with a torch whose public API no longer has
    TorchScript, the same functions from where it keeps them."""
    import torch

    if hasattr(torch.jit, "save"):
        torch.jit.save(torch.jit.script(module), path)
    else:
        from torch.jit import _script, _serialization

        _serialization.save(_script.script(module), path)


@pytest.mark.slow
def test_torch_module_plays_its_outputs_live_and_saved(tmp_path: Path) -> None:
    torch = pytest.importorskip("torch")
    module, reference = tanh_mlp()
    live = open_policy(module, "mlp")
    assert live.kind == "torch" and live.name == "mlp"
    assert_plays(live, reference)

    save_torchscript(module, tmp_path / "scripted.pt")
    torch.save(module, tmp_path / "pickled.pth")
    batch = torch.export.Dim("batch")
    program = torch.export.export(module, (torch.zeros(2, obs_size()),), dynamic_shapes=({0: batch},))
    torch.export.save(program, tmp_path / "exported.pt2")
    for path in (tmp_path / "scripted.pt", tmp_path / "pickled.pth", tmp_path / "exported.pt2"):
        saved = open_policy(path)
        assert saved.kind == "torch" and saved.name == path.stem and path.name in saved.source
        assert_plays(saved, reference)
    assert_batched_equals_alone(module)


@pytest.mark.slow
def test_torch_module_plays_from_the_command_line(tmp_path: Path) -> None:
    pytest.importorskip("torch")
    module, _ = tanh_mlp()
    save_torchscript(module, tmp_path / "mlp.pt")
    assert_cli_row(tmp_path / "mlp.pt", tmp_path, "mlp_row")


def test_a_state_dict_is_refused_naming_the_file(tmp_path: Path) -> None:
    torch = pytest.importorskip("torch")
    module, _ = tanh_mlp()
    torch.save(module.state_dict(), tmp_path / "weights.pt")
    with pytest.raises(PolicyError, match=r"weights\.pt.*not a BenchMARL experiment checkpoint.*state_dict") as info:
        open_policy(tmp_path / "weights.pt")
    assert "\n" not in str(info.value)


# ----------------------------------------------------------------------------- TorchRL


def grouped_module(probabilistic: bool = False):
    """A TorchRL policy on PettingZooWrapper's group keys and the numpy deterministic action:
    a linear layer, or a ProbabilisticActor of a TanhNormal whose loc is the linear layer's
    output (its deterministic action: tanh(loc))."""
    import torch
    from tensordict.nn import NormalParamExtractor, TensorDictModule
    from torchrl.modules import ProbabilisticActor, TanhNormal

    if not probabilistic:
        layer, w, b = fixed_linear(obs_size(), 4, 3)
        module = TensorDictModule(layer, in_keys=[("uav", "observation")], out_keys=[("uav", "action")])
        return module, lambda x: w @ x + b
    layer, w, b = fixed_linear(obs_size(), 8, 4)
    net = TensorDictModule(torch.nn.Sequential(layer, NormalParamExtractor()), in_keys=[("uav", "observation")],
                           out_keys=[("uav", "loc"), ("uav", "scale")])  # fmt: skip
    actor = ProbabilisticActor(net, in_keys=[("uav", "loc"), ("uav", "scale")], out_keys=[("uav", "action")],
                               distribution_class=TanhNormal, distribution_kwargs={"low": -1.0, "high": 1.0},
                               return_log_prob=True)  # fmt: skip
    return actor, lambda x: np.tanh((w @ x + b)[:4])


def test_torchrl_keys_are_the_ones_pettingzoo_wrapper_produces() -> None:
    pytest.importorskip("torchrl")
    from torchrl.envs.libs.pettingzoo import PettingZooWrapper

    module, _ = grouped_module()
    env = PettingZooWrapper(env=uie.parallel_env(ENTRY, max_steps=5), seed=0)
    assert list(env.group_map) == ["uav"]
    td = module(env.reset())
    assert td["uav", "action"].shape == env.full_action_spec["uav", "action"].shape
    env.step(td)  # the wrapper takes what the module writes


@pytest.mark.slow
def test_torchrl_module_plays_its_outputs_live_and_saved(tmp_path: Path) -> None:
    torch = pytest.importorskip("torch")
    pytest.importorskip("torchrl")
    module, reference = grouped_module()
    live = open_policy(module)
    assert live.kind == "torchrl"
    assert_plays(live, reference)
    torch.save(module, tmp_path / "td_module.pt")
    saved = open_policy(tmp_path / "td_module.pt")
    assert saved.kind == "torchrl" and "td_module.pt" in saved.source
    assert_plays(saved, reference)
    assert_batched_equals_alone(module)


def test_torchrl_probabilistic_actor_plays_its_deterministic_action(tmp_path: Path) -> None:
    torch = pytest.importorskip("torch")
    pytest.importorskip("torchrl")
    actor, reference = grouped_module(probabilistic=True)
    assert_plays(open_policy(actor, "tanh_normal"), reference)
    torch.save(actor, tmp_path / "actor.pt")
    assert_plays(open_policy(tmp_path / "actor.pt"), reference)


def test_torchrl_multiagent_network_acts_per_agent_and_refuses_other_team_sizes() -> None:
    torch = pytest.importorskip("torch")
    pytest.importorskip("torchrl")
    from tensordict import TensorDict
    from tensordict.nn import TensorDictModule
    from torchrl.modules import MultiAgentMLP

    from uav_info_env.benchmark.policy import Incompatible

    torch.manual_seed(0)
    net = MultiAgentMLP(n_agent_inputs=obs_size(), n_agent_outputs=4, n_agents=2, centralized=False,
                        share_params=False, depth=1, num_cells=8)  # fmt: skip
    module = TensorDictModule(net, in_keys=[("uav", "observation")], out_keys=[("uav", "action")])
    policy = open_policy(module, "per_agent")
    checked = 0
    for observations, actions in board_actions(policy):
        obs = torch.as_tensor(np.stack([observations["uav_0"], observations["uav_1"]]))[None]
        with torch.no_grad():
            expected = module(TensorDict({"uav": TensorDict({"observation": obs}, batch_size=[1, 2])}, batch_size=[1]))
        for j, agent in enumerate(("uav_0", "uav_1")):  # each agent its own network, in agent order
            np.testing.assert_allclose(
                actions[agent], np.clip(expected["uav", "action"][0, j].numpy(), -1, 1), rtol=1e-5, atol=1e-6
            )
            checked += 1
    assert checked == 2 * 3 * len(SEEDS)
    four = next(e for e in load_suite("v2")["entries"] if e["name"] == "procedural_4uav")
    with pytest.raises(Incompatible, match="teams of 2 UAVs, this entry has 4"):
        policy.env_kwargs(scenario_of(four, None))


# ----------------------------------------------------------------------------- RLlib


@pytest.fixture(scope="module")
def rllib_checkpoint(tmp_path_factory) -> Path:
    """A per-sensor PPO checkpoint of ``baselines/rllib_ppo.py``'s configuration after one tiny
    iteration (local env runner and learner)."""
    pytest.importorskip("ray.rllib")
    from types import SimpleNamespace

    import ray
    from baseline_scripts import load_baseline

    build_config = load_baseline("rllib_ppo").build_config

    args = SimpleNamespace(scenario=ENTRY, max_steps=20, seed=0, policies="per-sensor", env_runners=0,
                           envs_per_runner=2, batch=80, minibatch=40, epochs=1)  # fmt: skip
    started = not ray.is_initialized()  # a local env runner and learner: no Ray actors needed
    try:
        algo = build_config(args).build_algo()
        algo.train()
        path = Path(algo.save_to_path(str(tmp_path_factory.mktemp("rllib") / "checkpoint")))
        algo.stop()
    finally:
        if started and ray.is_initialized():
            ray.shutdown()
    return path


def rllib_mean(path: Path, module_id: str):
    """The Gaussian mean of module ``module_id``: the first half of its ``action_dist_inputs``
    (RLlib's diagonal Gaussian takes mean then log-std)."""
    import torch
    from ray.rllib.core.rl_module.rl_module import RLModule

    module = RLModule.from_checkpoint(str(path / "learner_group" / "learner" / "rl_module" / module_id))

    def mean(obs: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            inputs = module.forward_inference({"obs": torch.as_tensor(obs[None])})["action_dist_inputs"].numpy()
        assert inputs.shape == (1, 8)
        return inputs[0, :4]

    return mean


@pytest.mark.slow
def test_rllib_checkpoint_acts_for_each_uav_with_its_sensors_module(rllib_checkpoint: Path, tmp_path: Path) -> None:
    means = {m: rllib_mean(rllib_checkpoint, m) for m in ("sensor_0", "sensor_1")}
    policy = open_policy(rllib_checkpoint, "rllib")
    assert policy.kind == "rllib" and "sensor_0, sensor_1" in policy.source
    # paper_heterogeneous: uav_0 carries the wide sensor (sensor_0), uav_1 the precise one.
    checked = 0
    for observations, actions in board_actions(policy):
        for agent, module in (("uav_0", "sensor_0"), ("uav_1", "sensor_1")):
            np.testing.assert_allclose(
                actions[agent], np.clip(means[module](observations[agent]), -1, 1), rtol=1e-5, atol=1e-6
            )
            other = "sensor_1" if module == "sensor_0" else "sensor_0"
            assert not np.allclose(actions[agent], np.clip(means[other](observations[agent]), -1, 1))
            checked += 1
    assert checked == 2 * 3 * len(SEEDS)
    assert_batched_equals_alone(str(rllib_checkpoint))

    # One module chosen for every UAV.
    from uav_info_env.benchmark.adapters import rllib_policy

    assert_plays(rllib_policy(rllib_checkpoint, "one", module_id="sensor_1"), means["sensor_1"])

    # Modules that are not its training env's sensor groups: refused, not guessed.
    renamed = tmp_path / "renamed"
    shutil.copytree(rllib_checkpoint, renamed)
    modules = renamed / "learner_group" / "learner" / "rl_module"
    (modules / "sensor_1").rename(modules / "other")
    with pytest.raises(PolicyError, match=r"renamed: modules other, sensor_0 are not the sensor groups"):
        open_policy(renamed)


# ----------------------------------------------------------------------------- bad checkpoints


def test_unreadable_checkpoints_are_one_line_policy_errors_naming_the_file(
    ppo_checkpoint: Path, tmp_path: Path
) -> None:
    torch = pytest.importorskip("torch")
    module, _ = tanh_mlp()
    torch.save(module, tmp_path / "whole.pt")
    data = (tmp_path / "whole.pt").read_bytes()
    (tmp_path / "truncated.pt").write_bytes(data[: len(data) // 2])
    (tmp_path / "truncated.zip").write_bytes(ppo_checkpoint.read_bytes()[:1000])
    (tmp_path / "text.pt").write_text("not a checkpoint")
    (tmp_path / "text.zip").write_text("not a zip")
    (tmp_path / "text.pt2").write_text("not a program")
    torch.save([1, 2, 3], tmp_path / "list.pt")
    torch.save({"state": {"a": 1}, "weights": torch.zeros(2)}, tmp_path / "dict.pt")
    (tmp_path / "folder").mkdir()
    cases = {
        "missing.pt": "no such checkpoint file",
        "missing.pt2": "no such checkpoint file",
        "text.pt2": "not a torch.export program",
        "truncated.pt": "not a torch checkpoint",
        "text.pt": "not a torch checkpoint",
        "truncated.zip": "not a stable-baselines3 model",
        "text.zip": "not a stable-baselines3 model",
        "list.pt": "holds a list, not a torch module",
        "dict.pt": "not a BenchMARL experiment checkpoint",
        "folder": "not an RLlib checkpoint folder",
    }
    for name, reason in cases.items():
        with pytest.raises(PolicyError) as info:
            open_policy(tmp_path / name)
        message = str(info.value)
        assert name in message and reason in message and "\n" not in message, message


def test_a_benchmarl_checkpoint_without_benchmarl_says_what_to_install(tmp_path: Path) -> None:
    torch = pytest.importorskip("torch")
    try:
        import benchmarl  # noqa: F401

        pytest.skip("BenchMARL is installed here (its checkpoints are tested in tests/benchmarl_venv)")
    except ImportError:
        pass
    # The shape of a BenchMARL Experiment.state_dict(): counters under "state", a loss per group.
    torch.save({"state": {"n_iters_performed": 1, "total_frames": 10}, "loss_uav": {}}, tmp_path / "checkpoint_10.pt")
    with pytest.raises(
        PolicyError,
        match=r"checkpoint_10\.pt needs benchmarl, which is not installed: pip install uav_info_env\[benchmarl\]",
    ):
        open_policy(tmp_path / "checkpoint_10.pt")


def test_a_module_of_a_package_not_installed_says_which(tmp_path: Path, monkeypatch) -> None:
    torch = pytest.importorskip("torch")
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "gone_policy_pkg.py").write_text("import torch\nclass Net(torch.nn.Linear):\n    pass\n")
    monkeypatch.syspath_prepend(str(package))
    import gone_policy_pkg

    torch.save(gone_policy_pkg.Net(3, 4), tmp_path / "net.pt")
    monkeypatch.delitem(sys.modules, "gone_policy_pkg")
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p != str(package)])
    with pytest.raises(PolicyError, match=r"net\.pt needs gone_policy_pkg, which is not installed"):
        open_policy(tmp_path / "net.pt")
