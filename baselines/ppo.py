"""Train stable-baselines3 PPO, every UAV learning one shared policy, from a config file and a seed.

    .venv/bin/python -m baselines.ppo --config baselines/configs/generalist_entity.toml --seed 0
    .venv/bin/python -m baselines.ppo --config baselines/configs/generalist_entity.toml --seed 0 --resume
    .venv/bin/python -m baselines.ppo --scenario paper_heterogeneous --total-timesteps 1000000
    .venv/bin/python -m uav_info_env.benchmark --policy out/ppo/model.zip

A run is its config file (``baselines/configs/*.toml``: any option below, with underscores, plus
``parts``, the training distribution) and ``--seed``; flags given on the command line override the
file; both go through one schema (``script_options``) before any work, a bad value ending the
run with one line naming it and exit status 2. ``--policy``: ``mlp`` (SB3's MLP over the flat
observation, tied to its slot counts), ``entity`` (the permutation-invariant entity encoder,
``uav_info_env.train.nets``, which plays any layout) or ``ctde`` (the entity actor with a
centralised critic that also sees ``state()``).
``parts = [{scenario = "...", num_worlds = 8}, {generate = {...}, num_worlds = 8}]`` trains on
several scenarios at once (``uav_info_env.train.sb3_mixture.MixtureVecEnv``); without it, on
``--scenario`` with ``--num-envs`` worlds. A generated part with ``layout = "per_world"`` gives
each of its worlds its own map: world j's generator seed is ``episode_seed(generate.seed, j)``
(world 0 keeps ``generate.seed``), as a suite entry's ``layout = "per_seed"`` draws a map per
seed (default ``"fixed"``: one map for the part's worlds).

The env options ``--action-kind`` (a command kind, or ``tracked_velocity``: the action is a
desired velocity tracked by the planners' loop), ``--budget-distance`` (m per UAV, 0: none),
``--relative-scale`` (m, 0: the workspace diagonal), ``--uav-slots`` and ``--target-slots`` are
set on every scenario of the training distribution (built-in, TOML or generated parts) and on
the evaluation scenario, and recorded in every checkpoint saved
(``uav_info_env.train.checkpoint_env``), so the leaderboard plays it in the same env. Unset,
each scenario keeps its own value. ``--resume`` and ``--init-from`` refuse a checkpoint recorded
with other options.

``--normalize-observations`` puts a running mean/variance normaliser in front of the network
(``uav_info_env.train.normalize``; masks, padding and dead UAVs' zero rows untouched); its
statistics are part of the network's weights, so the checkpoint plays with them wherever it is
loaded.

``--critic-warmup-steps N`` (``uav_info_env.train.warmup.CriticWarmup``) makes every update up
to N agent-steps train the value function only, the actor (its weights, log-std, the features
extractor it shares with the critic, and any normaliser's statistics) frozen, so a policy given
by ``--init-from`` flies unchanged while its untrained critic fits its returns;
``--critic-warmup-learning-rate`` is Adam's step size during those updates. ``updates.csv``
logs every update's value loss, explained variance, KL and noise, and whether the actor was
frozen.

``--anchor-kl W`` (with ``--init-from``) adds ``W`` times the KL of the starting policy (frozen)
to the current one to PPO's loss (``uav_info_env.train.anchor.AnchoredPPO``), so a fine-tune
leaves its start only where the advantages pay for it; ``updates.csv`` logs its mean KL.
``--init-log-std`` sets the log-std after ``--init-from``'s weights are loaded (the anchor's
reference gets it too).

Training runs on ``UavSb3VecEnv`` (every (world, UAV) pair is one SB3 sub-env; collided UAVs are
masked), so ``--total-timesteps`` counts agent-steps; with ``--dead-uav-samples exclude`` (the
default, ``uav_info_env.train.sb3.LivePPO``) only flying UAVs' steps count, and dead UAVs' zero
observations are in no minibatch. Every ``--eval-every`` agent-steps (and at step 0
after ``--init-from``) the current policy plays ``--eval-seeds`` episodes of ``--scenario`` through the PettingZoo
ParallelEnv, exactly as the leaderboard plays it (deterministic actions, ``PPOPolicy``), and the
mean entropy removed per episode is written to ``eval.csv`` next to the APF planner's on the same
seeds; a checkpoint is saved at each evaluation (through a temporary file renamed into place).
``--resume`` continues from the newest intact checkpoint in ``OUT/checkpoints`` (a damaged newer
one is skipped with a warning, and the log rows written after the one used are dropped); a run
that does not resume replaces the folder's earlier run, its checkpoints included. The resumed
worlds restart from fresh episodes, seeded by the seed and the step count, so a resumed run is
reproducible but not identical to an uninterrupted one. At the end:
``model.zip`` (what the leaderboard loads), ``eval.csv``, ``learning_curve.png`` (entropy removed
vs agent-steps, APF as a line) and ``run.json`` (the budget: agent-steps, wall time per session,
every option).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import statistics
import time
from pathlib import Path
from typing import Any

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("train", "torch", "stable_baselines3")

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.logger import Logger

import uav_info_env as uie
from baselines import script_options
from baselines.checkpoints import keep_rows_up_to, newest_checkpoint, previous_sessions, save_atomically
from baselines.ppo_callbacks import EvalAgainstApf, UpdateLog, evaluate, plot_learning_curve, progress_bar_available
from baselines.ppo_options import (
    build_parser,
    check_same_env,
    check_training,
    env_options,
    part_scenarios,
    reward_overrides,
)
from uav_info_env.train.anchor import AnchoredPPO
from uav_info_env.train.checkpoint_env import record_env_options
from uav_info_env.train.entity_layout import EntityLayout
from uav_info_env.train.nets import CentralisedCriticPolicy, EntityExtractor
from uav_info_env.train.normalize import NormalizedFlattenExtractor, NormalizerUpdate, normalizers
from uav_info_env.train.sb3 import LivePPO, UavSb3VecEnv, UpdateThreads
from uav_info_env.train.sb3_mixture import MixtureVecEnv
from uav_info_env.train.warmup import CriticWarmup


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The command line over the config file over the defaults, every value checked before any
    work (``parser.error``: one line, exit status 2)."""
    parser = build_parser(__doc__)
    args = script_options.parse_with_config(parser, argv)
    check_training(parser, args)
    return args


