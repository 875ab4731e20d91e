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
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from .scene import Scene, SceneStatics

FORMAT = "uav_info_env.episode/2"
FIRST_FORMAT = "uav_info_env.episode/1"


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
            uav_paths=[self.uav_positions[: step + 1, j] for j in range(self.uav_positions.shape[1])]
            if paths
            else [],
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
        arrays = {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if f.name not in ("scenario", "seed", "policy")
        }
        np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)
        return path


def load_recording(path: str | os.PathLike[str]) -> EpisodeRecording:
    """Reads a recording written by `EpisodeRecording.save` (or ``record_episode(...,
    "x.npz")``). Raises ``ValueError`` naming the file when it is not one."""
    with np.load(path, allow_pickle=False) as data:
        try:
            meta = json.loads(str(data["meta"]))
        except KeyError:
            raise ValueError(f"{path}: not an episode recording (no 'meta' array)") from None
        if meta.get("format") not in (FORMAT, FIRST_FORMAT):
            raise ValueError(f"{path}: format {meta.get('format')!r}, expected {FORMAT!r}")
        arrays = {
            f.name: data[f.name]
            for f in fields(EpisodeRecording)
            if f.name not in ("scenario", "seed", "policy") and f.name in data
        }
    if meta["format"] == FIRST_FORMAT:
        steps, uavs = arrays["uav_alive"].shape
        arrays["own_entropy"] = np.repeat(arrays["target_entropy"][:, None, :], uavs, axis=1)
        arrays["links"] = np.zeros((steps, uavs + 1, uavs + 1), dtype=bool)
    return EpisodeRecording(
        scenario=meta["scenario"], seed=meta.get("seed"), policy=meta.get("policy", ""), **arrays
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
            raise ValueError("recording(): nothing captured; call capture() after reset()")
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
