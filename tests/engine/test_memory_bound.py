"""The belief bound in bytes against the whole lifecycle of the largest world it accepts: built,
stepped until every UAV holds its own copy of the beliefs, snapshotted, restored, pickled and
unpickled, inside a 4 GiB address space (a subprocess under ``RLIMIT_AS``); one target more is
refused before anything is allocated, naming the field."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

import uav_info_env as u

#: 512 MiB of beliefs (docs/reliability.md, "Bounds").
MAX_BELIEF_BYTES = 1 << 29
UAVS, CLASSES = 255, 256
#: Bytes of one copy of one target's belief: 8 per class, 24 for its vector, 8 for its entropy and
#: 8 for its information value under the one sensor model.
PER_TARGET_COPY = 8 * CLASSES + 24 + 8 + 8
#: The most targets the bound accepts with a copy per UAV plus the team's.
LARGEST = MAX_BELIEF_BYTES // ((UAVS + 1) * PER_TARGET_COPY)


def _spec(num_targets: int) -> dict:
    """255 kinematic UAVs on a 16 × 16 grid, `num_targets` targets known a priori, `local`
    knowledge, and one unknown obstacle beside uav_0: its discovery in the first step is a record
    no teammate receives, so every other UAV takes its own copy of the beliefs."""
    spec = u.Scenario.builtin("paper_single").to_dict()
    template = spec["uavs"][0]
    template.pop("start_region", None)
    template["dynamics"] = "kinematic"
    spec["workspace"] = {"min": [0.0, 0.0, 0.0], "max": [200.0, 200.0, 30.0]}
    spec["uavs"] = [dict(template, position=[5.0 + 10 * (i % 16), 5.0 + 10 * (i // 16), 20.0]) for i in range(UAVS)]
    spec["targets"] = [
        {"position": [2.0 + 0.19 * (i % 1000), 190.0 + 5 * (i // 1000), 0.5], "known": True} for i in range(num_targets)
    ]
    spec["obstacles"] = [
        {"position": [5.0, 5.0, 14.0], "known": False, "shape": {"kind": "cuboid", "half_extents": [0.5, 0.5, 0.5]}}
    ]
    spec["communication"] = {"mode": "local"}
    spec["observation"] = {"target_slots": 1, "obstacle_slots": 1, "uav_slots": 1}
    return spec


def test_one_target_past_the_bound_is_refused_naming_the_field():
    with pytest.raises(u.ScenarioError, match=r"^targets: .* bytes of beliefs, at most 536870912"):
        u.Scenario.from_toml("", overrides=_spec(LARGEST + 1))


@pytest.mark.slow
def test_the_largest_accepted_world_lives_its_whole_lifecycle_in_4_gib():
    script = textwrap.dedent(
        f"""
        import pickle, resource, sys
        resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30))
        import numpy as np
        import uav_info_env as u
        sys.path.insert(0, {os.path.dirname(__file__)!r})
        from test_memory_bound import _spec
        world = u.World(u.Scenario.from_toml("", overrides=_spec({LARGEST})))
        world.reset(0)
        world.step(np.zeros((world.num_uavs, 4)))
        assert world.records(0) == [("obstacle", 0, None)], world.records(0)
        data = world.snapshot()
        # Every teammate now holds its own copy of the beliefs: 256 copies in the bytes.
        assert len(data) > 0.95 * {(UAVS + 1) * LARGEST * CLASSES * 8}, len(data)
        print(f"snapshot_mib={{len(data) / 2**20:.0f}}")
        copy = u.World.from_snapshot(data)
        assert copy.snapshot() == data
        del copy
        world.restore(data)
        del data
        pickled = pickle.dumps(world)
        del world
        again = pickle.loads(pickled)
        del pickled
        again.step(np.zeros((again.num_uavs, 4)))
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
        print(f"ok peak_rss_gib={{peak:.2f}}")
        """
    )
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600, env=env)
    assert result.returncode == 0 and "ok" in result.stdout, result.stderr[-3000:]
    print(result.stdout)
