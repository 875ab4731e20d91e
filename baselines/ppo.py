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
import csv
import importlib.util
import io
import json
import math
import os
import re
import statistics
import time
import warnings
import zipfile
import zlib
from pathlib import Path
from typing import Any

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("train", "torch", "stable_baselines3")

import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import Logger

import uav_info_env as uie
from baselines import script_options
from baselines.script_options import MAX_SEED, MAX_THREADS, MAX_WORLDS, Float, Int, PathValue
from uav_info_env.cli import HelpFormatter
from uav_info_env.envs.env_args import ACTION_KINDS, resolve_env_args
from uav_info_env.train.anchor import AnchoredPPO
from uav_info_env.train.checkpoint_env import EnvOptions, model_env_options, read_env_options, record_env_options
from uav_info_env.train.entity_layout import EntityLayout
from uav_info_env.train.nets import CentralisedCriticPolicy, EntityExtractor
from uav_info_env.train.normalize import NormalizedFlattenExtractor, NormalizerUpdate, normalizers
from uav_info_env.train.sb3 import LivePPO, PPOPolicy, UavSb3VecEnv, UpdateThreads
from uav_info_env.train.sb3_mixture import MixtureVecEnv
from uav_info_env.train.warmup import CriticWarmup

ROOT = Path(__file__).resolve().parents[1]
EVAL_FIELDS = [
    "agent_steps",
    "wall_s",
    "ppo_entropy_removed_bits",
    "ppo_entropy_removed_sd",
    "apf_entropy_removed_bits",
    "train_episode_return",
]


def entropy_removed(scenario: Any, make_policy: Any, seed: int, max_steps: int | None) -> float:
    """Bits of global entropy one episode of ``make_policy(env)`` removes (ParallelEnv)."""
    env = uie.parallel_env(scenario=scenario, max_steps=max_steps)
    policy = make_policy(env)
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    start = env.metrics()["global_entropy"]
    while env.agents:
        observations, *_ = env.step(policy(observations))
    removed = start - env.metrics()["global_entropy"]
    env.close()
    return removed


def evaluate(scenario: Any, make_policy: Any, seeds: list[int], max_steps: int | None) -> list[float]:
    return [entropy_removed(scenario, make_policy, s, max_steps) for s in seeds]


