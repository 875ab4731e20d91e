"""The PettingZoo front ends against PettingZoo's own test utilities, seeds and hand-computed
expectations (rewards from scenario weights, termination rules, error behaviour)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, parallel_seed_test
from PIL import Image

import uav_info_env as uie
from uav_info_env import ActionError, ParameterError, ScenarioError, StateError

BUILTINS = ["paper_single", "paper_heterogeneous", "paper_wall"]
COMBINATIONS = [
    (scenario, kind, dynamics)
    for scenario in BUILTINS
    for kind in ("accel", "velocity", "waypoint", "thrust_torque")
    for dynamics in ("full", "kinematic")
    if not (kind == "thrust_torque" and dynamics == "kinematic")
]
# Episodes are cut short: the API tests check protocol, not long flights.
SHORT = 300


def hold(env):
    """A policy that commands zero for every live agent (hover / stop, whatever the kind)."""
    return lambda observations: {a: np.zeros(4, np.float32) for a in env.agents}


@pytest.mark.slow
@pytest.mark.parametrize("scenario,kind,dynamics", COMBINATIONS)
def test_parallel_api_and_seed(scenario, kind, dynamics):
    def make():
        return uie.parallel_env(scenario, max_steps=SHORT, action_kind=kind, dynamics=dynamics)

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(make(), num_cycles=1000)
        parallel_seed_test(make, num_cycles=SHORT)


def test_thrust_torque_needs_full_dynamics():
    with pytest.raises(ScenarioError, match="thrust_torque"):
        uie.parallel_env("paper_single", action_kind="thrust_torque", dynamics="kinematic")


@pytest.mark.parametrize("dead_uavs", ["stay", "remove"])
@pytest.mark.parametrize("scenario", BUILTINS)
def test_aec_api(scenario, dead_uavs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # A dead UAV kept in the env observes zeros by design (as SuperSuit's black_death).
        warnings.filterwarnings("ignore", "Observation numpy array is all zeros")
        api_test(uie.env(scenario, max_steps=SHORT, dynamics="kinematic", dead_uavs=dead_uavs), num_cycles=200)


def test_versioned_module_and_metadata():
    assert uie.info_search_v0.parallel_env is uie.parallel_env
    assert uie.info_search_v0.env is uie.env
    assert uie.info_search_v0.raw_env is uie.UavParallelEnv
    env = uie.info_search_v0.parallel_env("paper_heterogeneous")
    assert env.metadata["name"] == "info_search_v0"
    assert env.metadata["is_parallelizable"] is True
    assert set(env.metadata["render_modes"]) == {"human", "rgb_array"}
    assert env.metadata["render_fps"] == 10  # decision period 0.1 s
    assert env.possible_agents == ["uav_0", "uav_1"]
    assert env.agent_index("uav_1") == 1


def test_scenario_forms_are_equivalent(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(uie.load_scenario("paper_single").to_toml())
    by_name = uie.parallel_env("paper_single")
    by_path = uie.parallel_env(str(path))
    by_object = uie.parallel_env(uie.load_scenario("paper_single"))
    assert by_name.scenario == by_path.scenario == by_object.scenario
    overridden = uie.parallel_env("paper_single", max_steps=7, reward__collision_penalty=2.5)
    assert overridden.scenario.max_steps == 7
    assert overridden.scenario.to_dict()["reward"]["collision_penalty"] == 2.5


@pytest.mark.slow
@pytest.mark.parametrize("scenario", BUILTINS)
def test_observations_stay_in_their_spaces(scenario):
    env = uie.parallel_env(scenario, dynamics="kinematic", max_steps=500)
    space = env.observation_space("uav_0")
    rng = np.random.default_rng(3)
    observations, _ = env.reset(seed=11)
    seen = [np.stack(list(observations.values()))]
    for _ in range(10_000):
        if not env.agents:
            observations, _ = env.reset()
            seen.append(np.stack(list(observations.values())))
        actions = {a: rng.uniform(-1, 1, 4).astype(np.float32) for a in env.agents}
        observations, *_ = env.step(actions)
        if observations:
            seen.append(np.stack(list(observations.values())))
    values = np.concatenate(seen)
    assert values.dtype == np.float32 and np.isfinite(values).all()
    assert (values >= space.low).all() and (values <= space.high).all()
    # And gymnasium's own membership test on a sample of them.
    for row in values[:: max(1, len(values) // 200)]:
        assert space.contains(row)
    state = env.state() if env.agents else None
    if state is not None:
        assert env.state_space.contains(state)


def scripted_run(env, seed, policy, steps=None):
    """(observations, rewards, terminations, truncations, infos) of every step of an episode."""
    trace = [env.reset(seed=seed)]
    n = 0
    while env.agents and (steps is None or n < steps):
        trace.append(env.step(policy(trace[-1][0])))
        n += 1
    return trace


def random_policy(env, seed):
    rng = np.random.default_rng(seed)
    return lambda observations: {a: rng.uniform(-1, 1, 4) for a in env.agents}


def test_same_seed_same_episode_and_different_seed_differs():
    a = uie.parallel_env("paper_heterogeneous", dynamics="kinematic", max_steps=150)
    b = uie.parallel_env("paper_heterogeneous", dynamics="kinematic", max_steps=150)
    trace_a = scripted_run(a, 5, random_policy(a, 1))
    trace_b = scripted_run(b, 5, random_policy(b, 1))
    assert len(trace_a) == len(trace_b) > 1
    for step_a, step_b in zip(trace_a, trace_b):
        assert data_equivalence(step_a, step_b)
    assert a.metrics()["distance_per_uav"].tolist() == b.metrics()["distance_per_uav"].tolist()
    # The seed draws the unset true classes: another seed, another world.
    a.reset(seed=5)
    classes_5 = a.world.true_classes().copy()
    differs = False
    for seed in range(6, 12):
        a.reset(seed=seed)
        differs |= not np.array_equal(a.world.true_classes(), classes_5)
    assert differs


def test_reset_without_seed_follows_the_env_generator():
    a = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    b = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    a.reset(seed=9)
    b.reset(seed=9)
    a.reset()
    b.reset()
    assert np.array_equal(a.world.true_classes(), b.world.true_classes())


def toward_nearest_target(env, altitude=14.0):
    """Velocity commands toward the nearest unmeasured target slot (read through the layout),
    climbing to ``altitude`` first, above the built-in scenarios' obstacles."""
    slots = [i for i in range(env.world.num_targets)]
    rel = [env.observation_slice(f"targets[{k}].relative_position") for k in slots]
    done = [env.observation_slice(f"targets[{k}].measured_by_me") for k in slots]

    def policy(observations):
        actions = {}
        for agent, obs in observations.items():
            if agent not in env.agents:
                continue
            best, best_d = np.zeros(3), math.inf
            for r, m in zip(rel, done):
                v = obs[r].astype(float)
                d = float(np.linalg.norm(v[:2]))
                if obs[m][0] < 0.5 and d < best_d:
                    best, best_d = v, d
            direction = np.zeros(4)
            z = env.world.configurations()[env.agent_index(agent), 2]
            direction[2] = np.clip(altitude - z, -1.0, 1.0)
            if best_d < math.inf and best_d > 0 and z > altitude - 1.0:
                direction[:2] = best[:2] / best_d
            actions[agent] = direction
        return actions

    return policy


