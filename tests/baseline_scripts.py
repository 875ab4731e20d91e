"""Imports a script of baselines/ (not a package) as a module, for the tests."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

BASELINES = Path(__file__).resolve().parents[1] / "baselines"


def load_baseline(name: str) -> ModuleType:
    """``baselines/<name>.py`` as a fresh module, its folder on ``sys.path`` for its sibling
    imports, as when it runs as a script."""
    if str(BASELINES) not in sys.path:
        sys.path.insert(0, str(BASELINES))
    spec = importlib.util.spec_from_file_location(f"baseline_{name}", BASELINES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
