"""The trace digest of batched episodes: `_core.BatchWorld` stepping many worlds of generated and
built-in scenarios (kinematic and full dynamics, both auto-reset modes, batches of 1, 64 and 300
worlds, episodes ending on the way) under seeded random actions, every step's observations,
final observations, rewards and flags hashed, with the episode totals at the end.
`tests/support/data/batch_trace.json` holds the digests; an engine made faster must reproduce
them bit for bit.

Run as a script to print the digests of the installed build."""

from __future__ import annotations

import hashlib
import json
import sys

import numpy as np

from uav_info_env import _core

# (scenario, dynamics, worlds, autoreset mode, steps)
CASES = [
    ("generated_4uav", "kinematic", 64, "next_step", 160),
    ("generated_4uav", "full", 64, "same_step", 60),
    ("generated_4uav", "kinematic", 300, "same_step", 40),
    ("paper_heterogeneous", "full", 1, "next_step", 120),
    ("paper_wall", "kinematic", 16, "next_step", 200),
]


def _scenario(name: str, dynamics: str):
    if name == "generated_4uav":
        spec = _core.generate_scenario(num_uavs=4, seed=0).to_dict()
    else:
        spec = _core.Scenario.builtin(name).to_dict()
    spec["max_steps"] = 50  # episodes end and reset inside the trace
    for uav in spec["uavs"]:
        uav["dynamics"] = dynamics
    if dynamics == "kinematic":
        spec["physics_dt"] = spec["decision_period"]
    return _core.Scenario.from_toml("", overrides=spec)


def digest(name: str, dynamics: str, worlds: int, mode: str, steps: int) -> str:
    batch = _core.BatchWorld(_scenario(name, dynamics), worlds, seed=5, autoreset_mode=mode, threads=2)
    h = hashlib.sha256(np.asarray(batch.reset(5), dtype=np.float32).tobytes())
    rng = np.random.default_rng(17)
    for _ in range(steps):
        actions = rng.uniform(-1.0, 1.0, (worlds, batch.num_agents, 4))
        observations, rewards, terminated, truncated = batch.step(actions)
        for array in (observations, batch.final_observations, rewards, terminated, truncated):
            h.update(np.ascontiguousarray(array).tobytes())
        for array in (batch.active, batch.episode_over, batch.reset_mask):
            h.update(np.ascontiguousarray(array).tobytes())
    for array in (batch.total_entropy(), batch.accuracy(), batch.steps(), batch.episodes(), batch.configurations()):
        h.update(np.ascontiguousarray(array).tobytes())
    return h.hexdigest()


def digests() -> dict[str, str]:
    return {"/".join(map(str, case)): digest(*case) for case in CASES}


if __name__ == "__main__":
    json.dump(digests(), sys.stdout, indent=2)
    print()