def test_reward_sum_is_entropy_removed_minus_penalties():
    weights = dict(
        reward__team_share=0.5,
        reward__distance_penalty=0.02,
        reward__energy_penalty=0.001,
        reward__collision_penalty=3.0,
    )
    env = uie.parallel_env(
        "paper_heterogeneous", action_kind="velocity", dynamics="kinematic", max_steps=400,
        info_events=True, **weights,
    )  # fmt: skip
    trace = scripted_run(env, 2, toward_nearest_target(env))
    total = sum(sum(step[1].values()) for step in trace[1:])
    m = env.metrics()
    assert m["measurements"] > 0 and m["collisions"] == 0
    removed = m["initial_global_entropy"] - m["global_entropy"]
    assert removed > 1.0
    # Every agent is live to the last step, so its last info has its episode totals.
    thrust = sum(info["total_thrust_impulse"] for info in trace[-1][4].values())
    assert thrust > 0
    expected = removed - 0.02 * float(np.sum(m["distance_per_uav"])) - 0.001 * thrust
    assert total == pytest.approx(expected, abs=1e-6)
    # The infos' measurement events carry the bits: together they are the entropy removed.
    bits = sum(
        e["bits"]
        for step in trace[1:]
        for info in step[4].values()
        for e in info["events"]
        if e["type"] == "measurement"
    )
    assert bits == pytest.approx(removed, abs=1e-6)
    # The numeric per-step fields count the same events.
    infos = [info for step in trace[1:] for info in step[4].values()]
    assert sum(i["information_gain"] for i in infos) == pytest.approx(removed, abs=1e-6)
    assert sum(i["measurements"] for i in infos) == m["measurements"]
    assert m["steps"] == len(trace) - 1
    assert m["time"] == pytest.approx(0.1 * m["steps"])
    assert set(m) == {
        "initial_global_entropy", "global_entropy", "accuracy", "measurements",
        "distance_per_uav", "collisions", "steps", "time",
        "mean_own_entropy", "disagreement", "redundant_measurements", "communication",
    }  # fmt: skip
    # The default central station: every UAV knows what the team knows.
    assert m["mean_own_entropy"] == pytest.approx(m["global_entropy"], abs=1e-9)
    assert m["disagreement"] == 0.0 and m["communication"]["messages"] == 0


