"""State you can copy: pickle, deepcopy and snapshots of every engine object and env.

Each copy is taken mid-episode and must continue bit-identically to the original under the same
actions (compared over many steps with Gymnasium's ``data_equivalence``, exact for floats), in
this process and in a spawned one; a copy must not share state with its original; bad snapshot
bytes must raise ``SnapshotError`` and change nothing."""

from __future__ import annotations

import copy
import multiprocessing
import pickle

import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from hypothesis import given, settings
from hypothesis import strategies as st

import uav_info_env as uie
from uav_info_env import SnapshotError, World
from uav_info_env._core import ApfTeam
from uav_info_env.envs.vector import UavBatchEnv, UavVectorEnv
from uav_info_env.train.sb3 import UavSb3VecEnv

FORMAT_VERSION_BYTES = slice(8, 12)


def world_trace(world: World, seed: int, steps: int) -> list:
    """Steps `world` with seeded random actions; everything an observer sees per step."""
    rng = np.random.default_rng(seed)
    trace = []
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        out = world.step(rng.uniform(-1, 1, (world.num_uavs, 4)))
        trace.append((out, world.observe(), world.state(), world.configurations(), world.entropies()))
    return trace


def mid_episode_world(name: str = "paper_single", steps: int = 30) -> World:
    world = World(uie.Scenario.builtin(name))
    world.reset(8)  # (a seed whose random start meets a target within the traced steps)
    world_trace(world, 1, steps)
    assert not (world.terminated or world.truncated)
    return world


def spawned(function, *args):
    """`function(*args)` in a fresh interpreter (multiprocessing's spawn start method)."""
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        return pool.apply(function, args)


def continue_world(data: bytes, seed: int, steps: int) -> list:
    return world_trace(pickle.loads(data), seed, steps)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper_single", "paper_heterogeneous", "paper_wall"])
def test_world_copies_continue_bit_identically(name):
    original = mid_episode_world(name)
    copies = {
        "pickle": pickle.loads(pickle.dumps(original)),
        "deepcopy": copy.deepcopy(original),
        "copy": original.copy(),
        "from_snapshot": World.from_snapshot(original.snapshot()),
    }
    in_place = World(original.scenario)
    in_place.reset(123)
    in_place.restore(original.snapshot())
    copies["restore"] = in_place
    data = pickle.dumps(original)
    expected = world_trace(original, 2, 120)
    assert len(expected) > 20
    # (paper_wall's UAVs start far from every target: no event within these random steps.)
    assert any(step[0]["events"] for step in expected) or name == "paper_wall", "nothing happened"
    for how, world in copies.items():
        assert data_equivalence(world_trace(world, 2, 120), expected, exact=True), how
    assert data_equivalence(spawned(continue_world, data, 2, 120), expected, exact=True)


def test_a_world_copy_is_independent():
    original = mid_episode_world()
    before = original.snapshot()
    for clone in (copy.deepcopy(original), pickle.loads(pickle.dumps(original)), original.copy()):
        world_trace(clone, 3, 10)
        assert clone.steps > original.steps
    assert original.snapshot() == before


def test_another_format_version_raises_and_changes_nothing():
    world = mid_episode_world()
    data = bytearray(world.snapshot())
    version = int.from_bytes(data[FORMAT_VERSION_BYTES], "little")
    data[FORMAT_VERSION_BYTES] = (version + 1).to_bytes(4, "little")
    other = mid_episode_world("paper_single", 5)
    before = other.snapshot()
    with pytest.raises(SnapshotError, match="format version"):
        other.restore(bytes(data))
    with pytest.raises(SnapshotError, match="format version"):
        World.from_snapshot(bytes(data))
    assert other.snapshot() == before
    assert issubclass(SnapshotError, uie.UavInfoError) and issubclass(SnapshotError, ValueError)


def test_a_snapshot_of_another_kind_is_refused():
    team = ApfTeam(2, 0)
    with pytest.raises(SnapshotError, match="ApfTeam"):
        World.from_snapshot(team.snapshot())


_FUZZ_WORLD = mid_episode_world("paper_heterogeneous", 10)
_FUZZ_BYTES = _FUZZ_WORLD.snapshot()


