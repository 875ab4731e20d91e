"""Rank policies on a benchmark suite and write the board (LEADERBOARD.md, leaderboard.json,
CSV, LaTeX and marl-eval files, plots).

    python -m uav_info_env.benchmark                                # the reference policies on suite v2
    python -m uav_info_env.benchmark --policy mypol:Policy --entries paper_heterogeneous --seeds 0-3 --out out/mine
    python -m uav_info_env.benchmark --policy out/ppo/model.zip --name my_ppo --merge board/leaderboard.json --out board
    python -m uav_info_env.benchmark --policy apf_plus --policy apf_plus-attraction --seeds-per-entry 5
    python -m uav_info_env.benchmark --combine a/leaderboard.json b/leaderboard.json --out board
    python -m uav_info_env.benchmark --list

``--policy`` (repeatable) takes a built-in name (``--list`` shows them; ``lookahead[field=value,...]``
sets the look-ahead's parameters, ``learned_switch[params=PATH.json]`` plays the learned switch
rule of a parameter file), ``module:attr`` (a
policy class or factory found on the import path: called with the env, its instances called
with ``{agent: obs}`` and returning ``{agent: action}``; with an ``act_batch`` method, called once
per step for all worlds) or a checkpoint: ``.zip`` (stable-baselines3), ``.pt``/``.pth`` (a torch
or TorchRL module, a BenchMARL experiment checkpoint) or an RLlib checkpoint folder. ``--name``
names the row of the ``--policy`` before it. Without ``--policy`` (and ``--combine``), the
reference policies play.

Loading a checkpoint runs code from it (it is a pickle, as ``torch.load`` warns): give only
checkpoints you trust. The env record a checkpoint of this package carries is read as JSON
first, without unpickling anything.

``--merge`` adds this run's rows to a published board (only what they change is recomputed); a
row name already there from another policy is refused, and replacing a row's episodes needs
``--replace``. Every argument, the suite file and the merged board are checked before anything
is played; a bad one is a one-line error and exit status 2, and nothing is written. Outputs are
written to temporary files and renamed into place, so an interrupted run leaves the previous
board as it was.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..cli import HelpFormatter

PROG = "python -m uav_info_env.benchmark"


class _PolicyAction(argparse.Action):
    """``--policy`` and ``--name`` in the order given: each name goes to the policy before it."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:  # fmt: skip
        policies = getattr(namespace, "policies", None) or []
        if self.dest == "policy":
            policies.append([values, None])
        elif not policies:
            parser.error("--name: give it after the --policy it names")
        elif policies[-1][1] is not None:
            parser.error(f"--name: {values!r}: the policy {policies[-1][0]!r} is already named {policies[-1][1]!r}")
        else:
            policies[-1][1] = values
        namespace.policies = policies


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ 1, got {value}")
    return value


def _budget(text: str) -> float:
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of metres > 0, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a finite number of metres > 0, got {text!r}")
    return value


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=HelpFormatter)
    p.add_argument(
        "--policy",
        action=_PolicyAction,
        metavar="SPEC",
        help="a policy to rank (repeatable): built-in name, module:attr or checkpoint",
    )
    p.add_argument("--name", action=_PolicyAction, metavar="NAME", help="the row name of the --policy just before")
    p.add_argument(
        "--suite", default=None, help="a shipped suite's name (v0, v1, v2) or a suite TOML file (default: the newest)"
    )
    p.add_argument("--entries", default=None, help="comma-separated entries to play (default: all)")
    p.add_argument(
        "--seeds", default=None, help="the seeds to play, e.g. 0-3 or 0,3,5 (default: every seed of each entry)"
    )
    p.add_argument("--seeds-per-entry", type=_positive_int, default=None, help="the first K of each entry's seeds")
    p.add_argument("--max-steps", type=_positive_int, default=None, help="cap every entry's step limit (a smoke test)")
    p.add_argument("--distance-budget", type=_budget, default=100.0, help="m per UAV, for entries that set none")
    p.add_argument("--out", type=Path, default=Path("out") / "leaderboard", help="output folder")
    p.add_argument("--merge", type=Path, default=None, help="a leaderboard.json to add this run's rows to")
    p.add_argument(
        "--replace",
        action="store_true",
        help="with --merge: replace a row's existing episodes (or a row of another policy)",
    )
    p.add_argument(
        "--combine",
        type=Path,
        nargs="+",
        default=None,
        help="leaderboard.json files of the same suite: write one board of their rows instead of playing",
    )
    p.add_argument(
        "--workers", type=_positive_int, default=1, help="local processes playing (policy, entry) jobs in parallel"
    )
    p.add_argument(
        "--ray", action="store_true", help="play the jobs on a Ray cluster (RAY_ADDRESS, or a local instance)"
    )
    p.add_argument(
        "--ceiling",
        default="lookahead_privileged",
        metavar="NAME",
        help="the row taken as the empirical ceiling of the gap-closed table (left out when not on the board)",
    )
    p.add_argument("--no-plots", action="store_true", help="write no PNG figures")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--list", action="store_true", help="list the built-in policies and shipped suites, then exit")
    p.set_defaults(policies=None)
    return p


