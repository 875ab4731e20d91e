"""Imitate a reference planner: behaviour cloning, then DAgger, into the network PPO trains.

    .venv/bin/python -m baselines.imitate --config baselines/configs/imitate_entity.toml --seed 0
    .venv/bin/python -m baselines.imitate --config baselines/configs/imitate_entity.toml --seed 0 --resume
    .venv/bin/python -m uav_info_env.benchmark --policy out/imitate/model.zip

A run is its config file (``baselines/configs/imitate_*.toml``: any option below, with
underscores, plus ``parts``, the training distribution as for ``ppo.py``) and ``--seed``; flags
given on the command line override the file, both checked by ``ppo.py``'s schema before any work.

Round 0 is behaviour cloning: the expert (``--expert``: ``informative_greedy`` by default;
``lookahead``, the look-ahead planner over the informative greedy with its default parameters,
``lookahead[field=value,...]`` with some of them changed as the leaderboard names them
(``lookahead[horizon=0]``: rollouts to the end of the budget) or ``lookahead_privileged``, the
look-ahead's distance budget being each training world's ``budget.distance``
(``--budget-distance`` when given); ``apf``; or ``privileged_routing``; the two privileged ones
know the hidden classes or the whole world: upper references, not fair teachers) flies every
world of the training distribution for ``--steps-per-round`` batch steps and its actions
are recorded beside the observations. Each later round is a DAgger round: every UAV follows the
current network, except that at each step it takes the expert's action with probability
``--beta ** round``, and the expert labels every state visited. The expert is the batched
reference policy (``uav_info_env.policies.Batch*Policy``): one Rust call per batch of worlds and
step labels every UAV of every world, whoever flies it. Samples of dead UAVs (the zero
observations a collided UAV sees until its world resets) are not recorded. After each round the
network is fitted to all the samples so far (the aggregated data set): ``--epochs`` passes of
minibatches of ``--batch-size``, Adam at ``--learning-rate``, mean squared error between the
policy's action mean (what it plays deterministically) and the expert's action, with
``--validation-fraction`` of each round's samples held out to report the loss on unseen states.

The env options (``--action-kind``, ``--budget-distance``, ``--relative-scale``, ``--uav-slots``,
``--target-slots``) are ``ppo.py``'s: set on every scenario of the training distribution and
recorded in the checkpoint. The experts act in the UAVs' action head, so with
``--action-kind tracked_velocity`` the labels are the desired velocity and yaw rate each expert
plans (normalised by max_speed and max_yaw_rate), not its commands.

The network is an SB3 PPO policy, built exactly as ``ppo.py`` builds it (``--policy entity``:
the entity encoder, which plays any layout; ``mlp``: an MLP over the mixture's padded slots), so
``model.zip`` is a checkpoint the leaderboard plays with ``--ppo`` and ``ppo.py`` can fine-tune.
Its log-std is set to ``--log-std`` (the initial exploration of a PPO fine-tune); its value head is
not trained.

This is a compact DAgger loop over torch rather than the ``imitation`` library: that library
pins older Gymnasium and SB3 releases than this package needs, so it cannot share the
virtualenv.

Outputs in ``--out``: ``model.zip``, ``rounds/round_K.zip`` (the network after round K),
``dataset.npz`` (the aggregated samples), ``imitate.csv`` (per round: samples, training and
validation loss, wall time, and the entropy the network removes on ``--eval-seeds`` episodes of
``--scenario`` against the expert's on the same seeds) and ``run.json`` (the budget: samples,
wall time per session, every option). A round's outputs are written once it has finished, its
data set last (it names its round): ``--resume`` continues after the last finished round, and a
run that fails in its first round leaves nothing.

The worlds fly on from round to round (auto-resetting when an episode ends), so the rounds
together cover ``rounds * steps_per_round`` steps of the episodes: give ``--max-steps`` or more
to see whole episodes. A resumed run restarts the worlds from fresh episodes, seeded by the seed
and the round, so it is reproducible but not identical to an uninterrupted one.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
import statistics
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("train", "torch", "stable_baselines3")

import torch
from stable_baselines3 import PPO

from baselines import checkpoints, ppo, ppo_callbacks, ppo_options, script_options
from baselines.script_options import MAX_SEED, MAX_THREADS, Float, Int, PathValue
from uav_info_env import policies
from uav_info_env.benchmark.errors import PolicyError
from uav_info_env.benchmark.policy import LOOKAHEAD, lookahead_params, names_lookahead
from uav_info_env.cli import HelpFormatter, progress, say
from uav_info_env.train.sb3 import PPOPolicy, live_rows

ROOT = Path(__file__).resolve().parents[1]
# The expert's batched form (labels) and single-world form (evaluation), by name.
EXPERTS = {
    "informative_greedy": (policies.BatchInformativeGreedyPolicy, policies.InformativeGreedyPolicy),
    "apf": (policies.BatchAPFPolicy, policies.APFPolicy),
    "privileged_routing": (policies.BatchPrivilegedRoutingPolicy, policies.PrivilegedRoutingPolicy),
    "lookahead": (policies.BatchLookaheadPolicy, policies.LookaheadPolicy),
}


class Expert:
    """An expert's name (`EXPERTS`), or the look-ahead as the leaderboard names it:
    ``lookahead[field=value,...]`` with some `LookaheadParams` fields changed
    (``lookahead[horizon=0]``) or a named setting (``lookahead_privileged``, given the hidden
    classes: an upper reference, not a fair teacher)."""

    __name__ = "expert"

    def __call__(self, text: str) -> str:
        return self.check(text)

    def check(self, value: Any) -> str:
        if not isinstance(value, str):
            raise argparse.ArgumentTypeError(f"expected an expert's name, got {value!r}")
        if value in EXPERTS:
            return value
        if names_lookahead(value):
            try:
                lookahead_params(value)
            except PolicyError as error:
                raise argparse.ArgumentTypeError(str(error).removeprefix("policy: ")) from None
            return value
        raise argparse.ArgumentTypeError(
            f"expected one of {sorted(EXPERTS)} or lookahead[field=value,...], got {value!r}"
        )


def expert_factory(expert: str, batched: bool) -> Any:
    """The checked ``expert``'s policy class (``batched``: its batched form), its parameters bound."""
    base = LOOKAHEAD if names_lookahead(expert) else expert
    factory = EXPERTS[base][0 if batched else 1]
    if base != expert:
        params = lookahead_params(expert)
        return lambda env: factory(env, params=params)
    return factory


