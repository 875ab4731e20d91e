"""The fuzz suite's cases, run inside the worker subprocess of tests/support/fuzz_support.py.

Each case calls the package with one generated input and checks what it can about the result:
outputs finite and inside their spaces, and, when the call raised, the object left exactly as it
was (``Violation`` otherwise). Documented exceptions propagate to the worker, which counts them.
"""

from __future__ import annotations

import copy
import math

import numpy as np

import uav_info_env as u
from uav_info_env import _core


class Violation(AssertionError):
    """A promise broken without an exception: NaN out, a failed call that changed the state."""


def _finite(name: str, values) -> None:
    array = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(array)):
        raise Violation(f"{name} is not finite: {array.ravel()[~np.isfinite(array.ravel())][:5]}")


def _in_layout(observations: np.ndarray, layout) -> None:
    _finite("observation", observations)
    for name, start, stop, low, high in layout:
        block = observations[..., start:stop]
        if block.size and (block.min() < low - 1e-6 or block.max() > high + 1e-6):
            raise Violation(f"observation field {name} outside [{low}, {high}]: {block.min()}..{block.max()}")


def _world_snapshot(world) -> tuple:
    return (
        world.steps,
        world.time,
        world.configurations().tobytes(),
        world.configuration_rates().tobytes(),
        world.attitudes().tobytes(),
        world.alive().tobytes(),
        world.entropies().tobytes(),
        world.observe().tobytes(),
        world.terminated,
        world.truncated,
    )


def _fly_apf(world: u.World, steps: int) -> None:
    """Fly the APF team for up to `steps` decisions; its actions must be finite and in [-1, 1]."""
    team = _core.ApfTeam(world.num_uavs, 0)
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        actions = team.act(world)
        _finite("APF actions", actions)
        if np.abs(actions).max() > 1.0:
            raise Violation(f"APF actions outside [-1, 1]: {np.abs(actions).max()}")
        _step_checked(world, actions)


def _step_checked(world, actions) -> dict:
    """world.step(actions); on an exception the world must be unchanged; on success, finite."""
    before = _world_snapshot(world)
    try:
        result = world.step(actions)
    except BaseException:
        if _world_snapshot(world) != before:
            raise Violation("World.step raised but changed the world") from None
        raise
    for key in ("rewards", "information_gain", "distance_flown", "thrust_impulse"):
        _finite(key, result[key])
    for event in result["events"]:
        for value in event.values():
            if isinstance(value, float):
                _finite(f"event {event}", value)
    _in_layout(world.observe(), _core.observation_layout(world.scenario))
    _finite("state", world.state())
    _finite("configurations", world.configurations())
    _finite("entropies", world.entropies())
    return result


def run_world(scenario, seed: int, actions_seed: int, steps: int) -> str:
    world = u.World(scenario)
    world.reset(seed)
    rng = np.random.default_rng(actions_seed)
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        _step_checked(world, rng.uniform(-1.0, 1.0, (world.num_uavs, 4)))
    return f"steps={world.steps}"


# --- scenarios -------------------------------------------------------------------------------


def scenario_from_dict(spec: dict, steps: int) -> str:
    scenario = u.Scenario.from_toml("", overrides=spec)
    if scenario.to_dict() != u.Scenario.from_toml(scenario.to_toml()).to_dict():
        raise Violation("TOML round trip changed the scenario")
    return run_world(scenario, 0, 1, steps)


def scenario_must_fail(spec: dict) -> str:
    """A spec that must be refused (unknown key, positional list): returning is a violation."""
    try:
        u.Scenario.from_toml("", overrides=spec)
    except documented_errors():
        return "refused"
    raise Violation("accepted a scenario that has an unknown key or a positional struct")


def scenario_from_text(text: str) -> str:
    scenario = u.Scenario.from_toml(text)
    return run_world(scenario, 0, 1, 2)


def overrides_nested(depth: int, key_length: int, kind: str) -> str:
    if kind == "dict":
        value: object = 1.0
        for _ in range(depth):
            value = {"a": value}
        overrides = {"planner": value}
    elif kind == "list":
        value = 1.0
        for _ in range(depth):
            value = [value]
        overrides = {"planner": {"eta1": value}}
    elif kind == "dotted":
        overrides = {".".join(["a"] * depth): 1}
    elif kind == "long_key":
        overrides = {"x" * key_length: 1}
    elif kind == "self_list":
        loop: list = []
        loop.append(loop)
        overrides = {"planner": {"eta1": loop}}
    else:  # self_dict
        loop_dict: dict = {}
        loop_dict["a"] = loop_dict
        overrides = {"planner": loop_dict}
    base = u.Scenario.builtin("paper_single")
    try:
        base.replace(overrides)
    except BaseException:
        if base != u.Scenario.builtin("paper_single"):
            raise Violation("a failed replace() changed the scenario") from None
        raise
    return "replaced"


def generate(kwargs: dict, steps: int) -> str:
    scenario = u.generate_scenario(**kwargs)
    return run_world(scenario, 3, 4, steps)


# --- actions ---------------------------------------------------------------------------------


def _action_value(kind: str, shape: tuple, fill: float, layout: str):
    if kind == "none":
        return None
    if kind == "list":
        return np.full(shape, fill).tolist()
    if kind == "str":
        return np.full(shape, "x")
    if kind == "object":
        return np.full(shape, fill, dtype=object)
    dtype = np.dtype(kind)
    if dtype.kind in "iu":
        info = np.iinfo(dtype)
        value = np.full(shape, int(min(max(fill if math.isfinite(fill) else 0, info.min), info.max)), dtype)
    elif dtype.kind == "b":
        value = np.full(shape, bool(fill), dtype)
    else:
        with np.errstate(over="ignore", invalid="ignore"):
            value = np.full(shape, fill).astype(dtype)
    if layout == "fortran":
        value = np.asfortranarray(value)
    elif layout == "strided" and value.ndim:
        doubled = np.repeat(value, 2, axis=-1)
        value = doubled[..., ::2]
    return value


