"""Named regression tests for defects hostile inputs found (one per example they named, plus one
per defect class the fuzz suite covers). Inputs that used to abort the interpreter run in a
subprocess, so a regression fails the test instead of killing the run."""

from __future__ import annotations

import multiprocessing
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import uav_info_env as u
from uav_info_env import ActionError, ParameterError, ScenarioError
from uav_info_env.envs.vector import UavBatchEnv


def run_isolated(code: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=timeout
    )


# --- 1. no panic crosses into Python ---------------------------------------------------------


def test_generator_infinite_half_width_is_a_parameter_error():
    with pytest.raises(ParameterError, match=r"obstacle_half_width\[1\]"):
        u.generate_scenario(obstacle_half_width=[1, float("inf")])


def test_generator_huge_moving_radius_is_a_parameter_error():
    with pytest.raises(ParameterError, match="moving_radius"):
        u.generate_scenario(moving_radius=1e17)


def test_huge_smoother_bandwidth_is_refused_and_the_world_stays_usable():
    spec = u.Scenario.builtin("paper_single").to_dict()
    spec["uavs"][0]["airframe"]["controller"] = {"smoother_bandwidth": 1e308}
    with pytest.raises(ScenarioError, match=r"uavs\[0\]\.airframe\.controller\.smoother_bandwidth"):
        u.Scenario.from_toml("", overrides=spec)
    with pytest.raises(ParameterError, match="controller.smoother_bandwidth"):
        u.Quadrotor(params={"controller": {"smoother_bandwidth": 1e308}})


def test_observe_into_a_read_only_array_is_a_parameter_error():
    world = u.World(u.Scenario.builtin("paper_single"))
    world.reset(0)
    out = np.zeros_like(world.observe())
    out.setflags(write=False)
    with pytest.raises(ParameterError, match="out"):
        world.observe(out=out)
    state = np.zeros_like(world.state())
    state.setflags(write=False)
    with pytest.raises(ParameterError, match="out"):
        world.state(out=state)


def test_batch_of_2_62_worlds_is_a_parameter_error():
    with pytest.raises(ParameterError, match="num_envs"):
        u.BatchWorld(u.Scenario.builtin("paper_single"), 2**62)


def test_read_only_batch_buffers_are_a_parameter_error():
    env = UavBatchEnv("paper_single", 2, seed=0, threads=1)
    env.reset(0)
    env.batch.rewards.setflags(write=False)
    with pytest.raises(ParameterError, match="rewards"):
        env.step(np.zeros((2, env.num_agents, 4)))


# --- 2. no input kills the process -----------------------------------------------------------


def test_observation_slots_2_62_is_a_scenario_error_not_an_abort():
    result = run_isolated(
        """
        import uav_info_env as u
        try:
            u.Scenario.builtin("paper_single", {"observation.uav_slots": 2**62})
        except u.ScenarioError as e:
            assert "observation.uav_slots" in str(e), e
            print("refused")
        """
    )
    assert result.returncode == 0 and "refused" in result.stdout, result.stderr[-2000:]


def test_override_nested_200000_deep_is_refused_not_a_segfault():
    result = run_isolated(
        """
        import uav_info_env as u
        value = 1.0
        for _ in range(200_000):
            value = {"a": value}
        try:
            u.Scenario.builtin("paper_single", {"planner": value})
        except (u.ScenarioError, u.ParameterError) as e:
            assert "nested more than" in str(e), e
            print("refused")
        """
    )
    assert result.returncode == 0 and "refused" in result.stdout, result.stderr[-2000:]


def test_self_referential_override_is_refused():
    loop: list = []
    loop.append(loop)
    with pytest.raises(ParameterError, match="refers to itself"):
        u.Scenario.builtin("paper_single", {"planner": {"eta1": loop}})


def test_long_dotted_override_key_is_refused():
    with pytest.raises((ParameterError, ScenarioError), match="longer than"):
        u.Scenario.builtin("paper_single", {"a." * 100_000 + "b": 1})
    with pytest.raises(ScenarioError, match="nested more than"):
        u.Scenario.builtin("paper_single", {".".join(["a"] * 40): 1})


def test_recorded_substeps_are_bounded_before_allocation():
    quad = u.Quadrotor()
    with pytest.raises(ParameterError, match="record=True"):
        quad.step("velocity", [0, 0, 0, 0], 1e6, record=True)


@pytest.mark.slow
def test_too_many_targets_are_refused_before_building():
    spec = u.Scenario.builtin("paper_single").to_dict()
    spec["targets"] = [spec["targets"][0]] * 70_000
    with pytest.raises(ScenarioError, match="targets: must be at most 65536"):
        u.Scenario.from_toml("", overrides=spec)