CSV_FIELDS = [
    "round", "samples", "round_samples", "train_loss", "validation_loss", "wall_s",
    "entropy_removed_bits", "expert_entropy_removed_bits",
]  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--config", type=PathValue(), help="TOML file of options (underscored names) and parts")
    parser.add_argument(
        "--scenario", default="paper_heterogeneous", help="training scenario without parts, and the evaluation scenario"
    )
    parser.add_argument(
        "--seed", type=Int(0, MAX_SEED), default=0, help="run seed (worlds, mixing, minibatch order, initial weights)"
    )
    parser.add_argument(
        "--expert",
        type=Expert(),
        default="informative_greedy",
        help=f"the planner imitated: one of {sorted(EXPERTS)}, or lookahead[field=value,...] (e.g. lookahead[horizon=0])",
    )
    parser.add_argument("--policy", choices=("entity", "mlp"), default="entity", help="network (as ppo.py's)")
    parser.add_argument(
        "--entity-hidden", type=Int(1, ppo_options.MAX_HIDDEN), default=64, help="entity encoder width per part"
    )
    parser.add_argument(
        "--entity-pooling",
        choices=("deepset", "attention"),
        default="deepset",
        help="how the entity encoder pools a kind's slots (as ppo.py's)",
    )
    ppo_options.add_env_option_flags(parser)
    ppo_options.add_num_worlds(parser, default=64)
    parser.add_argument(
        "--max-steps", type=Int(1, ppo_options.MAX_STEPS), default=1500, help="episode limit of the training worlds"
    )
    parser.add_argument(
        "--rounds", type=Int(1), default=3, help="rounds: behaviour cloning, then rounds-1 DAgger rounds"
    )
    parser.add_argument("--steps-per-round", type=Int(1), default=200, help="batch steps of every world per round")
    parser.add_argument(
        "--beta",
        type=Float(0.0, 1.0),
        default=0.5,
        help="in round K a UAV takes the expert's action with probability beta**K, in [0, 1]",
    )
    parser.add_argument("--epochs", type=Int(1), default=4, help="passes over the aggregated samples per round")
    parser.add_argument("--batch-size", type=Int(1), default=4096, help="minibatch size")
    parser.add_argument("--learning-rate", type=Float(0.0, open_low=True), default=1e-3, help="Adam's step size")
    parser.add_argument(
        "--validation-fraction",
        type=Float(0.0, 0.5),
        default=0.05,
        help="share of each round's samples held out, in [0, 0.5]",
    )
    parser.add_argument(
        "--log-std",
        type=Float(-ppo_options.LOG_STD_BOUND, ppo_options.LOG_STD_BOUND),
        default=-1.0,
        help="the saved policy's log-std (PPO fine-tuning's initial noise)",
    )
    parser.add_argument(
        "--eval-seeds", type=Int(0), default=2, help="evaluation episodes per round (seeds 1000..; 0: none)"
    )
    parser.add_argument(
        "--eval-max-steps",
        type=Int(1, ppo_options.MAX_STEPS),
        default=None,
        help="evaluation episode limit (None: --max-steps)",
    )
    parser.add_argument("--threads", type=Int(0, MAX_THREADS), default=1, help="batch engine threads (0: all cores)")
    parser.add_argument("--torch-threads", type=Int(1, MAX_THREADS), default=2, help="torch intra-op threads")
    parser.add_argument("--out", type=PathValue(), default=ROOT / "out" / "imitate", help="output folder")
    parser.add_argument("--resume", action="store_true", help="continue after OUT/rounds' newest")
    return parser


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The command line over the config file over the defaults, every value checked before any
    work (``parser.error``: one line, exit status 2)."""
    parser = build_parser()
    args = script_options.parse_with_config(parser, argv)
    ppo_options.check_training(parser, args)
    return args


def ppo_args(args: argparse.Namespace) -> argparse.Namespace:
    """``ppo.py``'s options for the same network and training distribution (its defaults
    otherwise), so that the env and the model are built as PPO builds them."""
    built = ppo.parse_args(
        ["--policy", args.policy, "--entity-hidden", str(args.entity_hidden), "--entity-pooling", args.entity_pooling,
         "--seed", str(args.seed),
         "--scenario", str(args.scenario), "--num-worlds", str(args.num_worlds),
         "--max-steps", str(args.max_steps), "--threads", str(args.threads)]
    )  # fmt: skip
    built.parts = args.parts
    for name in ppo_options.ENV_OPTION_FLAGS:
        setattr(built, name, getattr(args, name))
    return built


def sub_env_parts(env: Any) -> list[Any]:
    """The ``UavSb3VecEnv`` parts of a training env, in sub-env order."""
    return list(getattr(env, "parts", [env]))


def actor_mean(policy: Any, observations: torch.Tensor) -> torch.Tensor:
    """The action mean of an SB3 actor-critic policy: what it plays deterministically."""
    return policy.get_distribution(observations).distribution.mean


def collect(
    env: Any, observations: Any, experts: list[Any], policy: Any, steps: int, beta: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, Any]:
    """``steps`` batch steps of ``env`` from its current ``observations``: every live UAV's
    observation and the expert's action for it, and the observations after the last step.
    ``beta``: the probability, per UAV and step, that the expert's action is played rather than
    the policy's (1: behaviour cloning, no forward pass)."""
    kept_observations, kept_actions = [], []
    for step in progress(range(steps), desc="collect", unit="step"):
        if step and step % 100 == 0:
            say(f"  step {step}/{steps}: {sum(len(x) for x in kept_observations)} samples")
        expert = np.concatenate([e.actions().reshape(-1, 4) for e in experts]).astype(np.float32)
        live = live_rows(observations)
        kept_observations.append(observations[live])
        kept_actions.append(expert[live])
        actions = expert
        if beta < 1.0:
            with torch.no_grad():
                learner = actor_mean(policy, torch.as_tensor(observations)).numpy()
            learner = np.clip(learner, -1.0, 1.0)
            actions = np.where(rng.random(len(expert))[:, None] < beta, expert, learner)
        observations, *_ = env.step(actions)
    return np.concatenate(kept_observations), np.concatenate(kept_actions), observations


