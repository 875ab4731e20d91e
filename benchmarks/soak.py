"""Soak run (not a test), in two parts through the public API.

The sweep: N worlds x M steps in every action kind and both dynamics modes, with random and APF
actions, checking after every step that observations and rewards are finite and inside their
spaces, and every few steps that each sampled world's beliefs are PMFs and its entropies finite.

The mix (``--minutes``): rounds, until the time is up, that each take a random action kind
(tracked_velocity included), dynamics mode, radio (central, range links with or without drops
and latency, local) and distance budget (none, 30 m or 100 m per UAV) and interleave, at random, batch steps (random or APF actions), snapshots replayed
(restored, stepped again with the same actions: bit-identical), restores of a snapshot of another
scenario (every size switched, the next step equal to the source's), pickles of the batch, of a
World and of a ParallelEnv (equal after the round trip), seeded and unseeded resets and command
kind changes; a refused call is counted as a failure. Prints agent-steps, counts of each event,
minutes and the process RSS at start, highest and end.

    nice -n 10 .venv/bin/python -W error::DeprecationWarning benchmarks/soak.py --minutes 10   # the docs' run
    nice -n 10 .venv/bin/python benchmarks/soak.py --worlds 8 --steps 200 --minutes 1   # a quick look

The scenario is procedural (``generate_scenario(num_uavs=4, seed=i)``: 10 targets, 20 static and
4 moving obstacles); kinematic runs use ``physics_dt = decision_period`` (one sub-step), full runs
the default 0.005 s (20 sub-steps). Random actions are uniform in [-1, 1]^4 (most UAVs crash, so
worlds auto-reset often: resets are soaked too); APF actions come from ``BatchTeams("apf", ...)`` in the same
call pattern as ``BatchAPFPolicy`` (not for thrust_torque, which the planner does not drive).
"""

from __future__ import annotations

import argparse
import collections
import pickle
import time

import numpy as np

import uav_info_env as u
from uav_info_env._core import BatchTeams, observation_layout
from uav_info_env.cli import HelpFormatter
from uav_info_env.envs.vector import UavBatchEnv

# (dynamics, action kind): the four command kinds, and tracked_velocity (the velocity-tracking
# action head over accel commands).
COMBOS = [
    ("kinematic", "accel"),
    ("kinematic", "velocity"),
    ("kinematic", "waypoint"),
    ("kinematic", "tracked_velocity"),
    ("full", "accel"),
    ("full", "velocity"),
    ("full", "waypoint"),
    ("full", "tracked_velocity"),
    ("full", "thrust_torque"),
]

# The mix's radio settings: the default, range links (with drops and latency) and none.
RADIOS = {
    "central": {"mode": "central"},
    "range": {"mode": "range", "radius": 20.0},
    "range with drops and latency": {"mode": "range", "radius": 20.0, "drop_probability": 0.3, "latency_steps": 3},
    "local": {"mode": "local"},
}


def rss_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def scenario(dynamics: str, kind: str, seed: int, radio: str = "central", budget: float = 0.0) -> u.Scenario:
    """The procedural scenario in `dynamics` and action `kind`, with the radio of `RADIOS` and a
    distance budget per UAV (m; 0: none)."""
    spec = u.generate_scenario(num_uavs=4, seed=seed).to_dict()
    for uav in spec["uavs"]:
        uav["dynamics"] = dynamics
        uav["command"] = "accel" if kind == "tracked_velocity" else kind
        uav["action"] = "tracked_velocity" if kind == "tracked_velocity" else "command"
    if dynamics == "kinematic":
        spec["physics_dt"] = spec["decision_period"]
    spec["communication"] = RADIOS[radio]
    spec["budget"] = {"distance": budget}
    return u.Scenario.from_toml("", overrides=spec)


def check_world_beliefs(world: u.World) -> None:
    for t in range(world.num_targets):
        p = world.belief(t)
        assert np.all(np.isfinite(p)) and np.all(p >= 0) and abs(p.sum() - 1) < 1e-9, (t, p.sum())
    assert np.all(np.isfinite(world.entropies())) and np.all(world.entropies() >= -1e-12)