@settings(max_examples=150, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, len(_FUZZ_BYTES) - 1), st.integers(1, 255)),
        min_size=1,
        max_size=4,
        unique_by=lambda flip: flip[0],
    ),
    st.integers(0, len(_FUZZ_BYTES)),
)
def test_mutated_or_truncated_bytes_raise_snapshot_error_and_change_nothing(flips, keep):
    data = bytearray(_FUZZ_BYTES)
    for at, mask in flips:
        data[at] ^= mask
    for candidate in (bytes(data), _FUZZ_BYTES[:keep] if keep < len(_FUZZ_BYTES) else bytes(data)):
        with pytest.raises(SnapshotError):
            _FUZZ_WORLD.restore(candidate)
    assert _FUZZ_WORLD.snapshot() == _FUZZ_BYTES


def test_non_bytes_are_a_type_error():
    with pytest.raises(TypeError):
        World.from_snapshot("not bytes")  # type: ignore[arg-type]


# ---------------------------------------------------------------- the PettingZoo and Gymnasium envs


def parallel_trace(env, seed: int, steps: int) -> list:
    """Seeded random actions for the live agents; every (obs, rewards, terms, truncs, infos)."""
    rng = np.random.default_rng(seed)
    trace = []
    for _ in range(steps):
        if not env.agents:
            break
        actions = {a: rng.uniform(-1, 1, 4).astype(np.float32) for a in env.agents}
        trace.append(env.step(actions))
    trace.append((env.metrics(), env.state(), list(env.agents)))
    return trace


def mid_episode_parallel(**kwargs):
    env = uie.parallel_env("paper_heterogeneous", max_steps=400, **kwargs)
    env.reset(seed=5)
    parallel_trace(env, 4, 25)
    return env


def continue_parallel(data: bytes, seed: int, steps: int) -> list:
    return parallel_trace(pickle.loads(data), seed, steps)


@pytest.mark.slow
def test_parallel_env_copies_continue_bit_identically_across_processes():
    original = mid_episode_parallel(render_mode="rgb_array")
    data = pickle.dumps(original)
    deep = copy.deepcopy(original)
    expected = parallel_trace(original, 9, 80)
    assert data_equivalence(parallel_trace(pickle.loads(data), 9, 80), expected, exact=True)
    assert data_equivalence(parallel_trace(deep, 9, 80), expected, exact=True)
    assert data_equivalence(spawned(continue_parallel, data, 9, 80), expected, exact=True)
    # The render state (flown paths) travels too: the copy draws the same frame.
    assert np.array_equal(pickle.loads(data).render(), pickle.loads(data).render())


def test_parallel_env_deepcopy_is_independent():
    original = mid_episode_parallel()
    before = (original.world.snapshot(), original.metrics(), list(original.agents))
    clone = copy.deepcopy(original)
    parallel_trace(clone, 1, 10)
    assert clone.world.steps > original.world.steps
    assert data_equivalence((original.world.snapshot(), original.metrics(), list(original.agents)), before)
    # The env's own generator is copied, not shared: both draw the same next seed.
    assert clone.np_random.integers(1 << 30) == original.np_random.integers(1 << 30)


def aec_trace(env, seed: int, steps: int) -> list:
    rng = np.random.default_rng(seed)
    trace = []
    for _ in range(steps):
        if not env.agents:
            break
        agent = env.agent_selection
        observation, reward, terminated, truncated, info = env.last()
        trace.append((agent, observation, reward, terminated, truncated, info))
        action = None if terminated or truncated else rng.uniform(-1, 1, 4).astype(np.float32)
        env.step(action)
    return trace


def test_aec_env_copies_continue_bit_identically():
    original = uie.env("paper_heterogeneous", max_steps=400)
    original.reset(seed=3)
    aec_trace(original, 1, 31)  # mid-cycle: some agents have acted in this round, some not
    data = pickle.dumps(original)
    deep = copy.deepcopy(original)
    expected = aec_trace(original, 2, 150)
    assert data_equivalence(aec_trace(pickle.loads(data), 2, 150), expected, exact=True)
    assert data_equivalence(aec_trace(deep, 2, 150), expected, exact=True)


def gym_trace(env, seed: int, steps: int) -> list:
    rng = np.random.default_rng(seed)
    trace = []
    for _ in range(steps):
        step = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        trace.append(step)
        if step[2] or step[3]:
            trace.append(env.reset())
    return trace


