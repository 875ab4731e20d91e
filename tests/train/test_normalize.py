"""The observation normaliser (``uav_info_env.train.normalize``): its statistics against numpy's
mean and variance over the same observations (read through the engine's field names, not the
normaliser's slicing), masks/padding/dead rows untouched, the statistics a training run ends
with, and a normalised checkpoint played by the leaderboard with its saved statistics."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

pytest.importorskip("stable_baselines3")

import torch  # noqa: E402
from baseline_scripts import load_baseline  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecEnvWrapper  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env._core import observation_layout  # noqa: E402
from uav_info_env.envs.vector import UavBatchEnv  # noqa: E402
from uav_info_env.train.entity_layout import EntityLayout  # noqa: E402
from uav_info_env.train.nets import EntityExtractor, policy_for_layout  # noqa: E402
from uav_info_env.train.normalize import NormalizerUpdate, ObservationNormalizer, normalizers  # noqa: E402
from uav_info_env.train.sb3 import UavSb3VecEnv  # noqa: E402

EPSILON, CLIP = 1e-8, 10.0


def field_columns(scenario) -> dict[str, list[list[int]]]:
    """Per part ("own", "targets", ...) the value columns of each slot, from the engine's field
    names (``own.x``, ``targets[k].name``), the masks (``*.mask``) apart: part -> slot -> columns."""
    parts: dict[str, dict[int, list[int]]] = {}
    for name, start, stop, *_ in observation_layout(scenario):
        kind, _, field = name.partition(".")
        slot = 0
        if "[" in kind:
            kind, slot = kind.split("[")[0], int(kind.split("[")[1].rstrip("]"))
        if field == "mask":
            parts.setdefault(kind + ".mask", {})[slot] = list(range(start, stop))
        else:
            parts.setdefault(kind, {}).setdefault(slot, []).extend(range(start, stop))
    return {part: [slots[k] for k in sorted(slots)] for part, slots in parts.items()}


def reference_samples(observations: np.ndarray, scenario) -> dict[str, np.ndarray]:
    """Per part, the values the statistics must count: own values of rows that are not all zero,
    an entity kind's values of the slots whose mask is 1 (one row per slot)."""
    columns = field_columns(scenario)
    rows = [row.astype(np.float64) for row in observations if np.any(row != 0)]
    samples = {"own": np.array([row[columns["own"][0]] for row in rows])}
    for kind in ("targets", "obstacles", "uavs"):
        values = [row[cols] for row in rows for cols, mask in zip(columns[kind], columns[kind + ".mask"])
                  if row[mask[0]] == 1.0]  # fmt: skip
        samples[kind] = np.array(values)
    return samples


def observations_of(scenario: str, steps: int, seed: int = 0) -> np.ndarray:
    """Flat observations of a few random-action steps of 3 worlds, with one UAV's rows zeroed
    (a dead UAV, as UavSb3VecEnv delivers it)."""
    env = UavBatchEnv(scenario, 3, seed=seed, max_steps=500)
    rng = np.random.default_rng(seed)
    env.reset(seed)
    batches = []
    for _ in range(steps):
        env.step(rng.uniform(-1, 1, size=(3, env.num_agents, 4)))
        batches.append(env.batch.observations.reshape(-1, env.layout.size).copy())
    values = np.concatenate(batches).astype(np.float32)
    values[:: env.num_agents * 2] = 0.0
    return values


def test_statistics_are_numpys_mean_and_variance_over_flying_uavs_and_present_slots() -> None:
    scenario = uie.load_scenario("paper_heterogeneous")
    first, second = observations_of("paper_heterogeneous", 6, 0), observations_of("paper_heterogeneous", 4, 1)
    normalizer = ObservationNormalizer(EntityLayout.of_observation(scenario))
    normalizer.merge(normalizer.moments(first))
    normalizer.merge(normalizer.moments(second))  # two updates: the running merge
    samples = reference_samples(np.concatenate([first, second]), scenario)
    for part, values in samples.items():
        assert len(values) >= 10, part
        count, mean, var = normalizer.statistics(part)
        assert count == len(values), part
        np.testing.assert_allclose(mean, values.mean(axis=0), rtol=1e-9, atol=1e-12, err_msg=part)
        np.testing.assert_allclose(var, values.var(axis=0), rtol=1e-7, atol=1e-12, err_msg=part)


