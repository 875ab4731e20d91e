"""PettingZoo's canonical SB3 route: SuperSuit turns the ParallelEnv into an SB3 VecEnv whose
sub-envs are the agents (one shared policy), ``concat_vec_envs_v1`` stacks copies of it, and SB3
PPO trains on that.

    .venv/bin/python examples/train_supersuit_sb3.py                  # ~1 min
    .venv/bin/python examples/train_supersuit_sb3.py --timesteps 512 --num-cpus 2

``pettingzoo_env_to_vec_env_v1`` needs a fixed set of agents. SuperSuit's answer to agent death,
``black_death_v3``, does not work with SuperSuit 3.11 at a step limit (it ends an episode only
when every agent is terminated *and* truncated, so it never resets): this example keeps episodes
short (paper_heterogeneous's UAVs start high) and an episode with a collision stops it with
SuperSuit's assertion. The nearest thing a UAV can hit is the workspace's south face, 2.75 m
from the wide UAV's start box (body radius included); at the 2 m/s per-axis speed limit that
takes 14 decisions, so the default 12-step episodes cannot collide (with 40-step episodes,
the 256-step run of seed 3 and the 20,000-step run of seed 0 ended in the assertion). ``--seed`` fixes the
episodes and the policy's initial weights. The same
training runs several times faster on ``uav_info_env.train.sb3.UavSb3VecEnv`` (every world of one Rust
batch; ``baselines/ppo.py``): this route exists for pipelines built on SuperSuit.
"""

from __future__ import annotations

import argparse
import time

import supersuit as ss
from stable_baselines3 import PPO
from stable_baselines3.common.utils import set_random_seed

import uav_info_env as uie
from uav_info_env.cli import HelpFormatter


def make_vec_env(copies: int, num_cpus: int, max_steps: int, seed: int):
    env = uie.parallel_env("paper_heterogeneous", max_steps=max_steps, dynamics="kinematic")
    # SuperSuit's vec envs cannot be reset with a seed: seed the env's generator before wrapping
    # (every later unseeded reset continues its stream; the copies start from this state).
    env.reset(seed=seed)
    env = ss.pettingzoo_env_to_vec_env_v1(env)
    return ss.concat_vec_envs_v1(env, copies, num_cpus=num_cpus, base_class="stable_baselines3")


def main(argv: list[str] | None = None) -> PPO:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--timesteps", type=int, default=20_000, help="agent-steps")
    parser.add_argument("--copies", type=int, default=4, help="env copies concatenated")
    parser.add_argument("--num-cpus", type=int, default=0, help="worker processes (0: in process)")
    parser.add_argument("--max-steps", type=int, default=12,
                        help="episode step limit (above 13 a collision can end the run)")
    parser.add_argument("--seed", type=int, default=0, help="episodes and initial weights")
    args = parser.parse_args(argv)

    set_random_seed(args.seed)  # Python, numpy and torch: the policy's weights and sampling
    vec_env = make_vec_env(args.copies, args.num_cpus, args.max_steps, args.seed)
    # No PPO(seed=...): SB3 2.9 would call vec_env.seed(), which SuperSuit 3.11 lacks.
    model = PPO("MlpPolicy", vec_env, n_steps=64, batch_size=128, n_epochs=2, device="cpu")
    started = time.perf_counter()
    model.learn(args.timesteps)
    wall = time.perf_counter() - started
    print(f"SuperSuit + SB3 PPO: {model.num_timesteps} agent-steps in {wall:.1f} s "
          f"({model.num_timesteps / wall:,.0f} agent-steps/s, {vec_env.num_envs} sub-envs)")
    vec_env.close()
    return model


if __name__ == "__main__":
    main()
