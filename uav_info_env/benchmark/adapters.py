"""Adapters from the training frameworks' policies to the benchmark's one protocol
(`uav_info_env.benchmark.policy.BoardPolicy`): each opens its policy once and acts for every
live agent of an entry's worlds in one forward pass per step (parameter sharing, deterministic
actions).

- stable-baselines3: a saved model (``.zip``) or a live one. PPO checkpoints of this package
  (``baselines/ppo.py``, ``baselines/imitate.py``) carry the env they were trained in, and are
  refitted to an entry's target count where their observation shape allows
  (``uav_info_env.train.sb3.PPOPolicy``); other algorithms act through ``model.predict``.
- torch: a ``torch.nn.Module`` mapping ``(B, obs_size)`` observations to ``(B, 4)`` actions, live
  or saved (``torch.jit.save``, or ``torch.save`` of the whole module).
- TorchRL: a ``TensorDictModule`` (or sequence) reading an observation key and writing an
  action key, as trained on ``PettingZooWrapper`` envs (keys ``("uav", "observation")`` and
  ``("uav", "action")``, or ``"observation"`` and ``"action"``), live or saved with ``torch.save``.
- BenchMARL: an experiment checkpoint (``checkpoint_*.pt`` in an experiment's folder).
- RLlib: a checkpoint folder (``Algorithm.save``) of the new API stack.

Loading a checkpoint runs code from it (pickles): open only checkpoints you trust. The env
record of an SB3 checkpoint is read as JSON, without unpickling anything.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import numpy as np

from .errors import PolicyError
from .policy import BoardPolicy, Incompatible, file_digest, python_policy, row_policy

__all__ = ["open_checkpoint", "open_object", "sb3_policy", "torch_module_policy"]


def _require(module: str, feature: str, extra: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise PolicyError(f"{feature} needs {module}, which is not installed: pip install uav_info_env[{extra}]") from None


def open_checkpoint(path: Path, name: str | None) -> BoardPolicy:
    """The policy saved at ``path`` (see the module doc for the formats)."""
    if path.is_dir():
        return rllib_policy(path, name)
    if path.suffix == ".zip":
        return sb3_checkpoint_policy(path, name)
    torch = _require("torch", f"policy {path}", "train")
    digest = file_digest(path)
    try:
        loaded: Any = torch.jit.load(str(path), map_location="cpu")
    except Exception:  # not TorchScript: a pickled module or a BenchMARL checkpoint
        try:
            loaded = torch.load(str(path), map_location="cpu", weights_only=False)
        except Exception as exc:
            raise PolicyError(f"policy: {path}: not a torch checkpoint this benchmark reads ({type(exc).__name__}: {exc})") from None
    if isinstance(loaded, dict):
        return benchmarl_policy(path, name)
    policy = open_object(loaded, name or path.stem)
    policy.source = f"{policy.kind} checkpoint sha256:{digest} ({path.name})"
    policy.spec = str(path)
    return policy


def open_object(obj: Any, name: str | None) -> BoardPolicy:
    """The policy of a live object: an SB3 model, a TorchRL module, a torch module, or a policy
    class or factory of the package's convention."""
    if _is_sb3_model(obj):
        return sb3_policy(obj, name or f"{type(obj).__name__.lower()}:model", source=f"live {type(obj).__name__} model")
    if _is_torch_module(obj):
        if _is_tensordict_module(obj):
            return torchrl_policy(obj, name or "torchrl:policy", source=f"TorchRL module {type(obj).__name__}")
        return torch_module_policy(obj, name or "torch:module", source=f"torch module {type(obj).__name__}")
    if callable(obj):
        label = f"{getattr(obj, '__module__', '?')}:{getattr(obj, '__qualname__', type(obj).__name__)}"
        return python_policy(obj, name or getattr(obj, "__name__", "policy"), source=label, spec=obj)
    raise PolicyError(f"policy: {type(obj).__name__} is not a policy class or factory, a model or a module")


