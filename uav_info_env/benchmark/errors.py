"""The benchmark's exceptions, under the package's `UavInfoError` (both are ``ValueError`` too).

- `SuiteError` — a suite file that is not valid: names the file, the entry and the field.
- `BoardError` — a leaderboard JSON that cannot be read or merged, or two policies under one
  row name: names the file (or the row) and what is wrong.
- `PolicyError` — a ``--policy`` that cannot be opened: names it and says why.
"""

from __future__ import annotations

from .._core import ParameterError
from ..suite import SuiteError

__all__ = ["BoardError", "PolicyError", "SuiteError"]


class BoardError(ParameterError):
    """A leaderboard JSON that is malformed, of another suite, or in conflict with a new row."""


class PolicyError(ParameterError):
    """A policy specification that names no built-in, importable object or readable checkpoint."""
