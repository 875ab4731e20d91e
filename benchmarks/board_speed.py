"""How long the benchmark takes: adding a 20-episode row to the committed board, a hand-written
numpy heuristic over the full suite, and the shipped learned checkpoint over the full suite.

    .venv/bin/python benchmarks/board_speed.py                       # merge + heuristic (workers 1 and 2)
    .venv/bin/python benchmarks/board_speed.py --learned results/checkpoints/dagger_velocity_entity_r4_s2.zip
    .venv/bin/python benchmarks/board_speed.py --only merge

Each figure is the wall time of the command line (``python -m uav_info_env.benchmark``, a fresh
process: imports included) as a user runs it, on a copy of the committed board; the machine's
load average is printed beside it, since wall times on a shared machine move with it.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BOARD = ROOT / "results" / "leaderboard" / "leaderboard.json"


def timed(argv: list[str], cwd: Path) -> float:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT / "examples"), os.environ.get("PYTHONPATH", "")]))
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "uav_info_env.benchmark", *argv, "--no-progress"], cwd=cwd, env=env,
                   check=True, stdout=subprocess.DEVNULL)  # fmt: skip
    return time.perf_counter() - start


def main() -> None:
    from uav_info_env.cli import HelpFormatter

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--board", type=Path, default=BOARD, help="the published board to merge onto (copied first)")
    parser.add_argument("--only", choices=("merge", "heuristic", "learned"), default=None, help="one measurement only")
    parser.add_argument("--learned", type=Path, default=None, help="a checkpoint to time over the full suite")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="process counts for the full-suite runs")
    parser.add_argument("--out", type=Path, default=None, help="write the figures as JSON here")
    args = parser.parse_args()
    figures: dict[str, object] = {"cpus": os.cpu_count()}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if args.only in (None, "merge"):
            shutil.copy(args.board, folder / "leaderboard.json")
            load = os.getloadavg()[0]
            seconds = timed(["--policy", "greedy", "--name", "greedy_again", "--entries", "paper_single",
                             "--merge", str(folder / "leaderboard.json"), "--out", str(folder)], folder)  # fmt: skip
            figures["merge_20_episode_row_s"] = round(seconds, 2)
            print(f"--merge of a 20-episode row onto {args.board.name}: {seconds:.1f} s (load {load:.1f})")
        learned = None if args.learned is None else args.learned.resolve()
        for kind, spec in (("heuristic", "seek_uncertain:SeekUncertain"), ("learned", learned)):
            if spec is None or args.only not in (None, kind):
                continue
            for workers in args.workers:
                load = os.getloadavg()[0]
                seconds = timed(["--policy", str(spec), "--out", str(folder / f"{kind}_{workers}"), "--no-plots",
                                 "--workers", str(workers)], folder)  # fmt: skip
                figures[f"{kind}_full_suite_workers_{workers}_s"] = round(seconds, 1)
                print(f"{kind} ({spec}) over the full suite, {workers} worker(s): {seconds:.0f} s (load {load:.1f})")
    if args.out is not None:
        args.out.write_text(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
