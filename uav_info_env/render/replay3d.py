"""Interactive 3-D replay of a recorded episode as one self-contained HTML file (plotly).

plotly was chosen because one ``pip install`` gives both the figure API and its JavaScript
library, which ``to_html(include_plotlyjs=True)`` inlines: the file opens offline in any browser,
with rotation, zoom, hover text, a time slider and a play button, and no viewer to install
(rerun's ``.rrd`` needs its own viewer application).

What a replay shows: the workspace box; obstacles with their heights (grey, pale until
discovered; moving ones brown, moving); targets coloured by their entropy over time (hover: the
entropy in bits); each UAV's path, its FOV volume (the FOV cut at the ground) and its marker
(hover: sensor, planner mode, altitude). One animation frame per recorded step.

Command line: ``python -m uav_info_env.render.replay3d episode.npz [-o episode.html]``.
"""

from __future__ import annotations

import argparse
import base64
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..optional import require
from .episode_recording import EpisodeRecording, load_recording
from .replay_meshes import fov_mesh, merge, place, shape_mesh
from .top_down import ENTROPY_STOPS, uav_colour


def rgb(colour: tuple[int, int, int], alpha: float | None = None) -> str:
    if alpha is None:
        return f"rgb{tuple(colour)}"
    return f"rgba({colour[0]}, {colour[1]}, {colour[2]}, {alpha})"


def typed(values, dtype: str = "f4") -> dict[str, str]:
    """An array in plotly.js's typed-array form (``{"dtype", "bdata"}``, base64 little-endian):
    compact, and written without per-number JSON."""
    array = np.ascontiguousarray(values, dtype=np.dtype(dtype).newbyteorder("<"))
    return {"dtype": dtype, "bdata": base64.b64encode(array.tobytes()).decode("ascii")}


def xyz(points: np.ndarray) -> dict[str, dict[str, str]]:
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    return {"x": typed(points[:, 0]), "y": typed(points[:, 1]), "z": typed(points[:, 2])}


def mesh_trace(vertices, faces, **kwargs) -> dict[str, Any]:
    faces = np.asarray(faces, dtype=int).reshape(-1, 3)
    return dict(
        type="mesh3d",
        **xyz(vertices),
        i=typed(faces[:, 0], "i4"),
        j=typed(faces[:, 1], "i4"),
        k=typed(faces[:, 2], "i4"),
        flatshading=True,
        hoverinfo="skip",
        **kwargs,
    )


