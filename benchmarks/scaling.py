"""How the batch engine's throughput scales with the batch and with the team, and its memory.

    .venv/bin/python benchmarks/scaling.py [--seconds 2] [--envs 1,4,16,64,256,1024,4096]
                                           [--uavs 1,2,4,8,16,32,64] [--uav-envs 64]
                                           [--pair 64,1024] [--rounds 12] [--pair-steps 100]

Three tables, both models (kinematic: eq. (2), one sub-step per 0.1 s decision; full: eq. (1) +
controller at 200 Hz, 20 sub-steps):

- **batch size**: the reference generated world (4 UAVs, 10 targets, 20 fixed + 4 moving
  obstacles, as in ``speed.py``) in batches of 1 to 4,096 worlds on every core;
- **team size**: ``--uav-envs`` worlds of ``generate_scenario(num_uavs=k)`` (the same 10 targets
  and obstacles in the same 100 m workspace) for k = 1 to 64 UAVs;
- **small against large batch, interleaved**: the two ``--pair`` batches of the reference world
  are built side by side and stepped in alternate blocks of equal agent-steps (``--pair-steps``
  steps of the large batch, as many agent-steps of the small one), ``--rounds`` times. Each round
  gives one ratio large / small, measured seconds apart, so a change of the machine's load
  between the rows of the first table does not pass for an effect of the batch size; the table
  gives each batch's median and the median ratio with its range.

Each row: agent-steps/s (UAV decision steps per wall-second, auto-resets included) and the
memory a world takes: the growth of a fresh process's resident memory when the batch is built and
reset, divided by its worlds (the batch's output buffers included; read from ``/proc/self/statm``,
Linux; at one world it includes the batch's fixed cost). Rows run one after another in one process; compare ratios
within a run, as the machine may be shared.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from speed import fmt, reference_scenario, timed  # noqa: E402

from baselines.script_options import MAX_WORLDS, Float, Int  # noqa: E402

MAX_UAVS = 64  # the team-size table's top; the generator places more, slowly


class Counts:
    """A comma-separated list of integers, each in ``[low, high]`` (argparse's type)."""

    def __init__(self, low: int, high: int) -> None:
        self.item = Int(low, high)
        self.__name__ = "comma-separated integers"

    def __call__(self, text: str) -> list[int]:
        values = [self.item(part.strip()) for part in text.split(",") if part.strip()]
        if not values:
            raise argparse.ArgumentTypeError(f"expected at least one integer, got {text!r}")
        return values


def team_scenario(dynamics: str, num_uavs: int):
    from uav_info_env import Scenario, generate_scenario

    spec = generate_scenario(num_uavs=num_uavs).to_dict()
    for uav in spec["uavs"]:
        uav["dynamics"] = dynamics
    if dynamics == "kinematic":
        spec["physics_dt"] = spec["decision_period"]
    return Scenario.from_toml("", overrides=spec)


MEMORY_PROBE = """
import gc, os, sys
from uav_info_env import Scenario, _core
page = os.sysconf("SC_PAGE_SIZE")
def resident():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * page
scenario = Scenario.from_toml(sys.stdin.read())
n = int(sys.argv[1])
_core.BatchWorld(scenario, 1, seed=0).reset(0)  # the pool's threads and the libraries' first use
gc.collect()
before = resident()
batch = _core.BatchWorld(scenario, n, seed=0)
batch.reset(0)
print(resident() - before)
"""


def memory_per_world(scenario, num_envs: int) -> float:
    """Bytes per world: the growth of a fresh process's resident memory when a batch of
    `num_envs` worlds is built and reset, over `num_envs` (a fresh process, so that memory freed
    by an earlier batch is not reused)."""
    out = subprocess.run(
        [sys.executable, "-c", MEMORY_PROBE, str(num_envs)],
        input=scenario.to_toml(),
        capture_output=True,
        text=True,
        check=True,
    )
    return int(out.stdout.strip().splitlines()[-1]) / num_envs


def reset_batch(scenario, num_envs: int):
    """A reset batch of `num_envs` worlds of `scenario` and its actions: small seeded
    accelerations, fixed for the run."""
    from uav_info_env import _core

    batch = _core.BatchWorld(scenario, num_envs, seed=0)
    batch.reset(0)
    return batch, np.random.default_rng(0).uniform(-0.05, 0.05, (num_envs, batch.num_agents, 4))


def throughput(scenario, num_envs: int, seconds: float) -> float:
    """Agent-steps per wall-second of a batch of `num_envs` worlds of `scenario`."""
    batch, actions = reset_batch(scenario, num_envs)
    steps, elapsed = timed(lambda: batch.step(actions), seconds)
    return num_envs * batch.num_agents * steps / elapsed


def interleaved(scenario, sizes: tuple[int, int], rounds: int, large_steps: int) -> tuple[float, float, list[float]]:
    """Median agent-steps/s of a small and a large batch of `scenario` stepped in alternate
    blocks of equal agent-steps, and the ratio large / small of each round."""
    small, large = sizes
    batches = [reset_batch(scenario, n) for n in sizes]
    steps = (large_steps * large // small, large_steps)
    agents = batches[0][0].num_agents
    rates: tuple[list[float], list[float]] = ([], [])
    for _ in range(rounds):
        for (batch, actions), n, count, out in zip(batches, sizes, steps, rates):
            start = time.perf_counter()
            for _ in range(count):
                batch.step(actions)
            out.append(n * agents * count / (time.perf_counter() - start))
    ratios = [b / a for a, b in zip(*rates)]
    return float(np.median(rates[0])), float(np.median(rates[1])), ratios


def main() -> None:
    from uav_info_env.cli import HelpFormatter

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument(
        "--seconds", type=Float(0.0, 3600.0, open_low=True), default=2.0, help="timed wall time per row"
    )
    parser.add_argument(
        "--envs", type=Counts(1, MAX_WORLDS), default="1,4,16,64,256,1024,4096", help="batch sizes (comma-separated)"
    )
    parser.add_argument(
        "--uavs", type=Counts(1, MAX_UAVS), default="1,2,4,8,16,32,64", help="UAVs per world (comma-separated)"
    )
    parser.add_argument(
        "--uav-envs", type=Int(1, MAX_WORLDS), default=64, help="worlds per batch in the team-size table"
    )
    parser.add_argument(
        "--pair", type=Counts(1, MAX_WORLDS), default="64,1024",
        help="the small and the large batch of the interleaved table (two comma-separated sizes, small first)",
    )  # fmt: skip
    parser.add_argument("--rounds", type=Int(1, 1000), default=12, help="rounds of the interleaved table")
    parser.add_argument(
        "--pair-steps",
        type=Int(1, 100_000),
        default=100,
        help="steps of the large batch per round of the interleaved table",
    )
    args = parser.parse_args()
    envs, uavs = args.envs, args.uavs
    if len(args.pair) != 2 or args.pair[0] >= args.pair[1]:
        parser.error(f"--pair: expected two sizes, the smaller first, got {args.pair}")

    load = os.getloadavg()[0]
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {load:.2f} at the start"
    )
    print("\nBatch size (reference world, 4 UAVs):\n")
    print("| worlds | kinematic agent-steps/s | full agent-steps/s | memory per world |")
    print("| ---: | ---: | ---: | ---: |")
    for n in envs:
        kinematic = throughput(reference_scenario("kinematic"), n, args.seconds)
        full = throughput(reference_scenario("full"), n, args.seconds)
        memory = memory_per_world(reference_scenario("full"), n)
        print(f"| {n:,} | {fmt(kinematic)} | {fmt(full)} | {memory / 1024:,.0f} KiB |", flush=True)

    print(f"\nTeam size ({args.uav_envs} worlds, 10 targets, 20 + 4 obstacles):\n")
    print("| UAVs per world | kinematic agent-steps/s | full agent-steps/s | memory per world |")
    print("| ---: | ---: | ---: | ---: |")
    for k in uavs:
        kinematic = throughput(team_scenario("kinematic", k), args.uav_envs, args.seconds)
        full = throughput(team_scenario("full", k), args.uav_envs, args.seconds)
        memory = memory_per_world(team_scenario("full", k), args.uav_envs)
        print(f"| {k} | {fmt(kinematic)} | {fmt(full)} | {memory / 1024:,.0f} KiB |", flush=True)
    small, large = args.pair
    print(f"\n{small:,} against {large:,} worlds, interleaved ({args.rounds} rounds, reference world):\n")
    print(f"| model | {small:,} worlds | {large:,} worlds | {large:,} / {small:,} per round: median (range) |")
    print("| --- | ---: | ---: | ---: |")
    for dynamics in ("kinematic", "full"):
        low, high, ratios = interleaved(reference_scenario(dynamics), args.pair, args.rounds, args.pair_steps)
        spread = f"{np.median(ratios):.2f} ({min(ratios):.2f}–{max(ratios):.2f})"
        print(f"| {dynamics} | {fmt(low)} | {fmt(high)} | {spread} |", flush=True)
    print(f"\nload average {os.getloadavg()[0]:.2f} at the end")


if __name__ == "__main__":
    main()
