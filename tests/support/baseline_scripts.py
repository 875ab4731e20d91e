"""Imports a training script of the ``baselines`` package as a fresh module, for the tests."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[2]
BASELINES = ROOT / "baselines"


def load_baseline(name: str) -> ModuleType:
    """``baselines/<name>.py`` as a fresh module of the ``baselines`` package (its module-level
    state is its own; its imports of sibling scripts are the package's)."""
    # The training scripts are the package `baselines` of the checkout (run as python -m
    # baselines.<script> from its root): the root on the import path, only for these tests (not
    # pytest-wide, so that tests/benchmarl_venv/ imports the installed wheel, not the checkout).
    if str(ROOT) not in sys.path:
        sys.path.append(str(ROOT))
    import baselines  # noqa: F401 (the parent package, for the script's own imports)

    spec = importlib.util.spec_from_file_location(f"baselines._test_{name}", BASELINES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses and pickling look the module up by name
    spec.loader.exec_module(module)
    return module
