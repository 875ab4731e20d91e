"""Named regressions for hostile or careless use the first fuzz suite did not reach: restores
across scenarios, forged pickles, unbounded sizes, Ctrl-C inside long calls, steps refused after a
teammate planned, and the front ends' small traps. Inputs that used to abort the interpreter run
in a subprocess, so a regression fails the test instead of killing the run."""

from __future__ import annotations

import _thread
import copy
import pickle
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest
from snapshot_forgery import batch_buffers

import uav_info_env as u
from uav_info_env import ActionError, ParameterError, ScenarioError, SnapshotError, StateError, _core
from uav_info_env.envs.gym_env import UavEnv
from uav_info_env.envs.vector import UavVectorEnv
from uav_info_env.render.replay3d import replay


def run_isolated(code: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=timeout
    )


def stepped_world(name: str, steps: int = 5, seed: int = 3) -> u.World:
    world = u.World(u.Scenario.builtin(name))
    world.reset(seed)
    team = _core.ApfTeam(world.num_uavs, seed)
    for _ in range(steps):
        world.step(team.act(world))
    return world


def with_override(name: str, path: list, value) -> u.Scenario:
    spec = u.Scenario.builtin(name).to_dict()
    node = spec
    for key in path[:-1]:
        node = node.setdefault(key, {}) if isinstance(key, str) else node[key]
    node[path[-1]] = value
    return u.Scenario.from_toml("", overrides=spec)


# --- restore of a snapshot of another scenario switches every size ---------------------------


def test_world_restore_of_another_scenario_switches_every_size():
    source = stepped_world("paper_heterogeneous")
    target = stepped_world("paper_single")
    target.restore(source.snapshot())
    assert target.scenario.to_toml() == source.scenario.to_toml()
    np.testing.assert_array_equal(target.observe(), source.observe())
    np.testing.assert_array_equal(target.state(), source.state())
    actions = np.full((source.num_uavs, 4), 0.2)
    out_source, out_target = source.step(actions), target.step(actions)
    np.testing.assert_array_equal(out_target["rewards"], out_source["rewards"])
    np.testing.assert_array_equal(target.state(), source.state())


@pytest.mark.parametrize("num_worlds", [2, 3])
def test_batch_restore_of_another_scenario_switches_every_size(num_worlds):
    source = u.BatchWorld(u.Scenario.builtin("paper_heterogeneous"), 3, seed=4)
    source.step(np.full((3, source.num_agents, 4), 0.1))
    target = u.BatchWorld(u.Scenario.builtin("paper_single"), num_worlds, seed=1)
    target.restore(source.snapshot())
    assert (target.num_envs, target.num_agents) == (3, source.num_agents)
    np.testing.assert_array_equal(target.observations, source.observations)
    np.testing.assert_array_equal(target.state(), source.state())
    actions = np.full((3, source.num_agents, 4), -0.3)
    for a, b in zip(source.step(actions), target.step(actions)):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(target.state(), source.state())


# --- no panic: scenario fields whose arithmetic overflows ------------------------------------


def test_start_region_yaw_of_1e308_is_a_scenario_error():
    with pytest.raises(ScenarioError, match=r"uavs\[0\]\.start_region\.yaw"):
        with_override(
            "paper_single", ["uavs", 0, "start_region"], {"min": [5, 5, 5], "max": [6, 6, 5], "yaw": [-1e308, 1e308]}
        )


def test_start_box_wider_than_f64_is_a_scenario_error():
    spec = u.Scenario.builtin("paper_single").to_dict()
    spec["workspace"] = {"min": [-1.7e308, 0, 0], "max": [1.7e308, 100, 100]}
    spec["uavs"][0]["start_region"] = {"min": [-1.6e308, 5, 5], "max": [1.6e308, 6, 5]}
    with pytest.raises(ScenarioError, match=r"uavs\[0\]\.start_region\.max\[0\]"):
        u.Scenario.from_toml("", overrides=spec)


