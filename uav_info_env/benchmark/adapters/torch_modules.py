"""Plain torch modules and TorchRL policy modules."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..policy import BoardPolicy, _ArrayBatched, row_policy
from .common import shape_fit as _shape_fit

__all__ = ["torch_module_policy", "torchrl_policy"]


def _input_width(module: Any) -> int | None:
    """The input width of ``module``'s first linear layer (TorchScript modules included), if any."""
    for sub in module.modules():
        kind = getattr(sub, "original_name", type(sub).__name__)  # TorchScript keeps the class name there
        weight = getattr(sub, "weight", None)
        if kind == "Linear" and weight is not None and weight.dim() == 2:
            return int(weight.shape[1])
    return None


def torch_module_policy(module: Any, name: str, source: str, obs_size: int | None = None) -> BoardPolicy:
    """A torch module ``(B, obs_size) -> (B, 4)`` (put in eval mode), run without gradients;
    actions clipped to [-1, 1]. ``obs_size``: the observation width it takes (an entry's
    target slots are refitted to it); default: its first linear layer's input width, if any."""
    import torch

    try:
        module.eval()
    except NotImplementedError:  # a torch.export program's module: its mode was fixed at export
        pass
    if obs_size is None:
        obs_size = _input_width(module)

    def act(rows: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            out = module(torch.as_tensor(rows, dtype=torch.float32))
        return np.clip(out.detach().cpu().numpy().astype(np.float32).reshape(len(rows), -1), -1.0, 1.0)

    shape = None if obs_size is None else (obs_size,)
    return row_policy(act, name, source, "torch", fit=_shape_fit(shape))


def _is_tensordict_module(obj: Any) -> bool:
    try:
        from tensordict.nn import TensorDictModuleBase
    except ImportError:
        return False
    return isinstance(obj, TensorDictModuleBase)


def _deterministic() -> Any:
    """TorchRL's exploration type of deterministic actions (``DETERMINISTIC``; ``MODE`` in
    releases before it)."""
    from torchrl.envs.utils import ExplorationType

    return getattr(ExplorationType, "DETERMINISTIC", None) or ExplorationType.MODE


class _GroupModule:
    """A TorchRL module on a group's keys, called with every world's ``(worlds, agents,
    obs_size)`` observations at once (the form ``PettingZooWrapper`` gives it)."""

    def __init__(self, module: Any, group: str) -> None:
        self.module, self.group = module, group

    def act_batch(self, observations: np.ndarray) -> np.ndarray:
        import torch
        from tensordict import TensorDict
        from torchrl.envs.utils import set_exploration_type

        obs = torch.as_tensor(observations, dtype=torch.float32)
        worlds, agents = obs.shape[:2]
        data = TensorDict(
            {self.group: TensorDict({"observation": obs}, batch_size=[worlds, agents])}, batch_size=[worlds]
        )
        with torch.no_grad(), set_exploration_type(_deterministic()):
            out = self.module(data)
        actions = out.get((self.group, "action")).detach().cpu().numpy().astype(np.float32)
        return np.clip(actions.reshape(worlds, agents, 4), -1.0, 1.0)


def _multiagent_net(module: Any) -> Any:
    """``module``'s first TorchRL multi-agent network (one input per agent of a fixed team), if any."""
    try:
        from torchrl.modules.models.multiagent import MultiAgentNetBase
    except ImportError:
        return None
    return next((m for m in module.modules() if isinstance(m, MultiAgentNetBase)), None)


def torchrl_policy(
    module: Any, name: str, source: str, group: str = "uav", obs_size: int | None = None, agents: int | None = None
) -> BoardPolicy:
    """A TorchRL policy module in deterministic exploration mode (see the module doc): on a
    group's keys (``(group, "observation")`` in, ``(group, "action")`` out) it gets every world's
    observations as ``(worlds, agents, obs_size)`` (zeros for finished worlds and collided UAVs,
    whose actions are ignored); on flat keys, ``(B, obs_size)`` rows of the live agents.
    ``obs_size`` (default: a multi-agent network's per-agent input width, else its first
    linear layer's input width) refits an entry's target slots; ``agents`` (default: a
    multi-agent network's ``n_agents``) refuses entries of another team size."""
    import torch
    from tensordict import TensorDict
    from torchrl.envs.utils import set_exploration_type

    in_keys = list(getattr(module, "in_keys", []))
    module.eval()
    net = _multiagent_net(module)
    if net is not None:  # a network of a fixed team size (TorchRL's MultiAgentMLP and the like)
        agents = int(net.n_agents) if agents is None else agents
        width = getattr(net, "n_agent_inputs", None)
        obs_size = int(width) if obs_size is None and width is not None else obs_size
    if obs_size is None:
        obs_size = _input_width(module)
    fit = _shape_fit(None if obs_size is None else (obs_size,), agents)
    if (group, "observation") in in_keys or "observation" not in in_keys:
        grouped = _GroupModule(module, group)
        return BoardPolicy(name=name, source=source, kind="torchrl", fit=fit,
                           make_actor=lambda envs: _ArrayBatched(grouped, envs))  # fmt: skip

    def act(rows: np.ndarray) -> np.ndarray:
        data = TensorDict({"observation": torch.as_tensor(rows, dtype=torch.float32)}, batch_size=[len(rows)])
        with torch.no_grad(), set_exploration_type(_deterministic()):
            out = module(data)
        return np.clip(out.get("action").detach().cpu().numpy().astype(np.float32).reshape(len(rows), 4), -1.0, 1.0)

    return row_policy(act, name, source, "torchrl", fit=fit)
