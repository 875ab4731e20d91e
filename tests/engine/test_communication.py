"""Per-UAV knowledge and the radio from Python, against independent references: the engine's own
`central` traces recorded before each UAV could hold knowledge (tests/data/central_trace.json),
numpy Bayes products over the records each UAV holds, PettingZoo's API checker, seeds."""

from __future__ import annotations

import copy
import json
import pickle
from pathlib import Path

import central_trace
import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import uav_info_env as u
from uav_info_env import _core

HERE = Path(__file__).parent


def radio(scenario, **communication):
    return scenario.replace({"communication": communication})


def generated(seed: int = 3, num_uavs: int = 3):
    return u.generate_scenario(num_uavs=num_uavs, num_targets=8, num_static_obstacles=4, seed=seed)


@pytest.mark.slow
def test_central_is_bit_identical_to_the_engine_before_per_uav_knowledge():
    expected = json.loads((HERE.parent / "support" / "data" / "central_trace.json").read_text())
    assert central_trace.digests() == expected


def test_central_is_the_default_and_writes_its_section():
    scenario = u.Scenario.builtin("paper_heterogeneous")
    assert scenario.to_dict()["communication"]["mode"] == "central"
    world = u.World(scenario)
    assert not world.has_own_knowledge
    assert world.links() == [] and world.vector_clock(0) is None and world.records(0) is None
    assert world.communication_stats() == dict.fromkeys(
        ["messages", "records_sent", "records_lost", "syncs", "links_dropped"], 0
    )


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("mode", "radio", "communication.mode"),
        ("radius", 0.0, "communication.radius"),
        ("radius", -5.0, "communication.radius"),
        ("drop_probability", 1.5, "communication.drop_probability"),
        ("drop_probability", float("nan"), "communication.drop_probability"),
        ("latency_steps", 5000, "communication.latency_steps"),
        ("latency_steps", -1, "communication.latency_steps"),
        ("relay", "flood", "communication.relay"),
        ("reward", "team", "communication.reward"),
        ("resolved_entropy", -1.0, "communication.resolved_entropy"),
        ("typo", 1, "communication.typo"),
        ("ground_station", {"position": [500.0, 0.0, 1.0], "radius": 10.0}, "communication.ground_station.position"),
        ("ground_station", {"position": [5.0, 5.0, 1.0], "radius": 0.0}, "communication.ground_station.radius"),
        ("ground_station", {"position": [5.0, 5.0, 1.0]}, "communication.ground_station"),
    ],
)
def test_bad_communication_input_names_the_field(field, value, message):
    base = {"mode": "range"}
    base[field] = value
    with pytest.raises(u.ScenarioError, match=message.replace(".", r"\.")):
        radio(u.Scenario.builtin("paper_heterogeneous"), **base)


@pytest.mark.parametrize("field", ["radius", "drop_probability", "latency_steps", "relay", "line_of_sight"])
def test_radio_settings_without_a_radio_are_refused(field):
    value = {"radius": 10.0, "drop_probability": 0.2, "latency_steps": 2, "relay": "hop", "line_of_sight": True}[field]
    with pytest.raises(u.ScenarioError, match=rf"communication\.{field}: applies to mode = \"range\" only"):
        radio(u.Scenario.builtin("paper_heterogeneous"), mode="local", **{field: value})


def test_infinite_range_without_loss_or_delay_equals_central():
    base = u.Scenario.builtin("paper_heterogeneous")
    traces = []
    for scenario in (base, radio(base, mode="range", radius=float("inf"))):
        world = u.World(scenario)
        world.reset(3)
        team = _core.ApfTeam(world.num_uavs, 3)
        trace = []
        for _ in range(500):
            if world.terminated or world.truncated:
                break
            out = world.step(team.act(world))
            trace.append(
                (out["rewards"].tobytes(), repr(out["events"]), world.observe().tobytes(), world.entropies().tobytes())
            )
        traces.append(trace)
    assert traces[0] == traces[1]


def _held_beliefs(world, priors: np.ndarray, likelihoods: list[tuple[np.ndarray, list[int]]], uav: int) -> np.ndarray:
    """numpy's Bayes product over the records `uav` holds: prior times each held reading's
    likelihood column, normalised."""
    beliefs = priors.copy()
    clock = world.vector_clock(uav)
    for origin, held in enumerate(clock):
        matrix, labels = likelihoods[origin]
        for kind, target, reading in world.records(origin)[:held]:
            if kind == "measurement":
                beliefs[target] *= matrix[:, labels.index(reading)]
                beliefs[target] /= beliefs[target].sum()
    return beliefs


def _sensor_model(spec: dict, num_classes: int):
    if spec["kind"] == "gaussian":
        return u.SensorModel.gaussian(spec["sigma"], num_classes)
    if spec["kind"] == "range_limited":
        return u.SensorModel.range_limited(
            spec["lo"], spec["hi"], spec["sigma"], num_classes, spec.get("outside", "confined")
        )
    raise AssertionError(spec)


