"""Env-steps/s through ``ParallelEnv.step`` with 4 UAVs and random actions, against mpe2's
``simple_spread_v3`` (N=3, continuous actions) measured in the same run.

    .venv/bin/python benchmarks/env_speed.py               # 5 s per measurement
    .venv/bin/python benchmarks/env_speed.py --seconds 10
    .venv/bin/python benchmarks/env_speed.py --scenario paper_heterogeneous
    .venv/bin/python benchmarks/env_speed.py --split --scenario paper_heterogeneous

``--split`` times, on the same worlds and actions, ``ParallelEnv.step`` against its two engine
calls alone (``World.step_agents``, which checks the action dict, steps and returns the per-agent
numbers, and ``World.observe``) and the bare ``World.step``: what is left is the Python around
one step.

The UAV scenario is procedural by default (``generate_scenario(num_uavs=4, seed=0)``: 10 targets,
20 static and 4 moving obstacles, 100 × 100 × 30 m; decision period 0.1 s, 20 physics sub-steps),
or the built-in ``--scenario``. Random
actions crash UAVs, so episodes are short: resets are counted inside the timed loop as a training
loop would pay them. Actions are drawn up front (as a policy's batch would be) so the figure is
the env's cost, not the sampler's. mpe2 runs in the peers' virtualenv (``.venv-peers`` at the
repository root, or ``$UAV_PEERS_VENV``, as for ``benchmarks/speed.py``; override with
``--peers-python``) through ``benchmarks/peers.py``'s own measurement.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import uav_info_env as uie
from uav_info_env.cli import HelpFormatter

HERE = Path(__file__).resolve().parent
DEFAULT_PEERS_PYTHON = Path(os.environ.get("UAV_PEERS_VENV", HERE.parent / ".venv-peers")) / "bin" / "python"


def measure_uav_env(dynamics: str, seconds: float, scale: float = 1.0, scenario: str | None = None) -> dict:
    env = uie.parallel_env(scenario or uie.generate_scenario(num_uavs=4, seed=0), dynamics=dynamics)
    r = len(env.possible_agents)
    rng = np.random.default_rng(0)
    pool = (scale * rng.uniform(-1.0, 1.0, size=(4096, 4))).astype(np.float32)
    env.reset(seed=0)
    steps, resets, k, live = 0, 0, 0, 0

    def step() -> None:
        nonlocal resets, k, live
        if not env.agents:
            env.reset()
            resets += 1
        live += len(env.agents)
        env.step({agent: pool[(k + i) & 4095] for i, agent in enumerate(env.agents)})
        k += 7

    for _ in range(50):
        step()
    live = 0
    start = time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        for _ in range(20):
            step()
        steps += 20
    return {
        "name": f"uav_info_env info_search_v0 ({scenario or 'generated'}, {r} UAVs, {dynamics}"
        + (f", actions x{scale:g})" if scale != 1.0 else ")"),
        "env_steps_per_s": steps / elapsed,
        "agent_steps_per_s": r * steps / elapsed,
        "episodes": resets,
        # Random actions crash UAVs: how many were still flying, on average, per step.
        "mean_live_uavs": live / max(steps, 1),
    }


def split(dynamics: str, scenario: str | None, steps: int = 3000, repeats: int = 5) -> None:
    """Prints the ParallelEnv step against its engine calls and the bare World.step (best of
    ``repeats`` runs of ``steps`` steps each; only the calls themselves are timed)."""
    env = uie.parallel_env(scenario or uie.generate_scenario(num_uavs=4, seed=0), dynamics=dynamics)
    world = uie.World(env.scenario)
    pool = np.random.default_rng(0).uniform(-1.0, 1.0, size=(4096, 4)).astype(np.float32)
    names, clock = env.possible_agents, time.perf_counter

    def parallel() -> float:
        env.reset(seed=0)
        spent, k = 0.0, 0
        for _ in range(steps):
            if not env.agents:
                env.reset()
            actions = {a: pool[(k + i) & 4095] for i, a in enumerate(env.agents)}
            start = clock()
            env.step(actions)
            spent += clock() - start
            k += 7
        return spent

    def engine_calls() -> float:
        world.reset(0)
        spent, k, live = 0.0, 0, list(names)
        for _ in range(steps):
            if world.terminated or world.truncated or not live:
                world.reset(k)
                live = list(names)
            actions = {a: pool[(k + i) & 4095] for i, a in enumerate(live)}
            start = clock()
            out = world.step_agents(actions, True)
            world.observe()
            spent += clock() - start
            k += 7
            live = [a for j, a in enumerate(names) if a in live and not out[2][j]]
        return spent

    def bare() -> float:
        world.reset(0)
        spent, k = 0.0, 0
        for _ in range(steps):
            if world.terminated or world.truncated:
                world.reset(k)
            actions = pool[np.arange(k, k + world.num_uavs) & 4095]
            start = clock()
            world.step(actions)
            spent += clock() - start
            k += 7
        return spent

    env_us, calls_us, bare_us = (1e6 * min(f() for _ in range(repeats)) / steps for f in (parallel, engine_calls, bare))
    print(
        f"{scenario or 'generated 4-UAV'}, {dynamics}: ParallelEnv.step {env_us:.1f} µs = engine calls "
        f"{calls_us:.1f} µs + Python {env_us - calls_us:.1f} µs ({(env_us - calls_us) / calls_us:.2f}× the "
        f"calls); bare World.step {bare_us:.1f} µs"
    )


def measure_mpe2(peers_python: Path, seconds: float) -> dict:
    code = (
        "import json, sys; sys.path.insert(0, sys.argv[1]); import peers; "
        "print(json.dumps(peers.mpe2_simple_spread(float(sys.argv[2]))))"
    )
    try:
        done = subprocess.run(
            [str(peers_python), "-c", code, str(HERE), str(seconds)],
            capture_output=True, text=True, check=True, timeout=120 + 4 * seconds,
        )  # fmt: skip
    except (OSError, subprocess.SubprocessError) as exc:
        return {"name": "mpe2 simple_spread_v3 (N=3, continuous)", "error": str(exc)}
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--seconds", type=float, default=5.0, help="timed wall time per env")
    parser.add_argument(
        "--peers-python", type=Path, default=DEFAULT_PEERS_PYTHON, help="python of the peers' virtualenv (mpe2)"
    )
    parser.add_argument("--scenario", default=None, help="a built-in scenario (default: the generated 4-UAV one)")
    parser.add_argument("--split", action="store_true", help="time the Python around one step instead")
    args = parser.parse_args(argv)
    if args.split:
        for dynamics in ("kinematic", "full"):
            split(dynamics, args.scenario)
        return

    mpe = measure_mpe2(args.peers_python, args.seconds)
    # Random actions crash UAVs within seconds, so fewer than 4 fly on average (printed); the
    # per-step cost is dominated by the world, not by the number of live agents.
    results = [measure_uav_env(dynamics, args.seconds, scenario=args.scenario) for dynamics in ("full", "kinematic")]
    results.append(mpe)
    reference = mpe.get("env_steps_per_s")
    for r in results:
        line = f"{r['name']:<58} "
        if "error" in r:
            line += f"error: {r['error']}"
        else:
            line += f"{r['env_steps_per_s']:>10,.0f} env-steps/s"
            if reference and r is not mpe:
                line += f"   {r['env_steps_per_s'] / reference:5.1f}× mpe2"
            if "mean_live_uavs" in r:
                line += f"   ({r['mean_live_uavs']:.1f} UAVs flying on average)"
        print(line)
    print(json.dumps(results))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