def training_env(args: argparse.Namespace) -> UavSb3VecEnv | MixtureVecEnv:
    """The training env: ``--scenario``, or the parts, each scenario with the env options set."""
    critic_state = args.policy == "ctde"
    options = env_options(args)
    if args.parts is None:
        return UavSb3VecEnv(
            options.apply(args.scenario), args.num_worlds, seed=args.seed, threads=args.threads, critic_state=critic_state,
            **reward_overrides(args),
        )  # fmt: skip
    parts = []
    for i, part in enumerate(args.parts):
        if ("scenario" in part) == ("generate" in part) or "num_worlds" not in part:
            raise uie.ScenarioError(f"parts[{i}]: give num_worlds and exactly one of 'scenario' or 'generate'")
        parts += [(options.apply(scenario), worlds) for scenario, worlds in part_scenarios(part)]
    return MixtureVecEnv(
        parts, seed=args.seed, threads=args.threads, critic_state=critic_state, **reward_overrides(args)
    )


def training_algorithm(args: argparse.Namespace) -> type[PPO]:
    """SB3's PPO (``--dead-uav-samples include``), LivePPO, or AnchoredPPO (``--anchor-kl`` > 0)."""
    if args.dead_uav_samples == "include":
        return PPO
    return AnchoredPPO if args.anchor_kl else LivePPO