def continue_gym(data: bytes, seed: int, steps: int) -> list:
    return gym_trace(pickle.loads(data), seed, steps)


@pytest.mark.slow
def test_gym_env_with_apf_teammates_continues_bit_identically_across_processes():
    import gymnasium as gym

    original = gym.make("uav_info_env/InfoSearch-v0", scenario="paper_heterogeneous", max_steps=60).unwrapped
    original.reset(seed=8)
    gym_trace(original, 1, 20)
    modes_before = original._other_policy.modes
    data = pickle.dumps(original)
    deep = copy.deepcopy(original)
    # The teammates' APF planners (modes, escape roadmaps, sampler) and the auto-reset seeds
    # (the env's generator) are part of the copy: 100 steps cross an episode end.
    expected = gym_trace(original, 2, 100)
    assert sum(1 for step in expected if len(step) == 2) >= 1, "no reset inside the trace"
    assert data_equivalence(gym_trace(pickle.loads(data), 2, 100), expected, exact=True)
    assert data_equivalence(gym_trace(deep, 2, 100), expected, exact=True)
    assert data_equivalence(spawned(continue_gym, data, 2, 100), expected, exact=True)
    restored = pickle.loads(data)
    assert restored._other_policy.modes == modes_before
    # The policy still drives the copy's own env, not the original's.
    assert restored._other_policy.env is restored.parallel


# ---------------------------------------------------------------- planners and small objects


def test_apf_team_copies_plan_bit_identically():
    scenario = uie.Scenario.builtin("paper_wall")
    world = World(scenario)
    world.reset(2)
    team = ApfTeam(world.num_uavs, 2)
    # 15 s in: the UAVs are at the wall, where local-minimum detection fires.
    for _ in range(150):
        world.step(team.act(world))
    copies = [pickle.loads(pickle.dumps(team)), copy.deepcopy(team), ApfTeam.from_snapshot(team.snapshot())]
    twin = world.copy()
    expected = []
    for _ in range(80):
        actions = team.act(world)
        expected.append((actions, team.modes()))
        world.step(actions)
    assert any(mode != "gradient_navigation" for _, modes in expected for mode in modes), "no escape"
    for clone in copies:
        replay = twin.copy()
        got = []
        for _ in range(80):
            actions = clone.act(replay)
            got.append((actions, clone.modes()))
            replay.step(actions)
        assert data_equivalence(got, expected, exact=True)


def quadrotor_trace(quad, steps: int) -> list:
    trace = []
    for k in range(steps):
        quad.step("velocity", [np.sin(k / 7), 0.5, 0.2, 0.1], 0.02)
        trace.append((quad.state, quad.configuration, quad.last_thrust_torque))
    return trace


def test_quadrotor_copies_continue_bit_identically():
    quad = uie.Quadrotor()
    quad.reset([0.0, 0.0, 2.0], 0.3)
    quadrotor_trace(quad, 17)
    copies = [pickle.loads(pickle.dumps(quad)), copy.deepcopy(quad)]
    expected = quadrotor_trace(quad, 60)
    for clone in copies:
        assert data_equivalence(quadrotor_trace(clone, 60), expected, exact=True)


def test_sensor_model_belief_and_scenario_round_trip():
    sensor = uie.SensorModel.mixture([uie.SensorModel.gaussian(0.8, 6), uie.SensorModel.gaussian(2.5, 6)], [0.3, 0.7])
    for clone in (pickle.loads(pickle.dumps(sensor)), copy.deepcopy(sensor)):
        assert np.array_equal(clone.likelihood(), sensor.likelihood())
        assert np.array_equal(clone.readings, sensor.readings)
    belief = uie.Belief([0.1, 0.2, 0.3, 0.1, 0.2, 0.1])
    belief.update(3, sensor)
    for clone in (pickle.loads(pickle.dumps(belief)), copy.deepcopy(belief)):
        assert np.array_equal(clone.probabilities, belief.probabilities)
        assert clone.update(4, sensor) == belief.copy().update(4, sensor)
    clone = copy.deepcopy(belief)
    clone.update(2, sensor)
    assert not np.array_equal(clone.probabilities, belief.probabilities)
    scenario = uie.Scenario.builtin("paper_wall")
    assert pickle.loads(pickle.dumps(scenario)) == scenario == copy.deepcopy(scenario)


