"""Imports a script of baselines/ (not a package) as a module, for the tests."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

BASELINES = Path(__file__).resolve().parents[1] / "baselines"


def load_baseline(name: str) -> ModuleType:
    """``baselines/<name>.py`` as a fresh module."""
    spec = importlib.util.spec_from_file_location(f"baseline_{name}", BASELINES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
