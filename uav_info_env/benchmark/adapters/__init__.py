"""Adapters from the training frameworks' policies to the benchmark's one protocol
(`uav_info_env.benchmark.policy.BoardPolicy`): each opens its policy once and acts for every
live agent of an entry's worlds in one forward pass per step (parameter sharing, deterministic
actions, clipped to the action box [-1, 1]).

- stable-baselines3: a saved model (``.zip``) or a live one. PPO checkpoints of this package
  (``baselines/ppo.py``, ``baselines/imitate.py``) carry the env they were trained in, and are
  refitted to an entry's target count where their observation shape allows
  (``uav_info_env.train.sb3.PPOPolicy``); other algorithms (A2C, SAC, TD3) act through
  ``policy.predict(..., deterministic=True)``. A ``.zip``'s algorithm is read from its JSON
  ``data`` entry (the policy class's module, PPO's ``clip_range``) before anything is loaded.
- torch: a ``torch.nn.Module`` mapping ``(B, obs_size)`` float32 observations to ``(B, 4)``
  actions, live or saved: ``torch.save`` of the whole module, TorchScript (``torch.jit.save``;
  still read by torch releases whose public API dropped it), or a ``torch.export`` program (``torch.export.save`` to a ``.pt2`` file, exported with a
  dynamic batch dimension: the board stacks a varying number of agents). A ``state_dict`` alone
  is refused: it has no network to run.
- TorchRL: a ``TensorDictModule`` (or a sequence, a ``ProbabilisticActor``) as trained on
  ``PettingZooWrapper(uav_info_env.parallel_env(...))``: the wrapper puts the agents in one group
  ``"uav"``, so the module reads ``("uav", "observation")`` of shape ``(worlds, agents,
  obs_size)`` and writes ``("uav", "action")``; a module of flat keys (``"observation"``,
  ``"action"``) gets ``(B, obs_size)`` rows. It runs under ``set_exploration_type(DETERMINISTIC)``
  (a ``ProbabilisticActor`` plays its distribution's deterministic action, e.g. a
  ``TanhNormal``'s tanh of the mean). A multi-agent network of a fixed team
  (``MultiAgentMLP``) plays only entries of its team size. Live or saved with ``torch.save``.
- BenchMARL: an experiment checkpoint (``<experiment>/checkpoints/checkpoint_*.pt``, in its
  experiment folder as BenchMARL wrote it), restored with ``Experiment.reload_from_file`` (which
  reads the experiment's ``config.pkl`` beside the ``checkpoints`` folder); its policy acts as a
  TorchRL module on its group's keys.
- RLlib: a checkpoint folder (``Algorithm.save_to_path``) of the new API stack: the RLModules
  in ``learner_group/learner/rl_module/<module id>``. One module acts for every UAV; several
  are this package's one policy per sensor type (``baselines/rllib_ppo.py --policies
  per-sensor``, modules named by ``uav_info_env.train.rllib.sensor_groups`` of the training env):
  each UAV of an entry is acted for by the module trained on its sensor model (an entry with a
  sensor no module was trained on is incompatible). The checkpoint's ``policy_mapping_fn`` is
  not used: it maps the training env's agent ids, not an entry's. The action is the module's
  inference distribution made deterministic (a diagonal Gaussian's mean: the first half of
  ``action_dist_inputs``, mean then log-std).

Loading a checkpoint runs code from it (pickles, as ``torch.load`` warns): open only
checkpoints you trust. The env record of an SB3 checkpoint is read as JSON, without unpickling
anything. Every checkpoint that cannot be opened (missing, truncated, of another format, a
framework that is not installed) is a one-line `PolicyError` naming the file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import PolicyError
from ..policy import BoardPolicy, file_digest, python_policy
from .benchmarl_checkpoint import benchmarl_policy, is_benchmarl_state
from .common import require as _require
from .common import why as _why
from .rllib_checkpoint import rllib_policy
from .sb3 import sb3_checkpoint_policy, sb3_policy
from .torch_modules import _is_tensordict_module, torch_module_policy, torchrl_policy

__all__ = [
    "benchmarl_policy",
    "open_checkpoint",
    "open_object",
    "rllib_policy",
    "sb3_checkpoint_policy",
    "sb3_policy",
    "torch_module_policy",
    "torchrl_policy",
]


def open_checkpoint(path: Path, name: str | None) -> BoardPolicy:
    """The policy saved at ``path`` (see the module doc for the formats): a folder is an RLlib
    checkpoint, a ``.zip`` an SB3 model, a ``.pt2`` a ``torch.export`` program, anything else a
    torch file (TorchScript, a pickled module, a BenchMARL experiment checkpoint)."""
    if path.is_dir():
        return rllib_policy(path, name)
    if path.suffix == ".zip":
        return sb3_checkpoint_policy(path, name)
    torch = _require("torch", f"policy {path}", "train")
    digest = file_digest(path)
    loaded: Any = None
    if path.suffix == ".pt2":
        try:
            loaded = torch.export.load(str(path)).module()
        except Exception as exc:
            raise PolicyError(f"policy: {path}: not a torch.export program ({_why(exc)})") from None
    else:
        try:
            loaded = _load_torchscript(torch, path)
        except Exception:  # not TorchScript: a pickled module or a BenchMARL checkpoint
            try:
                loaded = torch.load(str(path), map_location="cpu", weights_only=False)
            except ModuleNotFoundError as exc:  # the pickle names a class of a package not installed here
                raise PolicyError(f"policy {path} needs {exc.name}, which is not installed") from None
            except Exception as exc:
                raise PolicyError(
                    f"policy: {path}: not a torch checkpoint this benchmark reads ({_why(exc)})"
                ) from None
    if isinstance(loaded, dict):
        if is_benchmarl_state(loaded):
            return benchmarl_policy(path, name)
        keys = ", ".join(map(str, list(loaded)[:5])) + (", ..." if len(loaded) > 5 else "")
        raise PolicyError(
            f"policy: {path}: a dict ({keys}), not a BenchMARL experiment checkpoint; a state_dict has "
            "no network to run: save the module itself (torch.save(module) or torch.jit.save)"
        )
    if not _is_torch_module(loaded):
        raise PolicyError(f"policy: {path}: holds a {type(loaded).__name__}, not a torch module")
    policy = open_object(loaded, name or path.stem)
    policy.source = f"{policy.kind} checkpoint sha256:{digest} ({path.name})"
    policy.spec = str(path)
    return policy


def _load_torchscript(torch: Any, path: Path) -> Any:
    """A TorchScript module (``torch.jit.save``). Releases of torch that dropped TorchScript
    from the public API (``torch.jit.load`` gone) still ship its loader in
    ``torch.jit._serialization``: files saved with earlier releases keep playing."""
    load = getattr(torch.jit, "load", None)
    if load is None:
        from torch.jit import _serialization

        load = _serialization.load
    return load(str(path), map_location="cpu")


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