def fit(policy: Any, observations: np.ndarray, actions: np.ndarray, args: argparse.Namespace, seed: int) -> float:
    """``args.epochs`` passes of MSE on the action mean over the samples; the last pass's mean
    loss."""
    torch.manual_seed(seed)
    policy.set_training_mode(True)
    optimiser = torch.optim.Adam(policy.parameters(), lr=args.learning_rate)
    x, y = torch.as_tensor(observations), torch.as_tensor(actions)
    loss_sum = 0.0
    for _ in progress(range(args.epochs), desc="fit", unit="epoch"):
        loss_sum = 0.0
        order = torch.randperm(len(x))
        for start in range(0, len(x), args.batch_size):
            index = order[start : start + args.batch_size]
            loss = torch.nn.functional.mse_loss(actor_mean(policy, x[index]), y[index])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            loss_sum += float(loss.detach()) * len(index)
    policy.set_training_mode(False)
    return loss_sum / max(len(x), 1)


def validation_loss(policy: Any, observations: np.ndarray, actions: np.ndarray) -> float:
    if len(observations) == 0:
        return math.nan
    with torch.no_grad():
        mean = actor_mean(policy, torch.as_tensor(observations))
        return float(torch.nn.functional.mse_loss(mean, torch.as_tensor(actions)))


