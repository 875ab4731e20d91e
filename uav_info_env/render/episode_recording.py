"""A recorded episode: per-step arrays of everything a picture of it shows, saved as ``.npz``.

Format (``numpy.savez_compressed``, read back without pickle); ``T`` = steps + 1 (index 0 is the
state after ``reset``), ``r`` UAVs, ``n`` targets, ``m`` obstacles:

| array | shape, dtype | meaning |
|---|---|---|
| `meta` | (), str | JSON: `format` (`"uav_info_env.episode/1"`), `scenario` (the scenario's dict), `seed`, `policy` |
| `time` | (T,) float64 | simulated time, s |
| `uav_positions` | (T, r, 3) float32 | m, world frame (z up) |
| `uav_yaws` | (T, r) float32 | rad |
| `uav_alive` | (T, r) bool | |
| `uav_modes` | (T, r) str | the policy's mode (APF: `gradient_navigation`, `measuring`, `minimum_escaping`), `""` if none |
| `target_positions` | (n, 3) float32 | m (targets do not move) |
| `target_entropy` | (T, n) float32 | the shared belief's entropy, bits |
| `target_known` | (T, n) bool | discovered |
| `obstacle_positions` | (T, m, 3) float32 | centres, m (moving obstacles move) |
| `obstacle_known` | (T, m) bool | discovered |
| `global_entropy` | (T,) float64 | sum of the targets' entropies, bits |
| `own_entropy` | (T, r, n) float32 | each UAV's own belief's entropy per target, bits (the team's in `central` mode) |
| `links` | (T, r + 1, r + 1) bool | the step's radio links (symmetric; node `r` is the ground station) |

Recordings of the first format (`"uav_info_env.episode/1"`, without the last two arrays) load with
each UAV's entropies equal to the team's and no links.

`load_recording` checks a file against this table before it returns: the archive and every
array readable (checksums included), every array present with its dtype kind (float, bool, str)
and its shape, the sizes `T`, `r`, `n`, `m` the same across arrays (`T` ≥ 1) and equal to the
scenario's counts of UAVs, targets and obstacles, float arrays finite, `meta` a JSON object with
a known `format`, a `scenario` table the engine accepts (as `Scenario.from_toml("", overrides=...)`
does), an integer or null `seed` and a string `policy`. Anything else raises `RecordingError` (a `ValueError` and a `UavInfoError`) naming the
file and the field; a file that cannot be opened raises the `OSError` of opening it.
"""

from __future__ import annotations

import json
import os
import zipfile
import zlib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from .._core import Scenario, StateError, UavInfoError
from .scene import Scene, SceneStatics

FORMAT = "uav_info_env.episode/2"
FIRST_FORMAT = "uav_info_env.episode/1"


class RecordingError(UavInfoError, ValueError):
    """A file that is not a valid episode recording; the message names the file and the field."""


# Each array's dtype kind ("f" float, "b" bool, "U" str) and shape in the sizes T (frames),
# r (UAVs), n (targets), m (obstacles); `links` has r + 1 nodes (the ground station).
ARRAYS: dict[str, tuple[str, tuple[str, ...]]] = {
    "time": ("f", ("T",)),
    "uav_positions": ("f", ("T", "r", "3")),
    "uav_yaws": ("f", ("T", "r")),
    "uav_alive": ("b", ("T", "r")),
    "uav_modes": ("U", ("T", "r")),
    "target_positions": ("f", ("n", "3")),
    "target_entropy": ("f", ("T", "n")),
    "target_known": ("b", ("T", "n")),
    "obstacle_positions": ("f", ("T", "m", "3")),
    "obstacle_known": ("b", ("T", "m")),
    "global_entropy": ("f", ("T",)),
    "own_entropy": ("f", ("T", "r", "n")),
    "links": ("b", ("T", "r+1", "r+1")),
}
SECOND_FORMAT_ONLY = ("own_entropy", "links")
# Deflate never expands data more than about 1032 times: an array header claiming more than this
# many bytes per stored byte is forged, refused before numpy allocates it.
MAX_DEFLATE_RATIO = 1100
# Whatever reading a damaged archive or array raises (truncation, bit flips, bad headers).
_READ_ERRORS = (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, KeyError, TypeError,
                MemoryError, NotImplementedError, RuntimeError)  # fmt: skip


