"""Videos, recordings, the 3-D replay, the video wrappers, readable frames and the clear
failures of rendering without a display or without the optional packages."""

from __future__ import annotations

import re
import sys
import warnings

import numpy as np
import pytest
from PIL import Image

import uav_info_env as uie
from uav_info_env.envs.env_args import resolve_env_args
from uav_info_env.envs.vector import UavBatchEnv, UavVectorEnv
from uav_info_env.layout import Layout
from uav_info_env.render.episode_recording import EpisodeRecorder
from uav_info_env.render.replay3d import replay_figure
from uav_info_env.render.scene import SceneStatics, scene_from_state, scene_from_world
from uav_info_env.render.top_down import entropy_colour, render_top_down, uav_colour
from uav_info_env.render.video_wrappers import RecordVectorVideo, RecordVideo
from uav_info_env.render.window import HeadlessRenderWarning

STEPS = 12


def random_policy(env, seed):
    rng = np.random.default_rng(seed)
    return lambda observations: {a: rng.uniform(-1, 1, 4) for a in env.agents}


def hover(env):
    return lambda observations: {a: np.zeros(4) for a in env.agents}


def kinematic_env(scenario="paper_heterogeneous", **kwargs):
    return uie.parallel_env(scenario, dynamics="kinematic", **kwargs)


def kinematic(scenario):
    return resolve_env_args(scenario, dynamics="kinematic").scenario


def gif_frames(path) -> int:
    with Image.open(path) as gif:
        assert gif.format == "GIF"
        return gif.n_frames


def mp4_frames(path) -> tuple[int, dict]:
    """Decoded by ffmpeg itself (imageio-ffmpeg's reader), not by our writer."""
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    return sum(1 for _ in reader), meta


def test_every_video_format_is_written_and_decodes_to_steps_plus_one_frames(tmp_path):
    env = kinematic_env()
    gif = uie.record_episode(env, hover(env), tmp_path / "episode.gif", max_steps=STEPS, seed=1)
    assert gif_frames(gif) == STEPS + 1
    mp4 = uie.record_episode(env, hover(env), tmp_path / "episode.mp4", max_steps=STEPS, seed=1)
    count, meta = mp4_frames(mp4)
    assert count == STEPS + 1
    assert "h264" in meta["codec"] and tuple(meta["size"]) == (640, 640)
    html = uie.record_episode(env, hover(env), tmp_path / "episode.html", max_steps=STEPS, seed=1)
    text = html.read_text()
    assert text.count("Plotly.newPlot") == 1 and "addFrames" in text


@pytest.mark.slow
def test_a_video_of_an_episode_that_ends_early_has_one_frame_per_step(tmp_path):
    env = kinematic_env("paper_single")
    # Full speed up: the UAV leaves the workspace or hits something long before 500 steps.
    policy = lambda observations: {a: np.array([1.0, 1.0, 1.0, 0.0]) for a in env.agents}  # noqa: E731
    path = uie.record_episode(env, policy, tmp_path / "short.gif", max_steps=500, seed=0)
    assert env.world.steps < 500
    assert gif_frames(path) == env.world.steps + 1


def test_unknown_suffix_is_refused_before_anything_runs(tmp_path):
    env = kinematic_env()
    with pytest.raises(ValueError, match="episode.avi"):
        uie.record_episode(env, hover(env), tmp_path / "episode.avi", max_steps=3)
    assert not (tmp_path / "episode.avi").exists()


def test_html_replay_is_self_contained_with_one_frame_per_step(tmp_path):
    env = kinematic_env("paper_single")
    path = uie.record_episode(env, uie.APFPolicy(env), tmp_path / "replay.html", max_steps=STEPS, seed=0)
    html = path.read_text()
    assert not re.search(r"<script[^>]*\bsrc\s*=\s*[\"']?https?://", html, flags=re.I)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*[\"']?https?://", html, flags=re.I)
    assert len(html) > 1_000_000  # plotly.js itself is inlined


