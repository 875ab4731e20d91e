"""What each UAV's own knowledge costs: the batch engine per agent-step, central vs range vs local.

    .venv/bin/python benchmarks/communication_speed.py [--seconds 5] [--uavs 8] [--rounds 3]

The reference generated scenario of ``benchmarks/speed.py`` (full dynamics at 200 Hz physics, and
kinematic dynamics at one sub-step per decision, where the radio's share is largest) with
``--uavs`` UAVs, in the batch engine (``UavBatchEnv``, every core, 64 worlds) under fixed small random
accelerations with auto-resets, in each communication mode: ``central`` (the paper's station),
``range`` 30 m (component relay), ``range`` 30 m with 30 % drops and 5-step latency, and ``local``.
The modes are timed in interleaved rounds in one process, and each is reported as its best
round's agent-steps/s and its cost per agent-step relative to ``central`` in the same round set
(absolute speeds move 2-4x on a shared machine; the ratios are what to compare).
"""

from __future__ import annotations

import argparse

import numpy as np

MODES = {
    "central": {"mode": "central"},
    "range 30 m": {"mode": "range", "radius": 30.0},
    "range 30 m, 30 % drops, 5-step latency": {
        "mode": "range",
        "radius": 30.0,
        "drop_probability": 0.3,
        "latency_steps": 5,
    },
    "local": {"mode": "local"},
}


def scenario_with(uavs: int, communication: dict, dynamics: str):
    from uav_info_env import Scenario, generate_scenario

    spec = generate_scenario(num_uavs=uavs).to_dict()
    spec["communication"] = communication
    for uav in spec["uavs"]:
        uav["dynamics"] = dynamics
    if dynamics == "kinematic":
        spec["physics_dt"] = spec["decision_period"]
    return Scenario.from_toml("", overrides=spec)


def agent_steps_per_s(uavs: int, communication: dict, dynamics: str, num_envs: int, seconds: float) -> float:
    import time

    from uav_info_env.envs.vector import UavBatchEnv

    env = UavBatchEnv(scenario_with(uavs, communication, dynamics), num_envs, seed=0)
    env.reset(0)
    actions = np.random.default_rng(0).uniform(-0.05, 0.05, (num_envs, uavs, 4))
    for _ in range(3):
        env.step(actions)
    count, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        env.step(actions)
        count += 1
    return num_envs * uavs * count / elapsed


def main() -> None:
    from uav_info_env.cli import HelpFormatter

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--seconds", type=float, default=5.0, help="timed seconds per mode and round")
    parser.add_argument("--uavs", type=int, default=8, help="UAVs in the scenario")
    parser.add_argument("--num-envs", type=int, default=64, help="worlds in the batch")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds (best of)")
    args = parser.parse_args()
    print(
        f"| mode ({args.uavs} UAVs, {args.num_envs} worlds, best of {args.rounds}) | dynamics | agent-steps/s | cost per agent-step vs central |"
    )
    print("|---|---|---:|---:|")
    for dynamics in ("full", "kinematic"):
        best = dict.fromkeys(MODES, 0.0)
        for _ in range(args.rounds):
            for name, communication in MODES.items():
                rate = agent_steps_per_s(args.uavs, communication, dynamics, args.num_envs, args.seconds)
                best[name] = max(best[name], rate)
        for name, rate in best.items():
            print(f"| {name} | {dynamics} | {rate:,.0f} | {best['central'] / rate:.2f}x |")


if __name__ == "__main__":
    main()
