"""BenchMARL: an experiment checkpoint (``checkpoint_*.pt``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import PolicyError
from ..policy import BoardPolicy, file_digest
from .common import require as _require
from .common import why as _why
from .torch_modules import torchrl_policy

__all__ = ["benchmarl_policy", "is_benchmarl_state"]


def is_benchmarl_state(state: dict[Any, Any]) -> bool:
    """Whether ``state`` is a BenchMARL ``Experiment.state_dict()`` (its counters under
    ``"state"``, one ``loss_<group>`` per group)."""
    inner = state.get("state")
    return isinstance(inner, dict) and "n_iters_performed" in inner and any(str(k).startswith("loss_") for k in state)


def benchmarl_policy(path: Path, name: str | None) -> BoardPolicy:
    """A BenchMARL experiment checkpoint (``checkpoint_*.pt``), restored with its experiment's
    configuration (``Experiment.reload_from_file``: the experiment's ``config.pkl``, which
    BenchMARL writes two levels up for runs from Python and from its hydra runner alike); its
    policy acts through `torchrl_policy` on the experiment's one group. Restoring builds the
    experiment as BenchMARL does (its env, collector and losses), on the CPU and without
    loggers; it rewrites the experiment folder's ``config.pkl``."""
    _require("benchmarl", f"policy {path}", "benchmarl")
    from benchmarl.experiment import Experiment

    if not (path.resolve().parent.parent / "config.pkl").is_file():
        raise PolicyError(
            f"policy: {path}: a BenchMARL checkpoint without its experiment's config.pkl "
            f"(expected in {path.resolve().parent.parent}): keep the experiment folder as BenchMARL wrote it"
        )
    # Restored to act here: on the CPU, in the checkpoint's own folder (not the save folder of
    # the machine it was trained on), with no loggers (a wandb logger would go online).
    patch: dict[str, Any] = {"sampling_device": "cpu", "train_device": "cpu", "buffer_device": "cpu", "restore_map_location": "cpu",
             "save_folder": None, "loggers": []}  # fmt: skip
    try:
        experiment = Experiment.reload_from_file(str(path), experiment_patch=patch)
    except Exception as exc:
        raise PolicyError(f"policy: {path}: cannot restore the BenchMARL experiment ({_why(exc)})") from None
    groups = list(experiment.group_map)
    if len(groups) != 1:
        raise PolicyError(
            f"policy: {path}: an experiment of {len(groups)} agent groups ({', '.join(groups)}); the env has one"
        )
    group = groups[0]
    spec = experiment.observation_spec[group, "observation"]
    policy = torchrl_policy(experiment.policy, name or f"benchmarl:{path.parent.parent.name or path.stem}",
                            source=f"benchmarl checkpoint sha256:{file_digest(path)} ({path.name})", group=group,
                            obs_size=int(spec.shape[-1]), agents=len(experiment.group_map[group]))  # fmt: skip
    policy.spec = str(path)
    return policy