def test_recording_round_trips_and_matches_the_world(tmp_path):
    env = kinematic_env("paper_single")
    policy = uie.APFPolicy(env)
    path = uie.record_episode(env, policy, tmp_path / "episode.npz", max_steps=STEPS, seed=3)
    recording = uie.load_recording(path)
    assert recording.num_frames == STEPS + 1
    # The last recorded step is the world as the episode left it.
    q = env.world.configurations()
    np.testing.assert_allclose(recording.uav_positions[-1], q[:, :3], atol=1e-4)
    np.testing.assert_allclose(recording.target_entropy[-1], env.world.entropies(), atol=1e-5)
    assert recording.global_entropy[-1] == pytest.approx(env.world.total_entropy)
    assert set(recording.uav_modes[-1]) <= {"gradient_navigation", "measuring", "minimum_escaping"}
    assert recording.seed == 3 and recording.policy == "APFPolicy"
    # Moving obstacles move in the recording; fixed ones do not.
    moving = SceneStatics.from_scenario(env.scenario).obstacle_moving
    travel = np.abs(recording.obstacle_positions[-1] - recording.obstacle_positions[0]).sum(axis=1)
    assert moving.any() and (travel[moving] > 0).all() and (travel[~moving] == 0).all()
    # The same episode replayed from the file gives one animation frame per step.
    figure = replay_figure(recording)
    assert len(figure["frames"]) == STEPS + 1
    html = uie.replay(path)
    assert html.suffix == ".html" and html.stat().st_size > 1_000_000


def test_replay_frames_carry_the_entropy_and_modes_of_each_step(tmp_path):
    env = kinematic_env("paper_single")
    recorder = EpisodeRecorder(env, policy := uie.APFPolicy(env))
    observations, _ = env.reset(seed=0)
    policy.reset(seed=0)
    recorder.capture()
    # 200 steps: from its random start the UAV reaches its first target (measuring) at step 170.
    for _ in range(200):
        observations, *_ = env.step(policy(observations))
        recorder.capture()
    recording = recorder.recording()
    figure = replay_figure(recording)
    names = [trace.get("name") for trace in figure["data"]]
    for step in (0, 20, 40):
        frame = figure["frames"][step]
        targets = frame["data"][frame["traces"].index(names.index("targets"))]
        np.testing.assert_allclose(decoded(targets["marker"]["color"]), recording.target_entropy[step])
        assert f"H = {recording.target_entropy[step][0]:.2f} bits" in targets["text"][0]
        uavs = frame["data"][frame["traces"].index(names.index("UAVs"))]
        np.testing.assert_allclose(decoded(uavs["x"]), recording.uav_positions[step, :, 0])
        assert f"mode: {recording.uav_modes[step, 0]}" in uavs["hovertext"][0]
    assert len({tuple(recording.uav_modes[s]) for s in range(201)}) > 1  # the modes do change

    # The trail of each frame ends at that frame: no future shows; the whole path is a
    # legend click away (hidden by default).
    trail = names.index("uav_0 path")
    positions = recording.uav_positions.astype(np.float32)  # plotly's typed arrays: float32
    np.testing.assert_array_equal(decoded(figure["data"][trail]["x"]), positions[:1, 0, 0])
    for step in (0, 20, 200):
        frame = figure["frames"][step]
        shown = frame["data"][frame["traces"].index(trail)]
        np.testing.assert_array_equal(decoded(shown["x"]), positions[: step + 1, 0, 0])
        np.testing.assert_array_equal(decoded(shown["z"]), positions[: step + 1, 0, 2])
    whole = figure["data"][names.index("uav_0 whole path")]
    assert whole["visible"] == "legendonly"
    np.testing.assert_array_equal(decoded(whole["y"]), positions[:, 0, 1])


def decoded(typed_array: dict) -> np.ndarray:
    """plotly.js's typed-array form, decoded independently of our encoder."""
    import base64

    return np.frombuffer(base64.b64decode(typed_array["bdata"]), dtype=np.dtype(typed_array["dtype"]).newbyteorder("<"))


