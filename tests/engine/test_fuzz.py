"""Property-based fuzzing of every Python front end.

Hypothesis generates hostile inputs (scenario fields and overrides, TOML text, generator
arguments, actions of every dtype/shape/value/layout, Quadrotor parameters and commands, call
sequences, batch arguments, beliefs); each runs in a crash-proof worker (tests/support/fuzz_support.py)
and must end in a documented exception or a valid result (finite, inside its space, state
unchanged after an error). The per-category counts are printed at the end of the session.
``UAV_FUZZ_LONG=1`` multiplies the number of inputs by 25 for local runs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzz_support import LONG, Worker, check
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st

import uav_info_env as u

EXAMPLES = 1000 if LONG else 40
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=not LONG,
    suppress_health_check=list(HealthCheck),
    database=None,
    phases=[Phase.explicit, Phase.generate],  # no shrinking: a failure prints its input
)


@pytest.fixture(scope="module")
def worker():
    w = Worker()
    yield w
    w.close()


# --- hostile values --------------------------------------------------------------------------

FLOATS = st.sampled_from(
    [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e-300, 5e-324, 1e-9, 1e17, 1e308, -1e308, 0.5, 2.0, 100.0, 1e6]
) | st.floats(allow_nan=True, allow_infinity=True)
INTS = st.sampled_from(
    [0, -1, 1, 2**31, 2**32 + 1, 2**62, 2**63 - 1, 2**63, 2**64 - 1, 2**64, -(2**63), 10**30]
) | st.integers(-(2**70), 2**70)
SCALARS = (
    st.sampled_from([1, 2, 3, 0.1, 4.0, 10.0, 0.005])
    | FLOATS
    | INTS
    | st.booleans()
    | st.sampled_from(["", "x", "static", "accel", "full", "x" * 300])
)
VALUES = st.recursive(
    SCALARS,
    lambda children: (
        st.lists(children, max_size=4)
        | st.dictionaries(st.sampled_from(["kind", "typo", "radius", "a"]), children, max_size=3)
    ),
    max_leaves=8,
)


def _leaf_paths(value, path=()):
    if isinstance(value, dict):
        for key, child in value.items():
            yield from _leaf_paths(child, (*path, key))
        yield path
    elif isinstance(value, list) and value and isinstance(value[0], dict):
        for i, child in enumerate(value):
            yield from _leaf_paths(child, (*path, i))
    else:
        yield path


def _base_spec() -> dict:
    spec = u.Scenario.builtin("paper_heterogeneous").to_dict()
    spec["obstacles"].append(
        {"position": [40, 40, 5], "motion": {"kind": "waypoints", "points": [[45, 45, 5]], "speed": 1.0}}
    )
    spec["uavs"][0]["sensor"] = {
        "kind": "table",
        "matrix": (np.eye(spec["num_classes"]) * 0.5 + 0.5 / spec["num_classes"]).tolist(),
    }
    return spec


BASE = _base_spec()
PATHS = [p for p in _leaf_paths(BASE) if p]


def _set(spec, path, value):
    target = spec
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value


def _get(spec, path):
    for key in path:
        spec = spec[key]
    return spec


def _copy(spec):
    import copy

    return copy.deepcopy(spec)


# --- scenario fields -------------------------------------------------------------------------


@pytest.mark.slow
@FUZZ
@given(st.lists(st.tuples(st.sampled_from(PATHS), VALUES), min_size=1, max_size=3))
def test_scenario_fields(worker, edits):
    spec = _copy(BASE)
    for path, value in edits:
        try:
            _set(spec, path, value)
        except (TypeError, KeyError, IndexError):
            pass
    check(worker, "scenario fields", "scenario_from_dict", spec, 3)


TABLE_PATHS = [p for p in PATHS if isinstance(_get(BASE, p), dict)] + [()]


@pytest.mark.slow
@FUZZ
@given(st.sampled_from(TABLE_PATHS), st.sampled_from(["typo", "Kind", "x" * 50, "mass "]), VALUES)
def test_scenario_unknown_keys_are_refused(worker, path, key, value):
    spec = _copy(BASE)
    table = _get(spec, path)
    if key in table:
        return
    table[key] = value
    assert check(worker, "scenario unknown keys", "scenario_must_fail", spec) == "ok"


STRUCT_PATHS = [p for p in TABLE_PATHS if p and not isinstance(p[-1], int) or (p and isinstance(p[-1], int))]


@pytest.mark.slow
@FUZZ
@given(st.sampled_from([p for p in TABLE_PATHS if p]))
def test_scenario_positional_structs_are_refused(worker, path):
    spec = _copy(BASE)
    table = _get(spec, path)
    if not table:
        return
    _set(spec, path, list(table.values()))
    assert check(worker, "scenario positional", "scenario_must_fail", spec) == "ok"


TOML_PIECES = st.sampled_from(
    [
        "[[uavs]]\n",
        "position = [5, 5, 5]\n",
        "[uavs.sensor]\n",
        'kind = "gaussian"\n',
        "sigma = 1e400\n",
        "num_classes = 99999999999\n",
        "a = " + "[" * 5000 + "]" * 5000 + "\n",
        "b = {" * 300 + "}" * 300 + "\n",
        "max_steps = -1\n",
        "physics_dt = 10\n",
        "[observation]\nuav_slots = 4611686018427387904\n",
        "[[targets]]\n",
        "prior = [1, 0]\n",
        'x = "\\u0000"\n',
        "\x00",
        "=",
        "[",
        "num_classes = 2\n",
    ]
)


@FUZZ
@given(st.lists(TOML_PIECES, min_size=1, max_size=8))
def test_scenario_text(worker, pieces):
    check(worker, "scenario TOML text", "scenario_from_text", "".join(pieces))


@FUZZ
@given(
    st.integers(1, 300_000),
    st.integers(1, 1_000_000),
    st.sampled_from(["dict", "list", "dotted", "long_key", "self_list", "self_dict"]),
)
def test_override_nesting_and_keys(worker, depth, key_length, kind):
    check(worker, "override nesting", "overrides_nested", depth, key_length, kind, timeout=60)


# --- generator -------------------------------------------------------------------------------

GENERATOR_FIELDS = {
    "num_uavs": INTS,
    "num_targets": INTS,
    "num_static_obstacles": INTS,
    "num_moving_obstacles": INTS,
    "workspace_size": st.lists(FLOATS, min_size=3, max_size=3),
    "obstacle_half_width": st.lists(FLOATS, min_size=2, max_size=2),
    "obstacle_height": st.lists(FLOATS, min_size=2, max_size=2),
    "moving_radius": FLOATS,
    "moving_speed": FLOATS,
    "target_radius": FLOATS,
    "uav_altitude": FLOATS,
    "precise_fraction": FLOATS,
    "clearance": FLOATS,
    "seed": INTS,
}
MODEST = {
    "num_uavs": st.integers(1, 6),
    "num_targets": st.integers(0, 30),
    "num_static_obstacles": st.integers(0, 40),
    "num_moving_obstacles": st.integers(0, 6),
    "seed": st.integers(0, 2**64 - 1),
}


@FUZZ
@given(
    st.dictionaries(st.sampled_from(sorted(GENERATOR_FIELDS)), VALUES, max_size=3)
    | st.fixed_dictionaries({}, optional={k: v for k, v in GENERATOR_FIELDS.items()}),
    st.fixed_dictionaries({}, optional=MODEST),
)
def test_generator(worker, hostile, modest):
    kwargs = {**modest, **hostile}
    check(worker, "generator", "generate", kwargs, 2, timeout=60)


# --- actions ---------------------------------------------------------------------------------

ACTION_KINDS = st.sampled_from(
    [
        "float64",
        "float32",
        "float16",
        "longdouble",
        "int64",
        "int8",
        "uint64",
        "uint8",
        "bool",
        "complex128",
        "complex64",
        "object",
        "str",
        "none",
        "list",
        "datetime64[s]",
        "timedelta64[s]",
        "V8",
    ]
)
ACTION_FILLS = st.sampled_from([0.0, 0.5, -1.0, 1.0, 2.0, -7.0, 1e300, -1e300, math.nan, math.inf, -math.inf, 1e-320])
LAYOUTS = st.sampled_from(["c", "fortran", "strided"])
SHAPE_DELTA = st.sampled_from([0, 0, 0, 1, -1, 2])


@FUZZ
@given(ACTION_KINDS, SHAPE_DELTA, ACTION_FILLS, LAYOUTS)
def test_world_actions(worker, kind, delta, fill, layout):
    check(worker, "actions World.step", "world_action", kind, delta, fill, layout)


@pytest.mark.slow
@FUZZ
@given(ACTION_KINDS, SHAPE_DELTA, ACTION_FILLS, LAYOUTS)
def test_batch_actions(worker, kind, delta, fill, layout):
    check(worker, "actions UavBatchEnv.step", "batch_action", kind, delta, fill, layout)


@pytest.mark.slow
@FUZZ
@given(ACTION_KINDS, SHAPE_DELTA, ACTION_FILLS, LAYOUTS)
def test_parallel_actions(worker, kind, delta, fill, layout):
    check(worker, "actions ParallelEnv.step", "parallel_action", kind, delta, fill, layout)


@FUZZ
@given(
    ACTION_KINDS,
    SHAPE_DELTA,
    ACTION_FILLS,
    LAYOUTS,
    st.sampled_from(["accel", "velocity", "waypoint", "thrust_torque"]),
)
def test_quadrotor_actions(worker, kind, delta, fill, layout, command_kind):
    check(worker, "actions Quadrotor.step", "quadrotor_action", kind, delta, fill, layout, command_kind)


def test_one_action_policy_across_front_ends(worker):
    """The four front ends accept and refuse the same kinds of action (named regression)."""
    for kind in ["float64", "float32", "int64", "uint8", "bool", "complex128", "object", "str", "none", "list"]:
        outcomes = {
            name: worker.run("actions policy", name, (kind, 0, 0.5, "fortran"))[0]
            for name in ["world_action", "batch_action", "parallel_action"]
        }
        outcomes["quadrotor_action"] = worker.run(
            "actions policy", "quadrotor_action", (kind, 0, 0.5, "fortran", "velocity")
        )[0]
        expected = "ok" if kind in ("float64", "float32", "int64", "uint8", "list") else "error"
        assert set(outcomes.values()) == {expected}, (kind, outcomes)


# --- flight ----------------------------------------------------------------------------------

AIRFRAME_FIELDS = ["mass", "arm_length", "max_thrust", "max_torque", "gravity", "max_body_rate"]
GAIN_FIELDS = [
    "position_gain",
    "velocity_gain",
    "attitude_gain",
    "rate_gain",
    "smoother_bandwidth",
    "yaw_smoother_bandwidth",
]
NOISE_FIELDS = ["force_std", "torque_std", "position_std", "yaw_std", "velocity_std", "yaw_rate_std"]
LIMIT_FIELDS = [
    "max_accel",
    "max_yaw_accel",
    "max_speed",
    "max_yaw_rate",
    "max_waypoint_offset",
    "max_yaw_offset",
    "max_thrust",
    "max_torque",
]
# Half plausible, half hostile, and at most two fields per dict, so that valid vehicles fly too.
PLAUSIBLE = st.sampled_from([0.03, 0.1, 0.5, 1.0, 4.0, 10.0, 40.0, 100.0, 1e3])
SOME_FLOAT = PLAUSIBLE | FLOATS
PARAMS = st.dictionaries(
    st.sampled_from([*AIRFRAME_FIELDS, "inertia", "controller", "process_noise"]),
    SOME_FLOAT,
    max_size=2,
).map(
    lambda d: {
        **{k: v for k, v in d.items() if k not in ("inertia", "controller", "process_noise")},
        **(
            {
                "controller": {
                    GAIN_FIELDS[int(abs(d["controller"])) % 6 if math.isfinite(d["controller"]) else 0]: d["controller"]
                }
            }
            if "controller" in d
            else {}
        ),
        **({"process_noise": {NOISE_FIELDS[0]: d["process_noise"]}} if "process_noise" in d else {}),
        **({"inertia": [d["inertia"]] * 3} if "inertia" in d else {}),
    }
)
LIMITS = st.none() | st.dictionaries(st.sampled_from(LIMIT_FIELDS), SOME_FLOAT, max_size=2)
COMMAND_KINDS = st.sampled_from(["accel", "velocity", "waypoint", "thrust_torque", "bogus"])
COMMANDS = st.lists(
    st.sampled_from([0.0, 1.0, -1.0, 0.265, 1e3, -1e6, 1e300, math.nan]) | FLOATS, min_size=4, max_size=4
)


@FUZZ
@given(
    PARAMS,
    LIMITS,
    FLOATS | st.sampled_from([0.005, 0.001, 0.02, 0.1]),
    st.sampled_from(["full", "kinematic", "x"]),
    COMMAND_KINDS,
    COMMANDS,
    st.sampled_from([0.005, 0.5, 3.0, 30.0, 1e-9, -1.0, math.nan, 1e9, 1e12]),
    st.booleans(),
)
def test_quadrotor(worker, params, limits, dt, mode, kind, command, duration, record):
    check(worker, "quadrotor", "quadrotor", params, limits, dt, mode, kind, command, duration, record, timeout=120)


@pytest.mark.slow
@FUZZ
@given(
    st.sampled_from(["full", "kinematic"]),
    st.sampled_from(["accel", "velocity", "waypoint", "thrust_torque"]),
    st.fixed_dictionaries(
        {},
        optional={
            "max_body_rate": st.sampled_from([1.0, 35.0, 1000.0]),
            "controller": st.fixed_dictionaries(
                {}, optional={f: st.sampled_from([1e-3, 1.0, 50.0, 1e3]) for f in GAIN_FIELDS}
            ),
        },
    ),
    st.lists(st.sampled_from([-1.0, 1.0, 0.0, 0.3]), min_size=4, max_size=4),
    st.integers(1, 40),
    st.sampled_from(["command", "tracked_velocity"]),
    st.sampled_from([0.0, 0.05, 0.5, 5.0]),
)
def test_world_flight_stays_finite(worker, dynamics, command, airframe, action, steps, head, budget):
    check(worker, "world flight", "world_flight", dynamics, command, airframe, action, steps, head, budget, timeout=60)


# --- call sequences --------------------------------------------------------------------------

OPERATIONS = st.one_of(
    st.tuples(st.just("step"), st.lists(st.lists(FLOATS, min_size=4, max_size=4), min_size=1, max_size=4)),
    st.tuples(st.just("reset"), st.tuples(INTS) | st.tuples(INTS, INTS)),
    st.tuples(
        st.just("observe"),
        st.tuples(
            st.sampled_from([(3, 10), (0,), (2, 2, 2)]) | st.just((2, 70)),
            st.sampled_from(["float32", "float64"]),
            st.booleans(),
        ),
    ),
    st.tuples(st.just("state"), st.tuples(st.integers(0, 400), st.booleans())),
    st.tuples(
        st.just("set_command_kind"),
        st.tuples(INTS, st.sampled_from(["accel", "velocity", "waypoint", "thrust_torque", "", "ACCEL"])),
    ),
    st.tuples(
        st.sampled_from(["target_distance", "obstacle_distance"]),
        st.tuples(INTS, INTS)
        | st.tuples(st.integers(0, 3), st.integers(0, 3), st.lists(FLOATS, min_size=4, max_size=4)),
    ),
    st.tuples(st.just("belief"), st.tuples(INTS)),
    st.tuples(st.just("target_views"), st.tuples(INTS)),
    st.tuples(st.just("accessors"), st.just(())),
    st.tuples(st.just("copy"), st.just(())),
)


@pytest.mark.slow
@FUZZ
@given(st.lists(OPERATIONS, min_size=1, max_size=12))
def test_world_call_sequences(worker, operations):
    check(worker, "call sequences", "world_sequence", operations)


@FUZZ
@given(
    INTS,
    INTS,
    st.sampled_from(["next_step", "same_step", "bogus"]),
    st.sampled_from([0, 1, 2, 2**40, -1]),
    st.none() | INTS,
)
def test_batch_construction(worker, num_worlds, seed, mode, threads, ends_with):
    if isinstance(num_worlds, int) and 0 < num_worlds <= 64 or num_worlds > 2**16:
        check(worker, "batch arguments", "batch_construct", num_worlds, seed, mode, threads, ends_with, timeout=60)


# --- beliefs ---------------------------------------------------------------------------------

SENSORS = st.one_of(
    st.tuples(st.just("gaussian"), st.tuples(SOME_FLOAT, st.sampled_from([2, 8, 2, 8, 4096, 4097, 0, 2**62]))),
    st.tuples(
        st.just("range_limited"),
        st.tuples(
            INTS, INTS, FLOATS, st.sampled_from([2, 8, 64]), st.sampled_from(["confined", "uniform", "symbol", "x"])
        ),
    ),
    st.tuples(
        st.just("table"),
        st.tuples(
            st.sampled_from(
                [
                    [[1.0, 0.0], [0.0, 1.0]],
                    [[1e-300, 1.0 - 1e-300], [1.0 - 1e-300, 1e-300]],
                    [[0.5, 0.5]],
                    [[math.nan, 1], [1, 0]],
                ]
            )
        ),
    ),
)


PRIORS = st.lists(st.floats(0, 1) | st.just(1e-300), min_size=2, max_size=8).map(
    lambda p: list(np.asarray(p) / sum(p)) if sum(p) > 0 else p
)


@FUZZ
@given(
    st.none() | PRIORS | st.lists(FLOATS, min_size=0, max_size=8),
    st.none() | st.sampled_from([2, 8, 64, 0, 1, 2**62]),
    SENSORS,
    st.lists(INTS | st.integers(-2, 70), max_size=12),
)
def test_beliefs(worker, prior, k, sensor, readings):
    if prior is not None and k is not None and len(prior) != k and k in (2, 8):
        k = None  # mostly let the prior set K, so that updates run
    check(worker, "beliefs", "belief_updates", prior, k, sensor, readings)


@pytest.mark.slow
@FUZZ
@given(SENSORS, INTS, INTS, st.none() | st.sampled_from([0, 1, 10, 2**40, -1]))
def test_sensor_sampling(worker, sensor, true_class, seed, size):
    kind, args = sensor
    check(worker, "beliefs", "sensor_sample", kind, args, true_class, seed, size)


# --- restores across scenarios, forged snapshots, counts, planner values, refused steps -------

SCENARIO_NAMES = st.sampled_from(["paper_single", "paper_heterogeneous", "paper_wall", "generated_2", "generated_5"])


@pytest.mark.slow
@FUZZ
@given(
    st.sampled_from(["world", "batch"]),
    SCENARIO_NAMES,
    st.integers(0, 6),
    SCENARIO_NAMES,
    st.tuples(st.integers(1, 3), st.integers(1, 3)),
)
def test_restore_across_scenarios(worker, kind, source, steps, target, worlds):
    check(worker, "restore across scenarios", "restore_across", kind, source, steps, target, worlds, timeout=60)


@pytest.mark.slow
@FUZZ
@given(
    SCENARIO_NAMES,
    st.integers(0, 5),
    st.lists(st.tuples(st.integers(0, 2**20) | st.integers(0, 600), st.integers(0, 255)), min_size=1, max_size=6),
)
def test_forged_world_snapshots(worker, name, steps, edits):
    check(worker, "forged snapshots", "forged_world_snapshot", name, steps, edits, timeout=60)


@pytest.mark.slow
@FUZZ
@given(st.sampled_from(["observations", "final_observations", "rewards", "states", "terminated", "reset"]), FLOATS)
def test_forged_batch_buffers(worker, buffer, value):
    check(worker, "forged batch buffers", "forged_batch_buffers", buffer, value)


@FUZZ
@given(
    st.sampled_from(["apf", "privileged_routing", "informative_greedy", "sample", "bogus"]), INTS | st.integers(0, 2048)
)
def test_team_and_sample_sizes(worker, kind, n):
    check(worker, "team and sample sizes", "team_size", kind, n)


PLANNER_FIELDS = [
    "eta1",
    "d0",
    "eta_uav",
    "d0_uav",
    "eta2",
    "sigma",
    "a",
    "damping",
    "gradient_threshold",
    "stall_speed",
    "stall_time",
    "trap_radius",
    "trap_time",
    "escape_min_value",
    "attraction_min_value",
    "escape_milestones",
    "escape_margin",
    "escape_connection_radius",
    "escape_clearance",
    "waypoint_tolerance",
    "escape_timeout",
]


@FUZZ
@given(st.sampled_from(PLANNER_FIELDS), FLOATS | INTS | st.sampled_from([1e5, 1e6, 4096, 2, 0.01]), st.integers(1, 30))
def test_planner_values(worker, field, value, steps):
    check(worker, "planner values", "planner_values", field, value, steps, timeout=60)


@pytest.mark.slow
@FUZZ
@given(st.sampled_from(["gym", "vector"]), ACTION_FILLS, st.integers(0, 7))
def test_refused_steps_leave_teammates_untouched(worker, front_end, fill, index):
    check(worker, "refused steps, teammates", "refused_learner_step", front_end, fill, index, timeout=60)


@pytest.mark.slow
@FUZZ
@given(st.sampled_from(["parallel", "gym"]), INTS | FLOATS | st.booleans() | st.none() | st.sampled_from(["1", b"x"]))
def test_reset_seeds(worker, front_end, seed):
    check(worker, "reset seeds", "reset_seed", front_end, seed)


# --- communication ---------------------------------------------------------------------------

VALID_RADIO = st.fixed_dictionaries(
    {"mode": st.just("range")},
    optional={
        "radius": st.sampled_from([3.0, 10.0, 25.0, 60.0, math.inf]),
        "line_of_sight": st.booleans(),
        "drop_probability": st.sampled_from([0.0, 0.1, 0.5, 1.0]),
        "latency_steps": st.integers(0, 6),
        "relay": st.sampled_from(["component", "hop"]),
        "reward": st.sampled_from(["own", "union"]),
        "resolved_entropy": st.sampled_from([0.0, 0.1, 3.0]),
        "ground_station": st.fixed_dictionaries(
            {"position": st.just([30.0, 30.0, 5.0]), "radius": st.sampled_from([10.0, 40.0, math.inf])}
        ),
    },
) | st.fixed_dictionaries(
    {"mode": st.sampled_from(["local", "central"])}, optional={"reward": st.sampled_from(["own", "union"])}
)
HOSTILE_RADIO = st.fixed_dictionaries(
    {"mode": st.sampled_from(["range", "local", "central"]) | SCALARS},
    optional={
        "radius": st.sampled_from([5.0, 20.0, 60.0, math.inf]) | FLOATS | INTS,
        "line_of_sight": st.booleans() | SCALARS,
        "drop_probability": st.sampled_from([0.0, 0.3, 1.0]) | FLOATS,
        "latency_steps": st.sampled_from([0, 1, 5, 1000, 1001]) | INTS,
        "relay": st.sampled_from(["component", "hop"]) | SCALARS,
        "reward": st.sampled_from(["own", "union"]) | SCALARS,
        "resolved_entropy": st.sampled_from([0.0, 0.1, 8.0]) | FLOATS,
        "ground_station": st.fixed_dictionaries(
            {
                "position": st.lists(st.sampled_from([10.0, 50.0, 5.0]) | FLOATS, min_size=3, max_size=3),
                "radius": st.sampled_from([30.0, math.inf]) | FLOATS,
            }
        )
        | VALUES,
        "typo": VALUES,
    },
)


@pytest.mark.slow
@FUZZ
@given(VALID_RADIO | HOSTILE_RADIO, st.integers(1, 40), st.integers(0, 2**64 - 1))
def test_communication_sections(worker, communication, steps, seed):
    check(worker, "communication", "communication_world", communication, steps, seed, timeout=60)


# --- checkpoint env records ------------------------------------------------------------------

RECORD_VALUES = (
    st.sampled_from(["tracked_velocity", "accel", "velocity", "waypoint", "thrust_torque", "teleport"]) | VALUES
)


@FUZZ
@given(st.fixed_dictionaries(
    {"version": st.just(1) | VALUES},
    optional={k: RECORD_VALUES for k in ("action_kind", "budget_distance", "relative_scale", "uav_slots", "target_slots", "typo")},
) | VALUES)  # fmt: skip
def test_checkpoint_env_records(worker, record):
    check(worker, "checkpoint records", "checkpoint_record", record, timeout=60)


# --- critic warm-up ---------------------------------------------------------------------------


@pytest.mark.slow
@FUZZ
@given(st.integers(-(2**70), 2**70) | VALUES, st.none() | st.floats() | VALUES)
def test_critic_warmup_arguments(worker, steps, learning_rate):
    check(worker, "critic warm-up", "critic_warmup", steps, learning_rate, timeout=60)


# --- episode recordings ----------------------------------------------------------------------

RECORDING_ARRAYS = ["meta", "time", "uav_positions", "uav_yaws", "uav_alive", "uav_modes", "target_positions",
                    "target_entropy", "target_known", "obstacle_positions", "obstacle_known", "global_entropy",
                    "own_entropy", "links"]  # fmt: skip


@FUZZ
@given(st.sampled_from(["truncate", "flip"]), st.floats(0.0, 1.0), st.integers(0, 7))
def test_recording_truncations_and_bit_flips(worker, kind, where, bit):
    check(worker, "recording bytes", "recording_bytes", kind, where, bit, timeout=60)


@FUZZ
@given(
    st.sampled_from(RECORDING_ARRAYS),
    st.sampled_from(["drop", "cut", "grow", "flatten", "scalar", "transpose", "dtype", "fill"]),
    st.integers(0, 8),
    SCALARS,
)
def test_recording_array_edits(worker, name, edit, k, value):
    check(worker, "recording arrays", "recording_array", name, edit, k, value, timeout=60)


META_PATHS = [[], ["format"], ["seed"], ["policy"], ["scenario"], ["scenario", "uavs"], ["scenario", "targets"],
              ["scenario", "obstacles"], ["scenario", "workspace"], ["scenario", "workspace", "min"],
              ["scenario", "num_classes"], ["scenario", "uavs", 0, "fov"], ["scenario", "uavs", 0, "sensor"],
              ["scenario", "targets", 0, "shape"], ["scenario", "obstacles", 0, "shape"], ["scenario", "typo"]]  # fmt: skip


@FUZZ
@given(st.sampled_from(META_PATHS), VALUES)
def test_recording_meta_edits(worker, path, value):
    check(worker, "recording meta", "recording_meta", path, value, timeout=60)


# --- training configs ------------------------------------------------------------------------

PPO_KEYS = ["seed", "entity_hidden", "total_timesteps", "num_worlds", "max_steps", "eval_every", "eval_seeds",
            "eval_max_steps", "n_steps", "batch_size", "n_epochs", "critic_warmup_steps", "threads", "torch_threads",
            "torch_update_threads", "uav_slots", "target_slots", "learning_rate", "critic_warmup_learning_rate",
            "gamma", "gae_lambda", "log_std_init", "budget_distance", "relative_scale", "team_share",
            "distance_penalty", "policy", "entity_pooling", "dead_uav_samples", "action_kind",
            "normalize_observations", "tensorboard", "no_progress", "scenario", "out", "init_from", "parts",
            "resume", "config", "typo"]  # fmt: skip
IMITATE_KEYS = ["seed", "entity_hidden", "num_worlds", "max_steps", "rounds", "steps_per_round", "epochs",
                "batch_size", "eval_seeds", "eval_max_steps", "threads", "torch_threads", "uav_slots",
                "target_slots", "beta", "learning_rate", "validation_fraction", "log_std", "budget_distance",
                "relative_scale", "expert", "policy", "entity_pooling", "action_kind", "scenario", "out", "parts",
                "resume", "typo"]  # fmt: skip
# Values that are valid for some key, so that acceptance is exercised too.
PLAUSIBLE = st.sampled_from([0, 1, 2, 7, 64, 1024, 4096, 2**16, 0.0, 0.5, 1.0, 1e-3, -1.0, 20.0, True, False,
                             "mlp", "entity", "ctde", "attention", "include", "apf", "privileged_routing", "tracked_velocity",
                             "paper_single", "missing.toml", "out/x", "pyproject.toml"])  # fmt: skip
PART = st.fixed_dictionaries(
    {},
    optional={
        "scenario": st.sampled_from(["paper_single", "paper_wall", "missing.toml"]) | SCALARS,
        "generate": st.fixed_dictionaries({}, optional={"num_uavs": st.integers(-2, 4) | SCALARS, "num_targets": st.integers(-1, 6),
                                                        "seed": INTS, "typo": SCALARS}) | VALUES,
        "num_worlds": st.integers(-1, 3) | SCALARS,
        "typo": SCALARS,
    },
)  # fmt: skip
CONFIG_VALUES = PLAUSIBLE | VALUES | st.lists(PART, max_size=3)


@pytest.mark.slow
@FUZZ
@given(st.sampled_from(["ppo", "imitate"]).flatmap(
    lambda script: st.tuples(st.just(script), st.fixed_dictionaries({k: CONFIG_VALUES for k in (PPO_KEYS if script == "ppo" else IMITATE_KEYS)}))
))  # fmt: skip
def test_training_config_values(worker, case):
    """One input: a hostile value for every key of a script's config, each key alone in its file."""
    script, values = case
    check(worker, "training configs", "training_config", script, values, timeout=120)