@dataclass
class EpisodeRecording:
    """One episode's per-step arrays (see the module docstring for the format)."""

    scenario: dict[str, Any]
    time: np.ndarray
    uav_positions: np.ndarray
    uav_yaws: np.ndarray
    uav_alive: np.ndarray
    uav_modes: np.ndarray
    target_positions: np.ndarray
    target_entropy: np.ndarray
    target_known: np.ndarray
    obstacle_positions: np.ndarray
    obstacle_known: np.ndarray
    global_entropy: np.ndarray
    own_entropy: np.ndarray
    links: np.ndarray
    seed: int | None = None
    policy: str = ""

    @property
    def num_frames(self) -> int:
        return len(self.time)

    def statics(self) -> SceneStatics:
        return SceneStatics.from_scenario(self.scenario)

    def scene(self, step: int, statics: SceneStatics | None = None, paths: bool = True) -> Scene:
        """The top-down scene at ``step`` (paths flown so far included)."""
        statics = statics or self.statics()
        return statics.scene(
            uav_positions=self.uav_positions[step].astype(float),
            uav_yaws=self.uav_yaws[step].astype(float),
            uav_alive=self.uav_alive[step],
            target_positions=self.target_positions.astype(float),
            target_entropy=self.target_entropy[step].astype(float),
            target_known=self.target_known[step],
            obstacle_centres=self.obstacle_positions[step].astype(float),
            obstacle_known=self.obstacle_known[step],
            uav_paths=[self.uav_positions[: step + 1, j] for j in range(self.uav_positions.shape[1])] if paths else [],
            caption=f"t = {self.time[step]:.1f} s   H = {self.global_entropy[step]:.1f} / "
            f"{self.global_entropy[0]:.1f} bits",
        )

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Writes the recording as ``.npz`` (the suffix is added if missing)."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_name(path.name + ".npz")
        path.parent.mkdir(parents=True, exist_ok=True)
        meta = {"format": FORMAT, "scenario": self.scenario, "seed": self.seed, "policy": self.policy}
        arrays = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("scenario", "seed", "policy")}
        np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)
        return path


def load_recording(path: str | os.PathLike[str]) -> EpisodeRecording:
    """Reads a recording written by `EpisodeRecording.save` (or ``record_episode(...,
    "x.npz")``), checked against the format (the module docstring): a file that is not one
    raises `RecordingError` (a ``ValueError``) naming the file and the field."""
    try:
        archive = np.load(path, allow_pickle=False)
    except (FileNotFoundError, PermissionError, IsADirectoryError, NotADirectoryError):
        raise  # the file cannot be opened: the OSError of opening it
    except OSError:
        raise RecordingError(f"{path}: not an episode recording (not a numpy .npz archive)") from None
    except _READ_ERRORS as error:
        raise RecordingError(f"{path}: not an episode recording ({type(error).__name__}: {error})") from None
    if not isinstance(archive, np.lib.npyio.NpzFile):
        raise RecordingError(f"{path}: not an episode recording (a single array, not an .npz archive)")
    with archive as data:
        meta = _read_meta(path, data)
        names = [name for name in ARRAYS if meta["format"] == FORMAT or name not in SECOND_FORMAT_ONLY]
        missing = [name for name in names if name not in data.files]
        if missing:
            raise RecordingError(
                f"{path}: {missing[0]}: missing (a recording of format {meta['format']!r} has {names})"
            )
        arrays = {name: _read_array(path, data, name) for name in names}
    sizes = _check_shapes(path, arrays)
    _check_scenario(path, meta["scenario"], sizes)
    if meta["format"] == FIRST_FORMAT:
        steps, uavs = arrays["uav_alive"].shape
        arrays["own_entropy"] = np.repeat(arrays["target_entropy"][:, None, :], uavs, axis=1)
        arrays["links"] = np.zeros((steps, uavs + 1, uavs + 1), dtype=bool)
    return EpisodeRecording(scenario=meta["scenario"], seed=meta["seed"], policy=meta["policy"], **arrays)


