"""The tiny BenchMARL experiment both test files run: one iteration of `FRAMES` frames on the CPU,
one environment per worker, one pass of two minibatches, no evaluation, rendering or loggers."""

from __future__ import annotations

from benchmarl.experiment import ExperimentConfig

FRAMES = 120


def tiny_experiment_config(save_folder: object, checkpoint_at_end: bool = False) -> ExperimentConfig:
    """BenchMARL's default experiment config cut to one iteration of `FRAMES` frames, saving into
    ``save_folder``; ``checkpoint_at_end``: write a checkpoint when the iteration ends."""
    config = ExperimentConfig.get_from_yaml()
    config.sampling_device = config.train_device = config.buffer_device = "cpu"
    config.max_n_iters, config.max_n_frames = 1, None
    config.on_policy_collected_frames_per_batch = FRAMES
    config.on_policy_n_envs_per_worker = 1
    config.on_policy_n_minibatch_iters = 1
    config.on_policy_minibatch_size = FRAMES // 2
    config.evaluation, config.render, config.loggers = False, False, []
    config.checkpoint_interval, config.checkpoint_at_end = 0, checkpoint_at_end
    config.save_folder = str(save_folder)
    return config
