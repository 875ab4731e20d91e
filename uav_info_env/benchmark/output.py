"""A board and its outputs: `Board` is the board data (`uav_info_env.benchmark.board.BoardData`)
that writes itself, and `write_board` writes its files so that an interrupted write leaves the
previous board as it was: every file is written into a temporary folder beside them, then all
are renamed into place (``os.replace``, atomic per file) with Ctrl-C held off until the last
rename."""

from __future__ import annotations

import json
import os
import signal
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .board import BoardData
from .plots import write_plots
from .report import csv_episodes, csv_summary, latex_table, markdown, marl_eval

__all__ = ["BOARD_FILES", "Board", "PLOT_FILES", "write_board"]

BOARD_FILES = ("LEADERBOARD.md", "leaderboard.json", "episodes.csv", "summary.csv", "leaderboard.tex", "marl_eval.json")
PLOT_FILES = ("entries.png", "entropy_vs_distance.png", "density.png")


@contextmanager
def _interrupts_held() -> Iterator[None]:
    """SIGINT is held while the files are renamed, then raised (only the main thread can)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[Any] = []
    previous = signal.signal(signal.SIGINT, lambda *args: caught.append(args))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if caught:
            raise KeyboardInterrupt


def write_board(board: BoardData, out: Path, plots: bool = True, written_by: str | None = None) -> list[Path]:
    """The board's page, JSON, CSV tables, LaTeX table, marl-eval JSON and (``plots``) figures
    into ``out``; a figure the board has no data for is removed if an older one is there.
    Returns the files written."""
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out, prefix=".writing-") as tmp:
        folder = Path(tmp)
        page = markdown(board) if written_by is None else markdown(board, written_by)
        (folder / "LEADERBOARD.md").write_text(page)
        # Compact: the C encoder (an indented dump takes the pure-Python one, seconds on a full board).
        (folder / "leaderboard.json").write_text(json.dumps(board.to_json(), separators=(",", ":"), allow_nan=False))
        (folder / "episodes.csv").write_text(csv_episodes(board))
        (folder / "summary.csv").write_text(csv_summary(board))
        (folder / "leaderboard.tex").write_text(latex_table(board))
        (folder / "marl_eval.json").write_text(json.dumps(marl_eval(board), separators=(",", ":"), allow_nan=False))
        figures = [p.name for p in write_plots(board, folder)] if plots else []
        names = list(BOARD_FILES) + figures
        with _interrupts_held():
            for name in names:
                os.replace(folder / name, out / name)
            if plots:
                for stale in set(PLOT_FILES) - set(figures):
                    (out / stale).unlink(missing_ok=True)
    return [out / name for name in names]


class Board(BoardData):
    """What `uav_info_env.benchmark.evaluate` returns and `Board.load` reads: the board data,
    with its outputs."""

    def markdown(self) -> str:
        """The board's Markdown page (`uav_info_env.benchmark.report.markdown`)."""
        return markdown(self)

    def csv(self) -> str:
        """One CSV line per (policy, entry, seed) (`uav_info_env.benchmark.report.csv_episodes`)."""
        return csv_episodes(self)

    def marl_eval(self) -> dict[str, Any]:
        """marl-eval's raw-data JSON of the board (`uav_info_env.benchmark.report.marl_eval`)."""
        return marl_eval(self)

    def write(self, out: str | Path, plots: bool = True) -> list[Path]:
        """Every output file into the folder ``out``, atomically (`write_board`)."""
        return write_board(self, Path(out), plots=plots)

    def merge_into(self, path: str | Path, replace: bool = False) -> Board:
        """The board saved at ``path`` with this board's rows added (`BoardData.add`: a row of
        another source under an existing name is refused unless ``replace``)."""
        published = Board.load(Path(path), self.suite, self.max_steps_cap, self.distance_budget)
        for row in self.rows.values():
            published.add(row, replace=replace)
        return published
