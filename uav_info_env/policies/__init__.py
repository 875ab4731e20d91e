"""Every reference policy, single-world and batched, mirroring ``rust_core::policies``.

Layering: these modules import only ``uav_info_env._core`` (and each other); they take an env
by duck typing (a ParallelEnv, a bare ``World``, a ``UavBatchEnv`` or a ``BatchWorld``), so the envs
may import them, never the reverse.

Each single-world policy takes the env (a ParallelEnv from `uav_info_env.parallel_env`, or
a bare ``uav_info_env._core.World``), and ``policy(observations)`` returns ``{agent: action}``
for the live agents, with actions in the agents' ``Box(-1, 1, (4,))`` for their action head —
a normalised command of the UAV's kind, or, for a UAV with the ``tracked_velocity`` head, the
normalised desired velocity and yaw rate the policy plans (which the env tracks with the loop
the policy would run itself) — the same type a learned policy returns, so APF and PPO are
compared on equal footing.
``policy.actions()`` gives all UAVs' actions as one ``(num_uavs, 4)`` float32 array (zeros for
disabled UAVs). The batched forms return ``(N, agents, 4)`` for every world of a batch in one
Rust call.

- [`APFPolicy`][uav_info_env.policies.apf.APFPolicy] / [`BatchAPFPolicy`][uav_info_env.policies.apf.BatchAPFPolicy] (``apf``) — the paper's artificial-potential-field
  planner (Sec. III–IV).
- `GreedyPolicy` (``greedy``) — straight to the known target with the highest own
  information value (nearest among equals), no obstacle avoidance.
- `RandomPolicy` (``random``) — uniform random actions.
- `InformativeGreedyPolicy` / `BatchInformativeGreedyPolicy`
  (``informative_greedy``) — shortest paths on an occupancy grid of the known obstacles to the
  best value per metre; a fair competitor.
- `LookaheadPolicy` / `BatchLookaheadPolicy` (``lookahead``) — look-ahead search over the
  informative greedy: each UAV's goal chosen among the greedy's best by simulating the team on
  copies of the world that hold only what the team knows; a fair competitor.
- `LearnedSwitchPolicy` / `BatchLearnedSwitchPolicy` (``learned_switch``) — the look-ahead's
  choice with each candidate's gain predicted by a small network trained on its rollouts; the
  informative greedy's pilot flies the goals; a fair competitor.
- `PrivilegedRoutingPolicy` / `BatchPrivilegedRoutingPolicy` (``privileged_routing``)
  — joint routing with full knowledge from the start: **not** a fair competitor, and not an upper
  bound (its routes are heuristic).
"""

from .apf import APF_SETTINGS, APFPolicy, BatchAPFPolicy, apf_seed
from .greedy import GreedyPolicy
from .informative_greedy import BatchInformativeGreedyPolicy, InformativeGreedyPolicy
from .learned_switch import BatchLearnedSwitchPolicy, LearnedSwitchPolicy, read_switch_params
from .lookahead import BatchLookaheadPolicy, LookaheadPolicy
from .privileged_routing import BatchPrivilegedRoutingPolicy, PrivilegedRoutingPolicy
from .random import RandomPolicy
from .world_policy import _WorldPolicy  # noqa: F401 (the base a user's own policy may extend)

__all__ = [
    "APF_SETTINGS",
    "APFPolicy",
    "BatchAPFPolicy",
    "BatchInformativeGreedyPolicy",
    "BatchLearnedSwitchPolicy",
    "BatchLookaheadPolicy",
    "BatchPrivilegedRoutingPolicy",
    "GreedyPolicy",
    "InformativeGreedyPolicy",
    "LearnedSwitchPolicy",
    "LookaheadPolicy",
    "PrivilegedRoutingPolicy",
    "RandomPolicy",
    "apf_seed",
    "read_switch_params",
]