def new_model(args: argparse.Namespace, env: Any, tensorboard_log: str | None) -> PPO:
    policy: Any = "MlpPolicy"
    # Adam's multi-tensor implementation: the same update, fewer per-parameter kernel calls.
    policy_kwargs: dict[str, Any] = {"optimizer_kwargs": {"foreach": True}, "log_std_init": args.log_std_init}
    if args.policy != "mlp" or args.normalize_observations:
        layout = env.layout if isinstance(env, MixtureVecEnv) else EntityLayout.of_observation(env.env.scenario)
    if args.policy == "mlp" and args.normalize_observations:
        policy_kwargs["features_extractor_class"] = NormalizedFlattenExtractor
        policy_kwargs["features_extractor_kwargs"] = {"layout": layout}
    if args.policy != "mlp":
        extractor_kwargs: dict[str, Any] = {
            "layout": layout,
            "hidden": args.entity_hidden,
            "pooling": args.entity_pooling,
        }
        if args.normalize_observations:
            extractor_kwargs["normalize"] = True
        if args.policy == "ctde":
            policy = CentralisedCriticPolicy
            extractor_kwargs["state_layout"] = env.state_layout
        else:
            policy_kwargs["features_extractor_class"] = EntityExtractor
        policy_kwargs["features_extractor_kwargs"] = extractor_kwargs
    algorithm = training_algorithm(args)
    model = algorithm(
        policy,
        env,
        n_steps=args.n_steps,
        batch_size=args.batch_size,
        n_epochs=args.n_epochs,
        learning_rate=args.learning_rate,
        gamma=args.gamma,
        gae_lambda=args.gae_lambda,
        seed=args.seed,
        device="cpu",
        policy_kwargs=policy_kwargs,
        tensorboard_log=tensorboard_log,
        verbose=0,
    )
    record_env_options(model, env_options(args))  # saved with the model: played in the same env
    return model


