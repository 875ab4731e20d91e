import os
import sys
import tempfile
from pathlib import Path

# The numpy reference implementations live beside the tests.
sys.path.insert(0, str(Path(__file__).parent))

# SB3's default logger (a model whose learn() runs without set_logger) makes an empty
# SB3-<time> folder in the system temp folder each time: point it at one folder, removed at the
# end of the session (subprocesses inherit it).
_SB3_LOGS = tempfile.TemporaryDirectory(prefix="uav_info_env-tests-sb3-")
os.environ["SB3_LOGDIR"] = _SB3_LOGS.name
# torch's compiler cache (torchinductor_<user> in the temp folder otherwise): the same folder.
os.environ.setdefault("TORCHINDUCTOR_CACHE_DIR", os.path.join(_SB3_LOGS.name, "torchinductor"))


def pytest_unconfigure(config):
    _SB3_LOGS.cleanup()


def pytest_terminal_summary(terminalreporter):
    """The fuzz suite's counts of inputs per category and outcome (issue 11)."""
    from fuzz_support import COUNTS, FAILURE_OUTCOMES

    if not COUNTS:
        return
    terminalreporter.section("fuzz inputs per category")
    totals = {outcome: 0 for outcome in ("ok", "error", *FAILURE_OUTCOMES)}
    for category, counts in sorted(COUNTS.items()):
        for outcome in totals:
            totals[outcome] += counts[outcome]
        cells = ", ".join(f"{counts[o]} {o}" for o in totals if counts[o] or o in FAILURE_OUTCOMES)
        terminalreporter.write_line(f"{category:28s} {sum(counts.values()):6d} inputs: {cells}")
    cells = ", ".join(f"{n} {o}" for o, n in totals.items())
    terminalreporter.write_line(f"{'total':28s} {sum(totals.values()):6d} inputs: {cells}")