def dive(agent_names):
    """Full downward acceleration for the named agents, zero for the others."""

    def policy(env):
        return lambda observations: {
            a: np.array([0, 0, -1, 0], float) if a in agent_names else np.zeros(4) for a in env.agents
        }

    return policy


def test_collided_agent_is_terminated_penalised_and_removed():
    env = uie.parallel_env(
        "paper_heterogeneous",
        dynamics="kinematic",
        max_steps=400,
        reward__collision_penalty=4.0,
        dead_uavs="remove",
    )
    observations, _ = env.reset(seed=0)
    policy = dive({"uav_0"})(env)
    while "uav_0" in env.agents:
        observations, rewards, terminations, truncations, infos = env.step(policy(observations))
    assert terminations["uav_0"] is True and truncations["uav_0"] is False
    assert rewards["uav_0"] == pytest.approx(-4.0)  # no measurement, no distance weight
    (collision,) = [e for e in env.last_events["uav_0"] if e["type"] == "collision"]
    assert collision["with"] == "ground"
    assert infos["uav_0"]["collided"] == 1 and infos["uav_1"]["collided"] == 0
    assert "events" not in infos["uav_0"]  # numbers only, unless info_events=True
    assert env.agents == ["uav_1"] and terminations["uav_1"] is False
    assert env.metrics()["collisions"] == 1
    # The error names the options that accept it.
    with pytest.raises(ActionError, match="uav_0: this agent is done.*dead_uavs='stay'.*done_agent_actions='ignore'"):
        env.step({"uav_0": np.zeros(4), "uav_1": np.zeros(4)})
    env.step({"uav_1": np.zeros(4)})


