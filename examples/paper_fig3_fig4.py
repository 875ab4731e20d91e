"""Paper Figs. 3 and 4 (Sec. V-A): one UAV, ten targets, fixed and moving obstacles, APF planner.

Writes out/fig3_path.png (the path among obstacles and targets, coloured by altitude) and
out/fig4_entropy.png (global entropy over time, from 80 bits) and prints the measurements and the
altitude range flown.

Run: .venv/bin/python examples/paper_fig3_fig4.py [--seed N]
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
from matplotlib.collections import LineCollection  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.cli import HelpFormatter  # noqa: E402
from uav_info_env.render.plotting import plot_entropy, plot_top_down, run_episode  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--seed", type=int, default=0, help="episode seed")
    args = parser.parse_args()
    out = Path("out")
    out.mkdir(exist_ok=True)

    env = uie.parallel_env("paper_single")
    policy = uie.APFPolicy(env)
    trace = run_episode(env, policy, seed=args.seed)
    m = trace.metrics
    for e in trace.events:
        if e["type"] == "measurement":
            print(
                f"t = {e['time']:6.1f} s  uav_{e['uav']} measured target_{e['target']} "
                f"(reading {e['reading']}, {e['bits']:.3f} bits)"
            )
    print(
        f"global entropy {m['initial_global_entropy']:.1f} -> {m['global_entropy']:.2f} bits, "
        f"{m['measurements']} measurements, {m['distance_per_uav'][0]:.0f} m flown, "
        f"{m['collisions']} collisions, {m['time']:.1f} s"
    )

    z = trace.positions[:, 0, 2]
    print(f"altitude flown {z.min():.1f}-{z.max():.1f} m")

    fig, ax = plt.subplots(figsize=(6.8, 6))
    plot_top_down(ax, env, trace)
    # The altitude as the path's colour (the top-down view alone hides it).
    xy = trace.positions[:, 0, :2]
    segments = LineCollection(np.stack([xy[:-1], xy[1:]], axis=1), cmap="viridis", lw=3, zorder=4)
    segments.set_array(0.5 * (z[:-1] + z[1:]))
    ax.add_collection(segments)
    fig.colorbar(segments, ax=ax, shrink=0.8, label="altitude z (m)")
    ax.set_title("Fig. 3: APF path, one UAV, ten targets")
    fig.tight_layout()
    fig.savefig(out / "fig3_path.png", dpi=120)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    plot_entropy(ax, trace)
    ax.set_title("Fig. 4: global entropy")
    fig.tight_layout()
    fig.savefig(out / "fig4_entropy.png", dpi=120)
    print(f"wrote {out / 'fig3_path.png'} and {out / 'fig4_entropy.png'}")


if __name__ == "__main__":
    main()
