"""Privileged joint routing (Rust: ``rust_core::policies::OracleTeam``) — **not a fair
competitor, and not an upper bound**: it knows every target and fixed obstacle from the start and
plans the whole team's visiting order (best of many orderings by cheapest insertion +
relocation/2-opt, maximising the information gathered over a horizon), re-planned at each
reading. Its routes are heuristic, so other policies can and do beat it on some seeds.

``OraclePolicy`` and ``BatchOraclePolicy`` are the old names: deprecated aliases that warn."""

from __future__ import annotations

import warnings
from typing import Any

from .grid import _BatchGridBaselinePolicy, _GridBaselinePolicy

__all__ = [
    "BatchOraclePolicy",
    "BatchPrivilegedRoutingPolicy",
    "OraclePolicy",
    "PrivilegedRoutingPolicy",
]


class PrivilegedRoutingPolicy(_GridBaselinePolicy):
    """Joint routing with privileged knowledge (every target and obstacle from the start); NOT a
    fair competitor and not an upper bound."""

    kind = "oracle"


class BatchPrivilegedRoutingPolicy(_BatchGridBaselinePolicy):
    """`PrivilegedRoutingPolicy` for every world of a batch."""

    kind = "oracle"


def _deprecated(old: str, new: str) -> None:
    warnings.warn(f"{old} is deprecated; use {new}", DeprecationWarning, stacklevel=3)


class OraclePolicy(PrivilegedRoutingPolicy):
    """Deprecated name of `PrivilegedRoutingPolicy`."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        _deprecated("OraclePolicy", "PrivilegedRoutingPolicy")
        super().__init__(*args, **kwargs)


class BatchOraclePolicy(BatchPrivilegedRoutingPolicy):
    """Deprecated name of `BatchPrivilegedRoutingPolicy`."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        _deprecated("BatchOraclePolicy", "BatchPrivilegedRoutingPolicy")
        super().__init__(*args, **kwargs)