def test_dead_uavs_stay_until_the_episode_ends_observing_zeros_earning_nothing():
    # The default mode against the same episode in "remove" mode (the reference: PettingZoo's
    # agent removal), uav_0 diving into the ground, uav_1 flying on to the step limit.
    limit, args = 60, dict(dynamics="kinematic", reward__collision_penalty=4.0)
    env = uie.parallel_env("paper_heterogeneous", max_steps=limit, **args)
    reference = uie.parallel_env("paper_heterogeneous", max_steps=limit, dead_uavs="remove", **args)
    assert env.dead_uavs == "stay"
    observations, _ = env.reset(seed=0)
    ref_observations, _ = reference.reset(seed=0)
    dive_uav_0 = {"uav_0": np.array([0, 0, -1, 0.0]), "uav_1": np.array([-0.1, -0.05, 0, 0.0])}
    crashed_at, rng = None, np.random.default_rng(0)
    for step in range(limit):
        assert env.agents == ["uav_0", "uav_1"]
        actions = dict(dive_uav_0)
        if crashed_at is not None:  # a dead UAV's action is ignored, whatever it is, or missing
            actions["uav_0"] = [np.full(4, np.nan), rng.uniform(-1, 1, 4), None][step % 3]
            if actions["uav_0"] is None:
                del actions["uav_0"]
        observations, rewards, terminations, truncations, infos = env.step(actions)
        ref_observations, ref_rewards, ref_terms, ref_truncs, ref_infos = reference.step(
            {a: dive_uav_0[a] for a in reference.agents}
        )
        np.testing.assert_array_equal(observations["uav_1"], ref_observations["uav_1"])
        assert rewards["uav_1"] == ref_rewards["uav_1"] and infos["uav_1"] == ref_infos["uav_1"]
        last = step == limit - 1
        if crashed_at is None and infos["uav_0"]["collided"]:
            crashed_at = step
            assert rewards["uav_0"] == ref_rewards["uav_0"] == pytest.approx(-4.0)
            assert ref_terms["uav_0"] and reference.agents == ["uav_1"]
            frozen = infos["uav_0"]
        elif crashed_at is not None:
            assert rewards["uav_0"] == 0.0 and infos["uav_0"] == {**frozen, "collided": 0}
            assert not np.any(observations["uav_0"])
        assert terminations == {"uav_0": last and crashed_at is not None, "uav_1": False}
        assert truncations == {"uav_0": False, "uav_1": last}
    assert 0 < crashed_at < limit - 2 and env.agents == [] == reference.agents
    metrics, ref_metrics = env.metrics(), reference.metrics()
    np.testing.assert_array_equal(metrics.pop("distance_per_uav"), ref_metrics.pop("distance_per_uav"))
    assert metrics == ref_metrics


def test_episode_ends_when_every_uav_is_down():
    env = uie.parallel_env("paper_single", dynamics="kinematic")
    observations, _ = env.reset(seed=0)
    policy = dive({"uav_0"})(env)
    while env.agents:
        observations, rewards, terminations, truncations, infos = env.step(policy(observations))
    assert terminations == {"uav_0": True}
    with pytest.raises(StateError, match="reset"):
        env.step({"uav_0": np.zeros(4)})


def test_truncation_at_max_steps():
    env = uie.parallel_env("paper_heterogeneous", dynamics="kinematic", max_steps=5)
    env.reset(seed=0)
    for _ in range(5):
        _, _, terminations, truncations, _ = env.step({a: np.zeros(4) for a in env.agents})
    assert env.agents == []
    assert truncations == {"uav_0": True, "uav_1": True}
    assert terminations == {"uav_0": False, "uav_1": False}
    assert env.metrics()["steps"] == 5


def test_max_cycles_is_the_pettingzoo_alias_of_max_steps():
    # PettingZoo's own check: 4 cycles in the ParallelEnv and in the AEC env.
    max_cycles_test(uie.info_search_v0)
    by_cycles = uie.parallel_env("paper_heterogeneous", max_cycles=7)
    assert by_cycles.scenario == uie.parallel_env("paper_heterogeneous", max_steps=7).scenario
    assert by_cycles.scenario.max_steps == 7
    assert uie.parallel_env(max_steps=7, max_cycles=7).scenario.max_steps == 7
    with pytest.raises(ParameterError, match="max_cycles: is an alias of max_steps"):
        uie.parallel_env(max_steps=7, max_cycles=8)
    with pytest.raises(ParameterError, match="max_cycles: expected an integer"):
        uie.env(max_cycles=-1)


def test_out_of_range_actions_are_clipped_to_the_box():
    clipped = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    boxed = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    clipped.reset(seed=4)
    boxed.reset(seed=4)
    big = {"uav_0": np.array([5.0, -7.0, 0.3, 2.0]), "uav_1": np.array([-3.0, 0.5, -0.2, 0.0])}
    inside = {a: np.clip(v, -1, 1) for a, v in big.items()}
    for _ in range(5):
        out_clipped = clipped.step(big)
        out_boxed = boxed.step(inside)
    assert data_equivalence(out_clipped, out_boxed)