class EvalAgainstApf(BaseCallback):
    """Every ``every`` agent-steps: checkpoint, evaluate, append a row to ``eval.csv``."""

    def __init__(self, args: argparse.Namespace, apf_level: float, started: float, done: int = 0) -> None:
        """``done``: agent-steps already trained (a resumed run appends to its ``eval.csv``)."""
        super().__init__()
        self.args = args
        self.apf_level = apf_level
        self.started = started
        self.next_eval = (done // args.eval_every + 1) * args.eval_every
        self.last_eval = done if done else -1
        self.csv_path = args.out / "eval.csv"
        if not done:
            with open(self.csv_path, "w", newline="") as f:
                csv.writer(f).writerow(EVAL_FIELDS)

    def _on_training_start(self) -> None:
        # A run started from trained weights (--init-from) puts their level on the curve first.
        if self.last_eval < 0 and self.args.init_from is not None:
            self.evaluate_now()

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.next_eval:
            self.next_eval += self.args.eval_every
            self.evaluate_now()
        return True

    def evaluate_now(self) -> None:
        args = self.args
        # The model's count: after a rollout it may be below the callback's copy (LivePPO takes
        # a step's dead samples off after the callbacks have seen it).
        self.num_timesteps = self.model.num_timesteps
        self.last_eval = self.num_timesteps
        save_atomically(self.model, args.out / "checkpoints" / f"ppo_{self.num_timesteps}.zip")
        removed = evaluate(
            args.scenario, lambda env: PPOPolicy(env, self.model), args.eval_seed_list, args.eval_max_steps
        )
        returns = [info["r"] for info in self.model.ep_info_buffer]
        row = [
            self.num_timesteps,
            round(time.perf_counter() - self.started, 1),
            statistics.fmean(removed),
            statistics.stdev(removed) if len(removed) > 1 else 0.0,
            self.apf_level,
            statistics.fmean(returns) if returns else math.nan,
        ]
        with open(self.csv_path, "a", newline="") as f:
            csv.writer(f).writerow(row)
        if self.logger is not None:
            self.logger.record("eval/entropy_removed_bits", row[2])
            self.logger.record("eval/apf_entropy_removed_bits", self.apf_level)
        print(
            f"[eval] {self.num_timesteps} agent-steps, {row[1]:.0f} s since this session started (wall, the "
            f"APF reference included): PPO removes {row[2]:.2f} bits "
            f"per episode (APF {self.apf_level:.2f}), train return {row[5]:.3g}",
            flush=True,
        )


UPDATE_FIELDS = ["agent_steps", "actor_frozen", "learning_rate", "value_loss", "explained_variance",
                 "approx_kl", "clip_fraction", "policy_gradient_loss", "std", "anchor_kl"]  # fmt: skip


class UpdateLog(BaseCallback):
    """Appends each PPO update's statistics (SB3's ``train/*`` log values) to ``updates.csv``:
    read when the next rollout starts and at the end, before the logger drops them."""

    def __init__(self, path: Path, warmup: CriticWarmup, append: bool) -> None:
        super().__init__()
        self.path, self.warmup = path, warmup
        if not append:
            with open(path, "w", newline="") as f:
                csv.writer(f).writerow(UPDATE_FIELDS)

    def _write(self) -> None:
        values = self.logger.name_to_value
        if "train/value_loss" not in values:
            return
        row = [self.model.num_timesteps, int(self.warmup.frozen)]
        row += [values.get(f"train/{name}", math.nan) for name in UPDATE_FIELDS[2:]]
        with open(self.path, "a", newline="") as f:
            csv.writer(f).writerow(row)
        values.pop("train/value_loss")

    def _on_rollout_start(self) -> None:
        self._write()

    def _on_training_end(self) -> None:
        self._write()

    def _on_step(self) -> bool:
        return True


def plot_learning_curve(csv_path: Path, png_path: Path, scenario: str, apf_level: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    steps = [int(r["agent_steps"]) for r in rows]
    mean = [float(r["ppo_entropy_removed_bits"]) for r in rows]
    sd = [float(r["ppo_entropy_removed_sd"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    ax.plot(steps, mean, marker="o", label="PPO (deterministic)")
    ax.fill_between(steps, [m - s for m, s in zip(mean, sd)], [m + s for m, s in zip(mean, sd)], alpha=0.2)
    ax.axhline(apf_level, color="tab:red", linestyle="--", label="APF planner")
    ax.set_xlabel("agent-steps")
    ax.set_ylabel("entropy removed per episode (bits)")
    ax.set_title(f"PPO on {scenario} (eval seeds, ± 1 sd)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png_path)
    plt.close(fig)


def progress_bar_available() -> bool:
    """SB3's progress bar needs tqdm and rich."""
    return all(importlib.util.find_spec(m) is not None for m in ("tqdm", "rich"))


POLICIES = ("mlp", "entity", "ctde")
MAX_SLOTS = 4096  # the engine's bound on observation slots
MAX_STEPS = 2**64 - 1  # the engine's step counter
MAX_HIDDEN = 4096  # entity encoder width: the network's size grows with its square
MAX_ROLLOUT = 2**20  # rollout steps per sub-env (SB3 allocates them per sub-env up front)
LOG_STD_BOUND = 20.0  # a Gaussian sd between e^-20 and e^20
# The env options set on every scenario of the training distribution and recorded in the
# checkpoint (uav_info_env.train.checkpoint_env), by flag.
ENV_OPTION_FLAGS = {
    "action_kind": "--action-kind", "budget_distance": "--budget-distance",
    "relative_scale": "--relative-scale", "uav_slots": "--uav-slots", "target_slots": "--target-slots",
}  # fmt: skip


def add_env_option_flags(parser: argparse.ArgumentParser) -> None:
    """The env-option flags (shared with imitate.py); None: the scenarios' own values."""
    parser.add_argument(
        "--action-kind",
        choices=ACTION_KINDS,
        default=None,
        help="action head of every UAV: a command kind, or tracked_velocity (None: the scenarios')",
    )
    parser.add_argument(
        "--budget-distance",
        type=Float(),
        default=None,
        help="budget.distance, m per UAV (0: none; None: the scenarios')",
    )
    parser.add_argument(
        "--relative-scale",
        type=Float(),
        default=None,
        help="observation.relative_scale, m (0: the workspace diagonal; None: the scenarios')",
    )
    parser.add_argument(
        "--uav-slots", type=Int(0, MAX_SLOTS), default=None, help="observation.uav_slots (None: the scenarios')"
    )
    parser.add_argument(
        "--target-slots", type=Int(1, MAX_SLOTS), default=None,
        help="observation.target_slots (None: the scenario's; K slots let an mlp checkpoint play any scenario; "
        "not with parts, which observe their largest target count)",
    )  # fmt: skip


def env_options(args: argparse.Namespace) -> EnvOptions:
    """The env options the flags give, validated (a bad one raises ParameterError naming its flag)."""
    options = EnvOptions(**{name: getattr(args, name) for name in ENV_OPTION_FLAGS})
    options.check(ENV_OPTION_FLAGS.__getitem__)
    return options


def check_env_flags(args: argparse.Namespace) -> None:
    """The env-option flags as given on the command line or in the config file: valid, and no
    ``--target-slots`` with parts (a mixture observes its largest target count)."""
    env_options(args)
    if args.parts is not None and args.target_slots is not None:
        raise uie.ParameterError("--target-slots: a mixture (parts) observes its largest target count")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--config", type=PathValue(), help="TOML file of options (underscored names) and parts")
    parser.add_argument("--scenario", default="paper_heterogeneous", help="built-in name or TOML path")
    parser.add_argument("--seed", type=Int(0, MAX_SEED), default=0, help="training seed")
    parser.add_argument(
        "--policy",
        choices=POLICIES,
        default="mlp",
        help="network: MLP over slots, entity encoder, or entity encoder + centralised critic",
    )
    parser.add_argument("--entity-hidden", type=Int(1, MAX_HIDDEN), default=64, help="entity encoder width per part")
    parser.add_argument(
        "--entity-pooling",
        choices=("deepset", "attention"),
        default="deepset",
        help="how the entity encoder pools a kind's slots: masked mean and max, or the own state's attention",
    )
    parser.add_argument(
        "--normalize-observations",
        action=argparse.BooleanOptionalAction,
        default=False,
        help="a running mean/variance normaliser in front of the network (masks and padding untouched), "
        "saved with the checkpoint (uav_info_env.train.normalize)",
    )
    parser.add_argument("--total-timesteps", type=Int(1), default=1_000_000, help="agent-steps")
    parser.add_argument(
        "--num-envs",
        "--num-worlds",
        dest="num_worlds",
        type=Int(1, MAX_WORLDS),
        default=256,
        help="worlds per batch step (without parts); --num-worlds is the old name",
    )
    add_env_option_flags(parser)
    parser.add_argument("--team-share", type=Float(), default=None, help="reward.team_share (default: the scenario's)")
    parser.add_argument(
        "--distance-penalty", type=Float(), default=None, help="reward.distance_penalty per m (default: the scenario's)"
    )
    parser.add_argument(
        "--max-steps", type=Int(1, MAX_STEPS), default=1500, help="training episode limit (the suite's)"
    )
    parser.add_argument("--eval-every", type=Int(1), default=100_000, help="agent-steps between evaluations")
    parser.add_argument("--eval-seeds", type=Int(1), default=3, help="evaluation episodes (seeds 1000..)")
    parser.add_argument(
        "--eval-max-steps", type=Int(1, MAX_STEPS), default=None, help="evaluation episode limit (None: --max-steps)"
    )
    parser.add_argument("--n-steps", type=Int(1, MAX_ROLLOUT), default=256, help="rollout length per sub-env")
    parser.add_argument("--batch-size", type=Int(2), default=1024, help="PPO minibatch size")
    parser.add_argument("--n-epochs", type=Int(1), default=5, help="PPO epochs per rollout")
    parser.add_argument(
        "--learning-rate", type=Float(0.0, open_low=True), default=3e-4, help="Adam's step size (SB3's default)"
    )
    parser.add_argument(
        "--init-from",
        type=PathValue(),
        default=None,
        help="a checkpoint (e.g. imitate.py's model.zip) whose policy weights, log-std included, start the run; "
        "the network options must match it (None: fresh weights)",
    )
    parser.add_argument(
        "--critic-warmup-steps", type=Int(0), default=0,
        help="agent-steps during which only the value function learns (the actor, log-std and the extractor "
        "it shares with the critic frozen), e.g. after --init-from; 0: none",
    )  # fmt: skip
    parser.add_argument(
        "--critic-warmup-learning-rate", type=Float(0.0, open_low=True), default=None,
        help="Adam's step size during the critic warm-up (None: --learning-rate)",
    )  # fmt: skip
    parser.add_argument(
        "--anchor-kl", type=Float(0.0), default=0.0,
        help="weight of the KL of the --init-from policy (frozen) to the current one in PPO's loss "
        "(uav_info_env.train.anchor.AnchoredPPO; needs --init-from and --dead-uav-samples exclude); 0: none",
    )  # fmt: skip
    parser.add_argument(
        "--init-log-std", type=Float(-LOG_STD_BOUND, LOG_STD_BOUND), default=None,
        help="log of the Gaussian policy's sd set after loading --init-from's weights (None: the checkpoint's)",
    )  # fmt: skip
    parser.add_argument(
        "--gamma", type=Float(0.0, 1.0, open_low=True), default=0.99, help="discount per decision step, in (0, 1]"
    )
    parser.add_argument("--gae-lambda", type=Float(0.0, 1.0), default=0.95, help="GAE lambda, in [0, 1]")
    parser.add_argument(
        "--log-std-init",
        type=Float(-LOG_STD_BOUND, LOG_STD_BOUND),
        default=0.0,
        help="initial log of the Gaussian policy's sd (0: SB3's, sd 1)",
    )
    parser.add_argument(
        "--dead-uav-samples",
        choices=("exclude", "include"),
        default="exclude",
        help="exclude: dead UAVs' zero-observation samples are in no minibatch and no agent-step count "
        "(LivePPO); include: SB3's PPO as is, every sample trained on and counted",
    )
    parser.add_argument("--threads", type=Int(0, MAX_THREADS), default=1, help="batch engine threads (0: all cores)")
    parser.add_argument("--torch-threads", type=Int(1, MAX_THREADS), default=1, help="torch intra-op threads")
    parser.add_argument(
        "--torch-update-threads",
        type=Int(1, MAX_THREADS),
        default=None,
        help="torch threads during each PPO update, --torch-threads during rollouts (None: --torch-threads throughout)",
    )
    parser.add_argument("--out", type=PathValue(), default=ROOT / "out" / "ppo", help="output folder")
    parser.add_argument("--resume", action="store_true", help="continue from OUT/checkpoints' newest")
    parser.add_argument("--tensorboard", action="store_true", help="log to OUT/tb (needs tensorboard)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    return parser


def parse_with_config(parser: argparse.ArgumentParser, argv: list[str] | None) -> argparse.Namespace:
    """The command line over ``--config``'s file (options with underscores, plus ``parts``) over
    the parser's defaults, every value of either checked by the parser's own schema
    (``script_options``); an option the parser does not know is refused."""
    return script_options.parse_with_config(parser, argv)


# The reward and episode options, by flag, as scenario overrides.
SCENARIO_FLAGS = {"team_share": ("--team-share", "reward__team_share"),
                  "distance_penalty": ("--distance-penalty", "reward__distance_penalty"),
                  "max_steps": ("--max-steps", "max_steps")}  # fmt: skip


def check_training(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """What needs the engine to check, before any work (shared with imitate.py): the env
    options, ``--scenario`` and every part of the training distribution resolve to scenarios,
    and the reward and episode options are valid on them; else ``parser.error`` naming the flag
    or the part."""
    try:
        check_env_flags(args)
        options = env_options(args)
    except uie.ParameterError as error:
        parser.error(str(error))
    try:
        args.parts = script_options.check_parts(args.parts)
    except ValueError as error:
        parser.error(f"{args.config}: {error}")
    scenarios = [("--scenario", args.scenario)]
    for i, part in enumerate(args.parts or []):
        if "generate" in part:
            try:
                scenarios += [(f"parts[{i}].generate", scenario) for scenario, _ in part_scenarios(part)]
            except (uie.UavInfoError, ValueError, TypeError, OverflowError) as error:
                parser.error(f"{args.config}: parts[{i}].generate: {error}")
        else:
            scenarios.append((f"parts[{i}].scenario", part["scenario"]))
    for label, scenario in scenarios:
        where = label if label == "--scenario" else f"{args.config}: {label}"
        try:
            scenario = uie.load_scenario(scenario) if isinstance(scenario, (str, Path)) else scenario
        except OSError as error:
            parser.error(f"{where}: cannot read {scenario}: {error.strerror or error}")
        except (uie.UavInfoError, ValueError) as error:
            parser.error(f"{where}: {error}")
        try:
            scenario = options.apply(scenario)
        except (uie.UavInfoError, ValueError) as error:
            parser.error(f"{where}: with the env options: {error}")
        for name, (flag, override) in SCENARIO_FLAGS.items():
            value = getattr(args, name, None)
            if value is None:
                continue
            try:
                resolve_env_args(scenario, **{override: value})
            except (uie.UavInfoError, ValueError, OverflowError) as error:
                parser.error(f"{flag}: {error}")
    if getattr(args, "init_from", None) is not None:
        check_init_from(parser, args, options)
    given = {
        "--anchor-kl": bool(getattr(args, "anchor_kl", 0.0)),
        "--init-log-std": getattr(args, "init_log_std", None) is not None,
    }
    for flag in (flag for flag, on in given.items() if on and getattr(args, "init_from", None) is None):
        parser.error(f"{flag}: needs --init-from (the policy it applies to)")
    if given["--anchor-kl"] and getattr(args, "dead_uav_samples", "exclude") != "exclude":
        parser.error("--anchor-kl: needs --dead-uav-samples exclude (AnchoredPPO is a LivePPO)")
    if args.out.exists() and not args.out.is_dir():
        parser.error(f"--out: {args.out} is not a folder")


def check_init_from(parser: argparse.ArgumentParser, args: argparse.Namespace, options: EnvOptions) -> None:
    """``--init-from``: a whole checkpoint recorded with the env options the flags give (its
    record read without loading its network), with a normaliser if and only if the flags ask
    for one; else ``parser.error``."""
    source = args.init_from
    if not source.is_file():
        parser.error(f"--init-from: no checkpoint at {source}")
    damage = checkpoint_damage(source)
    if damage is not None:
        parser.error(f"--init-from: {source} is not a whole checkpoint ({damage})")
    try:
        theirs = read_env_options(source) or EnvOptions()
    except uie.ParameterError as error:
        parser.error(f"--init-from: {source}: {error}")
    for name, flag in ENV_OPTION_FLAGS.items():
        if getattr(theirs, name) != getattr(options, name):
            parser.error(
                f"{flag}: {source} was trained with {getattr(theirs, name)!r}, the flags give {getattr(options, name)!r}"
            )
    try:  # the weights alone (tensors only), for whether a normaliser is among them
        with zipfile.ZipFile(source) as archive:
            weights = torch.load(io.BytesIO(archive.read("policy.pth")), map_location="cpu", weights_only=True)
    except Exception as error:  # noqa: BLE001 - whatever torch.load raises, the weights are unreadable
        parser.error(f"--init-from: {source}: its weights cannot be read ({type(error).__name__}: {error})")
    normalized = any(key.endswith("normalizer.own_count") for key in weights)
    if normalized != args.normalize_observations:
        parser.error(
            f"--normalize-observations: {source} was trained {'with' if normalized else 'without'} "
            f"the normaliser, the flags give {args.normalize_observations}"
        )


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The command line over the config file over the defaults, every value checked before any
    work (``parser.error``: one line, exit status 2)."""
    parser = build_parser()
    args = parse_with_config(parser, argv)
    check_training(parser, args)
    return args


def reward_overrides(args: argparse.Namespace) -> dict[str, Any]:
    overrides: dict[str, Any] = {"max_steps": args.max_steps}
    if args.team_share is not None:
        overrides["reward__team_share"] = args.team_share
    if args.distance_penalty is not None:
        overrides["reward__distance_penalty"] = args.distance_penalty
    return overrides


def part_scenarios(part: dict[str, Any]) -> list[tuple[Any, int]]:
    """A checked part's (scenario, worlds) sub-parts: itself, or with ``layout = "per_world"``
    one world per map, world j's map generated at ``episode_seed(generate.seed, j)``."""
    if "scenario" in part:
        return [(part["scenario"], int(part["num_worlds"]))]
    spec = part["generate"]
    if part.get("layout", "fixed") == "fixed":
        return [(uie.generate_scenario(**spec), int(part["num_worlds"]))]
    seed = spec.get("seed", 0)
    return [(uie.generate_scenario(**dict(spec, seed=uie.episode_seed(seed, j))), 1) for j in range(part["num_worlds"])]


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


def check_same_env(source: Path, model: Any, args: argparse.Namespace) -> None:
    """Refuse a checkpoint (``--resume``, ``--init-from``) recorded with other env options than the
    flags give (one without a record counts as all-default), naming the first differing flag."""
    theirs, ours = model_env_options(model) or EnvOptions(), env_options(args)
    for name, flag in ENV_OPTION_FLAGS.items():
        if getattr(theirs, name) != getattr(ours, name):
            raise uie.ParameterError(
                f"{flag}: {source} was trained with {getattr(theirs, name)!r}, the flags give {getattr(ours, name)!r}"
            )


def newest_checkpoint(out: Path) -> Path | None:
    """The newest intact checkpoint in ``OUT/checkpoints``; a damaged newer one (a run killed
    while saving it, a bad copy) is skipped with a warning."""
    found = [
        (int(m.group(1)), p)
        for p in out.glob("checkpoints/ppo_*.zip")
        if (m := re.fullmatch(r"ppo_(\d+)\.zip", p.name))
    ]
    for _, path in sorted(found, reverse=True):
        damage = checkpoint_damage(path)
        if damage is None:
            return path
        warnings.warn(f"--resume: {path} is damaged ({damage}); skipped", stacklevel=2)
    return None


# What SB3 writes into every checkpoint and reads back.
CHECKPOINT_MEMBERS = ("data", "policy.pth")


def checkpoint_damage(path: Path) -> str | None:
    """Why ``path`` is not a whole SB3 checkpoint (not a zip, a member's checksum wrong, a member
    missing), or None."""
    try:
        with zipfile.ZipFile(path) as archive:
            bad = archive.testzip()
            names = set(archive.namelist())
    except (zipfile.BadZipFile, OSError, EOFError, ValueError, RuntimeError, zlib.error) as error:
        return f"{type(error).__name__}: {error}"
    if bad is not None:
        return f"member {bad!r} fails its checksum"
    missing = [m for m in CHECKPOINT_MEMBERS if m not in names]
    return f"no {missing} member" if missing else None


def save_atomically(model: Any, path: Path) -> None:
    """``model.save(path)`` through a temporary file renamed over ``path``: a run killed while
    saving leaves the previous file, never part of one."""
    partial = path.with_name(path.name + ".partial")
    with open(partial, "wb") as f:
        model.save(f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(partial, path)


def keep_rows_up_to(path: Path, done: int, column: str = "agent_steps") -> None:
    """Drop the rows of ``path`` (a CSV) written after ``done`` agent-steps: a resumed run
    continues from its checkpoint, not from what a later, lost one had logged."""
    if not path.exists():
        return
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or column not in rows[0]:
        return
    index = rows[0].index(column)
    kept = [rows[0]] + [r for r in rows[1:] if len(r) > index and r[index].isdigit() and int(r[index]) <= done]
    if len(kept) != len(rows):
        partial = path.with_name(path.name + ".partial")
        with open(partial, "w", newline="") as f:
            csv.writer(f).writerows(kept)
        os.replace(partial, path)


def previous_sessions(out: Path, done: int) -> list[dict[str, Any]]:
    """The training sessions ``OUT/run.json`` records, up to ``done`` agent-steps (a session that
    went past a lost checkpoint ends at ``done``); none if the file is missing or unreadable."""
    path = out / "run.json"
    if not path.exists():
        return []
    try:
        sessions = json.loads(path.read_text()).get("sessions", [])
        kept = [
            dict(s, to_agent_steps=min(int(s["to_agent_steps"]), done))
            for s in sessions
            if int(s["from_agent_steps"]) < done
        ]
    except (ValueError, TypeError, KeyError, AttributeError, OSError) as error:
        warnings.warn(f"--resume: {path} is unreadable ({error}); its sessions are not counted", stacklevel=2)
        return []
    return kept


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