def world_action(kind: str, shape_delta: int, fill: float, layout: str) -> str:
    world = u.World(u.Scenario.builtin("paper_heterogeneous"))
    world.reset(5)
    shape = (world.num_uavs, 4 + shape_delta) if shape_delta >= 0 else (4,)
    _step_checked(world, _action_value(kind, shape, fill, layout))
    return "stepped"


def batch_action(kind: str, shape_delta: int, fill: float, layout: str) -> str:
    from uav_info_env.envs.vector import UavBatchEnv

    env = UavBatchEnv(u.Scenario.builtin("paper_single"), 3, seed=1, threads=2)
    env.reset(1)
    shape = (3, env.num_agents, 4 + shape_delta) if shape_delta >= 0 else (3, 4)
    before = (env.batch.observations.tobytes(), env.batch.steps().tobytes(), env.batch.configurations().tobytes())
    try:
        observations, rewards, *_ = env.step(_action_value(kind, shape, fill, layout))
    except BaseException:
        after = (env.batch.observations.tobytes(), env.batch.steps().tobytes(), env.batch.configurations().tobytes())
        if after != before:
            raise Violation("UavBatchEnv.step raised but changed the batch") from None
        raise
    _in_layout(observations, _core.observation_layout(u.Scenario.builtin("paper_single")))
    _finite("rewards", rewards)
    return "stepped"


def parallel_action(kind: str, shape_delta: int, fill: float, layout: str) -> str:
    from uav_info_env import parallel_env

    env = parallel_env(scenario="paper_heterogeneous")
    env.reset(seed=2)
    shape = (4 + shape_delta,) if shape_delta >= 0 else (2, 2)
    actions = {agent: _action_value(kind, shape, fill, layout) for agent in env.agents}
    before = _world_snapshot(env.world)
    try:
        observations, rewards, *_ = env.step(actions)
    except BaseException:
        if _world_snapshot(env.world) != before:
            raise Violation("ParallelEnv.step raised but changed the world") from None
        raise
    for agent, observation in observations.items():
        if not env.observation_space(agent).contains(observation):
            raise Violation(f"{agent}'s observation is outside its space")
    _finite("rewards", list(rewards.values()))
    return "stepped"


def quadrotor_action(kind: str, shape_delta: int, fill: float, layout: str, command_kind: str) -> str:
    quad = u.Quadrotor()
    quad.reset([0.0, 0.0, 1.0])
    shape = (4 + shape_delta,) if shape_delta >= 0 else (2, 2)
    before = copy.deepcopy({k: np.asarray(v).tolist() for k, v in quad.state.items()})
    try:
        quad.step(command_kind, _action_value(kind, shape, fill, layout), 0.05)
    except BaseException:
        after = {k: np.asarray(v).tolist() for k, v in quad.state.items()}
        if after != before:
            raise Violation("Quadrotor.step raised but changed the vehicle") from None
        raise
    for key, value in quad.state.items():
        _finite(f"state[{key}]", value)
    return "stepped"


# --- flight ----------------------------------------------------------------------------------


def quadrotor(
    params: dict,
    limits: dict | None,
    physics_dt: float,
    mode: str,
    command_kind: str,
    command: list,
    duration: float,
    record: bool,
) -> str:
    quad = u.Quadrotor(params=params, limits=limits, physics_dt=physics_dt, mode=mode)
    quad.reset([0.0, 0.0, 5.0], 0.3)
    trace = quad.step(command_kind, command, duration, record=record)
    for key, value in quad.state.items():
        _finite(f"state[{key}]", value)
    _finite("configuration", quad.configuration)
    _finite("configuration_rate", quad.configuration_rate)
    if trace is not None:
        for key, value in trace.items():
            if key != "reference_position":
                _finite(f"record[{key}]", value)
    return f"diverged={quad.diverged}"


def world_flight(
    dynamics: str, command: str, airframe: dict, action: list, steps: int, head: str = "command", budget: float = 0.0
) -> str:
    spec = u.Scenario.builtin("paper_single").to_dict()
    spec["max_steps"] = 0
    spec["budget"] = {"distance": budget}
    for uav in spec["uavs"]:
        uav["dynamics"] = dynamics
        uav["command"] = command
        uav["action"] = head
        uav["airframe"].update(airframe)
    if dynamics == "kinematic":
        spec["physics_dt"] = spec["decision_period"]
    if head == "tracked_velocity" and command == "thrust_torque":
        try:
            u.Scenario.from_toml("", overrides=spec)
        except u.ScenarioError as exc:
            # kinematic + thrust_torque is refused first, on uavs[0].command
            assert "uavs[0].action" in str(exc) or dynamics == "kinematic", exc
            return "refused"
        raise AssertionError("tracked_velocity with thrust_torque was accepted")
    scenario = u.Scenario.from_toml("", overrides=spec)
    world = u.World(scenario)
    world.reset(0)
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        _step_checked(world, np.array([action] * world.num_uavs))
    return f"alive={world.alive().tolist()}"


# --- call sequences --------------------------------------------------------------------------


