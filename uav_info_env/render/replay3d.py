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
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from .episode_recording import EpisodeRecording, load_recording
from ..optional import require
from .top_down import ENTROPY_STOPS, uav_colour
from .scene import half_height

CIRCLE_SEGMENTS = 16


def rgb(colour: tuple[int, int, int], alpha: float | None = None) -> str:
    if alpha is None:
        return f"rgb{tuple(colour)}"
    return f"rgba({colour[0]}, {colour[1]}, {colour[2]}, {alpha})"


# --------------------------------------------------------------------------- meshes
def box_mesh(half: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (8, 3) and triangles (12, 3) of a box centred on the origin."""
    hx, hy, hz = half
    vertices = np.array(
        [[sx * hx, sy * hy, sz * hz] for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)], float
    )
    faces = np.array(
        [
            [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5],  # bottom, top
            [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],  # -y, +y
            [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],  # -x, +x
        ]
    )
    return vertices, faces


def prism_mesh(radius: float, half: float, segments: int = CIRCLE_SEGMENTS) -> tuple[np.ndarray, np.ndarray]:
    """A vertical cylinder (a ``segments``-gon prism) centred on the origin."""
    angles = np.linspace(0, 2 * math.pi, segments, endpoint=False)
    ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
    vertices = np.vstack(
        [np.c_[ring, np.full(segments, -half)], np.c_[ring, np.full(segments, half)], [[0, 0, -half], [0, 0, half]]]
    )
    faces = []
    for k in range(segments):
        n = (k + 1) % segments
        faces += [[k, n, segments + n], [k, segments + n, segments + k]]
        faces += [[2 * segments, n, k], [2 * segments + 1, segments + k, segments + n]]
    return vertices, np.array(faces)


def sphere_mesh(radius: float, rings: int = 6, segments: int = 12) -> tuple[np.ndarray, np.ndarray]:
    vertices = []
    for a in np.linspace(0, math.pi, rings + 1):
        for b in np.linspace(0, 2 * math.pi, segments, endpoint=False):
            vertices.append([radius * math.sin(a) * math.cos(b), radius * math.sin(a) * math.sin(b), radius * math.cos(a)])
    faces = []
    for i in range(rings):
        for k in range(segments):
            a, b = i * segments + k, i * segments + (k + 1) % segments
            faces += [[a, b, b + segments], [a, b + segments, a + segments]]
    return np.array(vertices), np.array(faces)


def shape_mesh(shape: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """A solid shape of the scenario schema as a triangle mesh in its own frame."""
    kind = shape.get("kind")
    if kind == "cuboid":
        return box_mesh(tuple(shape["half_extents"]))
    if kind == "wall":
        return box_mesh((shape["length"] / 2, shape["thickness"] / 2, shape["height"] / 2))
    if kind in ("cylinder", "capsule"):
        return prism_mesh(float(shape["radius"]), half_height(shape))
    return sphere_mesh(float(shape.get("radius", 0.5)))


def fov_mesh(fov: dict[str, Any], altitude: float) -> tuple[np.ndarray, np.ndarray]:
    """A FOV volume in the UAV's yaw frame (origin at the sensor), cut at the ground ``altitude``
    metres below it."""
    shape = fov.get("shape")
    if shape in ("cone", "frustum"):
        depth = max(min(fov["range"], altitude), 1e-3)
        near = min(float(fov.get("near", 0.0)), depth)
        if shape == "cone":
            angles = np.linspace(0, 2 * math.pi, CIRCLE_SEGMENTS, endpoint=False)
            radius = depth * math.tan(fov["half_angle"])
            base = np.c_[radius * np.cos(angles), radius * np.sin(angles), np.full(CIRCLE_SEGMENTS, -depth)]
            vertices = np.vstack([[[0.0, 0.0, 0.0]], base])
            cone = [[0, 1 + k, 1 + (k + 1) % CIRCLE_SEGMENTS] for k in range(CIRCLE_SEGMENTS)]
            return vertices, np.array(cone)
        tx, ty = math.tan(fov["half_angle_x"]), math.tan(fov["half_angle_y"])
        vertices = np.array(
            [[sx * d * tx, sy * d * ty, -d] for d in (near, depth) for sy in (-1, 1) for sx in (-1, 1)]
        )
        _, faces = box_mesh((1, 1, 1))
        return vertices, faces
    if shape == "ball":
        vertices, faces = sphere_mesh(float(fov["radius"]))
        return vertices + np.asarray(fov.get("center", [0, 0, 0]), float), faces
    if shape == "box":
        vertices, faces = box_mesh(tuple(fov["half_extents"]))
        return vertices + np.asarray(fov.get("center", [0, 0, 0]), float), faces
    return np.zeros((3, 3)), np.array([[0, 1, 2]])


def place(vertices: np.ndarray, position: np.ndarray, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return vertices @ rotation.T + np.asarray(position, float)


def merge(meshes: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One vertex and face array for several meshes, and each face's mesh index."""
    vertices, faces, owner, offset = [], [], [], 0
    for index, (v, f) in enumerate(meshes):
        vertices.append(v)
        faces.append(f + offset)
        owner.append(np.full(len(f), index))
        offset += len(v)
    if not meshes:
        return np.zeros((0, 3)), np.zeros((0, 3), int), np.zeros(0, int)
    return np.vstack(vertices), np.vstack(faces), np.concatenate(owner)


# --------------------------------------------------------------------------- figure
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
        type="mesh3d", **xyz(vertices), i=typed(faces[:, 0], "i4"), j=typed(faces[:, 1], "i4"),
        k=typed(faces[:, 2], "i4"), flatshading=True, hoverinfo="skip", **kwargs,
    )