# --- forged per-UAV knowledge tails ----------------------------------------------------------


@pytest.mark.slow
@FUZZ
@example("local", 5, [(0, 127)], 8)  # the last byte: links_dropped, 127 links in 5 steps without a radio
@example("range", 30, [(2, 100)], 8)  # records_lost
@given(
    st.sampled_from(["local", "range"]),
    st.integers(5, 60),
    st.lists(st.tuples(st.integers(0, 2**16), st.integers(-256, 255)), min_size=1, max_size=4),
    st.sampled_from([8, 64, 512, 4096]),
)
def test_forged_knowledge_tails(worker, mode, steps, edits, window):
    check(worker, "forged knowledge tails", "forged_knowledge_tail", mode, steps, edits, window, timeout=60)


# --- the look-ahead planner ------------------------------------------------------------------

LOOKAHEAD_FIELDS = [
    "rollouts",
    "candidates",
    "horizon",
    "distance_budget",
    "seed",
    "privileged",
    "base.cell_size",
    "base.clearance",
    "base.restarts",
    "base.horizon",
    "speed",
    "base.speed",
]


@FUZZ
@example("rollouts", 1000, 2)  # the largest budget: bounded by the episode's 25 steps
@example("privileged", 1, 2)  # not a boolean
@given(
    st.sampled_from(LOOKAHEAD_FIELDS),
    SCALARS | st.integers(0, 1100) | st.dictionaries(st.sampled_from(["cell_size", "x"]), SCALARS, max_size=2),
    st.integers(1, 4),
)
def test_lookahead_parameters(worker, field, value, steps):
    check(worker, "look-ahead parameters", "lookahead_params", field, value, steps, timeout=120)


