"""The entity encoder (uav_info_env.train.nets): its layout against the engine's named fields, permutation
invariance and mask handling, every suite layout from one checkpoint, the centralised critic's
state against the engine's state(), and the multi-scenario VecEnv."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

import torch  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env._core import state_layout  # noqa: E402
from uav_info_env.train.entity_layout import EntityLayout  # noqa: E402
from uav_info_env.train.nets import CentralisedCriticPolicy, EntityExtractor  # noqa: E402
from uav_info_env.train.sb3 import PPOPolicy, UavSb3VecEnv  # noqa: E402
from uav_info_env.train.sb3_mixture import MixtureVecEnv  # noqa: E402


def suite_scenarios() -> dict[str, uie.Scenario]:
    from uav_info_env.benchmark import load_suite, scenario_of

    return {e["name"]: scenario_of(e) for e in load_suite()["entries"]}


def test_layout_slots_are_the_engine_fields_of_every_suite_entry() -> None:
    for name, scenario in suite_scenarios().items():
        env = uie.parallel_env(scenario)
        layout = EntityLayout.of_observation(scenario)
        assert layout.size == env.observation_space(env.possible_agents[0]).shape[0], name
        assert layout.own == env.layout["own.alive"].stop
        for kind in layout.kinds:
            # Slot k starts at the engine's field KIND[k].<first> and ends with KIND[k].mask.
            names = [f for f in env.layout.names() if f.startswith(f"{kind.name}[")]
            assert kind.slots == len({n.split("]")[0] for n in names}), (name, kind.name)
            for k in range(kind.slots):
                mask = env.layout[f"{kind.name}[{k}].mask"]
                assert mask.stop == kind.offset + (k + 1) * kind.width
        targets = layout.kinds[0]
        assert targets.name == "targets" and targets.slots == uie.World(scenario).num_targets


def shuffled_slots(observations: np.ndarray, layout: EntityLayout, rng: np.random.Generator) -> np.ndarray:
    out = observations.copy()
    for kind in layout.kinds:
        block = out[:, kind.offset : kind.stop].reshape(len(out), kind.slots, kind.width)
        for row in block:
            row[:] = row[rng.permutation(kind.slots)]
    return out


def observations_after(scenario, steps: int) -> np.ndarray:
    """Real observations of every UAV after ``steps`` steps of APF: known, unknown, near and far
    entities, so the masks are mixed."""
    env = uie.parallel_env(scenario, max_steps=steps + 5)
    observations, _ = env.reset(seed=0)
    apf = uie.APFPolicy(env)
    apf.reset(seed=0)
    for _ in range(steps):
        observations, *_ = env.step(apf(observations))
    return np.stack([observations[a] for a in env.agents])


def entity_model(scenario, policy: str = "entity", pooling: str = "deepset") -> tuple[PPO, UavSb3VecEnv]:
    env = UavSb3VecEnv(scenario, 2, seed=0, max_steps=50, critic_state=policy == "ctde")
    extractor_kwargs = {"layout": EntityLayout.of_observation(env.env.scenario), "hidden": 16, "pooling": pooling}
    if policy == "ctde":
        extractor_kwargs["state_layout"] = env.state_layout
        model = PPO(CentralisedCriticPolicy, env, n_steps=32, batch_size=32, seed=0, device="cpu",
                    policy_kwargs={"features_extractor_kwargs": extractor_kwargs})  # fmt: skip
    else:
        model = PPO("MlpPolicy", env, n_steps=32, batch_size=32, seed=0, device="cpu",
                    policy_kwargs={"features_extractor_class": EntityExtractor,
                                   "features_extractor_kwargs": extractor_kwargs})  # fmt: skip
    return model, env


@pytest.mark.parametrize("pooling", ["deepset", "attention"])
@pytest.mark.parametrize("policy", ["entity", "ctde"])
def test_shuffled_slots_give_the_same_action_and_masked_slots_are_ignored(policy: str, pooling: str) -> None:
    # 13 target slots for 10 targets: 3 padding slots, masked.
    procedural = uie.generate_scenario(num_uavs=4, num_targets=10, num_static_obstacles=12, seed=104)
    scenario = uie.load_scenario(procedural, observation__target_slots=13)
    model, env = entity_model(scenario, policy, pooling)
    layout = EntityLayout.of_observation(env.env.scenario)
    obs = observations_after(scenario, 40)
    masks = [obs[:, k.offset : k.stop].reshape(len(obs), k.slots, k.width)[..., -1] for k in layout.kinds]
    assert all(0 < m.sum() < m.size for m in masks[:2])  # some target and obstacle slots masked, some not

    def act(o: np.ndarray) -> np.ndarray:
        batch = o if policy == "entity" else {"obs": o, "state": np.zeros((len(o), env.state_layout.size), np.float32)}
        return model.predict(batch, deterministic=True)[0]

    rng = np.random.default_rng(1)
    shuffled = shuffled_slots(obs, layout, rng)
    assert not np.array_equal(shuffled, obs)
    np.testing.assert_allclose(act(shuffled), act(obs), atol=1e-5)

    # Garbage in the masked slots (mask 0) changes nothing; in an unmasked slot it does.
    garbage = obs.copy()
    for kind, mask in zip(layout.kinds, masks):
        block = garbage[:, kind.offset : kind.stop].reshape(len(obs), kind.slots, kind.width)
        block[..., :-1] += np.where(mask[..., None] == 0, rng.uniform(-1, 1, block[..., :-1].shape), 0)
    np.testing.assert_allclose(act(garbage), act(obs), atol=1e-5)
    targets = layout.kinds[0]
    seen = int(np.flatnonzero(masks[0][0])[0])
    garbage[0, targets.offset + seen * targets.width] += 0.5
    assert not np.allclose(act(garbage)[0], act(obs)[0], atol=1e-5)


def test_the_centralised_critic_reads_the_state_and_the_actor_does_not() -> None:
    model, env = entity_model("paper_heterogeneous", "ctde")
    obs = env.reset()
    policy = model.policy
    tensors, _ = policy.obs_to_tensor(obs)
    other = {"obs": tensors["obs"], "state": torch.rand_like(tensors["state"])}
    with torch.no_grad():
        np.testing.assert_array_equal(policy._predict(tensors, True).numpy(), policy._predict(other, True).numpy())
        assert not torch.allclose(policy.predict_values(tensors), policy.predict_values(other))


def test_critic_state_is_the_engine_state_in_masked_entity_slots() -> None:
    scenario = "paper_heterogeneous"
    counts = {"uavs": 3, "targets": 7, "obstacles": 5}
    env = UavSb3VecEnv(scenario, 2, seed=0, critic_state=True, state_counts=counts)
    obs = env.reset()
    for step in range(3):
        obs, *_ = env.step(np.full((env.num_envs, 4), 0.3 * (-1) ** step, np.float32))
    assert set(obs) == {"obs", "state"} and obs["state"].shape == (env.num_envs, env.state_layout.size)
    engine = env.env.state()
    fields = state_layout(env.env.scenario)
    world = uie.load_scenario(scenario).to_dict()
    real = {"uavs": len(world["uavs"]), "targets": len(world["targets"]), "obstacles": len(world["obstacles"])}
    prefix = {"uavs": "uav", "targets": "target", "obstacles": "obstacle"}
    for kind in env.state_layout.kinds:
        assert kind.slots == counts[kind.name]
        for k in range(kind.slots):
            slot = obs["state"][:, kind.offset + k * kind.width : kind.offset + (k + 1) * kind.width]
            assert np.all(slot[:, -1] == (k < real[kind.name])), (kind.name, k)  # mask: real or padding
            entity = [f for f in fields if f[0].startswith(f"{prefix[kind.name]}_{k}.")]
            if k >= real[kind.name]:
                assert not entity and np.all(slot == 0)
                continue
            values = np.concatenate([engine[:, start:stop] for _, start, stop, *_ in entity], axis=1)
            # Sub-env i * r + j is UAV j of world i: every UAV of a world sees its world's state.
            np.testing.assert_array_equal(slot[:, :-1], np.repeat(values, env.num_agents, axis=0))
    with pytest.raises(ValueError, match="state_counts\\['targets'\\]"):
        UavSb3VecEnv(scenario, 1, critic_state=True, state_counts={**counts, "targets": 2})


def test_mixture_concatenates_the_parts_with_one_layout() -> None:
    procedural = uie.generate_scenario(num_uavs=3, num_targets=12, seed=5)
    env = MixtureVecEnv([("paper_single", 2), (procedural, 3)], seed=0, max_steps=20)
    assert env.num_envs == 2 * 1 + 3 * 3
    assert env.layout.kinds[0].slots == 12  # the largest target count; paper_single's 10 padded
    obs = env.reset()
    single = UavSb3VecEnv("paper_single", 2, seed=0, max_steps=20, observation__target_slots=12)
    np.testing.assert_array_equal(obs[:2], single.reset())
    actions = np.random.default_rng(0).uniform(-1, 1, (env.num_envs, 4)).astype(np.float32)
    obs, rewards, dones, infos = env.step(actions)
    np.testing.assert_array_equal(obs[:2], single.step(actions[:2])[0])
    assert obs.shape == (11, env.layout.size) and rewards.shape == dones.shape == (11,) and len(infos) == 11
    with pytest.raises(ValueError, match="obstacle or UAV slots"):
        MixtureVecEnv([("paper_single", 1), (uie.load_scenario("paper_wall", observation__uav_slots=5), 1)])


@pytest.fixture(scope="module")
def generalist_checkpoint(tmp_path_factory) -> Path:
    """A tiny training run of the generalist over a mixture, saved as the leaderboard loads it."""
    procedural = uie.generate_scenario(num_uavs=3, num_targets=7, num_static_obstacles=6, seed=7)
    env = MixtureVecEnv([("paper_heterogeneous", 2), (procedural, 2)], seed=0, max_steps=40)
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu",
                policy_kwargs={"features_extractor_class": EntityExtractor,
                               "features_extractor_kwargs": {"layout": env.layout, "hidden": 16}})  # fmt: skip
    model.learn(512)
    path = tmp_path_factory.mktemp("generalist") / "generalist.zip"
    model.save(path)
    return path


@pytest.mark.slow
def test_one_checkpoint_plays_every_suite_layout_with_its_trained_weights(generalist_checkpoint: Path) -> None:
    model = PPO.load(generalist_checkpoint, device="cpu")
    trained_obs = observations_after("paper_heterogeneous", 5)
    padded = uie.parallel_env("paper_heterogeneous", observation__target_slots=7)
    for name, scenario in suite_scenarios().items():
        env = uie.parallel_env(scenario, max_steps=3)
        observations, _ = env.reset(seed=0)
        actions = PPOPolicy(env, generalist_checkpoint)(observations)
        assert set(actions) == set(env.agents), name
        assert all(env.action_space(a).contains(v) for a, v in actions.items())
    # On paper_heterogeneous with its own 5 slots, the rebuilt policy acts as the trained one does
    # on the same observations padded to the 7 training slots (masked padding).
    env = uie.parallel_env("paper_heterogeneous")
    env.reset(seed=0)
    native = PPOPolicy(env, generalist_checkpoint)
    targets = EntityLayout.of_observation(padded.scenario).kinds[0]
    widened = np.zeros((len(trained_obs), padded.layout.size), np.float32)
    own_and_targets = targets.offset + 5 * targets.width
    widened[:, :own_and_targets] = trained_obs[:, :own_and_targets]
    widened[:, targets.stop :] = trained_obs[:, own_and_targets:]
    ours = native({a: o for a, o in zip(env.agents, trained_obs)})
    np.testing.assert_allclose(np.stack(list(ours.values())), model.predict(widened, deterministic=True)[0], atol=1e-5)


@pytest.mark.slow
def test_the_leaderboard_plays_the_generalist_on_every_entry_natively(generalist_checkpoint: Path) -> None:
    from uav_info_env import benchmark

    board = benchmark.evaluate(str(generalist_checkpoint), name="ppo:generalist", seeds_per_entry=1, max_steps=15)
    assert board.rows["ppo:generalist"].incompatible == {}
    episodes = board.rows["ppo:generalist"].episodes
    assert [e["entry"] for e in episodes] == [e["name"] for e in board.suite["entries"]]
    assert all(e["target_slots"] is None for e in episodes)  # no refit: each entry's own layout


@pytest.mark.parametrize("pooling", ["deepset", "attention"])
def test_more_padding_slots_change_nothing(pooling: str) -> None:
    """The same observations laid out with 3 or 9 masked padding target slots give the same
    actions: padded slots are skipped, not just zeroed."""
    from uav_info_env.train.nets import policy_for_layout

    procedural = uie.generate_scenario(num_uavs=4, num_targets=10, num_static_obstacles=12, seed=104)
    few, many = (uie.load_scenario(procedural, observation__target_slots=k) for k in (13, 19))
    model, _ = entity_model(few, "entity", pooling)
    wide = policy_for_layout(model, EntityLayout.of_observation(many))
    obs_few, obs_many = observations_after(few, 40), observations_after(many, 40)
    assert obs_many.shape[1] > obs_few.shape[1]
    np.testing.assert_allclose(
        wide.predict(obs_many, deterministic=True)[0], model.predict(obs_few, deterministic=True)[0], atol=1e-5
    )