# --- 3. finite in, finite out ----------------------------------------------------------------


def test_hover_thrust_with_full_yaw_torque_for_3_s_stays_finite():
    """The issue's example: thrust_torque at hover thrust with full yaw torque held for 3 s gave
    NaN rewards and observations; the body rate is now bounded by the airframe."""
    spec = u.Scenario.builtin("paper_single").to_dict()
    for uav in spec["uavs"]:
        uav["command"] = "thrust_torque"
    world = u.World(u.Scenario.from_toml("", overrides=spec))
    world.reset(0)
    airframe = spec["uavs"][0]["airframe"]
    hover = airframe["mass"] * airframe["gravity"] / airframe["max_thrust"] * 2 - 1
    action = np.array([[hover, 0.0, 0.0, 1.0]] * world.num_uavs)
    for _ in range(30):
        if world.terminated or world.truncated:
            break
        result = world.step(action)
        assert np.all(np.isfinite(result["rewards"]))
        assert np.all(np.isfinite(world.observe()))
    rates = world.configuration_rates()
    assert np.all(np.isfinite(rates))
    assert np.all(np.abs(rates[:, 3]) <= airframe["max_body_rate"] + 1e-9)


def test_quadrotor_yaw_spin_is_bounded_and_finite():
    quad = u.Quadrotor()
    quad.reset([0, 0, 5])
    hover = 0.027 * 9.80665
    quad.step("thrust_torque", [hover, 0, 0, 0.008], 3.0)
    state = quad.state
    assert all(np.all(np.isfinite(v)) for v in state.values())
    assert np.linalg.norm(state["body_rate"]) <= quad.params["max_body_rate"] + 1e-9
    assert -np.pi <= state["yaw"] <= np.pi


def test_physics_dt_has_an_upper_bound():
    with pytest.raises(ScenarioError, match="physics_dt"):
        u.Scenario.builtin("paper_single", {"physics_dt": 0.05, "decision_period": 0.1})
    with pytest.raises(ParameterError, match="physics_dt"):
        u.Quadrotor(physics_dt=10.0)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("mass", 1e9),
        ("gravity", 1e6),
        ("max_body_rate", -1.0),
        ("controller.rate_gain", 1e9),
        ("process_noise.force_std", 1e9),
    ],
)
def test_physical_parameters_have_plausible_ranges(field, value):
    params: dict = {}
    if "." in field:
        group, name = field.split(".")
        params[group] = {name: value}
    else:
        params[field] = value
    with pytest.raises(ParameterError, match=field.replace(".", r"\.")):
        u.Quadrotor(params=params)


def test_nan_configurations_in_distance_queries_raise():
    world = u.World(u.Scenario.builtin("paper_single"))
    world.reset(0)
    with pytest.raises(ParameterError, match=r"q\[2\]"):
        world.target_distance(0, 0, [1.0, 2.0, float("nan"), 0.0])
    with pytest.raises(ParameterError, match=r"q\[0\]"):
        world.obstacle_distance(0, 0, [float("inf"), 2.0, 3.0, 0.0])


# --- 4. an error changes nothing -------------------------------------------------------------


def _log_space_posterior(prior, likelihood):
    with np.errstate(divide="ignore"):
        log_terms = np.log(prior) + np.log(likelihood)
    log_terms -= log_terms.max()
    posterior = np.exp(log_terms)
    return posterior / posterior.sum()


def test_underflowing_reading_under_a_valid_prior_updates_in_log_space():
    """p(z) underflows to 0 in f64 although every term is positive: the update used to raise
    ParameterError mid-step; it now gives the exact posterior (numpy in log space)."""
    prior = np.array([1e-200, 1.0 - 1e-200])
    matrix = np.array([[1.0 - 1e-200, 1e-200], [1e-200, 1.0 - 1e-200]])
    sensor = u.SensorModel.table(matrix)
    belief = u.Belief(prior=prior)
    belief.update(1, sensor)  # reading 1 is likely only for class 1, which the prior all but rules out
    np.testing.assert_allclose(belief.probabilities, _log_space_posterior(prior, matrix[:, 0]), rtol=1e-12)
    assert abs(belief.probabilities.sum() - 1.0) < 1e-12


def test_truly_impossible_reading_still_raises_and_leaves_the_belief():
    sensor = u.SensorModel.table(np.array([[1.0, 0.0], [1.0, 0.0]]))
    belief = u.Belief(num_classes=2)
    with pytest.raises(ParameterError, match="impossible"):
        belief.update(2, sensor)
    np.testing.assert_array_equal(belief.probabilities, [0.5, 0.5])


