"""Every exception the package raises derives from ``UavInfoError`` (the engine's classes and the
Python-side subclasses), read from the source: a ``raise`` of a bare builtin exception is refused
unless it is one of the few caught inside the package and re-raised as its own class (listed
here with the reason). And the Python-side classes behave as documented: a wrong kind of
argument is a ``ParameterTypeError``, also a ``TypeError``."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import uav_info_env as uie

PACKAGE = Path(uie.__file__).parent
# What bad input or misuse raises in Python: the package raises its own subclasses instead. (The
# protocols' exceptions stay as Python has them: AttributeError from a module's __getattr__,
# ImportError for a missing optional package, a re-raised KeyboardInterrupt.)
INPUT_EXCEPTIONS = {"ValueError", "TypeError", "RuntimeError", "KeyError", "IndexError", "OverflowError", "Exception"}

# (file, function): why a builtin exception is right there.
INTERNAL = {
    ("benchmark/board.py", "_refuse_constant"): "json.loads' hook; the loader re-raises it as BoardError",
    ("render/episode_recording.py", "_read_array"): "caught below and re-raised as RecordingError",
    ("layout.py", "__getitem__"): "the mapping protocol: a missing field is a KeyError",
    (
        "render/headless_chromium.py",
        "chromium",
    ): "a missing system browser (install hint), as a missing package is an ImportError",
}


def bare_raises(path: Path) -> list[tuple[str, str, int]]:
    """(function, exception, line) of every ``raise <builtin exception>(...)`` in ``path``."""
    found = []

    def visit(node: ast.AST, function: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                visit(child, child.name)
                continue
            if isinstance(child, ast.Raise) and child.exc is not None:
                exc = child.exc.func if isinstance(child.exc, ast.Call) else child.exc
                if isinstance(exc, ast.Name) and exc.id in INPUT_EXCEPTIONS:
                    found.append((function, exc.id, child.lineno))
            visit(child, function)

    visit(ast.parse(path.read_text(), filename=str(path)), "<module>")
    return found


@pytest.mark.slow
def test_the_package_raises_only_its_own_exceptions():
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        relative = path.relative_to(PACKAGE).as_posix()
        for function, exc, line in bare_raises(path):
            if (relative, function) not in INTERNAL:
                offenders.append(f"{relative}:{line} ({function}) raises {exc}")
    assert not offenders, "raise a UavInfoError subclass instead:\n" + "\n".join(offenders)


def test_the_internal_list_names_only_raises_that_exist():
    for relative, function in INTERNAL:
        assert any(f == function for f, _, _ in bare_raises(PACKAGE / relative)), (relative, function)


def test_a_wrong_kind_of_argument_is_a_parameter_type_error(tmp_path):
    with pytest.raises(uie.ParameterTypeError, match="env: expected a uav_info_env ParallelEnv") as caught:
        uie.record_episode("not an env", None, tmp_path / "episode.npz")
    assert isinstance(caught.value, TypeError) and isinstance(caught.value, uie.UavInfoError)
    assert isinstance(caught.value, uie.ParameterError)


def test_python_side_errors_derive_from_the_engines(tmp_path):
    from uav_info_env.benchmark.errors import BoardError, PolicyError
    from uav_info_env.train.checkpoint_env import IncompatibleCheckpointError

    for cls in (uie.RecordingError, IncompatibleCheckpointError, BoardError, PolicyError, uie.ParameterTypeError):
        assert issubclass(cls, uie.UavInfoError), cls
    env = uie.parallel_env("paper_wall", dynamics="kinematic")
    with pytest.raises(uie.ParameterError, match="path: expected a name ending in"):
        uie.record_episode(env, uie.APFPolicy(env), tmp_path / "episode.txt")
    assert not list(tmp_path.iterdir())
