"""Optional dependencies: imported when a feature needs them, with an error naming the extra."""

from __future__ import annotations

import importlib
from types import ModuleType

# The pyproject extra that installs each optional module.
EXTRA_OF = {
    "matplotlib": "plot",
    "plotly": "plot",
    "imageio_ffmpeg": "plot",
    "selenium": "test",
}


def require(module: str, feature: str) -> ModuleType:
    """Imports ``module`` for ``feature``; raises an ``ImportError`` that says which extra to
    install (``pip install uav_info_env[plot]``) when it is missing."""
    try:
        return importlib.import_module(module)
    except ImportError as error:
        extra = EXTRA_OF[module.split(".")[0]]
        raise ImportError(
            f"{feature} needs {module.split('.')[0]}, which is not installed: pip install uav_info_env[{extra}]"
        ) from error