def test_failed_world_step_leaves_the_world_unchanged():
    world = u.World(u.Scenario.builtin("paper_heterogeneous"))
    world.reset(1)
    world.step(np.full((world.num_uavs, 4), 0.3))
    before = (world.steps, world.time, world.configurations().copy(), world.observe().copy())
    bad = np.full((world.num_uavs, 4), 0.3)
    bad[-1, 2] = np.nan
    with pytest.raises(ActionError, match=f"uav_{world.num_uavs - 1}"):
        world.step(bad)
    after = (world.steps, world.time, world.configurations(), world.observe())
    assert before[:2] == after[:2]
    np.testing.assert_array_equal(before[2], after[2])
    np.testing.assert_array_equal(before[3], after[3])


# --- 5. one input policy ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "bad", [None, np.zeros((2, 4), complex), np.zeros((2, 4), bool), np.full((2, 4), "x"), np.zeros((2, 4), object)]
)
def test_world_step_rejects_what_the_parallel_env_rejects(bad):
    world = u.World(u.Scenario.builtin("paper_heterogeneous"))
    world.reset(0)
    with pytest.raises(ActionError, match="actions"):
        world.step(bad)


def test_fortran_and_strided_actions_match_c_order():
    actions = np.random.default_rng(0).uniform(-1, 1, (2, 4))
    results = []
    for layout in (actions, np.asfortranarray(actions), np.repeat(actions, 2, axis=1)[:, ::2]):
        world = u.World(u.Scenario.builtin("paper_heterogeneous"))
        world.reset(3)
        world.step(layout)
        results.append(world.configurations())
    np.testing.assert_array_equal(results[0], results[1])
    np.testing.assert_array_equal(results[0], results[2])


def test_unknown_key_in_a_unit_variant_is_refused():
    spec = u.Scenario.builtin("paper_single").to_dict()
    spec["obstacles"] = [{"position": [50, 50, 5], "motion": {"kind": "static", "typo": 1}}]
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.motion\.typo"):
        u.Scenario.from_toml("", overrides=spec)


def test_struct_written_as_a_positional_list_is_refused():
    with pytest.raises(ScenarioError, match="reward"):
        u.Scenario.builtin("paper_single", {"reward": [0.5, 1, 0, 10]})
    with pytest.raises(ScenarioError, match="not positional"):
        u.Scenario.builtin("paper_single", {"uavs": [{"sensor": ["gaussian", 5.0]}]})


def test_generator_blames_obstacle_height_for_a_bad_height():
    with pytest.raises(ParameterError, match=r"obstacle_height") as err:
        u.generate_scenario(obstacle_height=[-1, 5])
    assert "obstacle_half_width" not in str(err.value)


@pytest.mark.parametrize("value", [2**63, 2**64 - 1])
def test_full_u64_seeds_and_max_steps_are_accepted(value):
    scenario = u.generate_scenario(
        seed=value, num_uavs=1, num_targets=1, num_static_obstacles=0, num_moving_obstacles=0
    )
    assert str(value) in scenario.name
    long = u.Scenario.builtin("paper_single", {"max_steps": value})
    assert long.max_steps == value
    assert u.Scenario.from_toml(long.to_toml()) == long


# --- 6. processes and signals ----------------------------------------------------------------


def _step_in_child(env, queue):
    env.step(np.zeros((env.num_envs, env.num_agents, 4)))
    queue.put(bool(np.all(np.isfinite(env.batch.observations))))


def test_batch_env_works_in_a_child_forked_after_its_pool_started():
    env = UavBatchEnv("paper_single", 4, seed=0, threads=2)
    env.reset(0)
    env.step(np.zeros((4, env.num_agents, 4)))  # the pool's threads now exist in this process
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_step_in_child, args=(env, queue))
    child.start()
    child.join(timeout=60)
    if child.is_alive():
        child.kill()
        pytest.fail("the forked child deadlocked stepping the batch")
    assert child.exitcode == 0
    assert queue.get(timeout=5) is True


@pytest.mark.slow
def test_long_quadrotor_step_is_interruptible():
    result = run_isolated(
        """
        import signal, threading, os, time
        import uav_info_env as u
        quad = u.Quadrotor()
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        start = time.monotonic()
        try:
            quad.step("velocity", [0, 0, 0, 0], 1e6)   # 2e8 sub-steps: minutes
        except KeyboardInterrupt:
            print("interrupted after", round(time.monotonic() - start, 1), "s")
        """
    )
    assert "interrupted" in result.stdout, result.stderr[-2000:]