@pytest.mark.parametrize("field", ["escape_margin", "eta1", "eta_uav", "eta2", "sigma", "d0", "damping"])
def test_planner_values_of_1e308_are_refused_naming_the_field(field):
    with pytest.raises(ScenarioError, match=rf"planner\.{field}: must be at most"):
        with_override("paper_wall", ["planner", field], 1e308)


def test_escape_milestones_are_bounded():
    with pytest.raises(ScenarioError, match=r"planner\.escape_milestones: must be at most 4096"):
        with_override("paper_wall", ["planner", "escape_milestones"], 20_000)
    with_override("paper_wall", ["planner", "escape_milestones"], 4096)


def test_generator_start_spread_in_a_narrow_workspace_does_not_panic():
    args = dict(
        num_uavs=1,
        num_targets=0,
        num_static_obstacles=0,
        num_moving_obstacles=0,
        workspace_size=[1.2, 1.2, 30],
        obstacle_half_width=[0.1, 0.2],
        moving_radius=0.2,
        target_radius=0.2,
        clearance=0,
        start_spread=0.5,
    )
    try:
        u.generate_scenario(**args)
    except (ParameterError, ScenarioError):
        pass  # refusing the too-narrow workspace is fine; a PanicException is not


def test_a_buffer_reshaped_from_python_is_a_parameter_error_and_changes_nothing():
    batch = u.BatchWorld(u.Scenario.builtin("paper_single"), 2)
    batch.step(np.full((2, 1, 4), 0.5))
    before = batch.snapshot()
    batch.rewards.shape = (-1,)
    with pytest.raises(ParameterError, match="rewards"):
        batch.reset(0)
    with pytest.raises(ParameterError, match="rewards"):
        batch.step(np.zeros((2, 1, 4)))
    assert batch.snapshot() == before


# --- sizes bounded before allocation ---------------------------------------------------------


@pytest.mark.parametrize(
    "make",
    [
        lambda n: _core.ApfTeam(n),
        lambda n: _core.GridBaselineTeam("privileged_routing", n),
        lambda n: _core.GridBaselineTeam("informative_greedy", n),
        lambda n: u.SensorModel.gaussian(5, 8).sample(1, 0, n),
    ],
    ids=["ApfTeam", "oracle", "informative_greedy", "sample"],
)
@pytest.mark.parametrize("n", [2**62, 10**10, 2**40])
def test_counts_beyond_their_bound_are_parameter_errors(make, n):
    with pytest.raises(ParameterError, match="num_uavs|size"):
        make(n)


def test_huge_counts_do_not_abort_the_process():
    result = run_isolated(
        """
        import uav_info_env as u
        from uav_info_env import _core
        for make in (lambda: _core.ApfTeam(10**10), lambda: _core.GridBaselineTeam("privileged_routing", 10**10),
                     lambda: u.SensorModel.gaussian(5, 8).sample(1, 0, 2**40)):
            try:
                make()
            except u.ParameterError:
                pass
        print("alive")
        """
    )
    assert result.returncode == 0 and "alive" in result.stdout, result.stderr


