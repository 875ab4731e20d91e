"""One command, one run: our env's speed and the peers', with the ratios.

    .venv/bin/python benchmarks/speed.py [--seconds 5] [--peers-venv PATH] [--skip-peers]

Ours: the batch API (``UavBatchEnv``, every core) with N = 1, 64, 1024 worlds of the reference
generated scenario (4 UAVs, 10 targets, 20 fixed + 4 moving obstacles; sensing, dwell, shared
beliefs, collisions and discovery on), in kinematic dynamics (eq. (2), one sub-step per 0.1 s
decision) and full dynamics (eq. (1) + controller, 200 Hz physics); plus the PettingZoo
ParallelEnv (``uav_info_env.parallel_env``) when it exists. Actions are fixed small random
accelerations; auto-resets are inside the timed loop.

Peers (``benchmarks/peers.py``, run in their own virtualenv, created here on first use with
pinned versions; ``--peers-venv`` or ``UAV_PEERS_VENV`` points at an existing one): mpe2
``simple_spread_v3``, VMAS ``navigation`` on CPU with 1 and 1024 envs, PyFlyt ``QuadX-Hover-v4``.

Prints env-steps/s, agent-steps/s and simulated UAV-seconds per wall-second per row, then the
ratios of our rows to each peer, as a Markdown table.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
PEER_PINS = ["mpe2==1.1.1", "vmas==1.5.2", "PyFlyt==0.29.0"]


def timed(step, seconds: float, warmup: int = 3) -> tuple[int, float]:
    for _ in range(warmup):
        step()
    count, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < seconds:
        step()
        count += 1
    return count, elapsed


def reference_scenario(dynamics: str):
    from uav_info_env import Scenario, generate_scenario

    spec = generate_scenario().to_dict()
    for uav in spec["uavs"]:
        uav["dynamics"] = dynamics
    if dynamics == "kinematic":
        spec["physics_dt"] = spec["decision_period"]
    return Scenario.from_toml("", overrides=spec)


def ours_batch(dynamics: str, num_envs: int, seconds: float) -> dict:
    from uav_info_env.envs.vector import UavBatchEnv

    scenario = reference_scenario(dynamics)
    env = UavBatchEnv(scenario, num_envs, seed=0)
    env.reset(0)
    r = env.num_agents
    actions = np.random.default_rng(0).uniform(-0.05, 0.05, (num_envs, r, 4))
    n, elapsed = timed(lambda: env.step(actions), seconds)
    dt = scenario.to_dict()["decision_period"]
    substeps = round(dt / scenario.to_dict()["physics_dt"])
    return {
        "name": f"uav_info_env batch, {dynamics} ({substeps} sub-steps), N={num_envs}, {r} UAVs",
        "env_steps_per_s": num_envs * n / elapsed,
        "agent_steps_per_s": num_envs * r * n / elapsed,
        "uav_seconds_per_s": num_envs * r * n * dt / elapsed,
    }


def ours_parallel_env(dynamics: str, seconds: float) -> dict | None:
    try:
        from uav_info_env import parallel_env  # type: ignore[attr-defined]
    except ImportError:
        print("(uav_info_env.parallel_env does not exist yet: ParallelEnv row skipped)")
        return None
    scenario = reference_scenario(dynamics)
    env = parallel_env(scenario)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    steps = [0]

    def step() -> None:
        if not env.agents:
            env.reset()
        env.step({a: rng.uniform(-0.05, 0.05, 4).astype(np.float32) for a in env.agents})
        steps[0] += len(env.agents)

    n, elapsed = timed(step, seconds)
    r = len(env.possible_agents)
    dt = scenario.to_dict()["decision_period"]
    return {
        "name": f"uav_info_env ParallelEnv, {dynamics}, {r} UAVs",
        "env_steps_per_s": n / elapsed,
        "agent_steps_per_s": r * n / elapsed,
        "uav_seconds_per_s": r * n * dt / elapsed,
    }


def peers_python(venv: Path) -> Path:
    python = venv / "bin" / "python"
    if not python.exists():
        print(f"creating the peers' virtualenv at {venv} ({', '.join(PEER_PINS)}; a few GB) ...")
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--upgrade", "pip"], check=True)
        subprocess.run([str(python), "-m", "pip", "install", "--quiet", *PEER_PINS], check=True)
    return python


def run_peers(venv: Path, seconds: float) -> dict[str, dict]:
    python = peers_python(venv)
    out = subprocess.run(
        [str(python), str(ROOT / "benchmarks" / "peers.py"), "--seconds", str(seconds)],
        check=True,
        capture_output=True,
        text=True,
    )
    results = {}
    for line in out.stdout.splitlines():
        if line.startswith("{"):
            row = json.loads(line)
            results[row["key"]] = row
    return results


def fmt(x: float) -> str:
    return f"{x:,.0f}" if x >= 100 else f"{x:,.2f}"


def main() -> None:
    from uav_info_env.cli import HelpFormatter

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--seconds", type=float, default=5.0, help="timed wall time per row")
    parser.add_argument(
        "--peers-venv",
        type=Path,
        default=Path(os.environ.get("UAV_PEERS_VENV", ROOT / ".venv-peers")),
        help="virtualenv of the pinned peer envs (created on first use)",
    )
    parser.add_argument("--skip-peers", action="store_true", help="only our env's rows")
    args = parser.parse_args()

    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"{platform.system()} {platform.release()}, Python {platform.python_version()}"
    )
    rows: list[dict] = []
    for dynamics in ("kinematic", "full"):
        for n in (1, 64, 1024):
            rows.append({"key": f"{dynamics}{n}", **ours_batch(dynamics, n, args.seconds)})
            print(f"  {rows[-1]['name']}: {fmt(rows[-1]['agent_steps_per_s'])} agent-steps/s", flush=True)
        parallel = ours_parallel_env(dynamics, args.seconds)
        if parallel:
            rows.append({"key": f"{dynamics}_parallel", **parallel})
    ours = list(rows)
    peers = {} if args.skip_peers else run_peers(args.peers_venv, args.seconds)
    rows += [p for p in peers.values() if "error" not in p]
    for p in peers.values():
        if "error" in p:
            print(f"peer {p['name']} failed: {p['error']}")

    print("\n| env | env-steps/s | agent-steps/s | UAV-s per wall-s |")
    print("| --- | ---: | ---: | ---: |")
    for row in rows:
        print(
            f"| {row['name']} | {fmt(row['env_steps_per_s'])} | {fmt(row['agent_steps_per_s'])} "
            f"| {fmt(row['uav_seconds_per_s'])} |"
        )
    ok_peers = [p for p in peers.values() if "error" not in p]
    if ok_peers:
        print("\nRatios (ours / peer): agent-steps/s, and simulated UAV-s per wall-s")
        print("| ours | " + " | ".join(p["name"] for p in ok_peers) + " |")
        print("| --- |" + " ---: |" * len(ok_peers))
        for row in ours:
            cells = [
                f"{row['agent_steps_per_s'] / p['agent_steps_per_s']:.1f}× / "
                f"{row['uav_seconds_per_s'] / p['uav_seconds_per_s']:.1f}×"
                for p in ok_peers
            ]
            print(f"| {row['name']} | " + " | ".join(cells) + " |")
    by_key = {r["key"]: r for r in rows}
    kin = by_key["kinematic1024"]["agent_steps_per_s"]
    full = max(by_key[f"full{n}"]["uav_seconds_per_s"] for n in (1, 64, 1024))
    print(f"\nkinematic batch, 1,024 worlds: {fmt(kin)} agent-steps/s")
    if "vmas1024" in peers and "error" not in peers["vmas1024"]:
        print(f"aim: >= 10x VMAS navigation 1024 envs: {kin / peers['vmas1024']['agent_steps_per_s']:.1f}x")
    for model in ("kinematic", "full"):
        small, large = by_key[f"{model}64"]["agent_steps_per_s"], by_key[f"{model}1024"]["agent_steps_per_s"]
        print(f"aim: {model}, 1,024 worlds >= 64 worlds: {fmt(large)} vs {fmt(small)} ({large / small:.2f}x)")
    if "pyflyt" in peers and "error" not in peers["pyflyt"]:
        print(f"aim: full dynamics >= 100x PyFlyt UAV-s per wall-s: {full / peers['pyflyt']['uav_seconds_per_s']:.0f}x")


if __name__ == "__main__":
    main()