def _is_sb3_model(obj: Any) -> bool:
    try:
        from stable_baselines3.common.base_class import BaseAlgorithm
    except ImportError:
        return False
    return isinstance(obj, BaseAlgorithm)


def _is_torch_module(obj: Any) -> bool:
    try:
        import torch
    except ImportError:
        return False
    return isinstance(obj, torch.nn.Module)


# ----------------------------------------------------------------------------- stable-baselines3


def sb3_checkpoint_policy(path: Path, name: str | None) -> BoardPolicy:
    """A saved SB3 model (``.zip``): PPO (this package's training scripts' checkpoints included)."""
    _require("stable_baselines3", f"policy {path}", "train")
    from stable_baselines3 import PPO

    from ..train.checkpoint_env import read_env_options

    options = read_env_options(path)
    digest = file_digest(path)
    try:
        model = PPO.load(str(path), device="cpu")
    except Exception as exc:
        raise PolicyError(f"policy: {path}: not a stable-baselines3 PPO checkpoint ({type(exc).__name__}: {exc})") from None
    policy = sb3_policy(model, name or f"ppo:{path.stem}", source=f"sb3 checkpoint sha256:{digest} ({path.name})")
    policy.env_options, policy.spec = options, str(path)
    return policy


def sb3_policy(model: Any, name: str, source: str) -> BoardPolicy:
    """An SB3 model acting deterministically for every live agent (one forward pass per step)."""
    from stable_baselines3 import PPO

    from ..envs.parallel import parallel_env
    from ..train.checkpoint_env import IncompatibleCheckpointError, model_env_options
    from ..train.sb3 import PPOPolicy, target_slots_fitting

    if not isinstance(model, PPO):
        def predict(rows: np.ndarray) -> np.ndarray:
            actions, _ = model.predict(rows, deterministic=True)
            return np.clip(np.asarray(actions, dtype=np.float32).reshape(-1, 4), -1.0, 1.0)

        return row_policy(predict, name, source, "sb3", fit=_shape_fit(model.observation_space.shape))

    def attempt(scenario: Any, **kwargs: Any) -> str | None:
        try:
            PPOPolicy(parallel_env(scenario, **kwargs), model)
        except IncompatibleCheckpointError as exc:
            return str(exc)
        return None

    def fit(scenario: Any) -> dict[str, Any]:
        reason = attempt(scenario)
        if reason is None:
            return {}
        slots = target_slots_fitting(model.observation_space.shape or (), scenario)
        if slots is None or attempt(scenario, observation__target_slots=slots) is not None:
            raise Incompatible(reason)
        return {"observation__target_slots": slots}

    def make_actor(envs: list[Any]) -> Any:
        from .policy import _RowBatched

        return _RowBatched(PPOPolicy(envs[0], model).act, envs)

    return BoardPolicy(name=name, source=source, kind="sb3", make_actor=make_actor, fit=fit,
                       env_options=model_env_options(model))  # fmt: skip


def _shape_fit(shape: tuple[int, ...] | None) -> Callable[[Any], dict[str, Any]]:
    """A fit that refits an entry's target slots to a flat observation shape."""

    def fit(scenario: Any) -> dict[str, Any]:
        from ..envs.parallel import parallel_env
        from ..train.sb3 import target_slots_fitting

        env = parallel_env(scenario)
        own = env.observation_space(env.possible_agents[0]).shape
        if shape is None or own is None or own == shape:
            return {}
        slots = target_slots_fitting(shape, scenario)
        if slots is None:
            raise Incompatible(f"the policy takes observations of shape {shape}, this entry's are {own}")
        return {"observation__target_slots": slots}

    return fit


# ----------------------------------------------------------------------------- torch


def torch_module_policy(module: Any, name: str, source: str, obs_size: int | None = None) -> BoardPolicy:
    """A torch module ``(B, obs_size) -> (B, 4)``, in eval mode, without gradients; actions
    clipped to [-1, 1]. ``obs_size``: the observation width it takes (refits an entry's target
    slots to it); default: read from its first linear layer, if any."""
    import torch

    module.eval()
    if obs_size is None:
        first = next((m for m in module.modules() if isinstance(m, torch.nn.Linear)), None)
        obs_size = None if first is None else int(first.in_features)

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


