import os
import sys
import tempfile
from pathlib import Path

import pytest

# The tests' helpers (numpy references, the browser, the fuzz cases, script loading) and their
# data live in tests/support/, importable by name from every test folder.
sys.path.insert(0, str(Path(__file__).parent / "support"))

# SB3's default logger (a model whose learn() runs without set_logger) makes an empty
# SB3-<time> folder in the system temp folder each time: point it at one folder, removed at the
# end of the session (subprocesses inherit it).
_SB3_LOGS = tempfile.TemporaryDirectory(prefix="uav_info_env-tests-sb3-")
os.environ["SB3_LOGDIR"] = _SB3_LOGS.name
# torch's compiler cache (torchinductor_<user> in the temp folder otherwise): the same folder.
os.environ.setdefault("TORCHINDUCTOR_CACHE_DIR", os.path.join(_SB3_LOGS.name, "torchinductor"))


@pytest.fixture(scope="session")
def ppo_checkpoint(tmp_path_factory) -> Path:
    """A tiny PPO checkpoint (MLP policy, 256 steps on paper_heterogeneous): the leaderboard tests'
    learned policy."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from uav_info_env.train.sb3 import UavSb3VecEnv

    env = UavSb3VecEnv("paper_heterogeneous", 2, seed=0, max_steps=100)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    path = tmp_path_factory.mktemp("ppo") / "tiny.zip"
    model.save(path)
    return path


def pytest_unconfigure(config):
    _SB3_LOGS.cleanup()


def browser_skip_note(terminalreporter) -> str | None:
    """One line when the browser tests (tests/render/test_browser.py) skipped: how many, and how to run
    them."""
    skipped = [r for r in terminalreporter.stats.get("skipped", []) if "test_browser.py" in r.nodeid]
    if not skipped:
        return None
    longrepr = skipped[0].longrepr
    reason = longrepr[2].removeprefix("Skipped: ") if isinstance(longrepr, tuple) else str(longrepr)
    return f"BROWSER TESTS SKIPPED ({len(skipped)}): {reason}; then run make test again"


def pytest_terminal_summary(terminalreporter):
    """A visible line when the browser tests skipped (also written to the file that
    $UAV_INFO_ENV_BROWSER_NOTE names, for `make test` to repeat at its end); the fuzz suite's
    counts of inputs per category and outcome."""
    note = browser_skip_note(terminalreporter)
    note_file = os.environ.get("UAV_INFO_ENV_BROWSER_NOTE")
    if note:
        terminalreporter.write_sep("!", note, yellow=True, bold=True)
    if note_file:
        if note:
            Path(note_file).write_text(note + "\n")
        else:
            Path(note_file).unlink(missing_ok=True)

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
