"""Old names kept for one minor version: a module's ``__getattr__`` that returns the new object
for an old name with a ``DeprecationWarning`` naming its replacement."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["REMOVED_IN", "renamed"]

REMOVED_IN = "0.3.0"
"""The version whose release removes the deprecated names."""


def renamed(module: str, namespace: Mapping[str, Any], old_to_new: Mapping[str, str]) -> Callable[[str], Any]:
    """A ``__getattr__`` for ``module`` (whose globals are ``namespace``) that resolves each old
    name of ``old_to_new`` to the object of its new name, warning on every access."""

    def __getattr__(name: str) -> Any:
        new = old_to_new.get(name)
        if new is None:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        warnings.warn(
            f"{module}.{name} is deprecated and will be removed in {REMOVED_IN}: use {new}",
            DeprecationWarning,
            stacklevel=2,
        )
        return namespace[new]

    return __getattr__