@pytest.mark.slow
@pytest.mark.parametrize(
    "communication",
    [
        {"mode": "local"},
        {"mode": "range", "radius": 15.0, "drop_probability": 0.3, "latency_steps": 3},
        {"mode": "range", "radius": 25.0, "relay": "hop", "line_of_sight": True},
        {"mode": "range", "radius": 8.0, "ground_station": {"position": [50.0, 50.0, 5.0], "radius": 40.0}},
    ],
)
def test_each_uav_believes_exactly_the_records_it_holds(communication):
    scenario = radio(generated(), **communication)
    world = u.World(scenario)
    world.reset(5)
    spec = scenario.to_dict()
    likelihoods = []
    for uav in spec["uavs"]:
        model = _sensor_model(uav["sensor"], spec["num_classes"])
        likelihoods.append((np.asarray(model.likelihood()), [int(z) for z in model.readings]))
    priors = np.array([world.own_belief(0, t) for t in range(world.num_targets)])
    team = _core.ApfTeam(world.num_uavs, 5)
    readings = 0
    for _ in range(250):
        if world.terminated or world.truncated:
            break
        world.step(team.act(world))
        for uav in range(world.num_uavs):
            expected = _held_beliefs(world, priors, likelihoods, uav)
            got = np.array([world.own_belief(uav, t) for t in range(world.num_targets)])
            np.testing.assert_allclose(got, expected, atol=1e-9)
            np.testing.assert_allclose(
                world.own_entropies(uav), [-(p[p > 0] * np.log2(p[p > 0])).sum() for p in expected], atol=1e-9
            )
        readings = world.measurements
    assert readings > 0, "no reading to check"


def test_the_env_reports_how_far_own_knowledge_is_from_the_team():
    """Without a radio each UAV's own entropy stays above the team's (it lacks its teammates'
    readings) and disagreement is positive; in central mode they coincide."""
    seen = {}
    for mode in ("central", "local"):
        env = u.parallel_env(radio(generated(seed=11, num_uavs=4), mode=mode), max_steps=400)
        policy = u.APFPolicy(env)
        observations, _ = env.reset(seed=1)
        policy.reset(seed=1)
        while env.agents:
            observations, *_ = env.step(policy(observations))
        seen[mode] = env.metrics()
    central, local = seen["central"], seen["local"]
    assert central["measurements"] > 0 and local["measurements"] > 0
    assert central["disagreement"] == 0.0
    assert central["mean_own_entropy"] == pytest.approx(central["global_entropy"], abs=1e-9)
    assert local["disagreement"] > 0.1
    assert local["mean_own_entropy"] > local["global_entropy"] + 0.1
    assert local["communication"]["messages"] == 0 == central["communication"]["messages"]


def test_snapshots_pickles_and_copies_carry_the_knowledge():
    scenario = radio(generated(seed=4), mode="range", radius=18.0, drop_probability=0.2, latency_steps=2)
    world = u.World(scenario)
    world.reset(1)
    team = _core.ApfTeam(world.num_uavs, 1)
    for _ in range(80):
        world.step(team.act(world))
    copies = [
        u.World.from_snapshot(world.snapshot()),
        pickle.loads(pickle.dumps(world)),
        copy.deepcopy(world),
        world.copy(),
    ]
    teams = [copy.deepcopy(team) for _ in copies]
    for _ in range(60):
        if world.terminated or world.truncated:
            break
        actions = team.act(world)
        world.step(actions)
        for other, other_team in zip(copies, teams):
            assert np.array_equal(other_team.act(other), actions)
            other.step(actions)
    for other in copies:
        assert other.snapshot() == world.snapshot()
        assert [other.vector_clock(n).tolist() for n in range(world.num_uavs)] == [
            world.vector_clock(n).tolist() for n in range(world.num_uavs)
        ]


def test_a_radio_scenario_passes_the_pettingzoo_checker():
    env = u.parallel_env(radio(generated(), mode="range", radius=20.0, latency_steps=1), max_steps=60)
    parallel_api_test(env, num_cycles=60)


def test_the_batch_engine_matches_single_worlds_with_a_radio():
    """World k of a batch seeded s plays the episode of World.reset(s, k): drops and latency
    included, under the same actions."""
    scenario = radio(generated(seed=9, num_uavs=4), mode="range", radius=20.0, drop_probability=0.25, latency_steps=2)
    n, r = 3, scenario.num_uavs
    batch = u.BatchWorld(scenario, n, seed=7)
    batch.reset(7)
    singles = []
    for k in range(n):
        world = u.World(scenario)
        world.reset(7, k)
        singles.append(world)
    rng = np.random.default_rng(0)
    for step in range(60):
        actions = rng.uniform(-1, 1, (n, r, 4)).astype(np.float32)
        batch.step(actions)
        for k, world in enumerate(singles):
            if not (world.terminated or world.truncated):
                world.step(actions[k])
                np.testing.assert_array_equal(batch.observations[k], world.observe(), err_msg=f"step {step}, world {k}")
    assert any(w.communication_stats()["links_dropped"] > 0 for w in singles)
    assert any(w.communication_stats()["syncs"] > 0 for w in singles)


