"""The obstacle-aware informative greedy (Rust: ``rust_core::policies::InformativeGreedyTeam``): every
UAV takes the known target with the highest information value per path length (shortest paths on
a 3-D occupancy grid through the **known** fixed obstacles, updated on discoveries), choosing
again whenever a reading or a discovery changes what the team knows; flies the path and avoids
other UAVs and moving obstacles locally. A fair competitor: it knows what the APF knows."""

from __future__ import annotations

from .grid import _BatchTeamPolicy, _GridBaselinePolicy

__all__ = ["BatchInformativeGreedyPolicy", "InformativeGreedyPolicy"]


class InformativeGreedyPolicy(_GridBaselinePolicy):
    """Obstacle-aware informative greedy (see the package doc)."""

    kind = "informative_greedy"


class BatchInformativeGreedyPolicy(_BatchTeamPolicy):
    """The informative greedy for every world of a batch."""

    kind = "informative_greedy"
