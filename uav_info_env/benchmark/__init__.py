"""The benchmark: suites as package data, policies opened through one protocol, play, statistics,
report, plots and the command line (``python -m uav_info_env.benchmark``).

    from uav_info_env import benchmark

    board = benchmark.evaluate("mypolicy:Policy", suite="v2", entries=["paper_heterogeneous"], seeds="0-3")
    print(board.markdown())
    board.write("out/mine")                                   # Markdown, JSON, CSV, LaTeX, marl-eval, plots
    board.merge_into("results/leaderboard/leaderboard.json").write("out/merged")

Modules (the suites are loaded and validated by ``uav_info_env.suite``, beside scenario loading):
``policy`` (the policy protocol), ``specs`` (what a ``--policy`` names) and
``adapters`` (SB3, torch, TorchRL, BenchMARL, RLlib), ``play`` (lockstep play, local processes,
Ray), ``metrics`` (one episode's scores), ``stats`` (intervals, IQM, probability of improvement),
``bound`` (the upper bound by proof, with ``bound_geometry``, ``bound_information`` and
``bound_tour``), ``headroom`` (the share of the gap to a ceiling row each row closes),
``board`` (rows, cached statistics, merging, the JSON), ``report`` (Markdown, CSV, LaTeX,
marl-eval), ``plots``, ``output`` (atomic writes), ``cli``.
The statistics need the ``stats`` extra; ``--help`` does not.
"""

from ..suite import DEFAULT_SUITE, load_suite, scenario_of, suite_names
from .board import BoardData, Row
from .errors import BoardError, PolicyError, SuiteError
from .evaluate import evaluate, merge, open_policies
from .output import Board
from .policy import BUILTIN_POLICIES, DEFAULT_POLICIES, BoardPolicy
from .specs import open_policy

__all__ = [
    "BUILTIN_POLICIES",
    "DEFAULT_POLICIES",
    "DEFAULT_SUITE",
    "Board",
    "BoardData",
    "BoardError",
    "BoardPolicy",
    "PolicyError",
    "Row",
    "SuiteError",
    "evaluate",
    "load_suite",
    "merge",
    "open_policies",
    "open_policy",
    "scenario_of",
    "suite_names",
]