def test_the_replay_draws_the_links_and_each_uavs_view(tmp_path):
    scenario = radio(
        generated(seed=4, num_uavs=3),
        mode="range",
        radius=25.0,
        ground_station={"position": [50.0, 50.0, 5.0], "radius": 30.0},
    )
    env = u.parallel_env(scenario, max_steps=80)
    path = u.record_episode(env, u.APFPolicy(env), tmp_path / "episode.npz", seed=2)
    recording = u.load_recording(path)
    world = u.World(scenario)
    world.reset(2)
    first = set(world.links())
    assert {(a, b) for a, b in zip(*np.nonzero(np.triu(recording.links[0])))} == first
    assert recording.links.any() and (recording.links == recording.links.transpose(0, 2, 1)).all()
    assert recording.own_entropy.shape == (recording.num_frames, 3, world.num_targets)
    np.testing.assert_allclose(recording.own_entropy[0], np.repeat(world.entropies()[None], 3, axis=0), atol=1e-5)
    html = u.replay(path).read_text()
    assert "radio links" in html and "ground station" in html and "uav_2: " in html


def test_recordings_of_the_first_format_still_load(tmp_path):
    env = u.parallel_env("paper_single", max_steps=5)
    path = u.record_episode(env, u.APFPolicy(env), tmp_path / "new.npz", seed=0)
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files if k not in ("own_entropy", "links")}
    meta = json.loads(str(arrays.pop("meta")))
    meta["format"] = "uav_info_env.episode/1"
    np.savez_compressed(tmp_path / "old.npz", meta=np.array(json.dumps(meta)), **arrays)
    old = u.load_recording(tmp_path / "old.npz")
    assert not old.links.any()
    np.testing.assert_array_equal(old.own_entropy[:, 0], old.target_entropy)


def test_sizes_are_bounded_before_allocation():
    # Belief copies: one per UAV plus the team's, counted before any belief exists.
    spec = {
        "num_classes": 4096,
        "uavs": [{"position": [5.0, 5.0, 5.0]}, {"position": [10.0, 5.0, 5.0]}],
        "targets": [{"position": [50.0, 50.0, 0.5]}] * 32768,
        "communication": {"mode": "local"},
    }
    with pytest.raises(u.ScenarioError, match=r"targets: 32768 targets × 4096 classes × 3 belief copies"):
        u.Scenario.from_toml("", overrides=spec)
    # Messages in flight: (UAVs + station) × latency × UAVs clock entries.
    uavs = [{"position": [1.0 + 0.5 * (i % 180), 1.0 + 0.5 * (i // 180), 5.0], "body_radius": 0.2} for i in range(200)]
    spec = {"uavs": uavs, "communication": {"mode": "range", "latency_steps": 1000}}
    with pytest.raises(u.ScenarioError, match=r"communication\.latency_steps: 1000 steps of latency among 200 nodes"):
        u.Scenario.from_toml("", overrides=spec)


# --- disagreement of a maximally wrong UAV ---------------------------------------------------


def _divergence_reference(p: np.ndarray, q: np.ndarray) -> float:
    """D_KL(p || q) in bits with numpy, a zero of q where p > 0 counted as 2^-1074 (the
    documented cap of World.disagreement)."""
    mask = p > 0
    q = np.where(q[mask] == 0.0, 2.0**-1074, q[mask])
    return float(max(np.sum(p[mask] * (np.log2(p[mask]) - np.log2(q))), 0.0))


def test_a_maximally_wrong_belief_diverges_by_the_documented_cap():
    # The team's belief spread over three classes; the UAV certain of the fourth.
    team = np.array([0.6, 0.3, 0.1, 0.0])
    wrong = np.array([0.0, 0.0, 0.0, 1.0])
    got = u.Belief(team).divergence_from(u.Belief(wrong))
    assert np.isfinite(got)
    assert got == pytest.approx(_divergence_reference(team, wrong), rel=1e-12)
    # Each excluded class weighs p (log2 p + 1074): about 1072.7 bits here, not 0.
    assert got > 1000
    # Certain of the wrong one of two classes: exactly the cap.
    assert u.Belief([1.0, 0.0]).divergence_from(u.Belief([0.0, 1.0])) == 1074.0
    rng = np.random.default_rng(3)
    for _ in range(20):
        p, q = rng.dirichlet(np.ones(16)), rng.dirichlet(np.ones(16))
        q[rng.integers(16)] = 0.0
        q /= q.sum()
        assert u.Belief(p).divergence_from(u.Belief(q)) == pytest.approx(_divergence_reference(p, q), rel=1e-12)
    with pytest.raises(u.ParameterError, match="^other: has 3 classes, this belief 4"):
        u.Belief(team).divergence_from(u.Belief(np.ones(3) / 3))
