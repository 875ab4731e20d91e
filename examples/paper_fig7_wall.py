"""Paper Fig. 7 (Sec. V-C): a wall with a single passage hides the target from two UAVs. Pure
gradient navigation brings the UAVs to the wall and is trapped there; minimum-escaping mode
samples a roadmap in a random subspace, follows it through the passage and measures the target.

Writes out/fig7_wall.png (left: escape disabled, trapped at the wall; right: with escape, the
roadmap the escape actually followed, its planned path dashed and the flown escape drawn thick)
and prints per UAV where its first local minimum was detected, and the measurement.

Run: .venv/bin/python examples/paper_fig7_wall.py [--seed N]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("plot", "matplotlib")

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.cli import HelpFormatter  # noqa: E402
from uav_info_env.render.plotting import plot_top_down, run_episode  # noqa: E402

WALL_X = 30.0


class RecordingAPF(uie.APFPolicy):
    """The APF policy, keeping each UAV's roadmap at the decision its escape started (the one
    that escape follows) and where each UAV's first local minimum was detected."""

    def reset(self, seed=None):
        super().reset(seed)
        self.used_roadmaps, self.first_minimum, self._was_escaping = {}, {}, {}

    def actions(self):
        actions = super().actions()
        positions = self.world.configurations()
        for j, mode in enumerate(self._team.modes()):
            agent = f"uav_{j}"
            escaping = mode == "minimum_escaping"
            # The roadmap of the last escape started before the hidden target was measured: the
            # one that led through the passage (earlier ones, in a smaller subspace, did not).
            if escaping and not self._was_escaping.get(agent) and self.world.measurements == 0:
                self.used_roadmaps[agent] = self.roadmap(agent)
            self._was_escaping[agent] = escaping
            if agent not in self.first_minimum and self.local_minima_detected(agent) >= 1:
                self.first_minimum[agent] = (positions[j, :3].copy(), self.world.time)
        return actions


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--seed", type=int, default=2, help="episode seed")
    args = parser.parse_args()
    out = Path("out")
    out.mkdir(exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.5))
    for ax, escape in zip(axes, (False, True)):
        env = uie.parallel_env("paper_wall", planner__escape_enabled=escape, max_steps=1500)
        policy = RecordingAPF(env)
        trace = run_episode(env, policy, seed=args.seed)
        m = trace.metrics
        label = "with minimum escaping" if escape else "gradient navigation only"
        print(f"{label}: {m['measurements']} measurement(s), {m['collisions']} collisions, {m['time']:.1f} s")
        for agent, (where, when) in sorted(policy.first_minimum.items()):
            print(
                f"  {agent}: first local minimum at t = {when:.1f} s, {WALL_X - where[0]:.1f} m "
                f"from the wall's plane (x = {where[0]:.1f}, y = {where[1]:.1f})"
            )
        measured = [e for e in trace.events if e["type"] == "measurement"]
        if measured:
            print(f"  hidden target measured by uav_{measured[0]['uav']} at t = {measured[0]['time']:.1f} s")
        plot_top_down(ax, env, trace, roadmaps=policy.used_roadmaps if escape else None)
        for where, _ in policy.first_minimum.values():
            ax.plot(where[0], where[1], "*", color="tab:purple", ms=12, zorder=5)
        if escape:
            for j in range(trace.positions.shape[1]):
                escaping = np.array([mode.get(f"uav_{j}") == "minimum_escaping" for mode in trace.modes])
                path = np.where(escaping[:, None], trace.positions[:, j, :2], np.nan)
                ax.plot(path[:, 0], path[:, 1], lw=3.5, alpha=0.5, color=f"C{j}")
        ax.set_title(
            f"{label}: {m['measurements']} measurement(s)\n★ first local minimum"
            + ("; thick: flown while escaping" if escape else ""),
            fontsize=9,
        )
    fig.suptitle("Fig. 7: trapped at the wall, escape through the passage")
    fig.tight_layout()
    fig.savefig(out / "fig7_wall.png", dpi=110)
    print(f"wrote {out / 'fig7_wall.png'}")


if __name__ == "__main__":
    main()