@pytest.mark.slow
def test_total_beliefs_of_a_batch_are_bounded():
    spec = u.Scenario.builtin("paper_single").to_dict()
    spec["num_classes"] = 4096
    spec["uavs"][0]["sensor"] = {"kind": "gaussian", "sigma": 5.0}
    spec["obstacles"] = []
    spec["targets"] = [{"position": [10.0 + (i % 60), 10.0 + (i // 60) % 60, 1.0]} for i in range(4096)]
    spec["observation"] = {"target_slots": 1, "obstacle_slots": 1, "uav_slots": 1}
    scenario = u.Scenario.from_toml("", overrides=spec)
    with pytest.raises(ParameterError, match="num_envs: 64 world"):
        u.BatchWorld(scenario, 64)


# --- snapshot and pickle validation ----------------------------------------------------------


def test_pickled_batch_buffers_are_checked_on_load():
    batch = u.BatchWorld(u.Scenario.builtin("paper_single"), 2)
    batch.step(np.full((2, 1, 4), 0.5))
    batch.state()
    constructor, args, state = batch.__reduce__()
    # The forger's encoder reproduces the genuine bytes: the forgery below differs only in NaN.
    assert batch_buffers(batch) == state
    restored = constructor(*args)
    restored.__setstate__(state)
    np.testing.assert_array_equal(restored.rewards, batch.rewards)
    for bad in (np.full_like(batch.rewards, np.nan), np.full_like(batch.rewards, np.inf)):
        victim = constructor(*args)
        with pytest.raises(SnapshotError, match="not finite"):
            victim.__setstate__(batch_buffers(batch, rewards=bad))
    flipped = bytearray(state)
    flipped[-3] ^= 0x10
    with pytest.raises(SnapshotError):
        constructor(*args).__setstate__(bytes(flipped))


def test_pickle_of_a_batch_round_trips_every_buffer():
    batch = u.BatchWorld(u.Scenario.builtin("paper_heterogeneous"), 3, autoreset_mode="same_step")
    for _ in range(3):
        batch.step(np.full((3, batch.num_agents, 4), 0.4))
    batch.state()
    copy_ = pickle.loads(pickle.dumps(batch))
    for name in (
        "observations",
        "final_observations",
        "rewards",
        "terminated",
        "active",
        "truncated",
        "episode_over",
        "reset_mask",
    ):
        np.testing.assert_array_equal(getattr(copy_, name), getattr(batch, name), err_msg=name)


# --- Ctrl-C inside long calls ----------------------------------------------------------------


def _interrupt_after(seconds: float) -> threading.Timer:
    timer = threading.Timer(seconds, _thread.interrupt_main)
    timer.start()
    return timer


def _long_step_scenario(num_uavs: int) -> u.Scenario:
    # 10^6 physics sub-steps per decision (the documented limit), kinematic flight.
    spec = u.generate_scenario(
        num_uavs=num_uavs, num_targets=2, num_static_obstacles=0, num_moving_obstacles=0, seed=1
    ).to_dict()
    spec.update(decision_period=10.0, physics_dt=1e-5)
    for uav in spec["uavs"]:
        uav["dynamics"], uav["command"] = "kinematic", "velocity"  # slow flight: nobody crashes
    return u.Scenario.from_toml("", overrides=spec)


def _interrupted(call, after: float = 0.5) -> float:
    start = time.monotonic()
    timer = _interrupt_after(after)
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
    return time.monotonic() - start


def test_ctrl_c_stops_a_long_world_step_and_leaves_the_world_as_it_was():
    world = u.World(_long_step_scenario(64))
    world.reset(0)
    before = world.snapshot()
    elapsed = _interrupted(lambda: world.step(np.full((64, 4), 0.01)))
    assert elapsed < 20, elapsed  # a whole step takes a minute or more
    assert world.snapshot() == before


def test_ctrl_c_stops_a_long_batch_step_and_leaves_the_batch_as_it_was():
    batch = u.BatchWorld(_long_step_scenario(16), 4, threads=2)
    before = batch.snapshot()
    elapsed = _interrupted(lambda: batch.step(np.full((4, 16, 4), 0.01)))
    assert elapsed < 20, elapsed
    assert batch.snapshot() == before


def test_ctrl_c_stops_the_generator():
    # A quarter of a second of generation on a quiet machine: interrupted early, in the placement.
    elapsed = _interrupted(
        lambda: u.generate_scenario(
            num_static_obstacles=60_000, num_targets=60_000, workspace_size=[100_000, 100_000, 50]
        ),
        after=0.05,
    )
    assert elapsed < 20, elapsed


# The grid baselines' first decision on a 3.6 M-cell grid (300 x 300 x 40 m at 1 m cells, 16
# UAVs, 256 targets) runs for minutes. In a child process with a timeout, so that a decision
# that ignores Ctrl-C fails the test instead of hanging it.
_GRID_DECISION = """
import os, signal, threading, time
import numpy as np
import uav_info_env as u
from uav_info_env import _core
scenario = u.generate_scenario(num_uavs=16, num_targets=256, workspace_size=[300, 300, 40], seed=5)
params = {{"cell_size": 1.0}}
if {batched}:
    batch = u.BatchWorld(scenario, 2, threads=2)
    team = _core.BatchTeams("{kind}", batch, params)
    call, state = (lambda: team.act(batch)), batch.snapshot
else:
    world = u.World(scenario)
    world.reset(0)
    team = _core.GridBaselineTeam("{kind}", 16, 0, params)
    call, state = (lambda: team.act(world)), world.snapshot
before = state()
threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
start = time.monotonic()
try:
    call()
    print("not interrupted")
except KeyboardInterrupt:
    print("latency", time.monotonic() - start - 1.0)
assert state() == before
if not {batched}:
    assert team.goals() == [None] * 16, team.goals()
"""


@pytest.mark.slow
@pytest.mark.parametrize("batched", [False, True], ids=["single", "batched"])
@pytest.mark.parametrize("kind", ["informative_greedy", "privileged_routing"])
def test_ctrl_c_stops_a_grid_baseline_decision_on_a_large_grid(kind, batched):
    result = run_isolated(_GRID_DECISION.format(kind=kind, batched=batched), timeout=150)
    assert result.returncode == 0, result.stderr[-2000:]
    words = result.stdout.split()
    assert words[0] == "latency", result.stdout
    assert float(words[1]) < 5.0, result.stdout  # about 0.01 s measured on a quiet machine


class _InterruptingArray:
    def __array__(self, dtype=None, copy=None):
        raise KeyboardInterrupt


@pytest.mark.parametrize(
    "call",
    [
        lambda: stepped_world("paper_single", 0).step(_InterruptingArray()),
        lambda: u.Quadrotor().step("velocity", _InterruptingArray(), 0.1),
        lambda: _core.as_actions(_InterruptingArray(), [4], "a"),
        lambda: u.BatchWorld(u.Scenario.builtin("paper_single"), 1).step(_InterruptingArray()),
    ],
    ids=["World.step", "Quadrotor.step", "as_actions", "BatchWorld.step"],
)
def test_keyboard_interrupt_during_action_conversion_stays_a_keyboard_interrupt(call):
    with pytest.raises(KeyboardInterrupt):
        call()


# --- a refused step or reset changes nothing -------------------------------------------------


def test_refused_learner_action_leaves_apf_teammates_untouched():
    env = UavEnv("paper_heterogeneous")
    env.reset(seed=2)
    for _ in range(3):
        env.step(np.full(4, 0.2, np.float32))
    twin = copy.deepcopy(env)
    planners = env._other_policy._team.snapshot()
    with pytest.raises(ActionError, match=r"uav_0: action\[1\]"):
        env.step(np.array([0.0, np.nan, 0.0, 0.0]))
    assert env._other_policy._team.snapshot() == planners
    for k in range(40):
        a, b = env.step(np.full(4, 0.1, np.float32)), twin.step(np.full(4, 0.1, np.float32))
        np.testing.assert_array_equal(a[0], b[0], err_msg=f"step {k}")


def test_refused_learner_action_leaves_the_vector_env_untouched():
    env = UavVectorEnv("paper_heterogeneous", num_envs=2)
    env.reset(seed=5)
    for _ in range(3):
        env.step(np.full((2, 4), 0.2))
    twin = copy.deepcopy(env)
    planners = env.other_actions.planners._teams.snapshot()
    bad = np.zeros((2, 4))
    bad[1, 2] = np.inf
    with pytest.raises(ActionError, match=r"world 1, uav_0"):
        env.step(bad)
    assert env.other_actions.planners._teams.snapshot() == planners
    for k in range(150):
        a, b = env.step(np.full((2, 4), 0.1)), twin.step(np.full((2, 4), 0.1))
        np.testing.assert_array_equal(a[0], b[0], err_msg=f"step {k}")


@pytest.mark.parametrize("seed", [2**64, -1, 1.5, True])
def test_refused_reset_seed_is_a_parameter_error_and_keeps_the_generator(seed):
    env = u.parallel_env("paper_single")
    env.reset(seed=7)
    state = env.np_random.bit_generator.state
    with pytest.raises(ParameterError, match="seed"):
        env.reset(seed=seed)
    assert env.np_random.bit_generator.state == state
    with pytest.raises(ParameterError, match="seed"):
        UavEnv("paper_single").reset(seed=seed)


def test_batch_reset_into_read_only_observations_changes_nothing():
    batch = u.BatchWorld(u.Scenario.builtin("paper_single"), 2)
    batch.step(np.full((2, 1, 4), 0.5))
    before = batch.snapshot()
    mask = batch.reset_mask.copy()
    batch.observations.setflags(write=False)
    with pytest.raises(ParameterError, match="observations"):
        batch.reset(0)
    np.testing.assert_array_equal(batch.reset_mask, mask)
    assert batch.snapshot() == before


# --- the front ends' small traps -------------------------------------------------------------


def test_env_pickles_and_copies_after_a_human_render():
    env = u.parallel_env("paper_single", render_mode="human")
    with pytest.warns(Warning):  # headless here: the window warns and draws nothing
        env.reset(seed=0)
    assert env._window is not None
    copy.deepcopy(env)
    twin = pickle.loads(pickle.dumps(env))
    np.testing.assert_array_equal(twin.state(), env.state())


def test_thrust_torque_teammates_for_planners_are_refused_at_construction():
    for other in (None, "apf", "greedy"):
        with pytest.raises(ParameterError, match="other_policy"):
            UavEnv("paper_heterogeneous", action_kind="thrust_torque", other_policy=other)
    env = UavEnv("paper_heterogeneous", action_kind="thrust_torque", other_policy="random")
    env.reset(seed=0)
    env.step(np.zeros(4, np.float32))


@pytest.mark.parametrize("q", [[1e200, 1e200, 1e200, 0.0], [0.0, 0.0, 0.0, 1e300]])
def test_distance_queries_far_outside_are_parameter_errors(q):
    world = stepped_world("paper_single", 0)
    with pytest.raises(ParameterError, match=r"q\["):
        world.target_distance(0, 0, q=q)
    with pytest.raises(ParameterError, match=r"q\["):
        world.obstacle_distance(0, 0, q=q)


def test_aec_step_after_the_end_is_a_state_error():
    env = u.env("paper_single", max_steps=2)
    env.reset(seed=0)
    while env.agents:
        *_, terminated, truncated, _ = env.last()
        if terminated or truncated:
            with pytest.raises(ActionError, match="done"):
                env.step(np.zeros(4, np.float32))
        env.step(None if terminated or truncated else np.zeros(4, np.float32))
    with pytest.raises(StateError, match="ended"):
        env.step(np.zeros(4, np.float32))


def test_recording_into_a_folder_is_refused_before_playing(tmp_path):
    calls = []

    def policy(observations):
        calls.append(1)
        return {a: np.zeros(4, np.float32) for a in observations}

    folder = tmp_path / "out.npz"
    folder.mkdir()
    with pytest.raises(ValueError, match="folder"):
        u.record_episode(u.parallel_env("paper_single", max_steps=5), policy, folder)
    assert calls == []
    recording = u.record_episode(u.parallel_env("paper_single", max_steps=3), policy, tmp_path / "e.npz")
    html = tmp_path / "e.html"
    html.mkdir()
    with pytest.raises(ValueError, match="folder"):
        replay(recording)