def start_from_init(model: PPO, source: PPO, args: argparse.Namespace) -> None:
    """``model``'s policy takes ``source``'s weights (``--init-from``), then ``--init-log-std``'s
    log-std if given."""
    model.policy.load_state_dict(source.policy.state_dict())
    if args.init_log_std is not None:
        with torch.no_grad():
            model.policy.log_std.fill_(args.init_log_std)


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    torch.set_num_threads(args.torch_threads)
    scenario_label = str(args.scenario)
    env = training_env(args)
    if isinstance(env, MixtureVecEnv) and args.policy == "mlp":
        # The MLP is tied to the mixture's padded target slots: it is evaluated (and recorded) with them.
        args.target_slots = env.layout.kinds[0].slots
    # Evaluated in the env it trains in (the APF level too: the planners act in any action head).
    args.scenario = env_options(args).apply(args.scenario)
    args.eval_max_steps = args.eval_max_steps or args.max_steps
    args.eval_seed_list = list(range(1000, 1000 + args.eval_seeds))
    (args.out / "checkpoints").mkdir(parents=True, exist_ok=True)

    tensorboard_log = None
    if args.tensorboard:
        if importlib.util.find_spec("tensorboard") is None:
            print("--tensorboard: tensorboard is not installed; continuing without it")
        else:
            tensorboard_log = str(args.out / "tb")

    started = time.perf_counter()
    apf_removed = evaluate(args.scenario, uie.APFPolicy, args.eval_seed_list, args.eval_max_steps)
    apf_level = statistics.fmean(apf_removed)
    print(f"APF removes {apf_level:.2f} bits per episode on the eval seeds", flush=True)

    sessions: list[dict[str, Any]] = []
    checkpoint = newest_checkpoint(args.out) if args.resume else None
    if checkpoint is not None:
        model = training_algorithm(args).load(checkpoint, env=env, device="cpu", tensorboard_log=tensorboard_log)
        check_same_env(checkpoint, model, args)
        sessions = previous_sessions(args.out, int(model.num_timesteps))
        for log in ("eval.csv", "updates.csv"):
            keep_rows_up_to(args.out / log, int(model.num_timesteps))
        print(f"resuming from {checkpoint} ({model.num_timesteps} agent-steps)", flush=True)
    else:
        if args.resume:
            print(f"--resume: no checkpoint in {args.out / 'checkpoints'}; starting afresh", flush=True)
        model = new_model(args, env, tensorboard_log)
        if args.init_from is not None:
            source = PPO.load(args.init_from, device="cpu")
            check_same_env(args.init_from, source, args)
            normalized = bool(normalizers(source.policy))
            if normalized != args.normalize_observations:
                raise uie.ParameterError(
                    f"--normalize-observations: {args.init_from} was trained "
                    f"{'with' if normalized else 'without'} the normaliser, the flags give "
                    f"{args.normalize_observations}"
                )
            start_from_init(model, source, args)
            print(f"policy weights from {args.init_from}", flush=True)
            if args.init_log_std is not None:
                print(f"log-std set to {args.init_log_std} (sd {math.exp(args.init_log_std):.3g})", flush=True)
    if isinstance(model, AnchoredPPO):
        # The anchor is the run's starting policy (--init-from's weights in this env's layout,
        # --init-log-std applied), rebuilt so that a resumed run anchors to it too.
        reference = new_model(args, env, None)
        start_from_init(reference, PPO.load(args.init_from, device="cpu"), args)
        model.set_anchor(reference.policy, args.anchor_kl)
        print(f"KL anchor to {args.init_from}, weight {args.anchor_kl}", flush=True)
    if tensorboard_log is None:
        # SB3's default logger makes an empty SB3-<time> folder in the system temp folder per run.
        model.set_logger(Logger(folder=None, output_formats=[]))
    done = int(model.num_timesteps)
    if checkpoint is None:
        # A fresh run replaces the folder's earlier run (its logs start afresh below): a later
        # --resume must not continue the earlier run's checkpoints with this run's logs.
        stale = sorted((args.out / "checkpoints").glob("ppo_*.zip"))
        for path in stale:
            path.unlink()
        if stale:
            print(f"a fresh run in {args.out}: the earlier run's {len(stale)} checkpoint(s) removed", flush=True)
    env.seed(args.seed + done)
    callback = EvalAgainstApf(args, apf_level, started, done)
    warmup = CriticWarmup(args.critic_warmup_steps, args.critic_warmup_learning_rate)
    callbacks: Any = [callback, UpdateLog(args.out / "updates.csv", warmup, append=done > 0), warmup]
    if normalizers(model.policy):
        callbacks.append(NormalizerUpdate(hold_until=args.critic_warmup_steps))
    if args.torch_update_threads is not None:
        callbacks.append(UpdateThreads(args.torch_update_threads, args.torch_threads))
    callbacks = CallbackList(callbacks)
    train_started = time.perf_counter()
    model.learn(
        max(args.total_timesteps - done, 0),
        callback=callbacks,
        reset_num_timesteps=done == 0,
        progress_bar=progress_bar_available() and not args.no_progress,
    )
    train_wall = time.perf_counter() - train_started
    if callback.last_eval != model.num_timesteps:
        callback.evaluate_now()  # the final policy is always on the curve
    save_atomically(model, args.out / "model.zip")
    plot_learning_curve(args.out / "eval.csv", args.out / "learning_curve.png", scenario_label, apf_level)
    sessions.append(
        {"from_agent_steps": done, "to_agent_steps": int(model.num_timesteps), "train_wall_s": round(train_wall, 1)}
    )
    wall = sum(s["train_wall_s"] for s in sessions)
    options = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items() if k not in ("scenario", "out")}
    run = {
        "scenario": scenario_label,
        "target_slots": args.target_slots,
        "seed": args.seed,
        "policy": args.policy,
        "agent_steps": int(model.num_timesteps),
        "train_wall_s": round(wall, 1),
        "agent_steps_per_s": round(model.num_timesteps / wall, 1) if wall > 0 else math.nan,
        "sub_envs": env.num_envs,
        "apf_eval_entropy_removed_bits": apf_level,
        "sessions": sessions,
        "options": options,
    }
    (args.out / "run.json").write_text(json.dumps(run, indent=1))
    print(
        f"saved {args.out / 'model.zip'}; {run['agent_steps']} agent-steps in {wall:.0f} s of training "
        "(wall time of learn() over every session, its evaluations and checkpoints included)"
    )


if __name__ == "__main__":
    main()