class ReplayScene:
    """What the replay's traces read, step by step: the recording, its statics and the
    obstacles' meshes."""

    def __init__(self, recording: EpisodeRecording):
        self.recording = recording
        self.spec = recording.scenario
        self.statics = recording.statics()
        self.ground = self.statics.workspace_min[2]
        self.num_uavs = recording.uav_positions.shape[1]
        obstacles = self.spec["obstacles"]
        self.moving = [k for k in range(len(obstacles)) if self.statics.obstacle_moving[k]]
        self.fixed = [k for k in range(len(obstacles)) if not self.statics.obstacle_moving[k]]
        self.shapes = [shape_mesh(o["shape"]) for o in obstacles]
        self.yaws = [float(o.get("yaw", 0.0)) for o in obstacles]
        communication = self.spec.get("communication", {})
        self.own_knowledge = communication.get("mode", "central") != "central"
        self.station = communication.get("ground_station")
        # The radio network's nodes: the UAVs, then the ground station (it does not move).
        self.nodes = [recording.uav_positions[:, j] for j in range(self.num_uavs)]
        if self.station is not None:
            position = np.asarray(self.station["position"], dtype=np.float32)
            self.nodes.append(np.repeat(position[None], recording.num_frames, axis=0))

    def obstacles(self, indices: list[int], step: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One mesh of the obstacles ``indices`` where they are at ``step``, and each face's
        obstacle."""
        positions = self.recording.obstacle_positions[step]
        return merge([(place(self.shapes[k][0], positions[k], self.yaws[k]), self.shapes[k][1]) for k in indices])

    def known_per_face(self, indices: list[int], owner: np.ndarray, step: int) -> dict[str, str]:
        return typed(self.recording.obstacle_known[step, indices][owner] if len(indices) else [])

    def fov(self, j: int, step: int) -> tuple[np.ndarray, np.ndarray]:
        p = self.recording.uav_positions[step, j].astype(float)
        v, f = fov_mesh(self.statics.fov_specs[j], p[2] - self.ground)
        if not self.recording.uav_alive[step, j]:
            v = np.repeat(p[None], len(v), axis=0)  # a downed UAV senses nothing
        else:
            v = place(v, p, float(self.recording.uav_yaws[step, j]))
        return v, f

    def link_lines(self, step: int) -> np.ndarray:
        n = len(self.nodes)
        a, b = np.nonzero(np.triu(self.recording.links[step, :n, :n]))
        segments = [[self.nodes[i][step], self.nodes[k][step], [np.nan] * 3] for i, k in zip(a, b)]
        return np.array(sum(segments, []), dtype=float).reshape(-1, 3)


# --------------------------------------------------------------------------- traces
# Each kind of trace that changes over the episode has a ``*_frame(scene, step)``, its data at a
# step (what an animation frame carries), and a ``*_traces(scene)``, the whole traces (style and
# the first step's data) the figure starts with.
def workspace_trace(scene: ReplayScene) -> dict[str, Any]:
    lo, hi = scene.statics.workspace_min, scene.statics.workspace_max
    corners = np.array([[x, y, z] for z in (lo[2], hi[2]) for y in (lo[1], hi[1]) for x in (lo[0], hi[0])])
    edges = [(0, 1), (1, 3), (3, 2), (2, 0), (4, 5), (5, 7), (7, 6), (6, 4), (0, 4), (1, 5), (2, 6), (3, 7)]
    box_line = np.array(sum(([corners[a], corners[b], [np.nan] * 3] for a, b in edges), []))
    return dict(
        type="scatter3d",
        **xyz(box_line),
        mode="lines",
        line=dict(color="rgb(120,120,120)", width=2),
        name="workspace",
        hoverinfo="skip",
    )


def obstacle_frames(scene: ReplayScene, step: int) -> list[dict[str, Any]]:
    """The fixed obstacles (only their colour changes: pale until discovered) and the moving
    ones."""
    v, _, owner = scene.obstacles(scene.fixed, step)
    frames = [dict(type="mesh3d", intensity=scene.known_per_face(scene.fixed, owner, step))]
    v, _, owner = scene.obstacles(scene.moving, step)
    frames.append(dict(type="mesh3d", **xyz(v), intensity=scene.known_per_face(scene.moving, owner, step)))
    return frames


def obstacle_traces(scene: ReplayScene) -> list[dict[str, Any]]:
    traces = []
    for indices, pale, dark, opacity, name in (
        (scene.fixed, "rgb(205,205,210)", "rgb(90,90,98)", 0.55, "obstacles (pale: not yet discovered)"),
        (scene.moving, "rgb(225,195,165)", "rgb(170,95,40)", 0.7, "moving obstacles"),
    ):
        v, f, owner = scene.obstacles(indices, 0)
        traces.append(
            mesh_trace(
                v,
                f,
                intensity=scene.known_per_face(indices, owner, 0),
                intensitymode="cell",
                colorscale=[[0, pale], [1, dark]],
                cmin=0,
                cmax=1,
                showscale=False,
                opacity=opacity,
                name=name,
                showlegend=True,
            )
        )
    return traces


def target_frame(scene: ReplayScene, step: int) -> dict[str, Any]:
    """Targets coloured by the team's entropy; hover: the team's and each UAV's own."""
    recording = scene.recording
    entropy, known = recording.target_entropy[step], recording.target_known[step]
    text = []
    for k, (h, kn) in enumerate(zip(entropy, known)):
        line = f"target_{k}<br>H = {h:.2f} bits"
        if scene.own_knowledge:  # each UAV's own view beside the team's (the union of what they learned)
            line += " (team)" + "".join(
                f"<br>uav_{j}: {recording.own_entropy[step, j, k]:.2f} bits" for j in range(scene.num_uavs)
            )
        text.append(line + ("" if kn else "<br>(not yet discovered by the team)"))
    symbols = ["circle" if kn else "circle-open" for kn in known]
    return dict(type="scatter3d", marker=dict(color=typed(entropy), symbol=symbols), text=text)


def target_trace(scene: ReplayScene) -> dict[str, Any]:
    frame = target_frame(scene, 0)
    colourscale = [[f, rgb(c)] for f, c in ENTROPY_STOPS]
    marker = dict(
        size=6,
        color=frame["marker"]["color"],
        colorscale=colourscale,
        cmin=0,
        cmax=scene.statics.max_entropy,
        symbol=frame["marker"]["symbol"],
        colorbar=dict(title=dict(text="target entropy (bits)"), len=0.6),
    )
    return dict(
        type="scatter3d",
        **xyz(scene.recording.target_positions),
        mode="markers",
        name="targets",
        marker=marker,
        text=frame["text"],
        hoverinfo="text",
    )


def trail_frames(scene: ReplayScene, step: int) -> list[dict[str, Any]]:
    return [dict(type="scatter3d", **xyz(scene.recording.uav_positions[: step + 1, j])) for j in range(scene.num_uavs)]


def trail_traces(scene: ReplayScene) -> list[dict[str, Any]]:
    """Each UAV's trail up to the frame shown (the frames extend it), then its whole path, future
    included, one click on the legend away ("legendonly")."""
    traces = []
    for whole in (False, True):
        for j in range(scene.num_uavs):
            path = scene.recording.uav_positions[:, j] if whole else scene.recording.uav_positions[:1, j]
            trace: dict[str, Any] = dict(
                type="scatter3d",
                **xyz(path),
                mode="lines",
                hoverinfo="skip",
                name=f"uav_{j} whole path" if whole else f"uav_{j} path",
                line=dict(color=rgb(uav_colour(j)), width=2 if whole else 3, dash="dot" if whole else "solid"),
                opacity=0.35 if whole else 0.6,
            )
            if whole:
                trace["visible"] = "legendonly"
            traces.append(trace)
    return traces


def fov_frames(scene: ReplayScene, step: int) -> list[dict[str, Any]]:
    return [dict(type="mesh3d", **xyz(scene.fov(j, step)[0])) for j in range(scene.num_uavs)]


def fov_traces(scene: ReplayScene) -> list[dict[str, Any]]:
    return [
        mesh_trace(*scene.fov(j, 0), color=rgb(uav_colour(j)), opacity=0.18, name=f"uav_{j} FOV", showlegend=True)
        for j in range(scene.num_uavs)
    ]


def uav_frame(scene: ReplayScene, step: int) -> dict[str, Any]:
    """The UAVs' markers (a cross when down); hover: sensor, planner mode, altitude."""
    recording, statics = scene.recording, scene.statics
    p = recording.uav_positions[step]
    text = [
        f"{statics.uav_labels[j]}<br>mode: {recording.uav_modes[step, j] or '–'}"
        f"<br>z = {p[j, 2]:.1f} m" + ("" if recording.uav_alive[step, j] else "<br>down")
        for j in range(scene.num_uavs)
    ]
    symbols = ["diamond" if a else "x" for a in recording.uav_alive[step]]
    return dict(type="scatter3d", **xyz(p), marker=dict(symbol=symbols), hovertext=text)


def uav_trace(scene: ReplayScene) -> dict[str, Any]:
    frame = uav_frame(scene, 0)
    marker = dict(size=5, color=[rgb(uav_colour(j)) for j in range(scene.num_uavs)], symbol=frame["marker"]["symbol"])
    return dict(
        type="scatter3d",
        x=frame["x"],
        y=frame["y"],
        z=frame["z"],
        mode="markers+text",
        name="UAVs",
        marker=marker,
        text=[f"uav_{j}" for j in range(scene.num_uavs)],
        textposition="top center",
        hovertext=frame["hovertext"],
        hoverinfo="text",
    )


def link_frame(scene: ReplayScene, step: int) -> dict[str, Any]:
    return dict(type="scatter3d", **xyz(scene.link_lines(step)))


def link_trace(scene: ReplayScene) -> dict[str, Any]:
    return dict(
        type="scatter3d",
        **xyz(scene.link_lines(0)),
        mode="lines",
        name="radio links",
        line=dict(color="rgb(40,160,90)", width=3, dash="dash"),
        hoverinfo="skip",
        visible=True if scene.recording.links.any() else "legendonly",
    )


def station_traces(scene: ReplayScene) -> list[dict[str, Any]]:
    if scene.station is None:
        return []
    return [
        dict(
            type="scatter3d",
            **xyz(np.asarray([scene.station["position"]], dtype=float)),
            mode="markers+text",
            name="ground station",
            text=["station"],
            textposition="top center",
            marker=dict(size=7, symbol="square", color="rgb(40,160,90)"),
            hovertext=[f"ground station, range {scene.station['radius']} m"],
            hoverinfo="text",
        )
    ]


# --------------------------------------------------------------------------- figure
def scene_layout(scene: ReplayScene) -> dict[str, Any]:
    """The title, the 3-D axes (to scale) and the camera."""
    recording, spec = scene.recording, scene.spec
    lo, hi = scene.statics.workspace_min, scene.statics.workspace_max
    title = f"{spec.get('name', 'episode')}: {recording.num_frames - 1} steps"
    title += f", seed {recording.seed}" if recording.seed is not None else ""
    title += f", {recording.policy}" if recording.policy else ""
    return dict(
        title=dict(text=title),
        scene=dict(
            xaxis=dict(title=dict(text="x (m)"), range=[lo[0], hi[0]]),
            yaxis=dict(title=dict(text="y (m)"), range=[lo[1], hi[1]]),
            zaxis=dict(title=dict(text="z (m)"), range=[lo[2], hi[2]]),
            aspectmode="manual",
            aspectratio=dict(x=1, y=(hi[1] - lo[1]) / (hi[0] - lo[0]), z=(hi[2] - lo[2]) / (hi[0] - lo[0])),
            camera=dict(eye=dict(x=-0.95, y=-1.35, z=0.85)),
            domain=dict(x=[0.12, 1.0], y=[0.08, 1.0]),
        ),
        legend=dict(x=0, y=1, bgcolor="rgba(255,255,255,0.6)"),
        margin=dict(l=0, r=0, t=40, b=0),
    )


def playback_controls(recording: EpisodeRecording, fps: float) -> dict[str, Any]:
    """The play/pause buttons (``fps`` frames a second) and the time slider, one step per frame."""
    play = dict(
        frame=dict(duration=1000.0 / fps, redraw=True), fromcurrent=True, mode="immediate", transition=dict(duration=0)
    )
    pause = dict(frame=dict(duration=0, redraw=False), mode="immediate")
    go_to = dict(mode="immediate", frame=dict(duration=0, redraw=True), transition=dict(duration=0))
    return dict(
        updatemenus=[
            dict(
                type="buttons",
                direction="left",
                x=0.0,
                y=0.0,
                xanchor="left",
                yanchor="top",
                pad=dict(t=40, r=10),
                buttons=[
                    dict(label="▶ play", method="animate", args=[None, play]),
                    dict(label="❚❚ pause", method="animate", args=[[None], pause]),
                ],
            )
        ],
        sliders=[
            dict(
                active=0,
                x=0.2,
                y=0.0,
                len=0.78,
                pad=dict(t=30),
                currentvalue=dict(prefix="t = ", suffix=" s"),
                steps=[
                    dict(method="animate", label=f"{recording.time[step]:.1f}", args=[[str(step)], go_to])
                    for step in range(recording.num_frames)
                ],
            )
        ],
    )


def replay_figure(recording: EpisodeRecording, fps: float | None = None) -> dict[str, Any]:
    """The plotly figure of a recording (as a dict: ``data``, ``layout``, ``frames``): one
    animation frame per recorded step, which carries only the traces that change."""
    scene = ReplayScene(recording)
    n = scene.num_uavs
    traces = [workspace_trace(scene), *obstacle_traces(scene), target_trace(scene)]  # 0-3
    trails = len(traces)
    traces += trail_traces(scene)  # n trails, then n whole paths
    fovs = len(traces)
    traces += fov_traces(scene)
    uavs = len(traces)
    traces += [uav_trace(scene), link_trace(scene), *station_traces(scene)]
    changing = [1, 2, 3, *range(trails, trails + n), *range(fovs, fovs + n), uavs, uavs + 1]
    frames = [
        dict(
            data=[
                *obstacle_frames(scene, step),
                target_frame(scene, step),
                *trail_frames(scene, step),
                *fov_frames(scene, step),
                uav_frame(scene, step),
                link_frame(scene, step),
            ],
            traces=changing,
            name=str(step),
        )
        for step in range(recording.num_frames)
    ]
    if fps is None:
        fps = 1.0 / float(scene.spec.get("decision_period", 0.1))
    layout = scene_layout(scene) | playback_controls(recording, fps)
    return dict(data=traces, layout=layout, frames=frames)


def write_replay_html(recording: EpisodeRecording, path: str | os.PathLike[str], fps: float | None = None) -> Path:
    """Writes the 3-D replay of ``recording`` as one HTML file with plotly's JavaScript inlined
    (no network needed to open it). Returns the path."""
    pio = require("plotly.io", "the 3-D replay")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # The figure is built from plain dicts in plotly.js's schema; skipping plotly.py's
    # validation of every frame makes writing ~10x faster.
    pio.write_html(
        replay_figure(recording, fps=fps),
        path,
        validate=False,
        include_plotlyjs=True,
        full_html=True,
        auto_play=False,
        config=dict(displaylogo=False, responsive=True),
    )
    return path


def replay(path: str | os.PathLike[str], out: str | os.PathLike[str] | None = None) -> Path:
    """The 3-D replay of a saved recording (``.npz``) as HTML, by default beside it
    (``episode.npz`` → ``episode.html``). Returns the HTML's path."""
    path = Path(path)
    out = Path(out) if out is not None else path.with_suffix(".html")
    if out.is_dir():  # before the replay is built, not after
        raise ParameterError(f"out: {str(out)!r} is a folder; expected a file to write")
    return write_replay_html(load_recording(path), out)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m uav_info_env.render.replay3d",
        description="Writes the interactive 3-D replay (self-contained HTML) of a recorded episode "
        "(.npz, from record_episode(env, policy, 'episode.npz')).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("recording", type=Path, help="the episode recording (.npz)")
    parser.add_argument(
        "-o", "--out", type=Path, default=None, help="the HTML to write (default: the recording's path with .html)"
    )
    args = parser.parse_args(argv)
    try:
        written = replay(args.recording, args.out)
    except OSError as error:  # the recording cannot be opened, or the HTML written
        parser.error(f"{error.filename or args.recording}: {error.strerror or error}")
    except ValueError as error:  # RecordingError names the file and the field; a folder as --out
        parser.error(str(error))
    print(written)


if __name__ == "__main__":
    main()
