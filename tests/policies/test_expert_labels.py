"""The reference policies act in their UAVs' action head. With ``tracked_velocity`` their action
is the desired velocity they plan (normalised by max_speed / max_yaw_rate), not a command, so
the imitation labels of a tracked_velocity training env are velocities: replayed through a
tracked_velocity world they reproduce the expert's own flight in a command world."""

from __future__ import annotations

import numpy as np
import pytest

import uav_info_env as uie
from uav_info_env.envs.vector import UavBatchEnv
from uav_info_env.policies import BatchAPFPolicy, BatchInformativeGreedyPolicy, BatchPrivilegedRoutingPolicy

STEPS = 300  # 30 s of paper_heterogeneous: every UAV accelerates, turns and reads targets
SEED = 3


def fly(action_kind: str | None, expert=None, labels: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Two worlds of paper_heterogeneous flown for STEPS steps, by ``expert`` or by replaying
    ``labels``: the UAVs' configurations after each step and the actions played."""
    env = UavBatchEnv("paper_heterogeneous", 2, seed=SEED, max_steps=STEPS + 10, action_kind=action_kind)
    env.reset(seed=SEED)
    policy = None if expert is None else expert(env)
    configurations, played = [], []
    for step in range(STEPS):
        actions = policy.actions() if policy is not None else labels[step]
        played.append(np.array(actions, dtype=np.float64))
        env.step(actions)
        configurations.append(env.batch.configurations().copy())
    env.close()
    return np.array(configurations), np.array(played)


@pytest.mark.parametrize("expert", [BatchInformativeGreedyPolicy, BatchPrivilegedRoutingPolicy, BatchAPFPolicy])
def test_velocity_labels_replayed_in_a_tracked_velocity_world_fly_the_experts_own_flight(expert) -> None:
    own, commands = fly(None, expert)
    _, labels = fly("tracked_velocity", expert)
    replayed, _ = fly("tracked_velocity", labels=labels)
    # The env's head runs the loop the expert runs in the command world, on a velocity that went
    # through one normalisation round trip (x / max_speed * max_speed, a few ulps): what is left
    # is rounding (measured: 1e-10 m after 300 steps for the informative greedy), far below
    # 1e-6 m. The grid pilots plan velocities within max_speed, so every label is exact. APF
    # plans accelerations u: its label q̇ + τu lies beyond the UAV's speed in some steps near full
    # speed, where it is clipped and the flights part; they agree up to the first clipped label.
    clipped = np.flatnonzero((np.abs(labels) >= 1.0).any(axis=(1, 2, 3)))
    agree_until = clipped[0] if len(clipped) else STEPS
    if expert is not BatchAPFPolicy:
        assert agree_until == STEPS
    assert agree_until >= 20
    assert np.abs(replayed[:agree_until] - own[:agree_until]).max() < 1e-6
    assert np.abs(commands - labels).max() > 0.1  # the labels are not the command world's actions
    wrong, _ = fly("tracked_velocity", labels=commands)
    assert np.abs(wrong - own).max() > 1.0


def test_informative_greedy_labels_are_its_bounded_velocity_with_no_yaw() -> None:
    """The grid pilots plan a velocity of at most max_speed and no yaw rate: the label's
    translational part has norm <= 1 and its yaw part is 0. From rest (the first step), the
    command world's accel command is that velocity's tracking acceleration v_d / τ scaled down
    to max_accel, keeping its direction: label and command point the same way."""
    spec = uie.load_scenario("paper_heterogeneous").to_dict()
    assert {u["command"] for u in spec["uavs"]} == {"accel"}  # what the closed form is for
    _, commands = fly(None, BatchInformativeGreedyPolicy)
    _, labels = fly("tracked_velocity", BatchInformativeGreedyPolicy)
    assert np.linalg.norm(labels[..., :3], axis=-1).max() <= 1.0 + 1e-12
    assert np.all(labels[..., 3] == 0.0)
    label, command = labels[0][..., :3], commands[0][..., :3]
    moving = np.linalg.norm(label, axis=-1) > 1e-3
    assert moving.all()
    unit = lambda x: x / np.linalg.norm(x, axis=-1, keepdims=True)  # noqa: E731
    np.testing.assert_allclose(unit(label), unit(command), rtol=0, atol=1e-9)
