"""The package's PEP 517 build backend: maturin's, once it has checked that Rust is installed.

Built from source without ``cargo`` on PATH, maturin would download a Rust toolchain of its own
(about 1 GB) while pip shows only "Building wheel ... still running". This backend stops at once
instead, with one line saying what to install. With ``cargo`` on PATH every hook is maturin's.

The module is named ``maturin`` because maturin's command line warns about any other
``build-backend``; it loads the installed maturin package (the build requirement) from the rest
of ``sys.path`` and wraps its hooks.
"""

from __future__ import annotations

import functools
import importlib.machinery
import importlib.util
import os
import shutil
import sys
from collections.abc import Callable
from typing import Any

NO_RUST = (
    "uav_info_env: building from source needs a Rust toolchain (cargo not on PATH): install one "
    "(rustup, or e.g. `apt install cargo`) or install a prebuilt wheel: `pip install --only-binary "
    ":all: uav_info_env`."
)


def _installed_maturin() -> Any:
    here = os.path.dirname(os.path.abspath(__file__))
    path = [p for p in sys.path if os.path.abspath(p or os.curdir) != here]
    spec = importlib.machinery.PathFinder.find_spec("maturin", path)
    if spec is None or spec.loader is None:
        sys.stderr.write("uav_info_env: the build requirement maturin is not installed\n")
        raise SystemExit(1)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_maturin = _installed_maturin()


def _needs_rust(hook: Callable[..., Any]) -> Callable[..., Any]:
    @functools.wraps(hook)
    def checked(*args: Any, **kwargs: Any) -> Any:
        if shutil.which("cargo") is None:
            # One line and no traceback: pip shows a hook's output as the error's first lines.
            sys.stderr.write(NO_RUST + "\n")
            sys.stderr.flush()
            raise SystemExit(1)
        return hook(*args, **kwargs)

    return checked


build_sdist = _maturin.build_sdist
get_requires_for_build_sdist = _maturin.get_requires_for_build_sdist
get_requires_for_build_wheel = _needs_rust(_maturin.get_requires_for_build_wheel)
get_requires_for_build_editable = _needs_rust(_maturin.get_requires_for_build_editable)
prepare_metadata_for_build_wheel = _needs_rust(_maturin.prepare_metadata_for_build_wheel)
build_wheel = _needs_rust(_maturin.build_wheel)
build_editable = _needs_rust(_maturin.build_editable)

__all__ = [
    "build_editable",
    "build_sdist",
    "build_wheel",
    "get_requires_for_build_editable",
    "get_requires_for_build_sdist",
    "get_requires_for_build_wheel",
    "prepare_metadata_for_build_wheel",
]
