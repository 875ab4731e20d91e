"""The look-ahead search planner over the informative greedy (Rust:
``rust_core::policies::LookaheadTeam``): at every re-plan event of the informative greedy the UAVs
choose their goals in turn among the greedy's ``candidates`` best, each candidate scored by
``rollouts`` simulations of the whole team (the chosen goals, then the greedy) on imagined copies
of the world that hold only what the team knows — undiscovered objects left out, hidden classes
redrawn from the team's beliefs — with the same rollout seeds for every candidate; a UAV leaves
the greedy's goal only for a candidate better by more than its standard error. A fair competitor:
it knows what the informative greedy knows. ``params`` is a dict of ``LookaheadParams`` fields
(``rollouts``, ``candidates``, ``horizon``, ``distance_budget``, ``seed``, ``privileged``,
``base``: a dict of the greedy's own); ``rollouts=0`` is exactly the informative greedy.
``privileged=True`` runs the rollouts on copies of the real world instead (the true hidden
classes, every object where it is): ``lookahead_privileged`` on the board, an upper reference,
not a fair policy."""

from __future__ import annotations

from .grid import _BatchTeamPolicy, _GridBaselinePolicy

__all__ = ["BatchLookaheadPolicy", "LookaheadPolicy"]


class LookaheadPolicy(_GridBaselinePolicy):
    """The look-ahead search planner over the informative greedy (see the module doc)."""

    kind = "lookahead"

    @property
    def stats(self) -> dict[str, int]:
        """This episode's counts: ``decisions`` (re-plan events planned with rollouts),
        ``choices`` (UAV choices among two or more candidates), ``switches`` (choices that left
        the greedy's goal) and ``rollouts`` simulated."""
        stats = self._team.stats()
        assert stats is not None  # a look-ahead team always has its counts
        return stats


class BatchLookaheadPolicy(_BatchTeamPolicy):
    """`LookaheadPolicy` for every world of a batch."""

    kind = "lookahead"

    def stats(self, index: int) -> dict[str, int]:
        """World ``index``'s counts this episode (see `LookaheadPolicy.stats`)."""
        stats = self._teams.stats(index)
        assert stats is not None  # a look-ahead team always has its counts
        return stats
