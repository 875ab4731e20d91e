"""The learned switch rule over the informative greedy (Rust:
``rust_core::policies::LearnedSwitchTeam``): at every re-plan event of the informative greedy the
UAVs choose their goals in turn among the greedy's ``candidates`` best, as the look-ahead does, but
each candidate's gain over the greedy's goal is predicted by a small network (trained on the
look-ahead's rollout gains: ``baselines/learned_switch.py``) instead of simulated; a UAV leaves the
greedy's goal for the best candidate whose predicted gain exceeds ``margin`` bits. The greedy's pilot
flies the goals. A fair competitor: it reads what the informative greedy reads. ``params`` is a
dict of ``LearnedSwitchParams`` fields (``candidates``, ``margin``, ``distance_budget``,
``network``: a dict of ``SwitchNetwork`` fields, ``base``: the greedy's own), or the JSON file
`read_switch_params` reads; the default network predicts no gain (exactly the informative greedy).
"""

from __future__ import annotations

import json
import os
from typing import Any

from .. import _core
from .grid import _BatchTeamPolicy, _GridBaselinePolicy

__all__ = ["BatchLearnedSwitchPolicy", "LearnedSwitchPolicy", "read_switch_params"]


def read_switch_params(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``LearnedSwitchParams`` fields of the JSON file ``path``, checked by the engine; raises
    ``ParameterError`` naming the file (and the field at fault)."""
    try:
        with open(path, encoding="utf-8") as f:
            params = json.load(f)
    except OSError as error:
        raise _core.ParameterError(f"params: cannot read {os.fspath(path)!r}: {error.strerror or error}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise _core.ParameterError(f"params: {os.fspath(path)!r} is not JSON: {error}") from None
    if not isinstance(params, dict):
        raise _core.ParameterError(f"params: {os.fspath(path)!r} must hold a JSON object of LearnedSwitchParams fields")
    try:
        _core.GridBaselineTeam("learned_switch", 1, 0, params)
    except _core.ParameterError as error:
        raise _core.ParameterError(f"params: {os.fspath(path)!r}: {error}") from None
    return params


class LearnedSwitchPolicy(_GridBaselinePolicy):
    """The learned switch rule over the informative greedy (see the module doc)."""

    kind = "learned_switch"

    @property
    def stats(self) -> dict[str, int]:
        """This episode's counts: ``decisions`` (re-plan events), ``choices`` (UAV choices among
        two or more candidates) and ``switches`` (choices that left the greedy's goal)."""
        stats = self._team.stats()
        assert stats is not None  # a learned switch team always has its counts
        return stats


class BatchLearnedSwitchPolicy(_BatchTeamPolicy):
    """`LearnedSwitchPolicy` for every world of a batch."""

    kind = "learned_switch"

    def stats(self, index: int) -> dict[str, int]:
        """World ``index``'s counts this episode (see `LearnedSwitchPolicy.stats`)."""
        stats = self._teams.stats(index)
        assert stats is not None  # a learned switch team always has its counts
        return stats