def set_statistics(normalizer: ObservationNormalizer, seed: int) -> None:
    """Arbitrary statistics, far from the identity."""
    rng = np.random.default_rng(seed)
    for name, width in normalizer.parts:
        getattr(normalizer, f"{name}_count").fill_(100.0)
        getattr(normalizer, f"{name}_mean").copy_(torch.from_numpy(rng.uniform(-0.5, 0.5, width)))
        getattr(normalizer, f"{name}_var").copy_(torch.from_numpy(rng.uniform(0.01, 2.0, width)))


def reference_normalised(observations: np.ndarray, scenario, normalizer: ObservationNormalizer) -> np.ndarray:
    """numpy's ``clip((x - mean) / sqrt(var + eps))`` per value, by field names; masks kept, padded
    slots and all-zero rows zero."""
    columns = field_columns(scenario)
    out = np.zeros_like(observations, dtype=np.float64)
    for r, row in enumerate(observations):
        if not np.any(row != 0):
            continue
        for part in ("own", "targets", "obstacles", "uavs"):
            _, mean, var = normalizer.statistics(part)
            masks = columns.get(part + ".mask", [[None]] * len(columns[part]))
            for cols, mask in zip(columns[part], masks):
                if mask[0] is not None:
                    out[r, mask[0]] = row[mask[0]]
                    if row[mask[0]] != 1.0:
                        continue
                out[r, cols] = np.clip((row[cols] - mean) / np.sqrt(var + EPSILON), -CLIP, CLIP)
    return out


def test_normalised_values_keep_masks_padding_and_dead_rows() -> None:
    scenario = uie.load_scenario("paper_heterogeneous", observation__target_slots=40)  # padded slots
    normalizer = ObservationNormalizer(EntityLayout.of_observation(scenario))
    set_statistics(normalizer, 3)
    env = UavBatchEnv(scenario, 2, seed=0)
    env.reset(0)
    env.step(np.zeros((2, env.num_agents, 4)))
    observations = env.batch.observations.reshape(-1, env.layout.size).astype(np.float32)
    observations[0] = 0.0
    out = normalizer(torch.from_numpy(observations)).numpy()
    np.testing.assert_allclose(out, reference_normalised(observations, scenario, normalizer), rtol=1e-5, atol=1e-5)
    assert not out[0].any()  # a dead UAV's row stays all zero


class Recorder(VecEnvWrapper):
    """Every observation the wrapped env returns."""

    def __init__(self, venv) -> None:
        super().__init__(venv)
        self.seen: list[np.ndarray] = []

    def reset(self):
        observations = self.venv.reset()
        self.seen.append(observations.copy())
        return observations

    def step_wait(self):
        observations, *rest = self.venv.step_wait()
        self.seen.append(observations.copy())
        return (observations, *rest)


def entity_model(env, normalize: bool, seed: int = 0) -> PPO:
    layout = EntityLayout.of_observation(uie.load_scenario("paper_heterogeneous"))
    kwargs = {"layout": layout, "hidden": 16, "normalize": normalize}
    return PPO(
        "MlpPolicy", env, n_steps=8, batch_size=32, n_epochs=1, seed=seed, device="cpu",
        policy_kwargs={"features_extractor_class": EntityExtractor, "features_extractor_kwargs": kwargs},
    )  # fmt: skip


