"""The vector envs with ``render_mode="rgb_array"`` under the ecosystems' own recorders: SB3's
``VecVideoRecorder`` over ``UavSb3VecEnv`` and Gymnasium's vector ``RecordVideo`` over
``UavVectorEnv`` write videos whose frames are the worlds' top-down frames (read back with
imageio); and ``num_envs`` is the one name of the world count."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("moviepy")
pytest.importorskip("stable_baselines3")

import gymnasium as gym  # noqa: E402
import imageio.v3 as iio  # noqa: E402
from stable_baselines3.common.vec_env import VecVideoRecorder  # noqa: E402
from stable_baselines3.common.vec_env.base_vec_env import tile_images  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env import ParameterError  # noqa: E402
from uav_info_env.envs.vector import UavBatchEnv, UavVectorEnv  # noqa: E402
from uav_info_env.render.vector_frames import BatchFrames  # noqa: E402
from uav_info_env.train.sb3 import UavSb3VecEnv  # noqa: E402

ARGS = dict(dynamics="kinematic", max_steps=50)


def test_sb3_vec_video_recorder_writes_the_worlds_frames(tmp_path) -> None:
    env = UavSb3VecEnv("paper_heterogeneous", num_envs=2, seed=1, render_mode="rgb_array", **ARGS)
    assert env.metadata["render_fps"] == 10 and env.num_envs == 2 * env.num_agents
    recorder = VecVideoRecorder(env, str(tmp_path), record_video_trigger=lambda step: step == 0, video_length=8)
    recorder.reset()
    first = tile_images(BatchFrames(env.env.scenario)(env.env.batch))  # the two worlds, SB3's tiling
    rng = np.random.default_rng(0)
    for _ in range(10):
        recorder.step(rng.uniform(-1, 1, (env.num_envs, 4)).astype(np.float32))
    recorder.close()
    (video,) = tmp_path.glob("*.mp4")
    frames = iio.imread(video, plugin="pyav") if _has_pyav() else iio.imread(video)
    assert len(frames) == 1 + 8 and frames[0].shape == first.shape == (640, 320, 3)  # reset + 8 steps
    # Lossy compression: the video's first frame is the worlds' first frame, nearly.
    assert np.abs(frames[0].astype(float) - first).mean() < 4.0
    assert np.abs(frames[-1].astype(float) - first).mean() > np.abs(frames[0].astype(float) - first).mean()


def _has_pyav() -> bool:
    try:
        import av  # noqa: F401
    except ImportError:
        return False
    return True


def test_without_rgb_array_the_recorder_refuses_and_render_warns() -> None:
    env = UavSb3VecEnv("paper_heterogeneous", num_envs=1, **ARGS)
    with pytest.raises(AssertionError, match="rgb_array"):
        VecVideoRecorder(env, "unused", record_video_trigger=lambda step: False)
    with pytest.warns(UserWarning, match="render_mode"):
        assert UavBatchEnv("paper_single", 1).render() is None
    with pytest.raises(ParameterError, match="render_mode"):
        UavVectorEnv("paper_single", 1, render_mode="human")


def test_gymnasium_vector_record_video(tmp_path) -> None:
    env = gym.make_vec("uav_info_env/InfoSearch-v0", num_envs=3, scenario="paper_single",
                       render_mode="rgb_array", **ARGS)  # fmt: skip
    frames = env.render()
    assert isinstance(frames, tuple) and len(frames) == 3 and frames[0].shape == (320, 320, 3)
    recorder = gym.wrappers.vector.RecordVideo(env, str(tmp_path), step_trigger=lambda step: step == 0, video_length=5)
    recorder.reset(seed=0)
    for _ in range(6):
        recorder.step(recorder.action_space.sample())
    recorder.close()
    assert len(list(tmp_path.glob("*.mp4"))) == 1


def test_num_envs_is_the_one_name_of_the_world_count() -> None:
    for env in (UavBatchEnv("paper_single", num_envs=3), UavVectorEnv("paper_single", num_envs=3)):
        assert env.num_envs == 3
    assert UavSb3VecEnv("paper_single", num_envs=3).num_worlds == 3
    batch = uie.BatchWorld(uie.load_scenario("paper_single"), 3)
    assert batch.num_envs == 3 and not hasattr(batch, "num_worlds")
    for make in (UavBatchEnv, UavVectorEnv, UavSb3VecEnv):
        with pytest.raises(uie.ParameterError, match="num_worlds"):
            make("paper_single", num_worlds=2)
    # The engine names the argument as the envs do, with nothing rewritten on the way.
    with pytest.raises(ParameterError, match="^num_envs: must be at least 1"):
        uie.BatchWorld(uie.load_scenario("paper_single"), 0)
    with pytest.raises(ParameterError, match="^num_envs: must be at least 1"):
        UavBatchEnv("paper_single", num_envs=0)