def world_sequence(operations: list) -> str:
    world = u.World(u.Scenario.builtin("paper_heterogeneous"))
    world.reset(0)
    for name, args in operations:
        try:
            if name == "step":
                _step_checked(world, np.asarray(args))
            elif name == "reset":
                world.reset(*args)
            elif name == "observe":
                out = np.zeros(args[0], dtype=args[1])
                if args[2]:
                    out.setflags(write=False)
                world.observe(out=out)
            elif name == "state":
                out = np.zeros(args[0], dtype=np.float32)
                if args[1]:
                    out.setflags(write=False)
                world.state(out=out)
            elif name == "set_command_kind":
                world.set_command_kind(*args)
            elif name in ("target_distance", "obstacle_distance"):
                distance, gradient = getattr(world, name)(*args)
                _finite(name, [distance, *gradient])
            elif name == "target_views":
                in_fov, line_of_sight = world.target_views(*args)
                assert in_fov.shape == line_of_sight.shape == (world.num_targets,), name
            elif name in ("belief",):
                _finite(name, world.belief(*args))
            elif name == "copy":
                copy.copy(world)
            else:
                for accessor in ("information_values", "entropies", "configurations", "map_classes"):
                    _finite(accessor, getattr(world, accessor)())
        except documented_errors():
            continue
    return f"steps={world.steps}"


def documented_errors():
    return (u.UavInfoError, ValueError, TypeError, OverflowError)


def batch_construct(num_worlds, seed, autoreset_mode, threads, episode_ends_with) -> str:
    from uav_info_env._core import BatchWorld

    batch = BatchWorld(u.Scenario.builtin("paper_single"), num_worlds, seed, autoreset_mode, threads, episode_ends_with)
    batch.step(np.zeros((batch.num_envs, batch.num_agents, 4)))
    _finite("observations", batch.observations)
    return "built"


# --- beliefs ---------------------------------------------------------------------------------


def belief_updates(prior: list | None, num_classes: int | None, sensor: tuple, readings: list) -> str:
    belief = u.Belief(prior=None if prior is None else np.asarray(prior), num_classes=num_classes)
    kind, args = sensor
    model = getattr(u.SensorModel, kind)(*args)
    for reading in readings:
        before = belief.probabilities.copy()
        try:
            belief.update(reading, model)
        except documented_errors():
            if not np.array_equal(before, belief.probabilities):
                raise Violation("a failed update changed the belief") from None
            continue
        p = belief.probabilities
        if not (np.all(np.isfinite(p)) and np.all(p >= 0) and abs(p.sum() - 1.0) < 1e-9):
            raise Violation(f"posterior is not a PMF: sum {p.sum()}")
        _finite("entropy", belief.entropy())
        _finite("information_value", belief.information_value(model))
    return "updated"


def sensor_sample(kind: str, args: tuple, true_class, seed, size) -> str:
    model = getattr(u.SensorModel, kind)(*args)
    model.sample(true_class, seed, size)
    return "sampled"


# --- restores, forged snapshots, counts, planner values, refused steps, seeds -----------------


def _scenario(name: str):
    if name.startswith("generated"):
        return u.generate_scenario(num_uavs=int(name[-1]), num_targets=3, seed=int(name[-1]))
    return u.Scenario.builtin(name)


def restore_across(kind: str, source: str, steps: int, target: str, worlds: tuple) -> str:
    """A snapshot of ``source`` after ``steps`` steps restored into an object of ``target``: the
    object must become the source's (sizes, observations, state, next step)."""

    def actions_of(obj):
        return np.full((*obj.observations.shape[:2], 4), 0.3) if kind == "batch" else np.full((obj.num_uavs, 4), 0.3)

    make = (
        (lambda name, n: u.BatchWorld(_scenario(name), n))
        if kind == "batch"
        else (lambda name, n: u.World(_scenario(name)))
    )
    src, dst = make(source, worlds[0]), make(target, worlds[1])
    if kind == "world":
        src.reset(1)
        dst.reset(2)
    for _ in range(steps):
        if kind == "world" and (src.terminated or src.truncated):
            break
        src.step(actions_of(src))
    dst.restore(src.snapshot())
    views = ("observations", "state") if kind == "batch" else ("observe", "state")
    for view in views:
        a, b = getattr(src, view), getattr(dst, view)
        a, b = (a() if callable(a) else a), (b() if callable(b) else b)
        if a.shape != b.shape or not np.array_equal(a, b):
            raise Violation(f"{view} differs after restore: {a.shape} vs {b.shape}")
    if kind == "world" and (src.terminated or src.truncated):
        return "restored (episode over)"
    out_a, out_b = src.step(actions_of(src)), dst.step(actions_of(dst))
    rewards = (out_a["rewards"], out_b["rewards"]) if kind == "world" else (out_a[1], out_b[1])
    if not np.array_equal(*rewards):
        raise Violation("the restored object steps differently")
    return "restored"


def forged_world_snapshot(name: str, steps: int, edits: list) -> str:
    """A world snapshot whose payload bytes are edited and resealed with a correct CRC: refused
    with the victim unchanged, or accepted and then a sound state (finite, in its spaces)."""
    from snapshot_forgery import payload_of, reseal

    world = u.World(_scenario(name))
    world.reset(3)
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        world.step(np.full((world.num_uavs, 4), 0.2))
    genuine = world.snapshot()
    payload = bytearray(payload_of(genuine))
    for position, value in edits:
        # Counted from the end: the episode state follows the scenario's TOML text.
        payload[-1 - position % len(payload)] = value
    forged = reseal(genuine, bytes(payload))
    victim = u.World(world.scenario)
    victim.reset(5)
    before = _world_snapshot(victim)
    try:
        victim.restore(forged)
    except BaseException:
        if _world_snapshot(victim) != before:
            raise Violation("a refused restore changed the world") from None
        raise
    _in_layout(victim.observe(), _core.observation_layout(victim.scenario))
    _finite("state", victim.state())
    _finite("total_entropy", victim.total_entropy)
    _finite("information_values", victim.information_values())
    norms = np.linalg.norm(victim.attitudes(), axis=1)
    if not np.allclose(norms, 1.0, atol=1e-6):
        raise Violation(f"restored attitudes are not unit quaternions: {norms}")
    for _ in range(3):
        if victim.terminated or victim.truncated:
            break
        _step_checked(victim, np.zeros((victim.num_uavs, 4)))
    return "accepted"


