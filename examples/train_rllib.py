"""Ray RLlib (new API stack): multi-agent PPO, one policy shared by every UAV, the worlds of each
env runner in one Rust batch (``UavMultiAgentEnvRunner``).

    .venv/bin/python examples/train_rllib.py                 # ~1 min on 2 cores
    .venv/bin/python examples/train_rllib.py --iterations 1 --env-runners 0

The full script, with one policy per sensor type, checkpoints, a progress CSV and
``--address`` for a multi-machine cluster, is ``baselines/rllib_ppo.py``.
"""

from __future__ import annotations

import argparse

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("rllib", "ray")

import ray
from ray.rllib.algorithms.ppo import PPOConfig

from uav_info_env.cli import HelpFormatter
from uav_info_env.train.rllib import UavMultiAgentEnv, UavMultiAgentEnvRunner


def main(argv: list[str] | None = None) -> list[float]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--iterations", type=int, default=3, help="iterations")
    parser.add_argument("--env-runners", type=int, default=1, help="0: sample in the driver")
    parser.add_argument("--envs-per-runner", type=int, default=4, help="worlds per runner's batch")
    args = parser.parse_args(argv)

    env_config = {"scenario": "paper_heterogeneous", "max_steps": 100, "dynamics": "kinematic"}
    config = (
        PPOConfig()
        .environment(UavMultiAgentEnv, env_config=env_config, disable_env_checking=True)
        .env_runners(
            env_runner_cls=UavMultiAgentEnvRunner,
            num_env_runners=args.env_runners,
            num_envs_per_env_runner=args.envs_per_runner,
            rollout_fragment_length=50,
        )
        .multi_agent(policies={"shared"}, policy_mapping_fn=lambda agent_id, episode, **kw: "shared")
        .training(train_batch_size_per_learner=400 * args.envs_per_runner, minibatch_size=200, num_epochs=2)
        .learners(num_learners=0)
    )
    ray.init(num_cpus=2, object_store_memory=100 * 2**20, include_dashboard=False)
    try:
        algo = config.build_algo()
        returns = []
        for iteration in range(args.iterations):
            result = algo.train()
            returns.append(result["env_runners"].get("episode_return_mean", float("nan")))
            print(f"iteration {iteration + 1}: episode return {returns[-1]:.3f}", flush=True)
        algo.stop()
    finally:
        ray.shutdown()
    return returns


if __name__ == "__main__":
    main()
