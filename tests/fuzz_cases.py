"""The fuzz suite's cases, run inside the worker subprocess of tests/fuzz_support.py.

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
    from uav_info_env.envs.vector import BatchEnv

    env = BatchEnv(u.Scenario.builtin("paper_single"), 3, seed=1, threads=2)
    env.reset(1)
    shape = (3, env.num_agents, 4 + shape_delta) if shape_delta >= 0 else (3, 4)
    before = (env.batch.observations.tobytes(), env.batch.steps().tobytes(), env.batch.configurations().tobytes())
    try:
        observations, rewards, *_ = env.step(_action_value(kind, shape, fill, layout))
    except BaseException:
        after = (env.batch.observations.tobytes(), env.batch.steps().tobytes(), env.batch.configurations().tobytes())
        if after != before:
            raise Violation("BatchEnv.step raised but changed the batch") from None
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


def quadrotor(params: dict, limits: dict | None, physics_dt: float, mode: str, command_kind: str,
              command: list, duration: float, record: bool) -> str:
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


def world_flight(dynamics: str, command: str, airframe: dict, action: list, steps: int,
                 head: str = "command", budget: float = 0.0) -> str:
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

    batch = BatchWorld(u.Scenario.builtin("paper_single"), num_worlds, seed, autoreset_mode,
                       threads, episode_ends_with)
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
    actions_of = lambda obj: np.full((*obj.observations.shape[:2], 4), 0.3) if kind == "batch" else np.full((obj.num_uavs, 4), 0.3)  # noqa: E731
    make = (lambda name, n: u.BatchWorld(_scenario(name), n)) if kind == "batch" else (lambda name, n: u.World(_scenario(name)))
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
    from uav_info_env.envs.gym_env import InfoSearchEnv
    from uav_info_env.envs.vector import UavVectorEnv

    if front_end == "gym":
        env = InfoSearchEnv("paper_heterogeneous")
        action, good = np.zeros(4), np.full(4, 0.1, np.float32)
    else:
        env = UavVectorEnv("paper_heterogeneous", num_envs=2)
        action, good = np.zeros((2, 4)), np.full((2, 4), 0.1)
    env.reset(seed=1)
    env.step(good)
    action.flat[index % action.size] = fill
    twin = copy.deepcopy(env)
    planners = lambda: (env._other_policy._team if front_end == "gym" else env.other_actions.planners._planners).snapshot()  # noqa: E731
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
    from uav_info_env.envs.gym_env import InfoSearchEnv

    env = u.parallel_env("paper_single") if front_end == "parallel" else InfoSearchEnv("paper_single")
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


# --- forged per-UAV knowledge tails (snapshot hardening) -------------------------------------


def _knowledge_world(mode: str, steps: int):
    """A generated 3-UAV world with per-UAV knowledge (`mode`: "local", or "range" with drops and
    latency), flown by the APF team for `steps` decisions."""
    spec = u.generate_scenario(num_uavs=3, num_targets=6, num_static_obstacles=3, seed=1).to_dict()
    spec["communication"] = {"mode": "local"} if mode == "local" else {
        "mode": "range", "radius": 25.0, "drop_probability": 0.3, "latency_steps": 2}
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
    if stats["messages"] % 2 or stats["messages"] // 2 + stats["links_dropped"] > pairs or stats["syncs"] > stats["records_sent"]:
        raise Violation(f"radio counters beyond what {world.steps} steps produce: {stats}")


def forged_knowledge_tail(mode: str, steps: int, edits: list, window: int) -> str:
    """A per-UAV world's snapshot whose knowledge tail (the payload's end: logs, clocks, messages
    in flight, links, counters) is edited (byte ``(position, value)`` pairs within the last
    ``window`` bytes; a negative value inserts ``-value - 1`` instead of overwriting) and resealed
    with a correct CRC: refused with the victim unchanged, or accepted as a sound state that
    steps on."""
    from snapshot_forgery import payload_of, reseal

    world = _knowledge_world(mode, steps)
    genuine = world.snapshot()
    payload = bytearray(payload_of(genuine))
    for position, value in edits:
        at = len(payload) - 1 - position % min(window, len(payload))
        if value < 0:
            payload.insert(at, (-value - 1) % 256)
        else:
            payload[at] = value % 256
    forged = reseal(genuine, bytes(payload))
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