def forged_batch_buffers(buffer: str, value: float) -> str:
    """A pickled batch whose buffer ``buffer`` is filled with ``value`` and resealed: a
    non-finite float is refused; anything accepted loads as written."""
    from snapshot_forgery import batch_buffers

    batch = u.BatchWorld(u.Scenario.builtin("paper_single"), 2)
    batch.step(np.full((2, 1, 4), 0.5))
    array = {"states": batch.state(), "reset": batch.reset_mask}.get(buffer, None)
    array = getattr(batch, buffer) if array is None else array
    forged = batch_buffers(batch, **{buffer: np.full_like(array, value)})
    constructor, args, _ = batch.__reduce__()
    copy_ = constructor(*args)
    copy_.__setstate__(forged)
    if array.dtype != bool and not math.isfinite(value):
        raise Violation(f"a non-finite {buffer} was accepted")
    return "accepted"


def team_size(kind: str, n) -> str:
    if kind == "apf":
        _core.ApfTeam(n)
    elif kind == "sample":
        u.SensorModel.gaussian(5, 8).sample(1, 0, n)
    else:
        _core.GridBaselineTeam(kind, n)
    return "built"


def planner_values(field: str, value, steps: int) -> str:
    """The APF planner under a hostile ``[planner]`` value: refused, or finite actions in [-1, 1]."""
    spec = u.Scenario.builtin("paper_wall").to_dict()
    spec.setdefault("planner", {})[field] = value
    scenario = u.Scenario.from_toml("", overrides=spec)
    world = u.World(scenario)
    world.reset(0)
    _fly_apf(world, steps)
    return "planned"


def refused_learner_step(front_end: str, fill: float, index: int) -> str:
    """A learner action with ``fill`` at ``index``: refused with every teammate untouched (the
    env then steps exactly as an untouched copy), or stepped."""
    from uav_info_env.envs.gym_env import UavEnv
    from uav_info_env.envs.vector import UavVectorEnv

    if front_end == "gym":
        env = UavEnv("paper_heterogeneous")
        action, good = np.zeros(4), np.full(4, 0.1, np.float32)
    else:
        env = UavVectorEnv("paper_heterogeneous", num_envs=2)
        action, good = np.zeros((2, 4)), np.full((2, 4), 0.1)
    env.reset(seed=1)
    env.step(good)
    action.flat[index % action.size] = fill
    twin = copy.deepcopy(env)
    planners = lambda: (env._other_policy._team if front_end == "gym" else env.other_actions.planners._teams).snapshot()  # noqa: E731
    before = planners()
    try:
        env.step(action)
    except documented_errors():
        if planners() != before:
            raise Violation("a refused step moved the teammates' planners") from None
        for k in range(20):
            a, b = env.step(good), twin.step(good)
            if not np.array_equal(a[0], b[0]):
                raise Violation(f"a refused step changed the env (differs {k} steps later)") from None
        raise
    return "stepped"


def reset_seed(front_end: str, seed) -> str:
    from uav_info_env.envs.gym_env import UavEnv

    env = u.parallel_env("paper_single") if front_end == "parallel" else UavEnv("paper_single")
    env.reset(seed=3)
    state = env.np_random.bit_generator.state
    try:
        env.reset(seed=seed)
    except BaseException:
        if env.np_random.bit_generator.state != state:
            raise Violation("a refused reset reseeded the env") from None
        raise
    return "reset"


def communication_world(communication: dict, steps: int, seed: int) -> str:
    """A generated `communication` section, valid or hostile: refused with a documented error, or
    the world steps with finite outputs, every UAV's beliefs stay finite PMFs, and a snapshot
    round trip keeps the knowledge."""
    spec = u.generate_scenario(num_uavs=3, num_targets=6, num_static_obstacles=3, seed=1).to_dict()
    spec["communication"] = communication
    world = u.World(u.Scenario.from_toml("", overrides=spec))
    world.reset(seed)
    team = _core.ApfTeam(world.num_uavs, 0)
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        _step_checked(world, team.act(world))
        for j in range(world.num_uavs):
            _finite("own entropies", world.own_entropies(j))
            total = float(np.sum(world.own_belief(j, 0)))
            if abs(total - 1.0) > 1e-9:
                raise Violation(f"uav_{j}'s belief sums to {total}")
        _finite("disagreement", world.disagreement())
    copy_of = u.World.from_snapshot(world.snapshot())
    if copy_of.snapshot() != world.snapshot():
        raise Violation("a snapshot round trip changed the knowledge")
    return f"steps={world.steps}"


def checkpoint_record(record) -> str:
    """A checkpoint's env record (``uav_info_env.train.checkpoint_env``): refused with
    ``ParameterError``, or options that build a world whose reference policy flies finite actions
    in [-1, 1] in every head."""
    from uav_info_env.train.checkpoint_env import EnvOptions

    try:
        options = EnvOptions.from_record(record)
    except u.ParameterError:
        return "refused"
    world = u.World(options.apply("paper_heterogeneous"))
    world.reset(0)
    _fly_apf(world, 5)
    return "flown"


def critic_warmup(steps, learning_rate) -> str:
    """A critic warm-up's agent-steps and step size (``uav_info_env.train.warmup``): refused with
    ``ParameterError``, or an integer >= 0 and None or a finite rate > 0."""
    from uav_info_env.train.warmup import CriticWarmup

    try:
        warmup = CriticWarmup(steps, learning_rate)
    except u.ParameterError:
        return "refused"
    rate = warmup.learning_rate
    if type(warmup.steps) is not int or warmup.steps < 0 or not (rate is None or (math.isfinite(rate) and rate > 0)):
        raise Violation(f"accepted steps={steps!r}, learning_rate={learning_rate!r}")
    return "accepted"