LEARNED_SWITCH_FIELDS = [
    "candidates",
    "margin",
    "distance_budget",
    "network.input_mean",
    "network.input_scale",
    "network.hidden_weights",
    "network.hidden_bias",
    "network.output_weights",
    "network.output_bias",
    "network.depth",
    "base.cell_size",
    "rollouts",
]
VECTORS = st.lists(SCALARS, max_size=20) | st.lists(st.lists(SCALARS, max_size=17), max_size=3)


@FUZZ
@example("network.input_mean", [0.0] * 16, 2)  # the right size: accepted
@example("network.hidden_weights", [[0.0] * 16], 2)  # a hidden unit without its bias: refused
@example("margin", -100.0, 2)  # the lowest margin: every predicted gain of 0 switches
@given(st.sampled_from(LEARNED_SWITCH_FIELDS), SCALARS | VECTORS | st.integers(0, 40), st.integers(1, 4))
def test_learned_switch_parameters(worker, field, value, steps):
    check(worker, "learned switch parameters", "learned_switch_params", field, value, steps, timeout=120)


@pytest.mark.slow
@FUZZ
@example(True, 3, [(0, 0)], 4)  # a flag turned off: mixed flags, accepted
@example(True, 3, [(2, 1), (0, 256)], 4)  # one flag for two teams: refused
@example(False, 3, [(0, -2)], 4)  # a byte inserted before a fair snapshot's last one
@given(
    st.booleans(),
    st.integers(0, 12),
    st.lists(st.tuples(st.integers(0, 2**16), st.integers(-256, 256)), min_size=1, max_size=4),
    st.sampled_from([4, 16, 256]),
)
def test_forged_lookahead_tails(worker, privileged, steps, edits, window):
    check(worker, "forged look-ahead tails", "forged_lookahead_tail", privileged, steps, edits, window, timeout=60)
