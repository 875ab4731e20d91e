"""A hand-written policy on the board: each UAV flies to the known target it can still learn the
most about (the highest own information value in its observation), braking as it arrives.

    python examples/seek_uncertain.py --entries paper_heterogeneous --seeds 0-3
    PYTHONPATH=examples python -m uav_info_env.benchmark --policy seek_uncertain:SeekUncertain --entries paper_heterogeneous --seeds 0-3

The class follows the benchmark's convention: it is made with the env, its instances map
``{agent: obs}`` to ``{agent: action}``; ``act_batch`` is its batched form (every world of an
entry in one call, ``(worlds, agents, obs_size)`` → ``(worlds, agents, 4)``), which the
benchmark uses when it is there. Actions are the default ``accel`` command, normalised to
[-1, 1]; it reads the observation's fields by name from the env's layout.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

GAIN = 6.0  # relative position (in units of the observation's relative scale) to command
DAMPING = 1.5  # normalised velocity to command: brake as the target comes near


class SeekUncertain:
    """Towards the target of the highest own information value, one UAV at a time."""

    def __init__(self, env) -> None:
        layout = env.layout
        slots = sorted({f.name.split("]")[0] + "]" for f in layout if f.name.startswith("targets[")},
                       key=lambda s: int(s[len("targets["):-1]))  # fmt: skip
        self.relative = [layout[f"{s}.relative_position"].slice for s in slots]
        self.value = [layout[f"{s}.value"].slice.start for s in slots]
        self.mask = [layout[f"{s}.mask"].slice.start for s in slots]
        self.velocity = layout["own.velocity"].slice

    def act_rows(self, rows: np.ndarray) -> np.ndarray:
        """Actions ``(B, 4)`` for ``B`` agents' flat observations."""
        value = rows[:, self.value] * rows[:, self.mask]  # masked slots are worth nothing
        best = np.argmax(value, axis=1)
        relative = np.stack([rows[:, s] for s in self.relative], axis=1)[np.arange(len(rows)), best]
        velocity = rows[:, self.velocity]
        actions = np.zeros((len(rows), 4), dtype=np.float32)
        # Horizontally towards the target; vertically hold the altitude (the FOV looks down).
        actions[:, :2] = GAIN * relative[:, :2] - DAMPING * velocity[:, :2]
        actions[:, 2] = -DAMPING * velocity[:, 2]
        idle = value.max(axis=1) <= 0.0  # nothing left to learn: brake and hover
        actions[idle, :2] = -DAMPING * velocity[idle, :2]
        return np.clip(actions, -1.0, 1.0)

    def __call__(self, observations: dict) -> dict:
        agents = list(observations)
        if not agents:
            return {}
        return dict(zip(agents, self.act_rows(np.stack([observations[a] for a in agents]))))

    def act_batch(self, observations: np.ndarray) -> np.ndarray:
        worlds, agents, size = observations.shape
        return self.act_rows(observations.reshape(-1, size)).reshape(worlds, agents, 4)


def main(argv: list[str] | None = None) -> None:
    from uav_info_env import benchmark
    from uav_info_env.cli import HelpFormatter

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--entries", default="paper_heterogeneous", help="comma-separated suite entries")
    parser.add_argument("--seeds", default="0-3", help="the seeds to play")
    parser.add_argument("--max-steps", type=int, default=None, help="cap the step limits (a smoke test)")
    parser.add_argument("--out", type=Path, default=Path("out") / "seek_uncertain", help="output folder")
    args = parser.parse_args(argv)
    board = benchmark.evaluate(SeekUncertain, entries=args.entries, seeds=args.seeds, name="seek_uncertain",
                               max_steps=args.max_steps)  # fmt: skip
    board.write(args.out)
    row = board.rows["seek_uncertain"].statistics()["summary"]["budget_removed_pct"]
    print(
        f"seek_uncertain: {row[0]:.1f} % of the initial entropy removed within the budget (mean of "
        f"{len(board.rows['seek_uncertain'].episodes)} episodes); board in {args.out}"
    )


if __name__ == "__main__":
    main()