# --- episode recordings --------------------------------------------------------------------

_RECORDING: dict = {}


def _recording_file() -> tuple[bytes, dict]:
    """A genuine recording (paper_heterogeneous, 6 APF steps), made once per worker: its bytes and
    its arrays."""
    if not _RECORDING:
        import tempfile
        from pathlib import Path

        folder = Path(tempfile.mkdtemp(prefix="uav-fuzz-recording-"))
        env = u.parallel_env("paper_heterogeneous", max_steps=6)
        path = u.record_episode(env, u.APFPolicy(env), folder / "episode.npz", seed=1)
        with np.load(path, allow_pickle=False) as data:
            _RECORDING["arrays"] = {name: data[name] for name in data.files}
        _RECORDING["bytes"] = path.read_bytes()
        _RECORDING["folder"] = folder
    return _RECORDING["bytes"], _RECORDING["arrays"]


def _load_checked(data: bytes, identical: bool) -> str:
    """``load_recording`` of ``data``: ``RecordingError`` (nothing else) or a recording whose arrays
    all agree in size and draw; ``identical``: its arrays must also be the genuine file's (an
    edit of the archive's bytes either is refused or changed nothing a reader sees)."""
    from uav_info_env import RecordingError

    path = _RECORDING["folder"] / "edited.npz"
    path.write_bytes(data)
    try:
        recording = u.load_recording(path)
    except RecordingError as error:
        if str(path) not in str(error):
            raise Violation(f"RecordingError without the file name: {error}") from None
        return "refused"
    except BaseException as error:  # noqa: BLE001 - the documented error is RecordingError alone
        raise Violation(f"load_recording raised {type(error).__name__}: {error}") from None
    try:
        return _check_loaded(recording, identical)
    except Violation:
        raise
    except BaseException as error:  # noqa: BLE001 - an accepted recording must replay
        raise Violation(f"accepted, then {type(error).__name__}: {error}") from None


def _check_loaded(recording, identical: bool) -> str:
    frames, uavs = recording.uav_alive.shape
    sizes = {
        "time": (frames,), "uav_positions": (frames, uavs, 3), "uav_yaws": (frames, uavs),
        "uav_modes": (frames, uavs), "global_entropy": (frames,), "links": (frames, uavs + 1, uavs + 1),
        "target_entropy": (frames, len(recording.target_positions)),
        "own_entropy": (frames, uavs, len(recording.target_positions)),
        "obstacle_known": (frames, len(recording.scenario["obstacles"])),
    }  # fmt: skip
    for name, shape in sizes.items():
        if getattr(recording, name).shape != shape:
            raise Violation(f"accepted {name} of shape {getattr(recording, name).shape}, expected {shape}")
    if frames < 1 or uavs != len(recording.scenario["uavs"]):
        raise Violation(f"accepted {frames} frames of {uavs} UAVs for a scenario of {len(recording.scenario['uavs'])}")
    from uav_info_env.render.replay3d import replay_figure

    for step in (0, frames - 1):
        recording.scene(step)
    if len(replay_figure(recording)["frames"]) != frames:
        raise Violation(f"the replay of {frames} frames has another number of frames")
    if identical:
        _, genuine = _recording_file()
        for name in sizes:
            if not np.array_equal(getattr(recording, name), genuine[name]):
                raise Violation(f"an edit of the file's bytes changed {name} without an error")
    return "loaded"


def recording_bytes(kind: str, where: float, bit: int) -> str:
    """The genuine recording cut at a fraction ``where`` of its length, or one bit flipped there."""
    data, _ = _recording_file()
    position = min(int(where * len(data)), len(data) - 1)
    if kind == "truncate":
        return _load_checked(data[:position], identical=True)
    flipped = bytearray(data)
    flipped[position] ^= 1 << bit
    return _load_checked(bytes(flipped), identical=True)


def _edit_array(array: np.ndarray, edit: str, k: int, value) -> np.ndarray | None:
    if edit == "drop":
        return None
    if edit == "cut" and array.ndim:
        axis = k % array.ndim
        return np.take(array, range(min(k, array.shape[axis])), axis=axis)
    if edit == "grow" and array.ndim:
        return np.concatenate([array, array[:1]], axis=k % array.ndim)
    if edit == "flatten":
        return array.reshape(-1)
    if edit == "scalar":
        return np.array(value)
    if edit == "transpose":
        return array.T
    if edit == "dtype":
        return array.astype([np.float16, np.float64, np.int64, np.uint8, np.bool_, np.str_][k % 6])
    if edit == "fill":
        try:
            return np.full(array.shape, value)
        except (TypeError, ValueError, OverflowError):
            return np.array(value)
    return array


def recording_array(name: str, edit: str, k: int, value) -> str:
    """The genuine recording with one array (``meta`` included) dropped, cut, grown, flattened,
    replaced by a scalar, transposed, recast or filled with a hostile value."""
    import io

    _, arrays = _recording_file()
    arrays = dict(arrays)
    try:
        changed = _edit_array(arrays[name], edit, k, value)
    except (TypeError, ValueError, OverflowError):
        return "not an array"
    if changed is None:
        del arrays[name]
    else:
        arrays[name] = changed
    buffer = io.BytesIO()
    try:
        np.savez_compressed(buffer, **arrays)
    except (TypeError, ValueError, OverflowError):
        return "not an array"
    return _load_checked(buffer.getvalue(), identical=False)


