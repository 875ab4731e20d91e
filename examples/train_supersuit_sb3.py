"""PettingZoo's canonical SB3 route: SuperSuit turns the ParallelEnv into an SB3 VecEnv whose
sub-envs are the agents (one shared policy), ``concat_vec_envs_v1`` stacks copies of it, and SB3
PPO trains on that.

    .venv/bin/python examples/train_supersuit_sb3.py                  # ~1 min
    .venv/bin/python examples/train_supersuit_sb3.py --timesteps 512 --num-cpus 2

``pettingzoo_env_to_vec_env_v1`` needs a fixed set of agents: the env's default
``dead_uavs="stay"`` keeps a collided UAV in ``agents`` (zero observations and rewards, actions
ignored) until the episode ends, so episodes with collisions and step limits train as they are,
without ``black_death_v3``. ``--seed`` fixes the episodes and the policy's initial weights
(``PPO(seed=...)``, with the one line below that SuperSuit's vec env needs for it). The same
training runs several times faster on ``uav_info_env.train.sb3.UavSb3VecEnv`` (every world of one
Rust batch; ``baselines/ppo.py``): this route exists for pipelines built on SuperSuit.
"""

from __future__ import annotations

import argparse
import time

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("supersuit", "supersuit", "stable_baselines3")

import supersuit as ss
from stable_baselines3 import PPO
from stable_baselines3.common.logger import Logger

import uav_info_env as uie
from uav_info_env.cli import HelpFormatter


def make_vec_env(copies: int, num_cpus: int, max_steps: int):
    env = uie.parallel_env("paper_heterogeneous", max_steps=max_steps, dynamics="kinematic")
    env = ss.pettingzoo_env_to_vec_env_v1(env)
    vec_env = ss.concat_vec_envs_v1(env, copies, num_cpus=num_cpus, base_class="stable_baselines3")
    # SuperSuit's SB3 vec env has no seed(), which PPO(seed=...) calls: seed its copies' resets.
    vec_env.seed = lambda seed=None: vec_env.venv.reset(seed=seed)
    return vec_env


def main(argv: list[str] | None = None) -> PPO:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--timesteps", type=int, default=20_000, help="agent-steps")
    parser.add_argument("--copies", type=int, default=4, help="env copies concatenated")
    parser.add_argument("--num-cpus", type=int, default=0, help="worker processes (0: in process)")
    parser.add_argument("--max-steps", type=int, default=100, help="episode step limit")
    parser.add_argument("--seed", type=int, default=0, help="episodes and initial weights")
    args = parser.parse_args(argv)

    vec_env = make_vec_env(args.copies, args.num_cpus, args.max_steps)
    model = PPO("MlpPolicy", vec_env, n_steps=64, batch_size=128, n_epochs=2, seed=args.seed, device="cpu")
    model.set_logger(Logger(folder=None, output_formats=[]))  # SB3's default makes a temp folder
    started = time.perf_counter()
    model.learn(args.timesteps)
    wall = time.perf_counter() - started
    print(
        f"SuperSuit + SB3 PPO: {model.num_timesteps} agent-steps in {wall:.1f} s "
        f"({model.num_timesteps / wall:,.0f} agent-steps/s, {vec_env.num_envs} sub-envs)"
    )
    vec_env.close()
    return model


if __name__ == "__main__":
    main()
