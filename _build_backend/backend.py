"""The package's PEP 517 build backend: maturin's, once it has checked that Rust is installed.

Built from source without ``cargo`` on PATH, maturin would download a Rust toolchain of its own
(about 1 GB) while pip shows only "Building wheel ... still running". This backend stops at once
instead, saying what to install. With ``cargo`` on PATH every hook is maturin's.
"""

from __future__ import annotations

import functools
import shutil
from typing import Any, Callable

import maturin
from maturin import build_sdist, get_requires_for_build_sdist

NO_RUST = (
    "uav_info_env: building from source needs a Rust toolchain (cargo and rustc, Rust >= 1.85), "
    "and `cargo` is not on PATH. Install one (your system's package manager, e.g. "
    "`apt install cargo`, or rustup) and run pip again, or install a prebuilt wheel "
    "(built by `make wheel` on a machine with Rust, or a release's): "
    "`pip install uav_info_env-<version>-cp310-abi3-<platform>.whl`."
)


def _needs_rust(hook: Callable[..., Any]) -> Callable[..., Any]:
    @functools.wraps(hook)
    def checked(*args: Any, **kwargs: Any) -> Any:
        if shutil.which("cargo") is None:
            raise RuntimeError(NO_RUST)
        return hook(*args, **kwargs)

    return checked


get_requires_for_build_wheel = _needs_rust(maturin.get_requires_for_build_wheel)
get_requires_for_build_editable = _needs_rust(maturin.get_requires_for_build_editable)
prepare_metadata_for_build_wheel = _needs_rust(maturin.prepare_metadata_for_build_wheel)
build_wheel = _needs_rust(maturin.build_wheel)
build_editable = _needs_rust(maturin.build_editable)

__all__ = [
    "build_editable",
    "build_sdist",
    "build_wheel",
    "get_requires_for_build_editable",
    "get_requires_for_build_sdist",
    "get_requires_for_build_wheel",
    "prepare_metadata_for_build_wheel",
]
