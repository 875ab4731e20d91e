"""TorchRL's PettingZooWrapper over the ParallelEnv: TorchRL's own ``check_env_specs``, a rollout
that crosses episode ends (resets) and measurement events, replayed step by step in a plain
ParallelEnv (the reference: same seeds, same actions, events from ``last_events``), and a
collector."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("torchrl")

from torchrl.collectors import Collector  # noqa: E402
from torchrl.envs.libs.pettingzoo import PettingZooWrapper  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

import uav_info_env as uie  # noqa: E402

SEED, LIMIT, STEPS = 2, 60, 130  # (a seed whose random starts reach a target inside the rollout)
ARGS = dict(dynamics="kinematic", action_kind="velocity", max_steps=LIMIT)


def wrapped(seed: int = SEED, **kwargs) -> PettingZooWrapper:
    env = uie.parallel_env("paper_heterogeneous", done_agent_actions="ignore", **ARGS, **kwargs)
    # Dead UAVs are masked, and an episode goes on until every UAV is done.
    return PettingZooWrapper(env=env, use_mask=True, done_on_any=False, return_state=True, seed=seed)


def dive_policy(td):
    td["uav", "action"] = torch.tensor([[0.0, 0.0, -1.0, 0.0], [0.0, 0.0, 0.0, 0.0]])
    return td


def test_the_wrapper_on_its_defaults_steps_through_a_death_and_a_reset() -> None:
    # TorchRL's defaults (no mask, an episode done when any agent is) need a fixed agent set:
    # the env's default dead_uavs="stay" keeps the dead UAV until the step limit.
    env = PettingZooWrapper(env=uie.parallel_env("paper_heterogeneous", **ARGS), seed=0)
    check_env_specs(env)
    td = env.rollout(LIMIT + 5, policy=dive_policy, break_when_any_done=False)
    collided = td["next", "uav", "info", "collided"][:, 0].numpy()
    (crashed,) = np.flatnonzero(collided)
    assert 0 < crashed < LIMIT - 1
    done = td["next", "done"].squeeze(-1).numpy()
    assert list(np.flatnonzero(done)) == [LIMIT - 1]  # the step limit, not the death
    dead = slice(crashed + 1, LIMIT)
    assert not td["next", "uav", "observation"][dead, 0].any()  # zero observations ...
    assert not td["next", "uav", "reward"][dead, 0].any()  # ... and rewards
    assert td["next", "uav", "observation"][dead, 1].abs().sum(-1).min() > 0  # uav_1 flies on
    assert td["next", "uav", "terminated"][LIMIT - 1, 0] and td["next", "uav", "truncated"][LIMIT - 1, 1]
    assert td["uav", "observation"][LIMIT, 0].any()  # after the reset uav_0 flies again
    # With PettingZoo's agent removal the defaults end the team's episode at the death.
    removing = PettingZooWrapper(env=uie.parallel_env("paper_heterogeneous", dead_uavs="remove", **ARGS), seed=0)
    td = removing.rollout(LIMIT, policy=dive_policy, break_when_any_done=False)
    crash = np.flatnonzero(td["next", "uav", "info", "collided"][:, 0].numpy())[0]
    assert np.flatnonzero(td["next", "done"].squeeze(-1).numpy())[0] == crash < LIMIT - 1


def test_masked_wrapper_needs_no_done_agent_actions_option() -> None:
    # The masked form sends actions for dead agents too; the default dead_uavs="stay" takes them.
    env = uie.parallel_env("paper_heterogeneous", **ARGS)
    td = PettingZooWrapper(env=env, use_mask=True, done_on_any=False, seed=0).rollout(
        LIMIT, policy=dive_policy, break_when_any_done=False
    )
    assert td["next", "uav", "info", "collided"][:, 0].sum() == 1 and td["next", "done"][-1]


def test_check_env_specs_passes() -> None:
    check_env_specs(wrapped())
    check_env_specs(PettingZooWrapper(env=uie.parallel_env("paper_single", **ARGS), seed=1))


def greedy_policy(env: PettingZooWrapper):
    """The greedy reference planner on the wrapped world (it measures targets quickly)."""
    planner = uie.GreedyPolicy(env._env)

    def policy(td):
        td["uav", "action"] = torch.as_tensor(planner.actions(), dtype=torch.float32)
        return td

    return policy


def test_rollout_through_resets_matches_the_parallel_env_step_by_step() -> None:
    env = wrapped()
    td = env.rollout(STEPS, policy=greedy_policy(env), break_when_any_done=False)
    assert td.batch_size == torch.Size([STEPS])
    done = td["next", "done"].squeeze(-1).numpy()
    assert list(np.flatnonzero(done)) == [LIMIT - 1, 2 * LIMIT - 1]  # two resets inside

    reference = uie.parallel_env("paper_heterogeneous", info_events=True, **ARGS)
    reference.reset(seed=SEED)  # the wrapper's construction-time reset
    observations, _ = reference.reset()
    actions = td["uav", "action"].numpy()
    info = td["next", "uav", "info"]
    measured = 0
    for t in range(STEPS):
        live = [(i, a) for i, a in enumerate(reference.possible_agents) if a in reference.agents]
        for i, agent in live:
            np.testing.assert_array_equal(td["uav", "observation"][t, i].numpy(), observations[agent])
        observations, rewards, _, _, infos = reference.step({a: actions[t, i] for i, a in live})
        events = reference.last_events
        for i, agent in live:
            assert td["next", "uav", "reward"][t, i].item() == pytest.approx(rewards[agent], rel=1e-6)
            count = sum(e["type"] == "measurement" for e in events[agent])
            assert info["measurements"][t, i].item() == count == infos[agent]["measurements"]
            assert info["information_gain"][t, i].item() == pytest.approx(
                sum(e["bits"] for e in infos[agent]["events"] if e["type"] == "measurement"), abs=1e-5
            )
            measured += count
        np.testing.assert_allclose(td["next", "state"][t].numpy(), reference.state(), rtol=1e-6)
        if not reference.agents:
            observations, _ = reference.reset()
    assert measured > 0  # the rollout crossed measurement events


def test_removed_uavs_are_masked_and_the_episode_goes_on() -> None:
    env = wrapped(seed=0, dead_uavs="remove")
    td = env.rollout(LIMIT, policy=dive_policy, break_when_any_done=False)
    mask = td["next", "uav", "mask"].numpy()
    crashed = int(np.argmin(mask[:, 0]))
    assert 0 < crashed < LIMIT - 1 and mask[crashed:, 0].sum() == 0
    assert mask[: LIMIT - 1, 1].all() and not mask[LIMIT - 1].any()  # both done at the limit
    assert td["next", "uav", "info", "collided"][crashed, 0].item() == 1
    assert not td["next", "done"][: LIMIT - 1].any()  # uav_1 still flies


def test_collector_gathers_frames_across_episodes() -> None:
    collector = Collector(lambda: wrapped(seed=4), policy=None, frames_per_batch=50, total_frames=100)
    batches = list(collector)
    collector.shutdown()
    assert [b.numel() for b in batches] == [50, 50]
    assert int(torch.cat([b["next", "done"] for b in batches]).sum()) == 100 // LIMIT
