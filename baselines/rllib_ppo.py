"""Multi-agent PPO with Ray RLlib (new API stack) on a Ray cluster: one Rust batch of worlds per
env runner (``uav_info_env.train.rllib``).

    .venv/bin/python -m baselines.rllib_ppo --iterations 50 --env-runners 2 --envs-per-runner 8 \\
        --out out/rllib_ppo                       # a local Ray cluster, started by the script
    .venv/bin/python -m baselines.rllib_ppo --address auto ...   # an existing cluster

Every UAV learns one shared policy (``--policy shared``, parameter sharing) or each sensor
type its own (``--policy per-sensor``: the UAVs grouped by sensor model,
``uav_info_env.train.rllib.sensor_groups``). Each iteration samples ``--batch`` agent-steps
(``train_batch_size_per_learner``) from the env runners, then trains the learner on them.
Writes ``OUT/progress.csv`` (one row per iteration: agent-steps sampled, mean episode return,
sampling and iteration wall time, agent-steps/s of sampling and overall), ``OUT/checkpoint``
(``Algorithm.save_to_path``, restorable with ``Algorithm.from_checkpoint``) and ``OUT/run.json``.
Needs the ``rllib`` extra.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import time
from pathlib import Path
from typing import Any

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("rllib", "ray")

import ray
from ray.rllib.algorithms.ppo import PPOConfig
from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
from ray.rllib.core.rl_module.rl_module import RLModuleSpec

from uav_info_env.cli import HelpFormatter
from uav_info_env.train.rllib import UavMultiAgentEnv, UavMultiAgentEnvRunner, sensor_groups

ROOT = Path(__file__).resolve().parents[1]
PROGRESS_FIELDS = [
    "iteration",
    "agent_steps",
    "env_steps",
    "episodes",
    "episode_return_mean",
    "sample_s",
    "iteration_s",
    "sample_agent_steps_per_s",
    "agent_steps_per_s",
]


def policy_mapping(groups: dict[str, list[str]]):
    """``policy_mapping_fn`` of ``groups`` (module id -> its agents)."""
    module_of = {agent: module for module, agents in groups.items() for agent in agents}

    def mapping(agent_id: str, episode: Any = None, **kwargs: Any) -> str:
        return module_of[agent_id]

    return mapping


def build_config(args: argparse.Namespace) -> PPOConfig:
    env_config = {"scenario": args.scenario, "max_steps": args.max_steps, "seed": args.seed}
    agents = UavMultiAgentEnv(env_config).possible_agents
    groups = {"shared": agents} if args.policies == "shared" else sensor_groups(env_config)
    # Each runner samples its share of the batch in whole fragments of its worlds' steps.
    fragment = max(1, math.ceil(args.batch / (max(args.env_runners, 1) * args.envs_per_runner * len(agents))))
    return (
        PPOConfig()
        .environment(UavMultiAgentEnv, env_config=env_config, disable_env_checking=True)
        .env_runners(
            env_runner_cls=UavMultiAgentEnvRunner,
            num_env_runners=args.env_runners,
            num_envs_per_env_runner=args.envs_per_runner,
            num_cpus_per_env_runner=1,
            rollout_fragment_length=fragment,
        )
        .multi_agent(
            policies=set(groups),
            policy_mapping_fn=policy_mapping(groups),
            count_steps_by="agent_steps",
        )
        .rl_module(
            rl_module_spec=MultiRLModuleSpec(
                rl_module_specs={module: RLModuleSpec(model_config={"fcnet_hiddens": [64, 64]}) for module in groups}
            )
        )
        .training(
            train_batch_size_per_learner=args.batch,
            minibatch_size=args.minibatch,
            num_epochs=args.epochs,
            lr=3e-4,
            gamma=0.99,
        )
        .learners(num_learners=0)
        .debugging(seed=args.seed)
    )


def _dig(result: dict, *keys: str, default: float = float("nan")) -> Any:
    for key in keys:
        if not isinstance(result, dict) or key not in result:
            return default
        result = result[key]
    return result


def progress_row(iteration: int, result: dict, iteration_s: float) -> dict[str, Any]:
    runners = result.get("env_runners", {})
    agent_steps = float(sum(_dig(runners, "num_agent_steps_sampled", default={}).values()))
    sample_s = float(_dig(result, "timers", "env_runner_sampling_timer"))
    return {
        "iteration": iteration,
        "agent_steps": int(agent_steps),
        "env_steps": int(_dig(runners, "num_env_steps_sampled", default=0)),
        "episodes": int(_dig(runners, "num_episodes", default=0)),
        "episode_return_mean": _dig(runners, "episode_return_mean"),
        "sample_s": sample_s,
        "iteration_s": iteration_s,
        "sample_agent_steps_per_s": agent_steps / sample_s if sample_s > 0 else float("nan"),
        "agent_steps_per_s": agent_steps / iteration_s,
    }


def main(argv: list[str] | None = None) -> list[dict[str, Any]]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--iterations", type=int, default=20, help="iterations")
    parser.add_argument("--env-runners", type=int, default=2, help="remote env runners (Ray actors)")
    parser.add_argument("--envs-per-runner", type=int, default=8, help="worlds in each runner's batch")
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "rllib_ppo", help="out")
    parser.add_argument(
        "--address", default=None, help="Ray cluster address ('auto': the running one); default: start a local cluster"
    )
    parser.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local cluster (default: all)")
    parser.add_argument("--object-store-mb", type=int, default=None, help="object store of the local cluster")
    parser.add_argument("--scenario", default="paper_heterogeneous", help="built-in name or TOML path")
    parser.add_argument("--policies", choices=("shared", "per-sensor"), default="shared", help="policies")
    parser.add_argument("--max-steps", type=int, default=1500, help="episode step limit")
    parser.add_argument("--batch", type=int, default=4000, help="agent-steps per iteration")
    parser.add_argument("--minibatch", type=int, default=500, help="minibatch")
    parser.add_argument("--epochs", type=int, default=5, help="epochs")
    parser.add_argument("--seed", type=int, default=0, help="seed")
    args = parser.parse_args(argv)
    for name in ("iterations", "envs_per_runner", "batch", "minibatch", "epochs"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')}: must be >= 1")
    if args.env_runners < 0:
        parser.error("--env-runners: must be >= 0")
    args.out.mkdir(parents=True, exist_ok=True)

    started_ray = not ray.is_initialized()
    if started_ray:
        if args.address is None:
            ray.init(
                num_cpus=args.num_cpus,
                object_store_memory=args.object_store_mb * 2**20 if args.object_store_mb else None,
                include_dashboard=False,
            )
        else:
            ray.init(address=args.address)
    try:
        algo = build_config(args).build_algo()
        rows = []
        with open(args.out / "progress.csv", "w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=PROGRESS_FIELDS)
            writer.writeheader()
            for iteration in range(1, args.iterations + 1):
                tick = time.perf_counter()
                result = algo.train()
                row = progress_row(iteration, result, time.perf_counter() - tick)
                writer.writerow(row)
                handle.flush()
                rows.append(row)
                print(
                    f"iteration {iteration}: {row['agent_steps']} agent-steps, return "
                    f"{row['episode_return_mean']:.3f}, {row['sample_agent_steps_per_s']:,.0f} "
                    f"agent-steps/s sampling",
                    flush=True,
                )
        checkpoint = algo.save_to_path((args.out / "checkpoint").resolve())
        algo.stop()
    finally:
        if started_ray:
            ray.shutdown()
    run = {
        "scenario": str(args.scenario),
        "policies": args.policies,
        "iterations": args.iterations,
        "env_runners": args.env_runners,
        "envs_per_runner": args.envs_per_runner,
        "batch": args.batch,
        "address": args.address,
        "checkpoint": str(checkpoint),
        "agent_steps": sum(r["agent_steps"] for r in rows),
    }
    (args.out / "run.json").write_text(json.dumps(run, indent=1))
    return rows


if __name__ == "__main__":
    main()
