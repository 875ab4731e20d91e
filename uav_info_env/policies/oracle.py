"""The oracle (Rust: ``rust_core::policies::OracleTeam``) — **an upper bound, not a fair
competitor**: it knows every target and fixed obstacle from the start and plans the whole team's
visiting order (best of many orderings by cheapest insertion + relocation/2-opt, maximising the
information gathered over a horizon), re-planned at each reading."""

from __future__ import annotations

from .grid import _BatchGridBaselinePolicy, _GridBaselinePolicy

__all__ = ["BatchOraclePolicy", "OraclePolicy"]


class OraclePolicy(_GridBaselinePolicy):
    """Oracle upper bound, NOT a fair competitor: knows every target and obstacle from the start."""

    kind = "oracle"


class BatchOraclePolicy(_BatchGridBaselinePolicy):
    """The oracle (an upper bound, NOT a fair competitor) for every world of a batch."""

    kind = "oracle"