def newest_round(out: Path) -> tuple[int, Path] | None:
    found = [
        (int(m.group(1)), p) for p in out.glob("rounds/round_*.zip") if (m := re.fullmatch(r"round_(\d+)\.zip", p.name))
    ]
    return max(found) if found else None


DATASET_KEYS = ("train_x", "train_y", "val_x", "val_y")


def finished_round(out: Path) -> tuple[int, Path, dict[str, np.ndarray]] | None:
    """The last round a previous session finished, its network and the samples up to it, or
    None. ``dataset.npz`` is written last in a round (it names its round), so a session that
    stopped anywhere inside a round left the previous round as its last finished one; a damaged
    or inconsistent output is skipped with a warning."""
    dataset = out / "dataset.npz"
    if not dataset.exists():
        return None
    try:
        with np.load(dataset, allow_pickle=False) as saved:
            arrays = {k: saved[k] for k in DATASET_KEYS}
            finished = int(saved["round"]) if "round" in saved else None
    except Exception as error:  # noqa: BLE001 - whatever np.load raises, the file is not a data set
        warnings.warn(
            f"--resume: {dataset} is damaged ({type(error).__name__}: {error}); starting afresh", stacklevel=2
        )
        return None
    if finished is None:  # written before data sets named their round: the newest round's
        newest = newest_round(out)
        if newest is None:
            return None
        finished = newest[0]
    network = out / "rounds" / f"round_{finished}.zip"
    damage = checkpoints.checkpoint_damage(network) if network.exists() else "missing"
    if damage is not None:
        warnings.warn(
            f"--resume: {dataset} is of round {finished}, whose {network} is {damage}; starting afresh", stacklevel=2
        )
        return None
    return finished, network, arrays


def previous_rows(path: Path, finished: int) -> list[list[str]]:
    """``imitate.csv``'s rows of the rounds up to ``finished`` (a later round's row belongs to
    a round that did not finish)."""
    if not path.exists():
        return []
    with open(path, newline="") as f:
        rows = list(csv.reader(f))[1:]
    return [r for r in rows if r and r[0].isdigit() and int(r[0]) <= finished]


def previous_sessions(path: Path, finished: int) -> list[dict[str, Any]]:
    """``run.json``'s rounds up to ``finished``; none if it is missing or unreadable."""
    try:
        rounds = json.loads(path.read_text()).get("rounds", [])
        return [r for r in rounds if int(r["round"]) <= finished]
    except FileNotFoundError:
        return []
    except (ValueError, TypeError, KeyError, AttributeError, OSError) as error:
        warnings.warn(f"--resume: {path} is unreadable ({error}); its rounds' wall time is not counted", stacklevel=2)
        return []


