"""The crash-proof runner of the fuzz suite (tests/engine/test_fuzz.py).

Each case runs in a worker subprocess (spawned, so nothing of the test process leaks into it)
and comes back classified:

- ``ok``: the call returned and its outputs passed the case's checks (finite, inside their
  spaces, state unchanged after an error);
- ``error``: it raised a documented exception (:data:`DOCUMENTED`);
- ``panic``: a ``pyo3_runtime.PanicException`` or any other ``BaseException``;
- ``violation``: the case's own check failed (NaN output, state changed by a failed call...);
- ``crash``: the worker died (SIGSEGV, SIGABRT, out of memory), found by the closed pipe;
- ``hang``: no answer within the case's timeout (the worker is killed and replaced).

Counts per category and outcome are kept in :data:`COUNTS` and printed at the end of the pytest
session (tests/conftest.py).
"""

from __future__ import annotations

import collections
import multiprocessing
import os
import traceback
from typing import Any

COUNTS: dict[str, collections.Counter] = collections.defaultdict(collections.Counter)
FAILURE_OUTCOMES = ("panic", "violation", "crash", "hang")

#: CI runs a few hundred inputs per category; ``UAV_FUZZ_LONG=1`` runs many more.
LONG = os.environ.get("UAV_FUZZ_LONG", "") not in ("", "0")


def documented():
    from uav_info_env import UavInfoError

    # OverflowError: Python's own error for an int beyond a C integer (an index of 2**70).
    return (UavInfoError, ValueError, TypeError, OverflowError)


def _serve(conn) -> None:
    import fuzz_cases  # noqa: PLC0415 - imported in the worker only

    allowed = documented()
    while True:
        try:
            name, args = conn.recv()
        except EOFError:
            return
        try:
            detail = getattr(fuzz_cases, name)(*args)
            reply = ("ok", repr(detail)[:300])
        except fuzz_cases.Violation as err:
            reply = ("violation", str(err)[:2000])
        except allowed as err:
            if type(err).__name__ == "PanicException":
                reply = ("panic", f"{err!r}")
            else:
                reply = ("error", f"{type(err).__name__}: {err}"[:500])
        except BaseException as err:  # noqa: BLE001 - PanicException derives from BaseException
            reply = ("panic", f"{type(err).__name__}: {err}\n{traceback.format_exc()[-1500:]}")
        conn.send(reply)


class Worker:
    """A subprocess that runs cases one at a time and is replaced when it crashes or hangs."""

    def __init__(self) -> None:
        self._context = multiprocessing.get_context("spawn")
        self._start()

    def _start(self) -> None:
        self._conn, child = self._context.Pipe()
        tests = os.path.dirname(os.path.abspath(__file__))
        env_path = os.environ.get("PYTHONPATH", "")
        os.environ["PYTHONPATH"] = tests + (os.pathsep + env_path if env_path else "")
        try:
            self._process = self._context.Process(target=_serve, args=(child,), daemon=True)
            self._process.start()
        finally:
            os.environ["PYTHONPATH"] = env_path
        child.close()

    def run(self, category: str, name: str, args: tuple, timeout: float = 20.0) -> tuple[str, str]:
        """Runs ``fuzz_cases.<name>(*args)``; returns (outcome, detail) and counts it."""
        try:
            self._conn.send((name, args))
            if self._conn.poll(timeout):
                outcome, detail = self._conn.recv()
            else:
                self._process.kill()
                self._process.join()
                self._start()
                outcome, detail = "hang", f"no answer in {timeout} s"
        except (EOFError, BrokenPipeError, ConnectionResetError):
            self._process.join()
            code = self._process.exitcode
            self._start()
            outcome, detail = "crash", f"worker died with exit code {code}"
        COUNTS[category][outcome] += 1
        return outcome, detail

    def close(self) -> None:
        self._conn.close()
        self._process.join(timeout=5)
        if self._process.is_alive():
            self._process.kill()


def check(worker: Worker, category: str, name: str, *args: Any, timeout: float = 20.0) -> str:
    """Runs a case and fails the test on a panic, crash, hang or violation."""
    outcome, detail = worker.run(category, name, args, timeout)
    assert outcome not in FAILURE_OUTCOMES, f"{category}/{name}{args!r:.600}: {outcome}: {detail}"
    return outcome