def torchrl_policy(module: Any, name: str, source: str, group: str = "uav") -> BoardPolicy:
    """A TorchRL policy module: observations under ``(group, "observation")`` (or
    ``"observation"``), actions read from ``(group, "action")`` (or ``"action"``), in
    deterministic exploration mode."""
    import torch
    from tensordict import TensorDict
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    in_keys = list(getattr(module, "in_keys", []))
    grouped = (group, "observation") in in_keys or not in_keys
    obs_key: Any = (group, "observation") if grouped else "observation"
    act_key: Any = (group, "action") if grouped else "action"
    module.eval()

    def act(rows: np.ndarray) -> np.ndarray:
        obs = torch.as_tensor(rows, dtype=torch.float32)
        if grouped:
            data = TensorDict({group: TensorDict({"observation": obs}, batch_size=[len(rows)])}, batch_size=[])
        else:
            data = TensorDict({"observation": obs}, batch_size=[len(rows)])
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            out = module(data)
        return np.clip(out.get(act_key).cpu().numpy().astype(np.float32).reshape(len(rows), 4), -1.0, 1.0)

    return row_policy(act, name, source, "torchrl")


# ----------------------------------------------------------------------------- BenchMARL, RLlib


def benchmarl_policy(path: Path, name: str | None) -> BoardPolicy:
    """A BenchMARL experiment checkpoint (``checkpoint_*.pt``), restored with its experiment's
    configuration; its policy acts through `torchrl_policy`."""
    _require("benchmarl", f"policy {path}", "benchmarl")
    from benchmarl.hydra_config import reload_experiment_from_file

    try:
        experiment = reload_experiment_from_file(str(path))
    except Exception as exc:
        raise PolicyError(f"policy: {path}: cannot restore the BenchMARL experiment ({type(exc).__name__}: {exc})") from None
    groups = list(experiment.group_map)
    policy = torchrl_policy(experiment.policy, name or f"benchmarl:{path.parent.parent.name or path.stem}",
                            source=f"benchmarl checkpoint sha256:{file_digest(path)} ({path.name})",
                            group=groups[0] if groups else "uav")  # fmt: skip
    policy.spec = str(path)
    return policy


def rllib_policy(path: Path, name: str | None, module_id: str | None = None) -> BoardPolicy:
    """An RLlib checkpoint folder (new API stack): its RLModule (``module_id``, default the only
    or the default policy) acting on stacked observations through ``forward_inference``."""
    _require("ray.rllib", f"policy {path}", "rllib")
    import torch
    from ray.rllib.core.rl_module.rl_module import RLModule

    candidates = sorted((path / "learner_group" / "learner" / "rl_module").glob("*")) if path.is_dir() else []
    folders = [c for c in candidates if c.is_dir()]
    if module_id is not None:
        folders = [c for c in folders if c.name == module_id]
    if not folders:
        raise PolicyError(f"policy: {path}: not an RLlib checkpoint folder (no learner_group/learner/rl_module/<id>)")
    chosen = folders[0]
    try:
        module = RLModule.from_checkpoint(str(chosen))
    except Exception as exc:
        raise PolicyError(f"policy: {path}: cannot restore its RLModule ({type(exc).__name__}: {exc})") from None

    def act(rows: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            out = module.forward_inference({"obs": torch.as_tensor(rows, dtype=torch.float32)})
        logits = out["action_dist_inputs"].cpu().numpy().astype(np.float32)
        # A diagonal Gaussian's inputs are (mean, log_std): the deterministic action is the mean.
        return np.clip(logits[:, :4], -1.0, 1.0)

    policy = row_policy(act, name or f"rllib:{path.name}", f"rllib checkpoint {path.name} (module {chosen.name})", "rllib")
    policy.spec = str(path)
    return policy
