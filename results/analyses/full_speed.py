"""Whether an imitation policy loses to its teacher by flying too slowly: its checkpoint played on
the suite as is, and with every velocity action scaled to full speed.

    .venv/bin/python results/analyses/full_speed.py results/checkpoints/dagger_lookahead_velocity_s2.zip \\
        --entries procedural_4uav,density_37 --seeds 0-3 --out out/full_speed

The experts fly at full speed almost always (their velocity labels have norm 1 in most samples),
while a network fitted to them by mean squared error averages labels that disagree, so its mean
action is shorter than any of them. For a checkpoint trained in the ``tracked_velocity`` head,
the ``+full_speed`` row plays the same network with each UAV's desired velocity (the first three
action components) rescaled to norm 1 whenever its norm is above ``--min-norm`` (a network that
asks to hover keeps hovering); the yaw rate is unchanged. Writes ``OUT/leaderboard.json`` and
``OUT/LEADERBOARD.md`` with both rows (pair them with ``seed_pairing.py``), and prints the mean
norm of the network's velocity actions and the distance flown per episode of both rows. A bad
checkpoint, entry or seed is one line and exit status 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
from pathlib import Path
from typing import Any

import numpy as np

from uav_info_env import UavInfoError
from uav_info_env.benchmark import open_policy
from uav_info_env.benchmark.board import Row
from uav_info_env.benchmark.output import Board
from uav_info_env.benchmark.play import play
from uav_info_env.cli import HelpFormatter
from uav_info_env.suite import DEFAULT_DISTANCE_BUDGET, load_suite, select


class FullSpeed:
    """An `Actor` whose UAVs fly the wrapped actor's direction at full speed; it records the
    norms it rescaled from."""

    def __init__(self, actor: Any, min_norm: float, norms: list[float]) -> None:
        self.actor, self.min_norm, self.norms = actor, min_norm, norms

    def reset(self, seeds: list[int]) -> None:
        self.actor.reset(seeds)

    def act(self, worlds: list[int], observations: list[dict[str, Any]]) -> list[dict[str, Any]]:
        out = []
        for actions in self.actor.act(worlds, observations):
            scaled = {}
            for agent, action in actions.items():
                action = np.array(action, dtype=np.float32)
                norm = float(np.linalg.norm(action[:3]))
                self.norms.append(norm)
                if norm > self.min_norm:
                    action[:3] /= norm
                scaled[agent] = action
            out.append(scaled)
        return out

    def local_minima_per_uav(self, world: int) -> float:
        return self.actor.local_minima_per_uav(world)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("checkpoint", type=Path, help="an SB3 checkpoint trained in the tracked_velocity head")
    parser.add_argument("--entries", default=None, help="comma-separated entries (default: all of suite v2)")
    parser.add_argument("--seeds", default=None, help="seeds of every entry, e.g. 0-3 (default: the suite's)")
    parser.add_argument("--min-norm", type=float, default=0.05, help="below this velocity norm, no rescaling")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    args = parser.parse_args(argv)
    if not 0.0 <= args.min_norm < 1.0:
        parser.error(f"--min-norm: must be in [0, 1), got {args.min_norm}")
    try:
        suite = load_suite("v2")
        chosen = select(suite, args.entries, args.seeds)
        plain = open_policy(str(args.checkpoint))
    except (UavInfoError, ValueError) as error:
        parser.error(str(error))
    options = plain.env_options
    if options is None or getattr(options, "action_kind", None) != "tracked_velocity":
        parser.error(f"{args.checkpoint}: not trained in the tracked_velocity head")
    norms: list[float] = []
    fast = dataclasses.replace(
        plain,
        name=f"{plain.name}+full_speed",
        source=f"{plain.source}, velocity actions at full speed above norm {args.min_norm}",
        make_actor=lambda envs: FullSpeed(plain.make_actor(envs), args.min_norm, norms),
        spec=None,
    )
    played = play([plain, fast], chosen, None, DEFAULT_DISTANCE_BUDGET, workers=1)
    board = Board(suite, None, DEFAULT_DISTANCE_BUDGET)
    for p in (plain, fast):
        board.add(Row(p.name, p.source, played[p.name].episodes, played[p.name].incompatible))
    board.write(args.out, plots=False)
    print(f"velocity action norm before rescaling: mean {statistics.fmean(norms):.3f}, median "
          f"{statistics.median(norms):.3f}, above 0.95 in {np.mean(np.array(norms) > 0.95):.1%}")  # fmt: skip
    for p in (plain, fast):
        episodes = played[p.name].episodes
        print(
            f"{p.name}: headline {statistics.fmean(e['budget_removed_pct'] for e in episodes):.2f} %, "
            f"{statistics.fmean(e['distance_m'] for e in episodes):.0f} m flown per episode"
        )
    print(f"wrote {args.out}/leaderboard.json", file=sys.stderr)


if __name__ == "__main__":
    main()
