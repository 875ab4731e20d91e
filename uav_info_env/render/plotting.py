"""Plotting helpers for the paper's figures: paths (Figs. 3, 7), global entropy over time
(Fig. 4) and information values over time (Sec. V-B). matplotlib is imported lazily (it is an
optional dependency: ``pip install uav_info_env[plot]``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class EpisodeTrace:
    """What [`run_episode`][uav_info_env.render.plotting.run_episode] records at every decision step (index 0 = after reset)."""

    times: np.ndarray
    positions: np.ndarray  # (T, num_uavs, 3)
    global_entropy: np.ndarray  # (T,)
    information_values: np.ndarray  # (T, num_uavs, num_targets)
    modes: list[dict[str, str]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    metrics: dict[str, Any] = field(default_factory=dict)


def run_episode(env, policy, seed: int | None = None, recorder=None) -> EpisodeTrace:
    """Plays one episode of a ParallelEnv with ``policy`` and records its trace; a
    [`EpisodeRecorder`][uav_info_env.render.episode_recording.EpisodeRecorder] given as ``recorder`` captures every
    step too (for the 3-D replay)."""
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    world = env.world
    times, positions, entropy, values, modes, events = [], [], [], [], [], []

    def record() -> None:
        times.append(world.time)
        positions.append(world.configurations()[:, :3].copy())
        entropy.append(world.total_entropy)
        values.append(world.information_values().copy())
        modes.append(dict(getattr(policy, "modes", {})))
        if recorder is not None:
            recorder.capture()

    record()
    while env.agents:
        observations, *_ = env.step(policy(observations))
        for agent, agent_events in env.last_events.items():
            for event in agent_events:
                if event.get("uav") == env.agent_index(agent):
                    events.append(dict(event, time=world.time))
        record()
    return EpisodeTrace(
        times=np.array(times),
        positions=np.array(positions),
        global_entropy=np.array(entropy),
        information_values=np.array(values),
        modes=modes,
        events=events,
        metrics=env.metrics(),
    )


def plot_top_down(ax, env, trace: EpisodeTrace, roadmaps: dict[str, dict] | None = None) -> None:
    """Obstacles, targets (numbered, coloured by their entropy at the end of the episode, as in
    the top-down frames: red uncertain to green classified), each UAV's path (start ○, end ×)
    and escape roadmaps."""
    import matplotlib.patches as patches
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import LinearSegmentedColormap, Normalize

    from .top_down import ENTROPY_STOPS

    scene = env.scene()
    lo, hi = scene.workspace_min, scene.workspace_max
    for ob in scene.obstacles:
        colour = "tab:brown" if ob.moving else "0.35"
        if ob.half_extents is not None:
            hx, hy = ob.half_extents
            rect = patches.Rectangle((ob.center[0] - hx, ob.center[1] - hy), 2 * hx, 2 * hy, color=colour, alpha=0.8)
            ax.add_patch(rect)
        else:
            ax.add_patch(patches.Circle(ob.center[:2], ob.radius, color=colour, alpha=0.8))
    stops = [(f, (r / 255, g / 255, b / 255)) for f, (r, g, b) in ENTROPY_STOPS]
    colours = LinearSegmentedColormap.from_list("entropy", stops)
    final = Normalize(0.0, scene.max_entropy)
    ax.scatter(*scene.target_positions[:, :2].T, c=scene.target_entropy, cmap=colours, norm=final,
               s=36, edgecolors="k", linewidths=0.5, zorder=3)  # fmt: skip
    for i, p in enumerate(scene.target_positions):
        ax.annotate(str(i), p[:2], textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.figure.colorbar(ScalarMappable(final, colours), ax=ax, shrink=0.7, label="target entropy at the end (bits)")
    for name, roadmap in (roadmaps or {}).items():
        m = roadmap["milestones"]
        for a, b in roadmap["edges"]:
            ax.plot(*m[[a, b], :2].T, color="0.8", lw=0.5, zorder=0)
        ax.plot(m[:, 0], m[:, 1], ".", color="0.6", ms=2, zorder=0)
        if len(roadmap["path"]):
            ax.plot(*roadmap["path"][:, :2].T, "--", color="k", lw=1.2, label=f"{name} escape path")
    for j in range(trace.positions.shape[1]):
        path = trace.positions[:, j]
        line = ax.plot(path[:, 0], path[:, 1], lw=1.5, label=f"uav_{j}")[0]
        ax.plot(*path[0, :2], "o", color=line.get_color(), mfc="none")
        ax.plot(*path[-1, :2], "x", color=line.get_color())
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), xlabel="x (m)", ylabel="y (m)", aspect="equal")
    ax.legend(loc="upper right", fontsize=7)


def plot_entropy(ax, trace: EpisodeTrace) -> None:
    """Global entropy (bits) over time, with the measurements marked."""
    ax.step(trace.times, trace.global_entropy, where="post")
    for e in trace.events:
        if e.get("type") == "measurement":
            ax.axvline(e["time"], color="0.85", lw=0.8, zorder=0)
    ax.set(xlabel="time (s)", ylabel="global entropy (bits)")


def plot_values(ax, trace: EpisodeTrace, target: int) -> None:
    """Each UAV's information value V for ``target`` over time."""
    for j in range(trace.information_values.shape[1]):
        ax.plot(trace.times, trace.information_values[:, j, target], label=f"uav_{j}")
    ax.set(xlabel="time (s)", ylabel=f"V of target {target} (bits)")
    ax.legend(fontsize=7)