def test_threads_sharing_one_world_get_borrow_errors_not_races():
    import threading

    world = u.World(u.Scenario.builtin("paper_heterogeneous"))
    world.reset(0)
    unexpected: list[BaseException] = []

    def hammer():
        for _ in range(50):
            try:
                if world.terminated or world.truncated:
                    world.reset(1)
                world.step(np.full((world.num_uavs, 4), 0.2))
                world.observe()
            except RuntimeError as err:  # pyo3's "Already borrowed": the documented outcome
                if "borrow" not in str(err):
                    unexpected.append(err)
            except BaseException as err:  # noqa: BLE001
                unexpected.append(err)

    threads = [threading.Thread(target=hammer) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not unexpected, unexpected[:3]
    assert np.all(np.isfinite(world.observe()))


def test_runaway_quadrotor_is_flagged_diverged_and_held_finite():
    quad = u.Quadrotor()
    quad.set_state([0, 0, 5], velocity=[5e3, 0, 0])  # finite, but beyond the divergence speed
    quad.step("velocity", [0, 0, 0, 0], 0.1)
    assert quad.diverged
    state = quad.state
    assert all(np.all(np.isfinite(v)) for v in state.values())
    np.testing.assert_array_equal(state["velocity"], [0, 0, 0])
    np.testing.assert_array_equal(state["position"], [0, 0, 5])
    quad.reset([0, 0, 1])
    assert not quad.diverged


def test_diverged_uav_is_disabled_with_its_own_collision_kind():
    """Velocity noise of 1000 m/s per sub-step (the top of its range) throws a kinematic UAV past
    the divergence speed at once: the world disables it as a "diverged" collision, finite."""
    spec = u.Scenario.builtin("paper_single").to_dict()
    spec["physics_dt"] = spec["decision_period"]
    for uav in spec["uavs"]:
        uav["dynamics"] = "kinematic"
        uav["airframe"]["process_noise"] = {"velocity_std": 1000.0}
    world = u.World(u.Scenario.from_toml("", overrides=spec))
    world.reset(0)
    result = world.step(np.zeros((world.num_uavs, 4)))
    kinds = {e["with"] for e in result["events"] if e["type"] == "collision"}
    assert kinds == {"diverged"}, result["events"]
    assert not world.alive().any()
    assert np.all(np.isfinite(result["rewards"])) and np.all(np.isfinite(world.observe()))
    assert np.all(np.isfinite(world.configurations()))


# --- per-UAV knowledge in forged snapshots ---------------------------------------------------


def _split_trailing_varints(payload: bytes, count: int) -> tuple[bytes, list[int]]:
    """The payload without its last `count` postcard varints, and their values (a varint's last
    byte is below 0x80, its earlier ones are not)."""
    ends, at = [], len(payload)
    for _ in range(count):
        start = at - 1
        while start > 0 and payload[start - 1] >= 0x80:
            start -= 1
        ends.append((start, at))
        at = start
    values = []
    for start, end in reversed(ends):
        values.append(sum((b & 0x7F) << (7 * i) for i, b in enumerate(payload[start:end])))
    return payload[:at], values


def test_forged_radio_counters_are_refused_and_never_wrap():
    from snapshot_forgery import payload_of, reseal, split_totals, varint

    spec = u.generate_scenario(num_uavs=3, num_targets=4, seed=2).to_dict()
    spec["communication"] = {"mode": "range", "radius": 1e6}
    world = u.World(u.Scenario.from_toml("", overrides=spec))
    world.reset(1)
    for _ in range(4):
        world.step(np.zeros((3, 4)))
    genuine = world.snapshot()
    # Before the episode totals, the payload ends with the radio's counters: messages,
    # records_sent, records_lost, syncs, links_dropped.
    knowledge, totals = split_totals(world, payload_of(genuine))
    head, counters = _split_trailing_varints(knowledge, 5)
    stats = world.communication_stats()
    assert counters == [stats[k] for k in ("messages", "records_sent", "records_lost", "syncs", "links_dropped")]
    assert reseal(genuine, head + b"".join(map(varint, counters)) + totals) == genuine
    before = world.snapshot()
    for field, value in [
        (0, 2**64 - 1),
        (0, stats["messages"] + 1),
        (0, 4 * 6 + 2),
        (1, 2**64 - 1),
        (3, stats["records_sent"] + 1),
        (4, 2**64 - 1),
        (2, 2**40),
    ]:
        forged = list(counters)
        forged[field] = value
        name = ("messages", "records_sent", "records_lost", "syncs", "links_dropped")[field]
        with pytest.raises(u.SnapshotError, match=f"radio counter {name}"):
            world.restore(reseal(genuine, head + b"".join(map(varint, forged)) + totals))
        assert world.snapshot() == before
