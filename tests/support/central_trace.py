"""The trace digest of `central` episodes: APF, greedy and the informative greedy flying
builtin and generated scenarios, every step's observations, rewards, events, beliefs and
poses hashed. `tests/data/central_trace.json` holds the digests the engine gave before each
UAV could hold its own knowledge; the default communication mode must reproduce them bit for bit.

Run as a script to print the digests of the installed build."""

from __future__ import annotations

import hashlib
import json
import sys

import numpy as np

from uav_info_env import _core

CASES = [
    ("paper_heterogeneous", "apf", 3, 500),
    ("paper_wall", "apf", 5, 1200),
    ("paper_single", "greedy", 2, 300),
    ("procedural_4uav", "informative_greedy", 1, 300),
    ("procedural_4uav", "privileged_routing", 2, 200),
]


def _scenario(name: str):
    if name == "procedural_4uav":
        return _core.generate_scenario(num_uavs=4, num_targets=12, num_static_obstacles=6, seed=7)
    return _core.Scenario.builtin(name)


def digest(name: str, policy: str, seed: int, steps: int) -> str:
    world = _core.World(_scenario(name))
    world.reset(seed)
    if policy == "apf":
        team = _core.ApfTeam(world.num_uavs, seed)
    else:
        team = _core.GridBaselineTeam(policy, world.num_uavs) if policy != "greedy" else None
    h = hashlib.sha256()
    for _ in range(steps):
        if world.terminated or world.truncated:
            break
        actions = _core.greedy_actions(world) if team is None else team.act(world)
        out = world.step(actions)
        for key in ("rewards", "information_gain", "distance_flown"):
            h.update(np.asarray(out[key], dtype=np.float64).tobytes())
        h.update(repr(out["events"]).encode())
        h.update(np.asarray(world.observe(), dtype=np.float32).tobytes())
        h.update(np.asarray(world.state(), dtype=np.float32).tobytes())
        h.update(np.asarray(world.entropies(), dtype=np.float64).tobytes())
        h.update(np.asarray(world.configurations(), dtype=np.float64).tobytes())
    return h.hexdigest()


def digests() -> dict[str, str]:
    return {f"{n}/{p}/{s}/{k}": digest(n, p, s, k) for n, p, s, k in CASES}


if __name__ == "__main__":
    json.dump(digests(), sys.stdout, indent=2)
    print()