def _read_meta(path: Any, data: Any) -> dict[str, Any]:
    if "meta" not in data.files:
        raise RecordingError(f"{path}: meta: missing (not an episode recording)")
    raw = _read_array(path, data, "meta")
    if raw.dtype.kind != "U" or raw.shape != ():
        raise RecordingError(f"{path}: meta: expected a string array of shape (), got {raw.dtype} {raw.shape}")
    try:
        meta = json.loads(str(raw))
    except ValueError as error:  # JSONDecodeError, or nesting too deep for the decoder
        raise RecordingError(f"{path}: meta: not JSON ({error})") from None
    except RecursionError:
        raise RecordingError(f"{path}: meta: not JSON (nested too deep)") from None
    if not isinstance(meta, dict):
        raise RecordingError(f"{path}: meta: expected a JSON object, got {type(meta).__name__}")
    if meta.get("format") not in (FORMAT, FIRST_FORMAT):
        raise RecordingError(f"{path}: meta.format: {meta.get('format')!r:.100}, expected {FORMAT!r}")
    if not isinstance(meta.get("scenario"), dict):
        raise RecordingError(f"{path}: meta.scenario: expected a table, got {type(meta.get('scenario')).__name__}")
    seed = meta.setdefault("seed", None)
    if seed is not None and (type(seed) is not int or not 0 <= seed < 2**64):
        raise RecordingError(f"{path}: meta.seed: expected null or an integer in [0, 2^64), got {seed!r:.100}")
    if not isinstance(meta.setdefault("policy", ""), str):
        raise RecordingError(f"{path}: meta.policy: expected a string, got {meta['policy']!r:.100}")
    return meta


def _read_array(path: Any, data: Any, name: str) -> np.ndarray:
    """Array ``name`` of the archive, its header checked against the stored size before numpy
    allocates it; a damaged member (bad checksum, cut short, bad header) is a RecordingError."""
    try:
        info = data.zip.getinfo(f"{name}.npy")
        with data.zip.open(info) as member:
            version = np.lib.format.read_magic(member)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(member)
            elif version == (2, 0):
                shape, _, dtype = np.lib.format.read_array_header_2_0(member)
            else:
                raise ValueError(f"npy format version {version}")
        claimed = int(np.prod(shape, dtype=object)) * dtype.itemsize
        stored = info.compress_size * (MAX_DEFLATE_RATIO if info.compress_type == zipfile.ZIP_DEFLATED else 1)
        if claimed > stored + 4096:
            raise ValueError(
                f"its header claims {claimed} bytes, more than its {info.compress_size} stored bytes can hold"
            )
        if dtype.hasobject:
            raise ValueError("object arrays are not part of the format")
        array = data[name]
    except _READ_ERRORS as error:
        raise RecordingError(f"{path}: {name}: unreadable ({type(error).__name__}: {error})") from None
    return array


def _check_shapes(path: Any, arrays: dict[str, np.ndarray]) -> dict[str, int]:
    """Every array's dtype kind and shape as ``ARRAYS`` states, the sizes agreeing; the sizes."""
    sizes: dict[str, int] = {"3": 3}
    source: dict[str, str] = {"3": "the format"}  # the array each size was first read from
    for name, array in arrays.items():
        kind, dims = ARRAYS[name]
        if array.dtype.kind != kind:
            expected = {"f": "float", "b": "bool", "U": "str"}[kind]
            raise RecordingError(f"{path}: {name}: expected a {expected} array, got dtype {array.dtype}")
        if array.ndim != len(dims):
            raise RecordingError(f"{path}: {name}: expected shape ({', '.join(dims)}), got {array.shape}")
        for dim, size in zip(dims, array.shape):
            symbol, extra = (dim[:-2], 1) if dim.endswith("+1") else (dim, 0)
            known = sizes.setdefault(symbol, size - extra)
            source.setdefault(symbol, name)
            if size != known + extra:
                raise RecordingError(
                    f"{path}: {name}: shape {array.shape} disagrees with {source[symbol]} "
                    f"({dim} = {known + extra} there)"
                )
        if kind == "f" and not np.isfinite(array).all():
            raise RecordingError(f"{path}: {name}: not finite")
    if sizes["T"] < 1:
        raise RecordingError(f"{path}: time: no frame (at least the state after reset is recorded)")
    return sizes


