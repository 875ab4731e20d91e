"""Peer environments' speed, run inside the peers' own virtualenv by benchmarks/speed.py.

Each peer steps with uniformly random actions for about `--seconds` of wall time after a warm-up;
resets are counted inside the timed loop, as a training loop would pay them. Prints one JSON
object per line: name, env_steps_per_s, agent_steps_per_s, uav_seconds_per_s (simulated seconds
of one agent per wall second, summed over agents), and the settings used.
"""

from __future__ import annotations

import argparse
import json
import os
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")


def timed(step, seconds: float, warmup: int = 20) -> tuple[int, float]:
    for _ in range(warmup):
        step()
    count, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        for _ in range(10):
            step()
        count += 10
    return count, elapsed


def mpe2_simple_spread(seconds: float) -> dict:
    from mpe2 import simple_spread_v3

    env = simple_spread_v3.parallel_env(N=3, continuous_actions=True, max_cycles=25)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    spaces = {a: env.action_space(a) for a in env.possible_agents}

    def step():
        if not env.agents:
            env.reset()
        actions = {a: rng.uniform(spaces[a].low, spaces[a].high).astype(np.float32) for a in env.agents}
        env.step(actions)

    n, elapsed = timed(step, seconds)
    dt = 0.1  # MPE's world step
    return {
        "name": "mpe2 simple_spread_v3 (N=3, continuous)",
        "env_steps_per_s": n / elapsed,
        "agent_steps_per_s": 3 * n / elapsed,
        "uav_seconds_per_s": 3 * n * dt / elapsed,
    }


def vmas_navigation(num_envs: int, seconds: float) -> dict:
    import torch
    import vmas

    torch.set_num_threads(2)
    env = vmas.make_env("navigation", num_envs=num_envs, device="cpu", continuous_actions=True, seed=0)
    env.reset()
    n_agents = len(env.agents)

    def step():
        actions = [torch.rand(num_envs, 2) * 2 - 1 for _ in range(n_agents)]
        _, _, dones, _ = env.step(actions)
        if dones.any():
            for i in torch.nonzero(dones).flatten().tolist():
                env.reset_at(i)

    n, elapsed = timed(step, seconds, warmup=5)
    dt = 0.1  # VMAS's default scenario dt
    return {
        "name": f"VMAS navigation (CPU, {num_envs} envs, {n_agents} agents)",
        "env_steps_per_s": num_envs * n / elapsed,
        "agent_steps_per_s": num_envs * n_agents * n / elapsed,
        "uav_seconds_per_s": num_envs * n_agents * n * dt / elapsed,
    }


def pyflyt_quadx_hover(seconds: float) -> dict:
    import gymnasium as gym
    import PyFlyt.gym_envs  # noqa: F401  (registers the envs)

    env = gym.make("PyFlyt/QuadX-Hover-v4")
    env.reset(seed=0)
    env.action_space.seed(0)
    agent_hz = getattr(env.unwrapped, "agent_hz", 40)

    def step():
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()

    n, elapsed = timed(step, seconds, warmup=5)
    return {
        "name": f"PyFlyt QuadX-Hover-v4 ({agent_hz} Hz agent)",
        "env_steps_per_s": n / elapsed,
        "agent_steps_per_s": n / elapsed,
        "uav_seconds_per_s": n / agent_hz / elapsed,
    }


def main() -> None:
    # Runs in the peers' virtualenv, without uav_info_env: the standard formatter.
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--seconds", type=float, default=5.0, help="timed wall time per env")
    args = parser.parse_args()
    runs = [
        ("mpe2", lambda: mpe2_simple_spread(args.seconds)),
        ("vmas1", lambda: vmas_navigation(1, args.seconds)),
        ("vmas1024", lambda: vmas_navigation(1024, args.seconds)),
        ("pyflyt", lambda: pyflyt_quadx_hover(args.seconds)),
    ]
    # pybullet writes to the C-level stdout on every reset: keep a private copy of stdout for
    # the results and point file descriptor 1 at /dev/null.
    results = os.fdopen(os.dup(1), "w")
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    for key, run in runs:
        try:
            result = run()
        except Exception as exc:  # a broken peer must not hide the others' numbers
            result = {"name": key, "error": f"{type(exc).__name__}: {exc}"}
        result["key"] = key
        results.write(json.dumps(result) + "\n")
        results.flush()


if __name__ == "__main__":
    main()
