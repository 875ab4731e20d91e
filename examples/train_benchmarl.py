"""BenchMARL: MAPPO, IPPO and MASAC from BenchMARL's own configs on one suite entry, the same small
budget each, then every trained policy evaluated deterministically on the same episodes. Runs in
the BenchMARL virtualenv (``make benchmarl-test`` creates it; BenchMARL 1.5.2 pins torchrl<0.12):

    .venv-benchmarl/bin/python examples/train_benchmarl.py                # ~10 min on 2 cores
    .venv-benchmarl/bin/python examples/train_benchmarl.py --frames 1200 --algorithms mappo

Prints one row per algorithm: frames trained, wall time, and over the evaluation episodes the
team's return and the entropy removed (bits).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from typing import Any

from uav_info_env.cli import HelpFormatter


def experiment_config(frames: int, batch: int, folder: str) -> Any:
    from benchmarl.experiment import ExperimentConfig

    config = ExperimentConfig.get_from_yaml()
    config.sampling_device = config.train_device = config.buffer_device = "cpu"
    config.max_n_iters, config.max_n_frames = None, frames
    config.on_policy_collected_frames_per_batch = config.off_policy_collected_frames_per_batch = batch
    config.on_policy_n_envs_per_worker = config.off_policy_n_envs_per_worker = 1
    config.on_policy_minibatch_size = config.off_policy_train_batch_size = batch // 2
    config.on_policy_n_minibatch_iters = 4
    config.off_policy_n_optimizer_steps = 20
    config.off_policy_init_random_frames = batch
    config.off_policy_memory_size = frames
    config.evaluation, config.render, config.loggers = False, False, []
    config.checkpoint_interval, config.checkpoint_at_end = 0, False
    config.save_folder = folder
    return config


def evaluate(experiment: Any, episodes: int, max_steps: int) -> tuple[float, float]:
    """Mean team return and entropy removed (bits) of the deterministic policy."""
    import torch
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    returns, bits = [], []
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        for _ in range(episodes):
            td = experiment.test_env.rollout(max_steps, policy=experiment.policy, break_when_any_done=True)
            returns.append(float(td["next", "uav", "reward"].sum()))
            bits.append(float(td["next", "uav", "info", "total_information_gain"][-1].sum()))
    return statistics.fmean(returns), statistics.fmean(bits)


def main(argv: list[str] | None = None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--entry", default="paper_heterogeneous", help="entry of the suite")
    parser.add_argument("--suite", default="v2", help="benchmark suite: a name (v0, v1, v2) or a TOML file")
    parser.add_argument("--algorithms", default="mappo,ippo,masac", help="comma-separated")
    parser.add_argument("--frames", type=int, default=12_000, help="env steps of training per algorithm")
    parser.add_argument("--batch", type=int, default=600, help="frames collected per iteration")
    parser.add_argument("--max-steps", type=int, default=100, help="episode step limit")
    parser.add_argument("--episodes", type=int, default=5, help="evaluation episodes")
    parser.add_argument("--seed", type=int, default=0, help="seed of the experiments")
    args = parser.parse_args(argv)
    from benchmarl.algorithms import IppoConfig, MappoConfig, MasacConfig
    from benchmarl.experiment import Experiment
    from benchmarl.models import MlpConfig

    from uav_info_env.train.benchmarl import suite_task

    algorithms = {"mappo": MappoConfig, "ippo": IppoConfig, "masac": MasacConfig}
    rows = []
    with tempfile.TemporaryDirectory(prefix="uav_info_env-benchmarl-") as folder:
        for name in args.algorithms.split(","):
            experiment = Experiment(
                task=suite_task(args.entry, args.suite, max_steps=args.max_steps, dynamics="kinematic"),
                algorithm_config=algorithms[name].get_from_yaml(),
                model_config=MlpConfig.get_from_yaml(),
                critic_model_config=MlpConfig.get_from_yaml(),
                seed=args.seed,
                config=experiment_config(args.frames, args.batch, folder),
            )
            started = time.perf_counter()
            experiment.run()
            wall = time.perf_counter() - started
            team_return, bits = evaluate(experiment, args.episodes, args.max_steps)
            rows.append(
                dict(algorithm=name, frames=experiment.total_frames, wall_s=wall, team_return=team_return, bits=bits)
            )
    print(
        f"\n{args.entry}, {args.max_steps}-step episodes, kinematic, seed {args.seed}; "
        f"evaluation: {args.episodes} deterministic episodes\n"
    )
    print("| algorithm | frames | wall (s) | team return | entropy removed (bits) |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['algorithm']} | {r['frames']:,} | {r['wall_s']:.0f} | {r['team_return']:.2f} | {r['bits']:.2f} |")
    return rows


if __name__ == "__main__":
    main()