@pytest.mark.parametrize(
    "actions,exception,pattern",
    [
        ({"uav_0": np.zeros(4), "uav_1": np.zeros(4), "uav_9": np.zeros(4)}, ActionError, "uav_9"),
        ({"uav_0": np.zeros(4)}, ActionError, "uav_1.*missing"),
        ({"uav_0": np.zeros(3), "uav_1": np.zeros(4)}, ActionError, "uav_0.*shape"),
        ({"uav_0": np.zeros((4, 1)), "uav_1": np.zeros(4)}, ActionError, "uav_0.*shape"),
        ({"uav_0": np.array(["a"] * 4), "uav_1": np.zeros(4)}, ActionError, "uav_0.*dtype"),
        ({"uav_0": [None] * 4, "uav_1": np.zeros(4)}, ActionError, "uav_0.*dtype"),
        # The engine's finiteness check names the agent and the entry.
        (
            {"uav_0": np.zeros(4), "uav_1": np.array([0, np.nan, 0, 0])},
            ActionError,
            r"^uav_1: action\[1\] is not finite",
        ),
        (
            {"uav_0": np.array([np.inf, 0, 0, 0]), "uav_1": np.zeros(4)},
            ActionError,
            r"^uav_0: action\[0\] is not finite",
        ),
        ({"uav_0": np.zeros(4, np.float32), "uav_1": [0.0, 0.0, -np.inf, 0.0]}, ActionError, r"^uav_1: action\[2\]"),
        ([np.zeros(4), np.zeros(4)], ActionError, "dict"),
    ],
)
def test_bad_actions_raise_naming_the_agent(actions, exception, pattern):
    env = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    env.reset(seed=0)
    before = env.world.configurations().copy()
    with pytest.raises(exception, match=pattern):
        env.step(actions)
    # Nothing moved: the step was refused as a whole.
    assert np.array_equal(env.world.configurations(), before)
    assert env.world.steps == 0


def test_check_action_is_the_steps_check_and_every_action_form_flies_alike():
    env = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    env.reset(seed=0)
    with pytest.raises(ActionError, match=r"^uav_1: action\[3\] is not finite \(NaN\)"):
        env.check_action("uav_1", np.array([0.0, 0.0, 0.0, np.nan], np.float32))
    with pytest.raises(ActionError, match="uav_7.*unknown agent"):
        env.check_action("uav_7", np.zeros(4))
    action = np.array([0.5, -0.25, 0.125, 0.75])
    assert env.check_action("uav_0", action.astype(np.float32)).dtype == np.float64
    # float64, float32, strided, Fortran-ordered rows, int lists: the same flight.
    wide = np.zeros((4, 8))
    wide[:, 0] = action
    forms = [action, action.astype(np.float32), wide[:, 0], list(action), np.asfortranarray(action[None])[0]]
    runs = []
    for form in forms:
        env.reset(seed=0)
        out = [env.step({"uav_0": form, "uav_1": np.zeros(4, np.int64)}) for _ in range(3)]
        runs.append((env.world.snapshot(), out[-1][1]))
    assert all(r == runs[0] for r in runs[1:])


def test_a_dead_agents_action_is_not_checked_while_it_stays():
    env = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    env.reset(seed=0)
    dead = env.world.num_uavs - 1
    while env.agents and len(env._flying) == len(env.agents):
        env.step({a: (np.array([0, 0, -1.0, 0]) if a == f"uav_{dead}" else np.zeros(4)) for a in env.agents})
    assert env.agents and env._flying == ["uav_0"], "uav_1 descended into the ground, the episode goes on"
    steps = env.world.steps
    env.step({"uav_0": np.zeros(4), "uav_1": np.full(4, np.nan)})  # a dead agent's NaN is ignored
    assert env.world.steps == steps + 1