def recording_meta(path: list, value) -> str:
    """The genuine recording with one field of its ``meta`` JSON (a path into it) set to a hostile
    value (or the whole ``meta`` when the path is empty)."""
    import io
    import json

    _, arrays = _recording_file()
    meta = json.loads(str(arrays["meta"]))
    if not path:
        meta = value
    else:
        target = meta
        try:
            for key in path[:-1]:
                target = target[key]
            target[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            return "no such field"
    try:
        text = json.dumps(meta, allow_nan=True)
    except (TypeError, ValueError, OverflowError):
        return "not JSON"
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **dict(arrays, meta=np.array(text)))
    return _load_checked(buffer.getvalue(), identical=False)


# --- training configs ------------------------------------------------------------------------

# The training scripts' documented bounds, per config key (the scripts' --help and
# docs/training.md): (kind, low, high); low/high None when unbounded, "open" marks low excluded.
_COUNT = ("int", 1, None)
TRAINING_BOUNDS: dict[str, dict[str, tuple]] = {
    "ppo": {
        "seed": ("int", 0, 2**32 - 1), "entity_hidden": ("int", 1, 4096), "total_timesteps": _COUNT,
        "num_worlds": ("int", 1, 2**16), "max_steps": ("int", 1, 2**64 - 1), "eval_every": _COUNT,
        "eval_seeds": _COUNT, "eval_max_steps": ("int", 1, 2**64 - 1), "n_steps": ("int", 1, 2**20),
        "batch_size": ("int", 2, None), "n_epochs": _COUNT, "critic_warmup_steps": ("int", 0, None),
        "threads": ("int", 0, 1024), "torch_threads": ("int", 1, 1024), "torch_update_threads": ("int", 1, 1024),
        "uav_slots": ("int", 0, 4096), "target_slots": ("int", 1, 4096),
        "learning_rate": ("float", "open", 0.0, None), "critic_warmup_learning_rate": ("float", "open", 0.0, None),
        "gamma": ("float", "open", 0.0, 1.0), "gae_lambda": ("float", 0.0, 1.0), "log_std_init": ("float", -20.0, 20.0),
        "budget_distance": ("float", 0.0, 1e7), "relative_scale": ("scale",),
        "team_share": ("float", 0.0, 1.0), "distance_penalty": ("float", 0.0, None),
        "policy": ("choice", "mlp", "entity", "ctde"), "entity_pooling": ("choice", "deepset", "attention"),
        "dead_uav_samples": ("choice", "exclude", "include"),
        "action_kind": ("choice", "accel", "velocity", "waypoint", "thrust_torque", "tracked_velocity"),
        "normalize_observations": ("bool",), "tensorboard": ("bool",), "no_progress": ("bool",),
        "scenario": ("scenario",), "out": ("path",), "init_from": ("file",),
    },
    "imitate": {
        "seed": ("int", 0, 2**32 - 1), "entity_hidden": ("int", 1, 4096), "num_worlds": ("int", 1, 2**16),
        "max_steps": ("int", 1, 2**64 - 1), "rounds": _COUNT, "steps_per_round": _COUNT, "epochs": _COUNT,
        "batch_size": _COUNT, "eval_seeds": ("int", 0, None), "eval_max_steps": ("int", 1, 2**64 - 1),
        "threads": ("int", 0, 1024), "torch_threads": ("int", 1, 1024),
        "uav_slots": ("int", 0, 4096), "target_slots": ("int", 1, 4096),
        "beta": ("float", 0.0, 1.0), "learning_rate": ("float", "open", 0.0, None),
        "validation_fraction": ("float", 0.0, 0.5), "log_std": ("float", -20.0, 20.0),
        "budget_distance": ("float", 0.0, 1e7), "relative_scale": ("scale",),
        "expert": ("choice", "informative_greedy", "apf", "privileged_routing"), "policy": ("choice", "entity", "mlp"),
        "entity_pooling": ("choice", "deepset", "attention"),
        "action_kind": ("choice", "accel", "velocity", "waypoint", "thrust_torque", "tracked_velocity"),
        "scenario": ("scenario",), "out": ("path",),
    },
}  # fmt: skip


def _toml(value) -> str:
    """``value`` as a TOML value (inline tables and arrays; nan and inf as TOML spells them)."""
    import json

    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_toml(v)}" for k, v in value.items()) + "}"
    raise TypeError(f"no TOML form for {value!r}")


def _within(bounds: tuple, value) -> bool:
    """Whether ``value`` is what ``bounds`` documents (an independent statement of the schema)."""
    from pathlib import Path

    kind = bounds[0]
    if kind == "int":
        return (
            type(value) is int
            and (bounds[1] is None or value >= bounds[1])
            and (bounds[2] is None or value <= bounds[2])
        )
    if kind == "float":
        open_low = bounds[1] == "open"
        low, high = bounds[2:] if open_low else bounds[1:]
        if not isinstance(value, float) or not math.isfinite(value):
            return False
        return (low is None or (value > low if open_low else value >= low)) and (high is None or value <= high)
    if kind == "scale":  # 0 (the workspace diagonal) or [1e-3, 1e7] m
        return isinstance(value, float) and (value == 0.0 or 1e-3 <= value <= 1e7)
    if kind == "choice":
        return value in bounds[1:]
    if kind == "bool":
        return type(value) is bool
    if kind == "path":
        return isinstance(value, Path)
    if kind == "file":  # a checkpoint: a zip file
        import zipfile

        return isinstance(value, Path) and value.is_file() and zipfile.is_zipfile(value)
    if kind == "scenario":
        return isinstance(value, str)
    return False


def _script(name: str):
    """``baselines.<name>``, the checkout's training script (its root appended to the import path,
    as tests/support/baseline_scripts.py does: the package itself stays the installed one)."""
    import importlib
    import sys
    from pathlib import Path

    root = str(Path(__file__).resolve().parents[2])
    if root not in sys.path:
        sys.path.append(root)
    return importlib.import_module(f"baselines.{name}")