def _check_scenario(path: Any, scenario: dict[str, Any], sizes: dict[str, int]) -> None:
    """The recorded scenario describes what the arrays show: a scenario the engine accepts, which
    the replay can draw, with the arrays' counts of UAVs, targets and obstacles."""
    try:
        Scenario.from_toml("", overrides=scenario)
    except (UavInfoError, ValueError, TypeError, OverflowError, RecursionError) as error:
        raise RecordingError(f"{path}: meta.scenario: not a valid scenario ({error})") from None
    try:
        SceneStatics.from_scenario(scenario)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError) as error:
        raise RecordingError(
            f"{path}: meta.scenario: not a scenario the replay can draw ({type(error).__name__}: {error})"
        ) from None
    for key, size in (("uavs", "r"), ("targets", "n"), ("obstacles", "m")):
        if len(scenario[key]) != sizes[size]:
            raise RecordingError(
                f"{path}: meta.scenario.{key}: {len(scenario[key])} in the scenario, {sizes[size]} in the arrays"
            )


class EpisodeRecorder:
    """Collects an [`EpisodeRecording`][uav_info_env.render.episode_recording.EpisodeRecording] from a ParallelEnv: call `capture` after
    ``reset`` and after every step."""

    def __init__(self, env: Any, policy: Any = None, seed: int | None = None) -> None:
        self.env = getattr(env, "unwrapped", env)
        self.policy = policy
        self.seed = seed
        self._steps: list[tuple] = []

    def capture(self) -> None:
        world = self.env.world
        q = world.configurations()
        modes = getattr(self.policy, "modes", None) or {}
        self._steps.append(
            (
                world.time,
                q[:, :3].astype(np.float32),
                q[:, 3].astype(np.float32),
                world.alive().copy(),
                [str(modes.get(agent, "")) for agent in self.env.possible_agents],
                world.entropies().astype(np.float32),
                world.target_known().copy(),
                world.obstacle_positions().astype(np.float32),
                world.obstacle_known().copy(),
                world.total_entropy,
                np.stack([world.own_entropies(j) for j in range(world.num_uavs)]).astype(np.float32),
                self._links(world),
            )
        )

    @staticmethod
    def _links(world: Any) -> np.ndarray:
        nodes = world.num_uavs + 1
        adjacency = np.zeros((nodes, nodes), dtype=bool)
        for a, b in world.links():
            adjacency[a, b] = adjacency[b, a] = True
        return adjacency

    def recording(self) -> EpisodeRecording:
        if not self._steps:
            raise StateError("recording(): nothing captured; call capture() after reset()")
        columns = list(zip(*self._steps))
        world = self.env.world
        num_obstacles = world.num_obstacles
        return EpisodeRecording(
            scenario=self.env.scenario.to_dict(),
            time=np.array(columns[0], dtype=float),
            uav_positions=np.stack(columns[1]),
            uav_yaws=np.stack(columns[2]),
            uav_alive=np.stack(columns[3]),
            uav_modes=np.array(columns[4], dtype=str).reshape(len(self._steps), -1),
            target_positions=world.target_positions().astype(np.float32).reshape(-1, 3),
            target_entropy=np.stack(columns[5]),
            target_known=np.stack(columns[6]),
            obstacle_positions=np.stack(columns[7]).reshape(len(self._steps), num_obstacles, 3),
            obstacle_known=np.stack(columns[8]).reshape(len(self._steps), num_obstacles),
            global_entropy=np.array(columns[9], dtype=float),
            own_entropy=np.stack(columns[10]).reshape(len(self._steps), world.num_uavs, -1),
            links=np.stack(columns[11]),
            seed=self.seed,
            policy=type(self.policy).__name__ if self.policy is not None else "",
        )
