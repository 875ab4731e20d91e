"""TorchRL: the ParallelEnv through ``PettingZooWrapper``, a ``Collector`` and a PPO
(MAPPO-style) update per batch with ``ClipPPOLoss``: a shared decentralised actor and a
centralised critic that reads the global ``state()`` (``return_state=True``).

    .venv/bin/python examples/train_torchrl.py                    # ~1 min
    .venv/bin/python examples/train_torchrl.py --frames 400 --frames-per-batch 200

The env's infos are fixed-shape numbers (``("uav", "info", ...)`` in the tensordicts); a collided
UAV stays in the group until the episode ends (the env's default ``dead_uavs="stay"``: zero
observations and rewards, the actions TorchRL still sends for it ignored) while the others fly
on (``done_on_any=False``).
"""

from __future__ import annotations

import argparse
import time

from uav_info_env.cli import needs_extra  # noqa: E402

needs_extra("torchrl", "torch", "torchrl", "tensordict")

import torch
from tensordict.nn import NormalParamExtractor, TensorDictModule
from torch import nn
from torchrl.collectors import Collector
from torchrl.envs.libs.pettingzoo import PettingZooWrapper
from torchrl.modules import MLP, MultiAgentMLP, ProbabilisticActor, TanhNormal
from torchrl.objectives import ClipPPOLoss, ValueEstimators

import uav_info_env as uie
from uav_info_env.cli import HelpFormatter

GROUP = "uav"  # TorchRL groups uav_0, uav_1, ... under their common prefix


def make_env(seed: int, max_steps: int) -> PettingZooWrapper:
    env = uie.parallel_env("paper_heterogeneous", max_steps=max_steps, dynamics="kinematic")
    return PettingZooWrapper(env=env, use_mask=True, done_on_any=False, return_state=True, seed=seed)


class BroadcastCritic(nn.Module):
    """V(state) for the team, one copy per agent (the centralised critic)."""

    def __init__(self, state_size: int, agents: int) -> None:
        super().__init__()
        self.agents = agents
        self.net = MLP(in_features=state_size, out_features=1, num_cells=[64, 64])

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        value = self.net(state)
        return value.unsqueeze(-2).expand(*value.shape[:-1], self.agents, 1)


def main(argv: list[str] | None = None) -> list[float]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--frames", type=int, default=6_000, help="env steps collected")
    parser.add_argument("--frames-per-batch", type=int, default=600, help="frames per batch")
    parser.add_argument("--max-steps", type=int, default=200, help="episode step limit")
    parser.add_argument("--seed", type=int, default=0, help="seed")
    args = parser.parse_args(argv)
    torch.manual_seed(args.seed)

    env = make_env(args.seed, args.max_steps)
    agents = len(env.group_map[GROUP])
    observation_size = env.observation_spec[GROUP, "observation"].shape[-1]
    state_size = env.observation_spec["state"].shape[-1]
    action_spec = env.full_action_spec[GROUP, "action"]

    actor_net = nn.Sequential(
        MultiAgentMLP(
            n_agent_inputs=observation_size,
            n_agent_outputs=2 * action_spec.shape[-1],
            n_agents=agents,
            centralised=False,
            share_params=True,  # parameter sharing: one policy for every UAV
            depth=2,
            num_cells=64,
        ),
        NormalParamExtractor(),
    )
    actor = ProbabilisticActor(
        TensorDictModule(actor_net, in_keys=[(GROUP, "observation")], out_keys=[(GROUP, "loc"), (GROUP, "scale")]),
        spec=action_spec,
        in_keys=[(GROUP, "loc"), (GROUP, "scale")],
        out_keys=[(GROUP, "action")],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": action_spec.space.low, "high": action_spec.space.high},
        return_log_prob=True,
        log_prob_key=(GROUP, "action_log_prob"),
    )
    critic = TensorDictModule(BroadcastCritic(state_size, agents), in_keys=["state"], out_keys=[(GROUP, "state_value")])
    loss = ClipPPOLoss(actor_network=actor, critic_network=critic, entropy_coeff=1e-3)
    loss.set_keys(
        reward=(GROUP, "reward"),
        action=(GROUP, "action"),
        sample_log_prob=(GROUP, "action_log_prob"),
        value=(GROUP, "state_value"),
        done=(GROUP, "done"),
        terminated=(GROUP, "terminated"),
    )
    loss.make_value_estimator(ValueEstimators.GAE, gamma=0.99, lmbda=0.95)
    optimiser = torch.optim.Adam(loss.parameters(), lr=3e-4)

    collector = Collector(env, actor, frames_per_batch=args.frames_per_batch, total_frames=args.frames)
    losses = []
    frames = 0
    started = time.perf_counter()
    for batch in collector:
        with torch.no_grad():
            loss.value_estimator(
                batch, params=loss.critic_network_params, target_params=loss.target_critic_network_params
            )
        terms = loss(batch)
        total = terms["loss_objective"] + terms["loss_critic"] + terms["loss_entropy"]
        optimiser.zero_grad()
        total.backward()
        optimiser.step()
        collector.update_policy_weights_()
        losses.append(total.item())
        frames += batch.numel()
        reward = batch["next", GROUP, "reward"].mean().item()
        print(f"frames {frames}: loss {losses[-1]:.4f}, mean reward {reward:.4f}", flush=True)
    collector.shutdown()
    wall = time.perf_counter() - started
    print(f"TorchRL PPO: {args.frames} env-steps ({args.frames * agents} agent-steps) in {wall:.1f} s")
    return losses


if __name__ == "__main__":
    main()