def training_config(script: str, values: dict) -> str:
    """Each (key, value) of ``values`` alone in a config file of ``script`` (ppo, imitate), parsed
    as the script parses it: refused with exit status 2 and one line naming the key, or accepted
    with the value the documented bounds allow, unchanged (a traceback is a violation)."""
    import contextlib
    import io
    import tempfile
    from pathlib import Path

    module = _script(script)
    bounds = TRAINING_BOUNDS[script]
    outcomes = []
    with tempfile.TemporaryDirectory(prefix="uav-fuzz-config-") as folder:
        for key, value in values.items():
            try:
                text = f"{key} = {_toml(value)}\n"
            except TypeError:
                continue
            config = Path(folder) / "run.toml"
            config.write_text(text)
            err = io.StringIO()
            try:
                with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                    args = module.parse_args(["--config", str(config)])
            except SystemExit as exit_:
                lines = err.getvalue().strip().splitlines()
                if exit_.code != 2 or not lines or ": error: " not in lines[-1] or "Traceback" in err.getvalue():
                    raise Violation(f"{script} {text!r}: exit {exit_.code}, stderr {err.getvalue()[-500:]!r}") from None
                if key.split(".")[0] not in lines[-1] and f"--{key.replace('_', '-')}" not in lines[-1]:
                    raise Violation(f"{script} {text!r}: the error does not name {key}: {lines[-1]}") from None
                outcomes.append("refused")
                continue
            except BaseException as error:  # noqa: BLE001 - anything but parser.error is a traceback
                raise Violation(f"{script} {text!r}: {type(error).__name__}: {error}") from None
            if key == "parts":
                if not (isinstance(value, list) and value and all(isinstance(p, dict) for p in value)):
                    raise Violation(f"{script}: accepted parts = {value!r}")
            elif key not in bounds:
                raise Violation(f"{script}: accepted the unknown key {key!r}")
            else:
                accepted = getattr(args, key)
                if not _within(bounds[key], accepted):
                    raise Violation(f"{script}: accepted {key} = {value!r} as {accepted!r}")
                expected = (
                    float(value)
                    if bounds[key][0] in ("float", "scale")
                    else Path(value)
                    if bounds[key][0] in ("path", "file")
                    else value
                )
                if accepted != expected:
                    raise Violation(f"{script}: {key} = {value!r} became {accepted!r}")
            outcomes.append("accepted")
    return f"{outcomes.count('refused')} refused, {outcomes.count('accepted')} accepted"


# --- forged per-UAV knowledge tails (snapshot hardening) -------------------------------------


def _knowledge_world(mode: str, steps: int):
    """A generated 3-UAV world with per-UAV knowledge (`mode`: "local", or "range" with drops and
    latency), flown by the APF team for `steps` decisions."""
    spec = u.generate_scenario(num_uavs=3, num_targets=6, num_static_obstacles=3, seed=1).to_dict()
    spec["communication"] = (
        {"mode": "local"}
        if mode == "local"
        else {"mode": "range", "radius": 25.0, "drop_probability": 0.3, "latency_steps": 2}
    )
    world = u.World(u.Scenario.from_toml("", overrides=spec))
    world.reset(4)
    team = _core.ApfTeam(world.num_uavs, 0)
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        world.step(team.act(world))
    return world


def _check_knowledge_sound(world) -> None:
    """What an accepted per-UAV state must satisfy, read through the public accessors: each log
    discovers an object at most once and holds no more readings than the world counted, clocks
    hold no more than the logs, own beliefs are PMFs, the disagreement and counters finite."""
    readings = 0
    for j in range(world.num_uavs):
        records = world.records(j)
        found = [(kind, index) for kind, index, _ in records if kind != "measurement"]
        if len(found) != len(set(found)):
            raise Violation(f"uav_{j}'s log discovers an object twice")
        readings += sum(kind == "measurement" for kind, _, _ in records)
        for target in range(world.num_targets):
            belief = world.own_belief(j, target)
            _finite("own belief", belief)
            if abs(float(belief.sum()) - 1.0) > 1e-9 or belief.min() < 0:
                raise Violation(f"uav_{j}'s belief of target {target} is not a PMF")
    if readings != world.measurements:
        raise Violation(f"the logs hold {readings} readings, the world counted {world.measurements}")
    logs = [len(world.records(j)) for j in range(world.num_uavs)]
    for node in range(world.num_uavs):
        clock = world.vector_clock(node)
        if any(int(c) > n for c, n in zip(clock, logs)):
            raise Violation(f"node {node} holds records that were never taken: {clock} of {logs}")
    _finite("disagreement", world.disagreement())
    # At most one message each way per candidate link and step, a sync brings a record.
    stats = world.communication_stats()
    pairs = world.steps * world.num_uavs * (world.num_uavs - 1) // 2
    if (
        stats["messages"] % 2
        or stats["messages"] // 2 + stats["links_dropped"] > pairs
        or stats["syncs"] > stats["records_sent"]
    ):
        raise Violation(f"radio counters beyond what {world.steps} steps produce: {stats}")