def replay_figure(recording: EpisodeRecording, fps: float | None = None):
    """The plotly figure of a recording (as a dict: ``data``, ``layout``, ``frames``): one
    animation frame per recorded step."""
    spec = recording.scenario
    statics = recording.statics()
    lo, hi = statics.workspace_min, statics.workspace_max
    ground = lo[2]
    num_uavs = recording.uav_positions.shape[1]
    obstacles = spec["obstacles"]
    moving = [k for k in range(len(obstacles)) if statics.obstacle_moving[k]]
    fixed = [k for k in range(len(obstacles)) if not statics.obstacle_moving[k]]
    shapes = [shape_mesh(o["shape"]) for o in obstacles]
    yaws = [float(o.get("yaw", 0.0)) for o in obstacles]
    if fps is None:
        fps = 1.0 / float(spec.get("decision_period", 0.1))

    def obstacle_meshes(indices, step):
        return merge(
            [(place(shapes[k][0], recording.obstacle_positions[step, k], yaws[k]), shapes[k][1]) for k in indices]
        )

    def known_per_face(indices, owner, step):
        return typed(recording.obstacle_known[step, indices][owner] if len(indices) else [])

    def fov_vertices(j, step):
        p = recording.uav_positions[step, j].astype(float)
        v, f = fov_mesh(statics.fov_specs[j], p[2] - ground)
        if not recording.uav_alive[step, j]:
            v = np.repeat(p[None], len(v), axis=0)  # a downed UAV senses nothing
        else:
            v = place(v, p, float(recording.uav_yaws[step, j]))
        return v, f

    own_knowledge = spec.get("communication", {}).get("mode", "central") != "central"
    station = spec.get("communication", {}).get("ground_station")
    nodes = [*(recording.uav_positions[:, j] for j in range(num_uavs))]
    if station is not None:
        nodes.append(np.repeat(np.asarray(station["position"], dtype=np.float32)[None], recording.num_frames, axis=0))

    def target_style(step):
        entropy = recording.target_entropy[step]
        known = recording.target_known[step]
        # Each UAV's own view beside the team's (the union of what every UAV learned).
        views = [
            "".join(f"<br>uav_{j}: {recording.own_entropy[step, j, k]:.2f} bits" for j in range(num_uavs))
            if own_knowledge else ""
            for k in range(len(entropy))
        ]
        text = [
            f"target_{k}<br>H = {h:.2f} bits" + (" (team)" + views[k] if own_knowledge else "")
            + ("" if kn else "<br>(not yet discovered by the team)")
            for k, (h, kn) in enumerate(zip(entropy, known))
        ]
        symbols = ["circle" if kn else "circle-open" for kn in known]
        return entropy, symbols, text

    def uav_style(step):
        p = recording.uav_positions[step]
        text = [
            f"{statics.uav_labels[j]}<br>mode: {recording.uav_modes[step, j] or '–'}"
            f"<br>z = {p[j, 2]:.1f} m" + ("" if recording.uav_alive[step, j] else "<br>down")
            for j in range(num_uavs)
        ]
        symbols = ["diamond" if a else "x" for a in recording.uav_alive[step]]
        return p, symbols, text

    colourscale = [[f, rgb(c)] for f, c in ENTROPY_STOPS]
    corners = np.array([[x, y, z] for z in (lo[2], hi[2]) for y in (lo[1], hi[1]) for x in (lo[0], hi[0])])
    edges = [(0, 1), (1, 3), (3, 2), (2, 0), (4, 5), (5, 7), (7, 6), (6, 4), (0, 4), (1, 5), (2, 6), (3, 7)]
    box_line = np.array(sum(([corners[a], corners[b], [np.nan] * 3] for a, b in edges), []))

    traces = [
        dict(
            type="scatter3d", **xyz(box_line), mode="lines",
            line=dict(color="rgb(120,120,120)", width=2), name="workspace", hoverinfo="skip",
        )
    ]
    v, f, fixed_owner = obstacle_meshes(fixed, 0)
    traces.append(
        mesh_trace(v, f, intensity=known_per_face(fixed, fixed_owner, 0), intensitymode="cell",
                   colorscale=[[0, "rgb(205,205,210)"], [1, "rgb(90,90,98)"]], cmin=0, cmax=1,
                   showscale=False, opacity=0.55, name="obstacles (pale: not yet discovered)",
                   showlegend=True)
    )
    v, f, moving_owner = obstacle_meshes(moving, 0)
    traces.append(
        mesh_trace(v, f, intensity=known_per_face(moving, moving_owner, 0), intensitymode="cell",
                   colorscale=[[0, "rgb(225,195,165)"], [1, "rgb(170,95,40)"]], cmin=0, cmax=1,
                   showscale=False, opacity=0.7, name="moving obstacles", showlegend=True)
    )
    entropy, symbols, text = target_style(0)
    targets = recording.target_positions
    traces.append(
        dict(
            type="scatter3d", **xyz(targets), mode="markers", name="targets",
            marker=dict(size=6, color=typed(entropy), colorscale=colourscale, cmin=0, cmax=statics.max_entropy,
                        symbol=symbols, colorbar=dict(title=dict(text="target entropy (bits)"), len=0.6)),
            text=text, hoverinfo="text",
        )
    )
    # Each UAV's trail up to the frame shown (the frames extend it); its whole path, future
    # included, is one click on the legend away ("legendonly").
    trail_first = len(traces)
    for whole in (False, True):
        for j in range(num_uavs):
            path = recording.uav_positions[:, j] if whole else recording.uav_positions[:1, j]
            trace: dict[str, Any] = dict(
                type="scatter3d", **xyz(path), mode="lines", hoverinfo="skip",
                name=f"uav_{j} whole path" if whole else f"uav_{j} path",
                line=dict(color=rgb(uav_colour(j)), width=2 if whole else 3, dash="dot" if whole else "solid"),
                opacity=0.35 if whole else 0.6,
            )
            if whole:
                trace["visible"] = "legendonly"
            traces.append(trace)
    fov_first = len(traces)
    for j in range(num_uavs):
        v, f = fov_vertices(j, 0)
        traces.append(
            mesh_trace(v, f, color=rgb(uav_colour(j)), opacity=0.18, name=f"uav_{j} FOV",
                       showlegend=True)
        )
    p, symbols, text = uav_style(0)
    traces.append(
        dict(
            type="scatter3d", **xyz(p), mode="markers+text", name="UAVs",
            marker=dict(size=5, color=[rgb(uav_colour(j)) for j in range(num_uavs)], symbol=symbols),
            text=[f"uav_{j}" for j in range(num_uavs)], textposition="top center",
            hovertext=text, hoverinfo="text",
        )
    )
    uav_trace = len(traces) - 1

    def link_lines(step):
        a, b = np.nonzero(np.triu(recording.links[step, : len(nodes), : len(nodes)]))
        segments = [[nodes[i][step], nodes[k][step], [np.nan] * 3] for i, k in zip(a, b)]
        return np.array(sum(segments, []), dtype=float).reshape(-1, 3)

    links: dict[str, Any] = dict(
        type="scatter3d", **xyz(link_lines(0)), mode="lines", name="radio links",
        line=dict(color="rgb(40,160,90)", width=3, dash="dash"), hoverinfo="skip",
    )
    links["visible"] = True if recording.links.any() else "legendonly"
    traces.append(links)
    link_trace = len(traces) - 1
    if station is not None:
        traces.append(
            dict(type="scatter3d", **xyz(np.asarray([station["position"]], dtype=float)), mode="markers+text",
                 name="ground station", text=["station"], textposition="top center",
                 marker=dict(size=7, symbol="square", color="rgb(40,160,90)"),
                 hovertext=[f"ground station, range {station['radius']} m"], hoverinfo="text")
        )

    changing = [1, 2, 3, *range(trail_first, trail_first + num_uavs), *range(fov_first, fov_first + num_uavs), uav_trace, link_trace]
    frames = []
    for step in range(recording.num_frames):
        data = [dict(type="mesh3d", intensity=known_per_face(fixed, fixed_owner, step))]
        v, _, _ = obstacle_meshes(moving, step)
        data.append(dict(type="mesh3d", **xyz(v), intensity=known_per_face(moving, moving_owner, step)))
        entropy, symbols, text = target_style(step)
        data.append(dict(type="scatter3d", marker=dict(color=typed(entropy), symbol=symbols), text=text))
        for j in range(num_uavs):
            data.append(dict(type="scatter3d", **xyz(recording.uav_positions[: step + 1, j])))
        for j in range(num_uavs):
            data.append(dict(type="mesh3d", **xyz(fov_vertices(j, step)[0])))
        p, symbols, text = uav_style(step)
        data.append(dict(type="scatter3d", **xyz(p), marker=dict(symbol=symbols), hovertext=text))
        data.append(dict(type="scatter3d", **xyz(link_lines(step))))
        frames.append(dict(data=data, traces=changing, name=str(step)))

    duration = 1000.0 / fps
    play = dict(frame=dict(duration=duration, redraw=True), fromcurrent=True, mode="immediate",
                transition=dict(duration=0))
    layout = dict(
        title=dict(text=f"{spec.get('name', 'episode')}: {recording.num_frames - 1} steps"
        + (f", seed {recording.seed}" if recording.seed is not None else "")
        + (f", {recording.policy}" if recording.policy else "")),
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
        updatemenus=[
            dict(type="buttons", direction="left", x=0.0, y=0.0, xanchor="left", yanchor="top",
                 pad=dict(t=40, r=10),
                 buttons=[dict(label="▶ play", method="animate", args=[None, play]),
                          dict(label="❚❚ pause", method="animate",
                               args=[[None], dict(frame=dict(duration=0, redraw=False), mode="immediate")])])
        ],
        sliders=[
            dict(
                active=0, x=0.2, y=0.0, len=0.78, pad=dict(t=30),
                currentvalue=dict(prefix="t = ", suffix=" s"),
                steps=[
                    dict(method="animate", label=f"{recording.time[step]:.1f}",
                         args=[[str(step)], dict(mode="immediate", frame=dict(duration=0, redraw=True),
                                                 transition=dict(duration=0))])
                    for step in range(recording.num_frames)
                ],
            )
        ],
    )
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
        replay_figure(recording, fps=fps), path, validate=False, include_plotlyjs=True,
        full_html=True, auto_play=False, config=dict(displaylogo=False, responsive=True),
    )
    return path


def replay(path: str | os.PathLike[str], out: str | os.PathLike[str] | None = None) -> Path:
    """The 3-D replay of a saved recording (``.npz``) as HTML, by default beside it
    (``episode.npz`` → ``episode.html``). Returns the HTML's path."""
    path = Path(path)
    out = Path(out) if out is not None else path.with_suffix(".html")
    if out.is_dir():  # before the replay is built, not after
        raise ValueError(f"out: {str(out)!r} is a folder; expected a file to write")
    return write_replay_html(load_recording(path), out)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m uav_info_env.render.replay3d",
        description="Writes the interactive 3-D replay (self-contained HTML) of a recorded episode "
        "(.npz, from record_episode(env, policy, 'episode.npz')).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("recording", type=Path, help="the episode recording (.npz)")
    parser.add_argument("-o", "--out", type=Path, default=None,
                        help="the HTML to write (default: the recording's path with .html)")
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
