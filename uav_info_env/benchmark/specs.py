"""What a ``--policy`` names, opened once into the benchmark's protocol: a built-in name, a
``module:attr`` on the import path, a checkpoint file or folder, or a live object."""

from __future__ import annotations

import importlib
import os
from pathlib import Path
from typing import Any

from . import adapters
from .errors import PolicyError
from .policy import (
    BUILTIN_POLICIES,
    BoardPolicy,
    learned_switch_policy,
    lookahead_policy,
    names_learned_switch,
    names_lookahead,
    python_policy,
    reference_policy,
)

__all__ = ["CHECKPOINT_SUFFIXES", "open_policy"]

CHECKPOINT_SUFFIXES = (".zip", ".pt", ".pth", ".pt2")


def open_policy(spec: Any, name: str | None = None) -> BoardPolicy:
    """The `BoardPolicy` of ``spec``: a built-in name (`BUILTIN_POLICIES`), the learned switch
    rule's ``learned_switch[params=PATH.json]``, ``"module:attr"``
    (imported from the usual import path: a class or factory of the convention in the module
    doc), a checkpoint file (``.zip``: stable-baselines3; ``.pt``/``.pth``: a TorchScript or
    pickled torch module, a TorchRL policy module or a BenchMARL experiment checkpoint; a
    folder: an RLlib checkpoint), or a live object (a policy class or factory, an SB3 model, a
    ``torch.nn.Module``, a TorchRL ``TensorDictModule``). ``name`` is the row's name (default: the
    built-in's name, ``attr`` or the checkpoint's file name). Loading a checkpoint runs code from
    it: open only checkpoints you trust. Raises `PolicyError` naming the spec."""
    if isinstance(spec, (str, os.PathLike)):
        text = os.fspath(spec)
        if names_lookahead(text):
            return lookahead_policy(text, name)
        if names_learned_switch(text):
            return learned_switch_policy(text, name)
        if text in BUILTIN_POLICIES:
            return reference_policy(text, name)
        path = Path(text)
        if path.suffix in CHECKPOINT_SUFFIXES or path.is_dir() or (path.exists() and ":" not in text):
            if not path.exists():
                raise PolicyError(f"policy: {text!r}: no such checkpoint file")
            return adapters.open_checkpoint(path, name)
        if ":" in text:
            return _from_module(text, name)
        raise PolicyError(
            f"policy: {text!r} is not a built-in ({', '.join(BUILTIN_POLICIES)}), a module:attr or a checkpoint file"
        )
    return adapters.open_object(spec, name)


def _from_module(text: str, name: str | None) -> BoardPolicy:
    module_name, _, attr = text.partition(":")
    if not module_name or not attr:
        raise PolicyError(f"policy: {text!r}: expected module:attr (e.g. mypolicy:Policy)")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise PolicyError(f"policy: {text!r}: cannot import {module_name!r}: {exc}") from None
    except Exception as exc:  # the user's module failed while importing
        raise PolicyError(f"policy: {text!r}: importing {module_name!r} raised {type(exc).__name__}: {exc}") from None
    target: Any = module
    for part in attr.split("."):
        if not hasattr(target, part):
            raise PolicyError(f"policy: {text!r}: {module_name!r} has no attribute {attr!r}")
        target = getattr(target, part)
    if not callable(target):
        raise PolicyError(f"policy: {text!r}: {attr!r} is not a class or factory (not callable)")
    return python_policy(target, name or attr.split(".")[-1], source=text, spec=text)