def forged_knowledge_tail(mode: str, steps: int, edits: list, window: int) -> str:
    """A per-UAV world's snapshot whose knowledge tail (the payload's end: logs, clocks, messages
    in flight, links, counters) is edited (byte ``(position, value)`` pairs within the last
    ``window`` bytes; a negative value inserts ``-value - 1`` instead of overwriting) and resealed
    with a correct CRC: refused with the victim unchanged, or accepted as a sound state that
    steps on."""
    from snapshot_forgery import payload_of, reseal, split_totals

    world = _knowledge_world(mode, steps)
    genuine = world.snapshot()
    # The edits aim at the knowledge, which comes just before the episode totals.
    knowledge, totals = split_totals(world, payload_of(genuine))
    payload = bytearray(knowledge)
    for position, value in edits:
        at = len(payload) - 1 - position % min(window, len(payload))
        if value < 0:
            payload.insert(at, (-value - 1) % 256)
        else:
            payload[at] = value % 256
    forged = reseal(genuine, bytes(payload) + totals)
    victim = u.World(world.scenario)
    victim.reset(5)
    before = (_world_snapshot(victim), victim.snapshot())
    try:
        victim.restore(forged)
    except BaseException:
        if (_world_snapshot(victim), victim.snapshot()) != before:
            raise Violation("a refused restore changed the world") from None
        raise
    _check_knowledge_sound(victim)
    team = _core.ApfTeam(victim.num_uavs, 0)
    for _ in range(3):
        if victim.terminated or victim.truncated:
            break
        _step_checked(victim, team.act(victim))
        _check_knowledge_sound(victim)
    return "accepted"


# --- the look-ahead planner: hostile parameters and forged privileged tails -------------------


def _lookahead_batch(num_worlds: int = 2):
    """Two worlds of a small generated scenario (2 UAVs, 4 targets, 2 obstacles) whose episodes
    end after 25 steps, so that any rollout count or horizon the parameters allow ends soon."""
    generated = u.generate_scenario(
        num_uavs=2, num_targets=4, num_static_obstacles=2, workspace_size=(30.0, 30.0, 15.0), seed=3
    )
    batch = u.BatchWorld(u.load_scenario(generated, max_steps=25), num_worlds, seed=2, threads=1)
    batch.reset()
    return batch


def _act_checked(teams, batch, steps: int) -> None:
    """``steps`` batched decisions of ``teams``: finite actions in [-1, 1], stepped into ``batch``."""
    for _ in range(steps):
        actions = teams.act(batch)
        _finite("look-ahead actions", actions)
        if actions.shape != (batch.num_envs, batch.num_agents, 4) or np.abs(actions).max(initial=0) > 1:
            raise Violation(f"look-ahead actions of shape {actions.shape} outside [-1, 1]")
        batch.step(actions)


def grid_team_params(kind: str, field: str, value, steps: int) -> str:
    """Batched teams of ``kind`` (``lookahead`` or ``learned_switch``) with one hostile parameter
    (``field``: one of its params' fields, ``base.X`` one of the greedy's ``BaselineParams``,
    ``network.X`` one of the learned switch rule's ``SwitchNetwork`` fields, or an unknown one):
    refused with a ``ParameterError`` naming the field, or finite actions in [-1, 1] for ``steps``
    decisions."""
    head, dot, rest = field.partition(".")
    params: dict = {head: {rest: value}} if dot else {field: value}
    batch = _lookahead_batch()
    try:
        teams = _core.BatchTeams(kind, batch, params)
    except u.ParameterError as err:
        if field.rsplit(".", 1)[-1] not in str(err):
            raise Violation(f"the error for {field} = {value!r} does not name it: {err}") from None
        raise
    _act_checked(teams, batch, steps)
    return "planned"


def lookahead_params(field: str, value, steps: int) -> str:
    """The batched look-ahead with one hostile parameter (see `grid_team_params`)."""
    return grid_team_params("lookahead", field, value, steps)


def learned_switch_params(field: str, value, steps: int) -> str:
    """The batched learned switch rule with one hostile parameter (see `grid_team_params`)."""
    return grid_team_params("learned_switch", field, value, steps)


def _flag_count(tail: bytes) -> int | None:
    """The number of flags in ``tail`` if it is a list of booleans as postcard writes one (a
    LEB128 count, canonical or not, then that many 0/1 bytes); ``None`` otherwise."""
    count, shift = 0, 0
    for at, byte in enumerate(tail[:10]):
        count |= (byte & 0x7F) << shift
        shift += 7
        if byte < 0x80:
            flags = tail[at + 1 :]
            return count if len(flags) == count and set(flags) <= {0, 1} else None
    return None


def forged_lookahead_tail(privileged: bool, steps: int, edits: list, window: int) -> str:
    """A snapshot of batched look-ahead teams (privileged ones carry every team's flag as the
    snapshot's tail) after ``steps`` decisions, its payload's last ``window`` bytes edited
    (``(position, value)``; a negative value inserts ``-value - 1``, 256 removes the byte) and
    resealed with a correct CRC: refused with a documented error, or teams that plan on the batch
    with finite actions in [-1, 1] (a forged goal may still be refused at a decision, against
    the world)."""
    from snapshot_forgery import payload_of, reseal

    batch = _lookahead_batch()
    teams = _core.BatchTeams("lookahead", batch, {"rollouts": 1, "privileged": privileged})
    _act_checked(teams, batch, steps)
    genuine = teams.snapshot()
    payload = bytearray(payload_of(genuine))
    for position, value in edits:
        at = len(payload) - 1 - position % min(window, len(payload))
        if value == 256:
            del payload[at]
        elif value < 0:
            payload.insert(at, (-value - 1) % 256)
        else:
            payload[at] = value % 256
    # Where the state before the tail is untouched, the tail alone decides: accepted exactly
    # when it is nothing or one flag per team (`_flag_count`).
    state = payload_of(genuine)[: -(batch.num_envs + 1)] if privileged else payload_of(genuine)
    tail = bytes(payload[len(state) :]) if payload.startswith(state) else None
    sound = tail is not None and (not tail or _flag_count(tail) == batch.num_envs)
    try:
        restored = _core.BatchTeams.from_snapshot(reseal(genuine, bytes(payload)))
    except u.SnapshotError:
        if sound:
            raise Violation(f"a sound tail {tail.hex()} was refused") from None
        raise
    if tail is not None and not sound:
        raise Violation(f"the tail {tail.hex()} for {batch.num_envs} teams was accepted")
    _act_checked(restored, batch, 3)
    return "accepted"
