"""RLlib sampling throughput (agent-steps/s of ``algo.train()``'s sampling phase, all env runners
together) with 1 and 2 env runners, in one run, on a local Ray cluster; with ``--default-runner``
also RLlib's own ``MultiAgentEnvRunner`` (a Python list of one-world ``UavMultiAgentEnv``s
stepped one after another) at 1 runner, against ``UavMultiAgentEnvRunner`` (one Rust batch).

    .venv/bin/python benchmarks/rllib_sampling.py --default-runner      # ~10 min on 2 cores
    .venv/bin/python benchmarks/rllib_sampling.py --runners 1 2 4 --envs-per-runner 16

The PPO update runs too (it is part of an iteration) but is not timed. The first iteration
(actor start-up) is dropped; the rest are averaged. Every configuration is measured twice, the
second pass in reverse order (load drift on a shared machine).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
from pathlib import Path

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("rllib", "ray")

import ray
from ray.rllib.env.multi_agent_env_runner import MultiAgentEnvRunner

from uav_info_env.cli import HelpFormatter

ROOT = Path(__file__).resolve().parents[1]


def load_rllib_ppo():
    spec = importlib.util.spec_from_file_location("rllib_ppo", ROOT / "baselines" / "rllib_ppo.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def measure(script, runners: int, args: argparse.Namespace, default_runner: bool) -> float:
    parsed = argparse.Namespace(
        scenario="paper_heterogeneous",
        policies="shared",
        max_steps=args.max_steps,
        batch=args.batch,
        minibatch=args.batch // 4,
        epochs=1,
        seed=0,
        env_runners=runners,
        envs_per_runner=args.envs_per_runner,
    )
    config = script.build_config(parsed)
    if default_runner:
        config.env_runners(env_runner_cls=MultiAgentEnvRunner)
    algo = config.build_algo()
    rates = []
    for iteration in range(args.iterations + 1):
        row = script.progress_row(iteration, algo.train(), 1.0)
        if iteration > 0:
            rates.append(row["sample_agent_steps_per_s"])
    algo.stop()
    return sum(rates) / len(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--runners", type=int, nargs="+", default=[1, 2], help="runners")
    parser.add_argument("--envs-per-runner", type=int, default=8, help="envs per runner")
    parser.add_argument("--batch", type=int, default=8000, help="agent-steps per iteration")
    parser.add_argument("--iterations", type=int, default=2, help="timed iterations per row")
    parser.add_argument("--max-steps", type=int, default=500, help="max steps")
    parser.add_argument("--default-runner", action="store_true", help="add RLlib's own runner at 1 runner")
    args = parser.parse_args()

    script = load_rllib_ppo()
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"ray {ray.__version__}; {args.envs_per_runner} worlds per runner, batch {args.batch}"
    )
    ray.init(num_cpus=max(args.runners) + 1, include_dashboard=False)
    configs = [(f"UavMultiAgentEnvRunner x{k}", k, False) for k in args.runners]
    if args.default_runner:
        configs.append(("RLlib MultiAgentEnvRunner x1", 1, True))
    # Each configuration twice, the second pass in reverse order, so that a drift of the
    # machine's load over the run does not favour the configurations measured last.
    rates: dict[str, list[float]] = {name: [] for name, _, _ in configs}
    try:
        for name, runners, default in configs + configs[::-1]:
            rates[name].append(measure(script, runners, args, default))
    finally:
        ray.shutdown()
    base = sum(rates[configs[0][0]]) / 2
    for name, both in rates.items():
        rate = sum(both) / 2
        print(
            f"{name:<32} {rate:>10,.0f} agent-steps/s sampling   {rate / base:5.2f}x   "
            f"(passes: {both[0]:,.0f}, {both[1]:,.0f})"
        )


if __name__ == "__main__":
    main()