def test_missing_optional_packages_name_the_extra(tmp_path, monkeypatch):
    env = kinematic_env()
    for module in ("plotly", "plotly.graph_objects"):
        monkeypatch.setitem(sys.modules, module, None)
    with pytest.raises(ImportError, match=re.escape("pip install uav_info_env[plot]")):
        uie.record_episode(env, hover(env), tmp_path / "episode.html", max_steps=3)
    assert env.world.steps == 0  # refused before playing
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(ImportError, match=r"\.mp4.*pip install uav_info_env\[plot\]"):
        uie.record_episode(env, hover(env), tmp_path / "episode.mp4", max_steps=3)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)
    human = kinematic_env(render_mode="human")
    with pytest.raises(ImportError, match=r"render_mode='human'.*pip install uav_info_env\[plot\]"):
        human.reset(seed=0)


def test_human_mode_without_a_display_warns_once_and_says_what_to_do(monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    env = kinematic_env("paper_single", render_mode="human")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env.reset(seed=0)
        for _ in range(3):
            env.step({"uav_0": np.zeros(4)})
    headless = [w for w in caught if issubclass(w.category, HeadlessRenderWarning)]
    assert len(headless) == 1
    message = str(headless[0].message)
    assert "rgb_array" in message and "record_episode" in message
    env.close()


def test_parallel_record_video_wrapper_writes_the_triggered_episodes(tmp_path):
    env = RecordVideo(
        kinematic_env(max_steps=5), tmp_path / "videos", episode_trigger=lambda k: k != 1, video_format="gif"
    )
    for seed in range(3):
        observations, _ = env.reset(seed=seed)
        while env.agents:
            observations, *_ = env.step({a: np.zeros(4) for a in env.agents})
    env.close()
    assert [p.name for p in env.videos] == ["episode-0.gif", "episode-2.gif"]
    assert [gif_frames(p) for p in env.videos] == [6, 6]


def test_state_scene_matches_the_world_scene():
    """A batch world's scene, read from its global state, against the single World with the
    same seed (world 0's first episode is World.reset(seed, env_index=0))."""
    batch = UavBatchEnv(kinematic("paper_single"), num_envs=2, seed=5)
    batch.reset(seed=5)
    world = uie.World(batch.scenario)
    world.reset(5, env_index=0)
    actions = np.tile(np.array([0.5, -0.3, 0.2, 0.1]), (2, batch.num_agents, 1))
    for _ in range(30):
        batch.step(actions)
        world.step(actions[0])
    statics = SceneStatics.from_scenario(batch.scenario)
    layout = Layout(uie._core.state_layout(batch.scenario))
    from_state = scene_from_state(statics, layout, batch.state()[0])
    from_world = scene_from_world(statics, world)
    half = (statics.workspace_max - statics.workspace_min) / 2
    tolerance = float(np.max(half)) * 1e-6  # float32 normalised positions
    np.testing.assert_allclose(from_state.uav_positions, from_world.uav_positions, atol=tolerance)
    np.testing.assert_allclose(from_state.uav_yaws, from_world.uav_yaws, atol=1e-5)
    np.testing.assert_allclose(from_state.target_entropy, from_world.target_entropy, atol=1e-5)
    assert (from_state.target_known == from_world.target_known).all()
    for a, b in zip(from_state.obstacles, from_world.obstacles):
        np.testing.assert_allclose(a.center, b.center, atol=tolerance)
        assert a.known == b.known


@pytest.mark.parametrize(
    ("make", "worlds", "size"),
    [
        (lambda: UavBatchEnv(kinematic("paper_heterogeneous"), num_envs=4, seed=0), "grid", (640, 640)),
        (lambda: UavVectorEnv(kinematic("paper_heterogeneous"), num_envs=3, seed=0), 0, (640, 640)),
    ],
)
def test_vector_record_video_writes_world_0_or_a_grid(tmp_path, make, worlds, size):
    env = RecordVectorVideo(make(), tmp_path, worlds=worlds, video_length=7, video_format="mp4")
    env.reset(seed=0)
    for _ in range(10):
        if isinstance(env.env, UavBatchEnv):
            env.step(np.zeros((env.num_envs, env.num_agents, 4)))
        else:
            env.step(env.action_space.sample())
    env.close()
    assert [p.name for p in env.videos] == ["vector-0.mp4"]
    count, meta = mp4_frames(env.videos[0])
    assert count == 8 and tuple(meta["size"]) == size


def test_vector_record_video_refuses_a_world_that_does_not_exist(tmp_path):
    with pytest.raises(ValueError, match="world 4"):
        RecordVectorVideo(UavBatchEnv("paper_single", num_envs=4, seed=0), tmp_path, worlds=[0, 4])


def frame_of(env, uav_altitude: float) -> np.ndarray:
    env.reset(seed=0)
    scene = env.scene()
    scene.uav_positions = scene.uav_positions.copy()
    scene.uav_positions[0, 2] = uav_altitude
    return render_top_down(scene)


def marker_rows(frame: np.ndarray, colour, columns: slice) -> np.ndarray:
    region = frame[:, columns].astype(int)
    return np.nonzero((np.abs(region - np.array(colour)).sum(axis=2) < 10).any(axis=1))[0]


def test_altitude_strip_places_the_uav_in_proportion_to_its_height():
    env = kinematic_env("paper_single")
    top = env.scenario.to_dict()["workspace"]["max"][2]
    low, high = frame_of(env, 0.25 * top), frame_of(env, 0.75 * top)
    # The strip is the rightmost panel; the UAV's marker there moves up as it climbs.
    columns = slice(560, 640)
    rows_low = marker_rows(low, uav_colour(0), columns)
    rows_high = marker_rows(high, uav_colour(0), columns)
    assert rows_low.size and rows_high.size
    shift_half = rows_low.mean() - rows_high.mean()
    rows_quarter = marker_rows(frame_of(env, 0.5 * top), uav_colour(0), columns).mean() - rows_high.mean()
    assert shift_half > 100  # half the workspace's height is most of the strip
    assert rows_quarter == pytest.approx(shift_half / 2, abs=2)


def test_a_target_is_drawn_in_the_colour_of_its_entropy():
    """Two frames that differ only in target 0's entropy differ only on that target's disc,
    which is red when it is fully uncertain and green once classified."""
    env = kinematic_env("paper_heterogeneous")
    env.reset(seed=0)
    scene = env.scene()
    frames = []
    for entropy in (scene.max_entropy, 0.0):
        scene.target_entropy = scene.target_entropy.copy()
        scene.target_entropy[0] = entropy
        frames.append(render_top_down(scene))
    changed = (frames[0] != frames[1]).any(axis=2)
    rows, columns = np.nonzero(changed)
    radius_px = max(np.ptp(rows), np.ptp(columns)) / 2
    assert 2 <= radius_px <= 12  # one small disc, nothing else on the frame changed
    centre = frames[0][int(rows.mean()), int(columns.mean())], frames[1][int(rows.mean()), int(columns.mean())]
    assert tuple(centre[0]) == entropy_colour(1.0) and tuple(centre[1]) == entropy_colour(0.0)


def test_replay_command_line_writes_the_html_beside_the_recording(tmp_path):
    import subprocess

    env = kinematic_env("paper_single")
    npz = uie.record_episode(env, hover(env), tmp_path / "run.npz", max_steps=4, seed=0)
    result = subprocess.run(
        [sys.executable, "-m", "uav_info_env.render.replay3d", str(npz)],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    assert result.stdout.strip() == str(tmp_path / "run.html")
    assert "Plotly.newPlot" in (tmp_path / "run.html").read_text()
    with pytest.raises(ValueError, match="not an episode recording"):
        np.savez(tmp_path / "other.npz", x=np.zeros(3))
        uie.replay(tmp_path / "other.npz")


def test_top_down_plot_colours_targets_by_their_final_entropy():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from uav_info_env.render.plotting import plot_top_down, run_episode

    env = kinematic_env("paper_heterogeneous", action_kind="velocity", max_steps=130)
    trace = run_episode(env, uie.GreedyPolicy(env), seed=2)
    final = env.world.entropies() / np.log2(env.scenario.to_dict()["num_classes"])
    assert final.min() < 1.0 == final.max()  # some classified, some untouched: colours differ
    fig, ax = plt.subplots()
    plot_top_down(ax, env, trace)
    fig.canvas.draw()  # matplotlib maps the values to colours when drawing
    (targets,) = ax.collections
    expected = np.array([entropy_colour(f) for f in final]) / 255
    np.testing.assert_allclose(targets.get_facecolors()[:, :3], expected, atol=2 / 255)
    plt.close(fig)