def test_state_errors_and_bad_arguments():
    env = uie.parallel_env("paper_heterogeneous")
    with pytest.raises(StateError, match="reset"):
        env.step({"uav_0": np.zeros(4), "uav_1": np.zeros(4)})
    with pytest.raises(StateError, match="reset"):
        env.state()
    with pytest.raises(ActionError, match="uav_7"):
        env.action_space("uav_7")
    with pytest.raises(ParameterError, match="render_mode"):
        uie.parallel_env(render_mode="video")
    with pytest.raises(ParameterError, match="action_kind"):
        uie.parallel_env(action_kind="teleport")
    with pytest.raises(ParameterError, match="dynamics"):
        uie.parallel_env(dynamics="quantum")
    with pytest.raises(ParameterError, match="observation"):
        uie.parallel_env(observation="image")
    with pytest.raises(ParameterError, match="max_steps"):
        uie.parallel_env(max_steps=-3)
    with pytest.raises(ParameterError, match="no built-in scenario"):
        uie.parallel_env("paper_nowhere")


def test_layout_finds_fields_by_name():
    env = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    observations, _ = env.reset(seed=3)
    k = env.world.num_classes
    entropies = env.world.entropies()
    for t in range(env.world.num_targets):
        value = observations["uav_1"][env.observation_slice(f"targets[{t}].entropy")]
        # slot k is target_k when the scenario leaves target_slots at 0; normalised by log2 K.
        assert value[0] == pytest.approx(entropies[t] / math.log2(k), rel=1e-6)
    field = env.layout["own.position"]
    assert (field.start, field.stop) == (0, 3) and field.low == -1.0 and field.high == 1.0
    assert env.layout.size == env.observation_space("uav_0").shape[0]
    with pytest.raises(KeyError, match="targets\\[99\\]"):
        env.observation_slice("targets[99].entropy")
    state = env.state()
    assert env.state_space.contains(state)
    assert state[env.state_layout["uav_1.alive"].slice][0] == 1.0


def test_dict_observations_match_the_flat_ones():
    flat = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    as_dict = uie.parallel_env("paper_heterogeneous", dynamics="kinematic", observation="dict")
    obs_flat, _ = flat.reset(seed=8)
    obs_dict, _ = as_dict.reset(seed=8)
    space = as_dict.observation_space("uav_0")
    for agent in flat.agents:
        assert space.contains(obs_dict[agent])
        for field in flat.layout:
            assert np.array_equal(obs_dict[agent][field.name], obs_flat[agent][field.slice])


def test_observations_are_not_overwritten_by_later_steps():
    env = uie.parallel_env("paper_single", dynamics="kinematic")
    first, _ = env.reset(seed=0)
    kept = first["uav_0"].copy()
    for _ in range(5):
        env.step({"uav_0": np.array([1.0, 0.0, 0.0, 0.0])})
    assert np.array_equal(first["uav_0"], kept)


def test_rgb_array_rendering_and_paths():
    env = uie.parallel_env("paper_wall", dynamics="kinematic", render_mode="rgb_array")
    env.reset(seed=0)
    frame0 = env.render()
    for _ in range(10):
        env.step({a: np.array([1.0, 0.5, 0, 0]) for a in env.agents})
    frame = env.render()
    assert frame.shape == (640, 640, 3) and frame.dtype == np.uint8
    assert not np.array_equal(frame0, frame)  # the UAVs moved and left paths
    assert len(env.scene().uav_paths[0]) == 11


def test_render_without_mode_warns_and_human_mode_runs_headless(monkeypatch):
    env = uie.parallel_env("paper_single", dynamics="kinematic")
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None
    import matplotlib

    matplotlib.use("Agg")
    human = uie.parallel_env("paper_single", dynamics="kinematic", render_mode="human")
    human.reset(seed=0)
    human.step({"uav_0": np.zeros(4)})
    assert human.render() is None
    human.close()


def test_record_episode_writes_a_gif(tmp_path):
    env = uie.parallel_env("paper_heterogeneous", dynamics="kinematic")
    path = uie.record_episode(env, random_policy(env, 0), tmp_path / "episode.gif", max_steps=12, seed=1)
    assert path.exists()
    with Image.open(path) as gif:
        assert gif.format == "GIF"
        assert gif.n_frames == 13  # the reset frame and one per step
