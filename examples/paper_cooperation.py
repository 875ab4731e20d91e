"""Paper Sec. V-B: cooperation of a wide (gaussian σ = 5) and a precise (σ = 0.1 on [5, 25])
UAV under the APF planner. The wide UAV rushes to the targets first; the precise UAV is drawn
to a target only once a wide reading has put that target's posterior peak in its range.

Prints a summary and writes out/cooperation_paths.png (both paths),
out/cooperation_values.png (each UAV's information value V over time, per target) and
out/cooperation_replay.html (the episode's interactive 3-D replay, opens offline in a browser).
This is what `make demo` runs.

Run: .venv/bin/python examples/paper_cooperation.py [--seed N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("plot", "matplotlib")

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.cli import HelpFormatter  # noqa: E402
from uav_info_env.render.episode_recording import EpisodeRecorder  # noqa: E402
from uav_info_env.render.plotting import plot_top_down, plot_values, run_episode  # noqa: E402
from uav_info_env.render.replay3d import write_replay_html  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--seed", type=int, default=0, help="episode seed")
    parser.add_argument("--scenario", default="paper_heterogeneous", help="built-in name or TOML path")
    args = parser.parse_args()
    out = Path("out")
    out.mkdir(exist_ok=True)

    env = uie.parallel_env(args.scenario)
    policy = uie.APFPolicy(env)
    started = time.perf_counter()
    recorder = EpisodeRecorder(env, policy, seed=args.seed)
    trace = run_episode(env, policy, seed=args.seed, recorder=recorder)
    wall = time.perf_counter() - started
    m = trace.metrics
    print(f"APF on {args.scenario}, seed {args.seed}")
    for e in trace.events:
        if e["type"] == "measurement":
            print(
                f"  t = {e['time']:5.1f} s  uav_{e['uav']} measured target_{e['target']}: "
                f"reading {e['reading']:3d}, {e['bits']:+.3f} bits"
            )
        elif e["type"] == "collision":
            print(f"  t = {e['time']:5.1f} s  uav_{e['uav']} collided with {e['with']}")
    removed = m["initial_global_entropy"] - m["global_entropy"]
    print(
        f"entropy      {m['initial_global_entropy']:.2f} -> {m['global_entropy']:.2f} bits "
        f"({removed:.2f} removed, {100 * removed / m['initial_global_entropy']:.0f} %)"
    )
    print(f"accuracy     {m['accuracy']:.2f} (MAP class = true class)")
    print(f"measurements {m['measurements']}")
    print(f"distance     {', '.join(f'{d:.0f} m' for d in m['distance_per_uav'])}")
    print(f"collisions   {m['collisions']}")
    print(f"time         {m['time']:.1f} s simulated in {wall:.2f} s wall ({m['steps']} steps)")

    fig, ax = plt.subplots(figsize=(6, 6))
    plot_top_down(ax, env, trace)
    ax.set_title("Wide (uav_0) and precise (uav_1) UAVs under APF")
    fig.tight_layout()
    fig.savefig(out / "cooperation_paths.png", dpi=120)
    n = trace.information_values.shape[2]
    fig, axes = plt.subplots(n, 1, figsize=(7, 1.6 * n), sharex=True)
    for t, ax in enumerate(axes if n > 1 else [axes]):
        plot_values(ax, trace, t)
        ax.set_xlabel("")
    fig.supxlabel("time (s)")
    fig.tight_layout()
    fig.savefig(out / "cooperation_values.png", dpi=110)
    replay = write_replay_html(recorder.recording(), out / "cooperation_replay.html")
    print(f"wrote {out / 'cooperation_paths.png'}, {out / 'cooperation_values.png'} and {replay}")


if __name__ == "__main__":
    main()
