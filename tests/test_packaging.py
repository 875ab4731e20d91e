"""The wheel holds the uav_info_env package, the compiled module and its metadata: nothing else."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel_names(tmp_path_factory) -> list[str]:
    maturin = shutil.which("maturin", path=str(Path(sys.executable).parent))
    if maturin is None:
        pytest.fail("maturin is not installed in the test environment (make test installs it)")
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [maturin, "build", "--release", "--quiet", "--out", str(out)],
        cwd=ROOT,
        check=True,
        capture_output=True,
    )
    (wheel,) = out.glob("*.whl")
    with zipfile.ZipFile(wheel) as archive:
        return archive.namelist()


def test_wheel_contains_only_the_package_and_metadata(wheel_names):
    tops = {name.split("/")[0] for name in wheel_names}
    assert tops == {"uav_info_env", "uav_info_env-0.1.0.dist-info"}, tops


def test_wheel_ships_the_compiled_module_and_typing(wheel_names):
    assert any(n.startswith("uav_info_env/_core.") and n.endswith(".so") for n in wheel_names)
    assert "uav_info_env/_core.pyi" in wheel_names
    assert "uav_info_env/py.typed" in wheel_names
    assert "uav_info_env/__init__.py" in wheel_names
    assert not any("__pycache__" in n for n in wheel_names)