def soak(dynamics: str, command: str, policy: str, worlds: int, steps: int, seed: int) -> int:
    env = UavBatchEnv(scenario(dynamics, command, seed), worlds, seed=seed)
    layout = observation_layout(env.scenario)
    low = np.array([f[3] for f in layout for _ in range(f[2] - f[1])], dtype=np.float32)
    high = np.array([f[4] for f in layout for _ in range(f[2] - f[1])], dtype=np.float32)
    env.reset(seed)
    planners = BatchTeams("apf", env.batch) if policy == "apf" else None
    rng = np.random.default_rng(seed)
    for step in range(steps):
        if planners is None:
            actions = rng.uniform(-1.0, 1.0, (worlds, env.num_agents, 4))
        else:
            actions = planners.act(env.batch)
            assert np.all(np.isfinite(actions)) and np.all(np.abs(actions) <= 1.0 + 1e-9)
        observations, rewards, *_ = env.step(actions)
        assert np.all(np.isfinite(observations)) and np.all(np.isfinite(rewards)), (dynamics, command, step)
        assert np.all(observations >= low) and np.all(observations <= high), (dynamics, command, step)
        if step % 100 == 0:
            assert np.all(np.isfinite(env.batch.total_entropy()))
    # The beliefs themselves: a World of the same scenario driven the same way for a while.
    world = u.World(env.scenario)
    world.reset(seed)
    for _ in range(min(steps, 300)):
        if world.terminated or world.truncated:
            world.reset(seed + 1)
        world.step(rng.uniform(-1.0, 1.0, (world.num_uavs, 4)))
        check_world_beliefs(world)
    return worlds * steps * env.num_agents


def peak_rss_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def checked(batch: u.BatchWorld, outputs) -> None:
    observations, rewards, *_ = outputs
    assert np.all(np.isfinite(observations)) and np.all(np.isfinite(rewards))
    assert np.all(np.isfinite(batch.state()))