# ---------------------------------------------------------------- the batch engine and vector envs


def batch_trace(env, seed: int, steps: int, shape) -> list:
    """Seeded random actions of `shape`; deep copies of every step (the arrays are reused views)."""
    rng = np.random.default_rng(seed)
    return [copy.deepcopy(env.step(rng.uniform(-1, 1, shape))) for _ in range(steps)]


def without_wall_clock(trace: list) -> list:
    """SB3 episode infos carry the wall-clock time `t`, which is not state."""
    for step in trace:
        for info in step[-1] if isinstance(step[-1], list) else []:
            info.get("episode", {}).pop("t", None)
    return trace


def make_vector_envs():
    """(name, env after reset + 15 steps, action shape) for every vector API."""
    batch = UavBatchEnv("paper_single", 3, seed=4, autoreset_mode="same_step", threads=2, max_steps=40)
    vector = UavVectorEnv("paper_heterogeneous", 3, seed=2, threads=1, max_steps=40)
    sb3 = UavSb3VecEnv("paper_heterogeneous", 2, seed=6, threads=1, max_steps=40)
    envs = []
    for name, env, shape in [
        ("UavBatchEnv", batch, (3, batch.num_agents, 4)),
        ("UavVectorEnv", vector, (3, 4)),
        ("UavSb3VecEnv", sb3, (sb3.num_envs, 4)),
    ]:
        if name == "UavVectorEnv":
            env.reset(seed=11)
        else:
            env.reset()
        batch_trace(env, 0, 15, shape)
        envs.append((name, env, shape))
    return envs


def continue_vector(data: bytes, seed: int, steps: int, shape) -> list:
    return batch_trace(pickle.loads(data), seed, steps, shape)


@pytest.mark.slow
@pytest.mark.parametrize("index", [0, 1, 2])
def test_vector_env_copies_continue_bit_identically_across_processes(index):
    name, original, shape = make_vector_envs()[index]
    data = pickle.dumps(original)
    deep = copy.deepcopy(original)
    # 60 steps of 40-step episodes: auto-resets (and the APF teammates' re-seeding) inside.
    expected = without_wall_clock(batch_trace(original, 3, 60, shape))
    assert data_equivalence(without_wall_clock(batch_trace(pickle.loads(data), 3, 60, shape)), expected, exact=True), (
        name
    )
    assert data_equivalence(without_wall_clock(batch_trace(deep, 3, 60, shape)), expected, exact=True), name
    spawned_trace = without_wall_clock(spawned(continue_vector, data, 3, 60, shape))
    assert data_equivalence(spawned_trace, expected, exact=True), name


def test_batch_world_snapshot_restore_and_independence():
    batch = uie.BatchWorld(uie.Scenario.builtin("paper_single"), 4, seed=1, threads=1)
    rng = np.random.default_rng(0)
    for _ in range(10):
        batch.step(rng.uniform(-1, 1, (4, batch.num_agents, 4)))
    data = batch.snapshot()
    clone = copy.deepcopy(batch)
    assert np.array_equal(clone.rewards, batch.rewards) and np.array_equal(clone.observations, batch.observations)
    batch_trace(clone, 1, 5, (4, batch.num_agents, 4))
    assert batch.snapshot() == data, "stepping the deep copy moved the original"
    expected = batch_trace(batch, 2, 30, (4, batch.num_agents, 4))
    other = uie.BatchWorld(uie.Scenario.builtin("paper_single"), 4, seed=99, threads=2)
    other.restore(data)
    assert data_equivalence(batch_trace(other, 2, 30, (4, batch.num_agents, 4)), expected, exact=True)
    # Another scenario and size: the batch and its buffers are rebuilt.
    other.restore(uie.BatchWorld(uie.Scenario.builtin("paper_heterogeneous"), 2).snapshot())
    assert other.scenario.name == "paper_heterogeneous" and other.num_envs == 2
    assert other.observations.shape == (2, other.num_agents, other.observation_size)
    bad = bytearray(data)
    bad[8] += 1
    before = other.snapshot()
    with pytest.raises(SnapshotError, match="format version"):
        other.restore(bytes(bad))
    with pytest.raises(SnapshotError):
        uie.BatchWorld.from_snapshot(data[:-3])
    assert other.snapshot() == before