def test_training_ends_with_the_statistics_of_every_observation_but_the_last_rollouts() -> None:
    scenario = uie.load_scenario("paper_heterogeneous")
    env = Recorder(UavSb3VecEnv("paper_heterogeneous", 2, seed=0, max_steps=100))
    model = entity_model(env, normalize=True)
    model.learn(3 * 8 * env.num_envs, callback=NormalizerUpdate())
    assert len(env.seen) == 1 + 3 * 8  # the reset, then 3 rollouts of 8 steps
    # The third rollout's observations take effect with the next rollout (none): not counted.
    samples = reference_samples(np.concatenate(env.seen[: 1 + 2 * 8]), scenario)
    (normalizer,) = normalizers(model.policy)
    for part in ("own", "targets", "uavs"):
        count, mean, var = normalizer.statistics(part)
        assert count == len(samples[part]), part
        np.testing.assert_allclose(mean, samples[part].mean(axis=0), rtol=1e-6, atol=1e-9, err_msg=part)
        np.testing.assert_allclose(var, samples[part].var(axis=0), rtol=1e-6, atol=1e-9, err_msg=part)


class ReferencePolicy:
    """The checkpoint's weights without its normaliser, fed numpy-normalised observations."""

    def __init__(self, env, model: PPO, normalizer: ObservationNormalizer) -> None:
        self.env, self.normalizer = env, normalizer
        self.policy = policy_for_layout(model, EntityLayout.of_observation(env.scenario))

    def reset(self, seed=None) -> None:
        pass

    def __call__(self, observations: dict) -> dict:
        agents = [a for a in self.env.agents if a in observations]
        if not agents:
            return {}
        batch = np.stack([observations[a] for a in agents])
        normalised = reference_normalised(batch, self.env.scenario, self.normalizer).astype(np.float32)
        with torch.no_grad():
            actions = self.policy._predict(torch.from_numpy(normalised), deterministic=True).numpy()
        return dict(zip(agents, np.clip(actions, -1.0, 1.0).astype(np.float32)))


@pytest.mark.slow
def test_the_leaderboard_plays_a_normalised_checkpoint_with_its_saved_statistics(tmp_path: Path) -> None:
    env = UavSb3VecEnv("paper_heterogeneous", 2, seed=0, max_steps=100)
    model = entity_model(env, normalize=True)
    (normalizer,) = normalizers(model.policy)
    set_statistics(normalizer, 7)
    path = tmp_path / "normalised.zip"
    model.save(path)
    # The same weights, no normaliser: the reference network.
    raw = entity_model(env, normalize=False)
    weights = {k: v for k, v in model.policy.state_dict().items() if "normalizer" not in k}
    raw.policy.load_state_dict(weights)

    from uav_info_env import benchmark
    from uav_info_env.benchmark.play import run_episode
    from uav_info_env.suite import entry_budgets, layout_seed, scenario_of

    # Its own layout and another (other UAV, target and obstacle counts).
    board = benchmark.evaluate(str(path), suite="v1", entries=["paper_heterogeneous", "procedural_4uav"],
                               name="ppo:normalised", seeds_per_entry=2, max_steps=60)  # fmt: skip
    row = board.rows["ppo:normalised"]
    assert not row.incompatible and len(row.episodes) == 4
    for episode in row.episodes:
        entry = next(e for e in board.suite["entries"] if e["name"] == episode["entry"])
        play = uie.parallel_env(scenario=scenario_of(entry, layout_seed(entry, episode["seed"])), max_steps=60)
        reference = run_episode(play, ReferencePolicy(play, raw, normalizer), episode["seed"], entry_budgets(entry)[0])
        for key in ("distance_m", "entropy_removed_bits"):
            np.testing.assert_allclose(episode[key], reference[key], rtol=1e-5, err_msg=f"{episode['entry']} {key}")


def test_checkpoints_without_the_option_have_no_normaliser() -> None:
    # Every committed checkpoint predates the option: none gains a normaliser on load.
    for path in sorted((Path(__file__).parents[2] / "results" / "checkpoints").glob("*.zip")):
        model = PPO.load(path, device="cpu")
        assert not normalizers(model.policy), path.name