def mixed_round(rng: np.random.Generator, worlds: int, steps: int, counts: collections.Counter) -> int:
    """One round of the mix (see the module doc); returns its agent-steps."""
    dynamics, command = COMBOS[rng.integers(len(COMBOS))]
    radio = list(RADIOS)[rng.integers(len(RADIOS))]
    budget = float(rng.choice([0.0, 30.0, 100.0]))
    seed = int(rng.integers(2**63))
    batch = u.BatchWorld(
        scenario(dynamics, command, seed % 1000, radio, budget),
        worlds,
        seed=seed,
        autoreset_mode=("next_step", "same_step")[rng.integers(2)],
    )
    other_radio = list(RADIOS)[rng.integers(len(RADIOS))]
    other = u.BatchWorld(
        scenario(*COMBOS[rng.integers(len(COMBOS))], seed % 1000 + 1, other_radio), int(rng.integers(1, 4))
    )
    planners = None if command == "thrust_torque" else BatchTeams("apf", batch)
    agent_steps = 0

    def actions() -> np.ndarray:
        if planners is not None and rng.random() < 0.3:
            a = planners.act(batch)
            assert np.all(np.isfinite(a)) and np.all(np.abs(a) <= 1.0 + 1e-9)
            return a
        return rng.uniform(-1.0, 1.0, (batch.num_envs, batch.num_agents, 4))

    for _ in range(steps):
        event = rng.random()
        if event < 0.04:
            data = batch.snapshot()
            replay = [actions() for _ in range(3)]
            first = [tuple(o.copy() for o in batch.step(a)) for a in replay]
            batch.restore(data)
            again = [tuple(o.copy() for o in batch.step(a)) for a in replay]
            assert all(np.array_equal(x, y) for a, b in zip(first, again) for x, y in zip(a, b)), "replay differs"
            agent_steps += 6 * batch.num_envs * batch.num_agents
            counts["snapshot replays"] += 1
        elif event < 0.06:
            # Restore across scenarios, then back to a batch of this round's scenario.
            saved = batch.snapshot()
            batch.restore(other.snapshot())
            assert batch.observations.shape == other.observations.shape
            assert np.array_equal(batch.state(), other.state())
            probe = np.zeros((other.num_envs, other.num_agents, 4))
            assert all(np.array_equal(x, y) for x, y in zip(batch.step(probe), other.step(probe)))
            other.restore(saved)
            batch, other = other, batch
            planners = None if command == "thrust_torque" else BatchTeams("apf", batch)
            counts["restores across scenarios"] += 1
        elif event < 0.07:
            copy_ = pickle.loads(pickle.dumps(batch))
            assert copy_.snapshot() == batch.snapshot()
            assert np.array_equal(copy_.observations, batch.observations)
            assert np.array_equal(copy_.rewards, batch.rewards)
            world = u.World(batch.scenario)
            world.reset(int(rng.integers(2**32)))
            world.step(np.zeros((world.num_uavs, 4)))
            env = u.parallel_env(batch.scenario)
            env.reset(seed=int(rng.integers(2**32)))
            assert pickle.loads(pickle.dumps(env)).world.snapshot() == env.world.snapshot()
            assert pickle.loads(pickle.dumps(world)).snapshot() == world.snapshot()
            counts["pickles"] += 1
        elif event < 0.08:
            batch.reset(int(rng.integers(2**63)) if rng.random() < 0.5 else None)
            counts["resets"] += 1
        elif event < 0.085:
            world = u.World(batch.scenario)
            world.reset(int(rng.integers(2**32)))
            # thrust_torque needs full dynamics and the command head (tracked_velocity refuses it).
            torque = dynamics == "full" and command != "tracked_velocity"
            kinds = ["accel", "velocity", "waypoint"] + (["thrust_torque"] if torque else [])
            for j in range(world.num_uavs):
                world.set_command_kind(j, kinds[rng.integers(len(kinds))])
            for _ in range(20):
                if world.terminated or world.truncated:
                    break
                out = world.step(rng.uniform(-1.0, 1.0, (world.num_uavs, 4)))
                assert np.all(np.isfinite(out["rewards"])) and np.all(np.isfinite(world.observe()))
            check_world_beliefs(world)
            counts["command kind changes"] += 1
        else:
            checked(batch, batch.step(actions()))
            agent_steps += batch.num_envs * batch.num_agents
            counts["steps"] += 1
    assert np.all(np.isfinite(batch.total_entropy()))
    counts[f"rounds {dynamics}/{command}"] += 1
    counts[f"rounds with radio {radio}"] += 1
    counts[f"rounds with budget {budget:g} m"] += 1
    return agent_steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--worlds", type=int, default=64, help="worlds")
    parser.add_argument(
        "--steps",
        type=int,
        default=11000,
        help="steps of a kinematic random run; full random runs take 1/8 of it, APF runs 1/16 of those "
        "(1/16 and 1/128): the planner costs far more per step than the world",
    )
    parser.add_argument("--minutes", type=float, default=9.0, help="minutes of the mix after the sweep")
    parser.add_argument("--mix-worlds", type=int, default=16, help="worlds of each round of the mix")
    args = parser.parse_args()
    start_rss, start = rss_mb(), time.perf_counter()
    total = 0
    for dynamics, command in COMBOS:
        # The APF planner drives accel, velocity and waypoint commands, not raw thrust/torque.
        for policy in ("random",) if command == "thrust_torque" else ("random", "apf"):
            share = (1 if dynamics == "kinematic" else 8) * (16 if policy == "apf" else 1)
            steps = max(1, args.steps // share)
            t0 = time.perf_counter()
            n = soak(dynamics, command, policy, args.worlds, steps, seed=len(policy) + total % 97)
            total += n
            print(
                f"{dynamics:9s} {command:13s} {policy:6s} {n:>11,d} agent-steps "
                f"{time.perf_counter() - t0:7.1f} s  RSS {rss_mb():7.1f} MB",
                flush=True,
            )
    sweep_minutes = (time.perf_counter() - start) / 60
    print(
        f"sweep: {total:,d} agent-steps in {sweep_minutes:.1f} min; every check passed (finite, in bounds, PMFs)",
        flush=True,
    )
    rng = np.random.default_rng(2026)
    counts: collections.Counter = collections.Counter()
    mixed, mix_start = 0, time.perf_counter()
    while time.perf_counter() - mix_start < args.minutes * 60:
        mixed += mixed_round(rng, args.mix_worlds, 400, counts)
    print(
        f"mix: {mixed:,d} agent-steps in {(time.perf_counter() - mix_start) / 60:.1f} min; "
        + ", ".join(f"{n:,d} {name}" for name, n in sorted(counts.items())),
        flush=True,
    )
    minutes = (time.perf_counter() - start) / 60
    print(
        f"total {total + mixed:,d} agent-steps in {minutes:.1f} min; RSS start {start_rss:.1f} MB, "
        f"highest {peak_rss_mb():.1f} MB, end {rss_mb():.1f} MB; every check passed"
    )


if __name__ == "__main__":
    main()