MISSING_STATS = "the benchmark's statistics need {missing}: pip install 'uav_info_env[stats]'"


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    from ..suite import suite_names
    from .policy import BUILTIN_POLICIES

    if args.list:
        print("built-in policies: " + ", ".join(BUILTIN_POLICIES))
        print("suites: " + ", ".join(suite_names()))
        return 0
    missing = [m for m in ("scipy", "rliable") if importlib.util.find_spec(m) is None]
    if missing:
        parser().error(MISSING_STATS.format(missing=" and ".join(missing)))
    return _run(args)


def _run(args: argparse.Namespace) -> int:
    from ..suite import DEFAULT_SUITE, load_suite
    from .board import Row
    from .errors import BoardError, PolicyError, SuiteError
    from .evaluate import open_policies, selection
    from .output import Board, write_board
    from .play import play, progress_bar
    from .policy import DEFAULT_POLICIES

    usage = parser()
    try:
        suite = load_suite(args.suite if args.suite is not None else DEFAULT_SUITE)
        if args.combine:
            if args.policies or args.merge:
                raise SuiteError("--combine: writes a board of existing rows; give no --policy or --merge with it")
            boards = [Board.load(path, suite, args.max_steps, args.distance_budget) for path in args.combine]
            board = boards[0]
            for other in boards[1:]:
                for row in other.rows.values():
                    board.add(row, replace=True)
        else:
            chosen = selection(suite, args.entries, args.seeds, args.seeds_per_entry, args.max_steps,
                               args.distance_budget, args.workers)  # fmt: skip
            pairs = args.policies or [[p, None] for p in DEFAULT_POLICIES]
            policies = open_policies([p for p, _ in pairs], [n for _, n in pairs])
            board = Board.load(args.merge, suite, args.max_steps, args.distance_budget) if args.merge else Board(
                suite, args.max_steps, args.distance_budget)  # fmt: skip
            planned = {(e["name"], s) for e in chosen["entries"] for s in e["seeds"]}
            for policy in policies:  # refused before playing: a row of another policy, or kept episodes
                board.check_add(policy.name, policy.source, planned, args.replace)
    except (SuiteError, BoardError, PolicyError) as exc:
        usage.error(str(exc))
    if not args.combine:
        total = len(policies) * sum(len(e["seeds"]) for e in chosen["entries"])
        update, close = progress_bar(total, not args.no_progress)
        try:
            played = play(policies, chosen, args.max_steps, args.distance_budget, args.workers, args.ray, update)
        except PolicyError as exc:
            print(f"{PROG}: error: {exc}", file=sys.stderr)
            return 1
        finally:
            close()
        for policy in policies:
            row = Row(policy.name, policy.source, played[policy.name].episodes, played[policy.name].incompatible)
            board.add(row, replace=args.replace)
    board.ceiling_row = args.ceiling
    written = write_board(board, args.out, plots=not args.no_plots)
    print((args.out / "LEADERBOARD.md").read_text())
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0
