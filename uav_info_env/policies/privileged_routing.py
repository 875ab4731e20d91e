"""Privileged joint routing (Rust: ``rust_core::policies::PrivilegedRoutingTeam``) — **not a fair
competitor, and not an upper bound**: it knows every target and fixed obstacle from the start and
plans the whole team's visiting order (best of many orderings by cheapest insertion +
relocation/2-opt, maximising the information gathered over a horizon), re-planned at each
reading. Its routes are heuristic, so other policies can and do beat it on some seeds."""

from __future__ import annotations

from .grid import _BatchTeamPolicy, _GridBaselinePolicy

__all__ = ["BatchPrivilegedRoutingPolicy", "PrivilegedRoutingPolicy"]


class PrivilegedRoutingPolicy(_GridBaselinePolicy):
    """Joint routing with privileged knowledge (every target and obstacle from the start); NOT a
    fair competitor and not an upper bound."""

    kind = "privileged_routing"


class BatchPrivilegedRoutingPolicy(_BatchTeamPolicy):
    """`PrivilegedRoutingPolicy` for every world of a batch."""

    kind = "privileged_routing"