@pytest.mark.slow
@pytest.mark.parametrize("policy", ["mlp", "ctde"])
def test_ppo_script_trains_and_saves_the_statistics(tmp_path: Path, policy: str, capsys) -> None:
    """``--normalize-observations``: the MLP's flatten extractor and both of the centralised
    critic policy's observation encoders (actor, critic) get one, updated alike and saved."""
    load_baseline("ppo").main(
        [
            "--scenario", "paper_heterogeneous", "--policy", policy, "--entity-hidden", "16",
            "--total-timesteps", "512", "--num-worlds", "2", "--n-steps", "64", "--batch-size", "64",
            "--n-epochs", "1", "--max-steps", "60", "--eval-every", "512", "--eval-seeds", "1",
            "--out", str(tmp_path), "--no-progress", "--dead-uav-samples", "include", "--normalize-observations",
        ]
    )  # fmt: skip
    model = PPO.load(tmp_path / "model.zip", device="cpu")
    found = normalizers(model.policy)
    assert len(found) == (2 if policy == "ctde" else 1)
    # Two rollouts: the reset and the first rollout's 64 steps are counted (no UAV collides in
    # this seeded run), the second rollout's are pending.
    sub_envs = json.loads((tmp_path / "run.json").read_text())["sub_envs"]
    assert {n.statistics("own")[0] for n in found} == {sub_envs * 65.0}
    # Its weights were trained on normalised inputs: a run without the normaliser refuses them,
    # before any work.
    with pytest.raises(SystemExit) as exit_info:
        load_baseline("ppo").main(["--policy", policy, "--init-from", str(tmp_path / "model.zip"),
                                   "--out", str(tmp_path / "refused"), "--total-timesteps", "1", "--num-worlds", "1",
                                   "--eval-seeds", "1", "--eval-max-steps", "5"])  # fmt: skip
    assert exit_info.value.code == 2
    assert "--normalize-observations" in capsys.readouterr().err.strip().splitlines()[-1]
    assert not (tmp_path / "refused").exists()


@settings(max_examples=40, deadline=None, derandomize=True, database=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    scale=st.sampled_from([0.0, 1e-12, 1e-6, 1.0]),
    masked=st.floats(0.0, 1.0),
    rows=st.integers(1, 40),
    shift=st.floats(-1.3, 0.7),
)
def test_fuzz_normalised_values_stay_finite_and_bounded(
    seed: int, scale: float, masked: float, rows: int, shift: float
) -> None:
    """Statistics of any batch of observations in the observation space (values in [-1, 1],
    masks 0/1), including constant values (``scale`` 0: zero variance) and near-constant ones,
    then observations ``shift`` away from them: the normalised values are finite and within
    ±clip, masks kept, padding zero."""
    scenario = uie.load_scenario("paper_heterogeneous")
    layout = EntityLayout.of_observation(scenario)
    rng = np.random.default_rng(seed)
    columns = field_columns(scenario)

    def batch(offset: float = 0.0) -> np.ndarray:
        values = np.clip(0.3 + offset + scale * rng.standard_normal((rows, layout.size)), -1, 1).astype(np.float32)
        for kind in ("targets", "obstacles", "uavs"):
            for mask in columns[kind + ".mask"]:
                values[:, mask[0]] = rng.random(rows) >= masked
        return values

    normalizer = ObservationNormalizer(layout)
    for _ in range(3):
        normalizer.merge(normalizer.moments(batch()))
    observations = batch(shift)
    out = normalizer(torch.from_numpy(observations)).numpy()
    assert np.isfinite(out).all() and np.abs(out).max() <= CLIP
    for kind in ("targets", "obstacles", "uavs"):
        for cols, mask in zip(columns[kind], columns[kind + ".mask"]):
            np.testing.assert_array_equal(out[:, mask[0]], observations[:, mask[0]])
            assert not out[observations[:, mask[0]] == 0][:, cols].any()
