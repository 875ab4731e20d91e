"""The wheel of ``make wheel``: abi3 (CPython >= 3.10) with a manylinux tag (a policy maturin
checked the extension against), the uav_info_env
package, the compiled module and its metadata and nothing else; it installs into a clean
virtualenv whose PATH has no Rust and runs the README's quickstart there. A source install
without Rust fails at once, saying what to install."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel() -> Path:
    if shutil.which("cargo") is None:
        pytest.fail("make wheel needs cargo (make test runs on a machine with Rust)")
    subprocess.run(["make", "--no-print-directory", "-s", "wheel"], cwd=ROOT, check=True, capture_output=True)
    (path,) = (ROOT / "dist").glob("uav_info_env-*.whl")
    return path


@pytest.fixture(scope="module")
def wheel_names(wheel: Path) -> list[str]:
    with zipfile.ZipFile(wheel) as archive:
        return archive.namelist()


def no_rust_path() -> str:
    """PATH without the folders that hold cargo or rustc."""
    folders = os.environ.get("PATH", "").split(os.pathsep)
    kept = [f for f in folders if not any(Path(f, tool).exists() for tool in ("cargo", "rustc"))]
    path = os.pathsep.join(kept)
    assert shutil.which("cargo", path=path) is None and shutil.which("rustc", path=path) is None
    return path


def test_wheel_is_abi3_with_a_manylinux_tag(wheel: Path, wheel_names: list[str]) -> None:
    assert re.fullmatch(r"uav_info_env-0\.1\.0-cp310-abi3-manylinux_2_\d+_x86_64\.whl", wheel.name), wheel.name
    with zipfile.ZipFile(wheel) as archive:
        tags = re.findall(r"^Tag: (.*)$", archive.read("uav_info_env-0.1.0.dist-info/WHEEL").decode(), re.M)
    assert tags == [wheel.name.split("-", 2)[2].removesuffix(".whl")]
    # The stable-ABI module name: no interpreter tag in it.
    assert "uav_info_env/_core.abi3.so" in wheel_names


def test_wheel_contains_only_the_package_and_metadata(wheel_names):
    tops = {name.split("/")[0] for name in wheel_names}
    assert tops == {"uav_info_env", "uav_info_env-0.1.0.dist-info"}, tops


def test_wheel_ships_the_compiled_module_and_typing(wheel_names):
    assert any(n.startswith("uav_info_env/_core.") and n.endswith(".so") for n in wheel_names)
    assert "uav_info_env/_core.pyi" in wheel_names
    assert "uav_info_env/py.typed" in wheel_names
    assert "uav_info_env/__init__.py" in wheel_names
    assert not any("__pycache__" in n for n in wheel_names)


def readme_quickstart() -> str:
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Quickstart", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_wheel_installs_and_runs_the_quickstart_without_rust(wheel: Path, tmp_path: Path) -> None:
    env = {**os.environ, "PATH": no_rust_path()}
    env.pop("VIRTUAL_ENV", None)
    subprocess.run([sys.executable, "-m", "venv", str(tmp_path / "venv")], check=True, env=env)
    python = str(tmp_path / "venv" / "bin" / "python")
    subprocess.run([python, "-m", "pip", "install", "--quiet", str(wheel)], check=True, env=env, cwd=tmp_path)
    # From an empty folder, so that the checkout's uav_info_env/ is not the one imported.
    run = subprocess.run(
        [python, "-c", "import uav_info_env; print(uav_info_env.__file__)\n" + readme_quickstart()],
        check=True, env=env, cwd=tmp_path, capture_output=True, text=True,
    )  # fmt: skip
    installed, summary = run.stdout.splitlines()[:2]
    assert installed.startswith(str(tmp_path / "venv"))
    assert re.fullmatch(r"\d+ steps, \d+\.\d\d bits removed, \d+ collisions, return -?\d+\.\d\d", summary), summary


def test_a_source_install_without_rust_fails_at_once_saying_what_to_install(tmp_path: Path) -> None:
    env = {**os.environ, "PATH": no_rust_path()}
    run = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-w", str(tmp_path), str(ROOT)],
        env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert run.returncode != 0
    out = run.stdout + run.stderr
    assert "needs a Rust toolchain" in out and "prebuilt wheel" in out, out[-2000:]
    assert not list(tmp_path.glob("*.whl"))
