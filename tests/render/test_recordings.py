"""``load_recording`` checks a file against the recording format before returning: a damaged or
edited file raises ``RecordingError`` (a ``ValueError`` of the package's ``UavInfoError``
hierarchy) naming the file and the field, never another exception, never a shorter episode."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

import uav_info_env as uie
from uav_info_env import RecordingError

STEPS = 6


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    env = uie.parallel_env("paper_heterogeneous", max_steps=STEPS)
    return uie.record_episode(env, uie.APFPolicy(env), tmp_path_factory.mktemp("rec") / "episode.npz", seed=1)


def arrays_of(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as data:
        return {name: data[name] for name in data.files}


def edited(tmp_path: Path, source: Path, **changes) -> Path:
    """``source`` rewritten with ``changes`` (an array, or None: left out)."""
    arrays = arrays_of(source)
    for name, value in changes.items():
        if value is None:
            del arrays[name]
        else:
            arrays[name] = value
    path = tmp_path / "edited.npz"
    np.savez_compressed(path, **arrays)
    return path


def refused(path: Path, field: str) -> str:
    with pytest.raises(RecordingError) as info:
        uie.load_recording(path)
    message = str(info.value)
    assert str(path) in message and field in message, message
    assert isinstance(info.value, ValueError) and isinstance(info.value, uie.UavInfoError)
    return message


def test_an_intact_recording_loads_with_every_array(recording: Path) -> None:
    loaded = uie.load_recording(recording)
    assert loaded.num_frames == STEPS + 1 and loaded.uav_positions.shape == (STEPS + 1, 2, 3)


def test_a_truncated_file_is_refused(tmp_path: Path, recording: Path) -> None:
    data = recording.read_bytes()
    path = tmp_path / "cut.npz"
    path.write_bytes(data[: len(data) // 2])
    refused(path, "not an episode recording")


def test_a_bit_flip_in_an_array_is_refused_naming_the_array(tmp_path: Path, recording: Path) -> None:
    with zipfile.ZipFile(recording) as archive:
        info = max(archive.infolist(), key=lambda i: i.compress_size)
        name_length = len(info.filename.encode())
    data = bytearray(recording.read_bytes())
    # The local header is 30 bytes, then the name and the extra field (savez writes none).
    start = info.header_offset + 30 + name_length
    data[start + info.compress_size // 2] ^= 0x10
    path = tmp_path / "flipped.npz"
    path.write_bytes(bytes(data))
    refused(path, info.filename.removesuffix(".npy"))


def test_a_missing_array_is_refused_naming_it(tmp_path: Path, recording: Path) -> None:
    refused(edited(tmp_path, recording, uav_yaws=None), "uav_yaws")


def test_meta_that_is_not_json_is_refused_naming_the_file(tmp_path: Path, recording: Path) -> None:
    refused(edited(tmp_path, recording, meta=np.array("{not json")), "meta")


def test_meta_that_is_a_list_is_refused(tmp_path: Path, recording: Path) -> None:
    refused(edited(tmp_path, recording, meta=np.array(json.dumps([1, 2]))), "meta")


def test_a_time_array_of_2_frames_beside_positions_of_7_is_refused(tmp_path: Path, recording: Path) -> None:
    time = arrays_of(recording)["time"]
    message = refused(edited(tmp_path, recording, time=time[:2]), "uav_positions")
    assert "time (T = 2 there)" in message


@pytest.mark.parametrize(
    "name, make, field",
    [
        ("uav_alive", lambda a: a.astype(np.float32), "uav_alive"),
        ("uav_positions", lambda a: a[..., :2], "uav_positions"),
        ("links", lambda a: a[:, :-1, :-1], "links"),
        ("target_positions", lambda a: np.full_like(a, np.nan), "target_positions"),
        ("uav_modes", lambda a: a.reshape(-1), "uav_modes"),
        ("own_entropy", lambda a: a[:, :, :-1], "own_entropy"),
        ("time", lambda a: a[:0], "time"),
    ],
)
def test_a_wrong_dtype_or_shape_is_refused_naming_the_array(tmp_path, recording, name, make, field) -> None:
    refused(edited(tmp_path, recording, **{name: make(arrays_of(recording)[name])}), field)


def meta_with(recording: Path, edit) -> np.ndarray:
    meta = json.loads(str(arrays_of(recording)["meta"]))
    edit(meta)
    return np.array(json.dumps(meta))


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda m: m.update(format="uav_info_env.episode/9"), "meta.format"),
        (lambda m: m.update(scenario=[]), "meta.scenario"),
        (lambda m: m["scenario"].pop("workspace"), "meta.scenario"),
        (lambda m: m["scenario"].update(num_classes=1), "meta.scenario"),
        (lambda m: m["scenario"]["targets"][0].update(shape={"kind": "teapot"}), "meta.scenario"),
        (lambda m: m["scenario"]["uavs"].pop(), "meta.scenario.uavs"),
        (lambda m: m["scenario"]["obstacles"].append(m["scenario"]["obstacles"][0]), "meta.scenario.obstacles"),
        (lambda m: m.update(seed="3"), "meta.seed"),
        (lambda m: m.update(policy=7), "meta.policy"),
    ],
)
def test_bad_meta_is_refused_naming_the_field(tmp_path, recording, edit, field) -> None:
    refused(edited(tmp_path, recording, meta=meta_with(recording, edit)), field)


def test_an_array_header_claiming_more_than_the_file_holds_is_refused(tmp_path: Path, recording: Path) -> None:
    """A forged shape is refused from the header, before numpy allocates 2^40 floats."""
    path = tmp_path / "forged.npz"
    with zipfile.ZipFile(recording) as source, zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as target:
        for info in source.infolist():
            data = source.read(info)
            if info.filename == "time.npy":
                header = "{'descr': '<f8', 'fortran_order': False, 'shape': (1099511627776,), }"
                header += " " * (118 - len(header)) + "\n"
                data = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode() + data[128:]
            target.writestr(info.filename, data)
    refused(path, "time")


def test_a_file_that_is_not_an_archive_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "text.npz"
    path.write_text("hello")
    refused(path, "not an episode recording")
    single = tmp_path / "single.npy"
    np.save(single, np.zeros(3))
    refused(single, "not an episode recording")


def test_a_missing_file_is_the_oserror_of_opening_it(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        uie.load_recording(tmp_path / "nowhere.npz")


def test_the_replay_command_line_refuses_a_damaged_recording_in_one_line(
    tmp_path: Path, recording: Path, capsys
) -> None:
    from uav_info_env.render import replay3d

    data = recording.read_bytes()
    path = tmp_path / "cut.npz"
    path.write_bytes(data[: len(data) // 3])
    for target in (path, tmp_path / "nowhere.npz"):
        with pytest.raises(SystemExit) as exit_info:
            replay3d.main([str(target)])
        err = capsys.readouterr().err
        assert exit_info.value.code == 2 and "Traceback" not in err
        assert str(target) in err.strip().splitlines()[-1]
    assert not (tmp_path / "cut.html").exists()