def evaluate(args: argparse.Namespace, model: PPO) -> tuple[float, float]:
    """Mean entropy removed per episode by the network and by the expert on the eval seeds."""
    if args.eval_seeds == 0:
        return math.nan, math.nan
    seeds = list(range(1000, 1000 + args.eval_seeds))
    limit = args.eval_max_steps or args.max_steps
    # In the env it trains in (the expert acts in any action head).
    scenario = ppo_options.env_options(args).apply(args.scenario)
    learned = ppo_callbacks.evaluate(scenario, lambda env: PPOPolicy(env, model), seeds, limit)
    expert = ppo_callbacks.evaluate(scenario, expert_factory(args.expert, batched=False), seeds, limit)
    return statistics.fmean(learned), statistics.fmean(expert)


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    torch.set_num_threads(args.torch_threads)
    built = ppo_args(args)
    env = ppo.training_env(built)
    experts = [expert_factory(args.expert, batched=True)(part.env) for part in sub_env_parts(env)]
    dataset = args.out / "dataset.npz"
    csv_path = args.out / "imitate.csv"

    # Nothing is written before a round has finished: a session that fails leaves the folder
    # as it found it, or, part-way through writing a round, without that round's data set.
    sessions: list[dict[str, Any]] = []
    rows: list[list[Any]] = []
    first = 0
    resumed = finished_round(args.out) if args.resume else None
    if resumed is not None:
        finished, network, saved = resumed
        first = finished + 1
        model = PPO.load(network, env=env, device="cpu")
        ppo_options.check_same_env(network, model, built)
        train_x, train_y, val_x, val_y = (saved[k] for k in DATASET_KEYS)
        rows = previous_rows(csv_path, finished)
        sessions = previous_sessions(args.out / "run.json", finished)
        print(f"resuming after round {finished} ({len(train_x) + len(val_x)} samples)", flush=True)
    else:
        if args.resume:
            print(f"--resume: no finished round in {args.out}; starting afresh", flush=True)
        model = ppo.new_model(built, env, None)
        size = env.observation_space.shape[0]
        train_x = val_x = np.zeros((0, size), dtype=np.float32)
        train_y = val_y = np.zeros((0, 4), dtype=np.float32)
    policy = model.policy
    policy.set_training_mode(False)

    started = time.perf_counter()
    env.seed(args.seed * 1_000_003 + first)
    observations = env.reset()
    for k in range(first, args.rounds):
        rng = np.random.default_rng([args.seed, k])
        x, y, observations = collect(env, observations, experts, policy, args.steps_per_round, args.beta**k, rng)
        held = rng.random(len(x)) < args.validation_fraction
        train_x, train_y = np.concatenate([train_x, x[~held]]), np.concatenate([train_y, y[~held]])
        val_x, val_y = np.concatenate([val_x, x[held]]), np.concatenate([val_y, y[held]])
        train_loss = fit(policy, train_x, train_y, args, seed=args.seed * 1_000_003 + k)
        with torch.no_grad():
            policy.log_std.fill_(args.log_std)
        val_loss = validation_loss(policy, val_x, val_y)
        removed, expert_removed = evaluate(args, model)
        row = [k, len(train_x) + len(val_x), len(x), train_loss, val_loss, round(time.perf_counter() - started, 1),
               removed, expert_removed]  # fmt: skip
        rows.append(row)
        # The round's wall time is saved with it, so an interrupted session still counts.
        sessions.append({"round": k, "samples": len(x), "wall_s": round(time.perf_counter() - started, 1)})
        if k == first and resumed is None:
            dataset.unlink(missing_ok=True)  # an older run's last round is no longer this folder's
        (args.out / "rounds").mkdir(parents=True, exist_ok=True)
        checkpoints.save_atomically(model, args.out / "rounds" / f"round_{k}.zip")
        checkpoints.write_atomically(csv_path, lambda f: csv.writer(f).writerows([CSV_FIELDS, *rows]))
        write_run(args, sessions, train_x, val_x)
        # Last: the round is finished once its data set, which names it, is in place.
        checkpoints.write_atomically(
            dataset,
            lambda f: np.savez(f, train_x=train_x, train_y=train_y, val_x=val_x, val_y=val_y, round=np.int64(k)),  # noqa: B023 (called at once)
            mode="wb",
        )
        print(
            f"[round {k}] {row[1]} samples (+{len(x)}), loss {train_loss:.4f} (validation {val_loss:.4f}), "
            f"{row[5]:.0f} s; removes {removed:.2f} bits per eval episode ({args.expert} {expert_removed:.2f})",
            flush=True,
        )
        started = time.perf_counter()
    checkpoints.save_atomically(model, args.out / "model.zip")
    print(f"saved {args.out / 'model.zip'}")


def write_run(args: argparse.Namespace, sessions: list[dict[str, Any]], train_x: np.ndarray, val_x: np.ndarray) -> None:
    options = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items() if k not in ("out", "resume")}
    run = {
        "expert": args.expert,
        "policy": args.policy,
        "seed": args.seed,
        "samples": int(len(train_x) + len(val_x)),
        "wall_s": round(sum(s["wall_s"] for s in sessions), 1),
        "rounds": sessions,
        "options": options,
    }
    checkpoints.write_atomically(args.out / "run.json", lambda f: f.write(json.dumps(run, indent=1)))


if __name__ == "__main__":
    main()
