"""The command line of baselines/ppo.py, shared in part with imitate.py: the options, their
bounds, and the checks that need the engine (scenarios, parts, the env options, a starting
checkpoint), each refusing a bad value with one line naming it before any work."""

from __future__ import annotations

import argparse
import io
import zipfile
from pathlib import Path
from typing import Any

import torch

import uav_info_env as uie
from baselines import script_options
from baselines.checkpoints import checkpoint_damage
from baselines.script_options import MAX_SEED, MAX_THREADS, MAX_WORLDS, Float, Int, PathValue
from uav_info_env.cli import HelpFormatter
from uav_info_env.envs.env_args import ACTION_KINDS, resolve_env_args
from uav_info_env.train.checkpoint_env import EnvOptions, model_env_options, read_env_options

ROOT = Path(__file__).resolve().parents[1]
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
    "target_line_of_sight": "--target-line-of-sight",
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
    parser.add_argument(
        "--target-line-of-sight",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="observation.target_line_of_sight: each target slot says whether an obstacle hides the target "
        "(None: the scenarios')",
    )


def add_num_worlds(parser: argparse.ArgumentParser, default: int) -> None:
    """``--num-envs`` (``--num-worlds``, its old name): the training worlds of one batch step
    when the config has no parts."""
    parser.add_argument(
        "--num-envs",
        "--num-worlds",
        dest="num_worlds",
        type=Int(1, MAX_WORLDS),
        default=default,
        help="worlds per batch step (without parts); --num-worlds is the old name",
    )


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


def build_parser(description: str | None = None) -> argparse.ArgumentParser:
    """baselines/ppo.py's parser, its help led by `description` (the script's docstring)."""
    parser = argparse.ArgumentParser(description=description, formatter_class=HelpFormatter)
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
    add_num_worlds(parser, default=256)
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


def check_same_env(source: Path, model: Any, args: argparse.Namespace) -> None:
    """Refuse a checkpoint (``--resume``, ``--init-from``) recorded with other env options than the
    flags give (one without a record counts as all-default), naming the first differing flag."""
    theirs, ours = model_env_options(model) or EnvOptions(), env_options(args)
    for name, flag in ENV_OPTION_FLAGS.items():
        if getattr(theirs, name) != getattr(ours, name):
            raise uie.ParameterError(
                f"{flag}: {source} was trained with {getattr(theirs, name)!r}, the flags give {getattr(ours, name)!r}"
            )
