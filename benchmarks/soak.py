"""Soak run (issue 11; not a test): N worlds x M steps in every action kind and both dynamics
modes, with random and APF actions, checking after every step that observations and rewards are
finite and inside their spaces, and every few steps that each sampled world's beliefs are PMFs and
its entropies finite; prints agent-steps, minutes and the process RSS at start and end.

    nice .venv/bin/python benchmarks/soak.py                      # the docs' run (>= 1e7 agent-steps)
    nice .venv/bin/python benchmarks/soak.py --worlds 8 --steps 200   # a quick look

The scenario is procedural (``generate_scenario(num_uavs=4, seed=i)``: 10 targets, 20 static and
4 moving obstacles); kinematic runs use ``physics_dt = decision_period`` (one sub-step), full runs
the default 0.005 s (20 sub-steps). Random actions are uniform in [-1, 1]^4 (most UAVs crash, so
worlds auto-reset often: resets are soaked too); APF actions come from ``BatchApf`` in the same
call pattern as ``BatchApfPolicy`` (not for thrust_torque, which the planner does not drive).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import uav_info_env as u
from uav_info_env._core import BatchApf, observation_layout
from uav_info_env.envs.vector import BatchEnv
from uav_info_env.cli import HelpFormatter

COMBOS = [
    ("kinematic", "accel"),
    ("kinematic", "velocity"),
    ("kinematic", "waypoint"),
    ("full", "accel"),
    ("full", "velocity"),
    ("full", "waypoint"),
    ("full", "thrust_torque"),
]


def rss_mb() -> float:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def scenario(dynamics: str, command: str, seed: int) -> u.Scenario:
    spec = u.generate_scenario(num_uavs=4, seed=seed).to_dict()
    for uav in spec["uavs"]:
        uav["dynamics"] = dynamics
        uav["command"] = command
    if dynamics == "kinematic":
        spec["physics_dt"] = spec["decision_period"]
    return u.Scenario.from_toml("", overrides=spec)


def check_world_beliefs(world: u.World) -> None:
    for t in range(world.num_targets):
        p = world.belief(t)
        assert np.all(np.isfinite(p)) and np.all(p >= 0) and abs(p.sum() - 1) < 1e-9, (t, p.sum())
    assert np.all(np.isfinite(world.entropies())) and np.all(world.entropies() >= -1e-12)


def soak(dynamics: str, command: str, policy: str, worlds: int, steps: int, seed: int) -> int:
    env = BatchEnv(scenario(dynamics, command, seed), worlds, seed=seed)
    layout = observation_layout(env.scenario)
    low = np.array([f[3] for f in layout for _ in range(f[2] - f[1])], dtype=np.float32)
    high = np.array([f[4] for f in layout for _ in range(f[2] - f[1])], dtype=np.float32)
    env.reset(seed)
    planners = BatchApf(env.batch) if policy == "apf" else None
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--worlds", type=int, default=64, help="worlds")
    parser.add_argument("--steps", type=int, default=11000,
                        help="steps of a kinematic random run; full random runs take 1/8 of it, APF runs 1/16 of those "
                        "(1/16 and 1/128): the planner costs far more per step than the world")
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
            print(f"{dynamics:9s} {command:13s} {policy:6s} {n:>11,d} agent-steps "
                  f"{time.perf_counter() - t0:7.1f} s  RSS {rss_mb():7.1f} MB", flush=True)
    minutes = (time.perf_counter() - start) / 60
    print(f"total {total:,d} agent-steps in {minutes:.1f} min; RSS start {start_rss:.1f} MB, end {rss_mb():.1f} MB; "
          "every check passed (finite, in bounds, PMFs)")


if __name__ == "__main__":
    main()
