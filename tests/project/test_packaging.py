"""The wheel of ``make wheel``: abi3 (CPython >= 3.10) tagged manylinux_2_17 (the policy maturin
checked the extension against, and the tag auditwheel finds it consistent with), the
uav_info_env package, the compiled module and its metadata and nothing else; it installs into a
clean virtualenv whose PATH has no Rust and runs the README's quickstart there. A source install
without Rust fails at once, with one line saying what to install."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:
    tomllib = pytest.importorskip("tomli")

ROOT = Path(__file__).resolve().parents[2]
# make wheel rewrites dist/: under pytest-xdist these tests run on one worker (make test's --dist loadgroup).
pytestmark = pytest.mark.xdist_group("wheel")

VERSION = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]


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


def test_the_versions_agree() -> None:
    cargo = tomllib.loads((ROOT / "Cargo.toml").read_text())["workspace"]["package"]["version"]
    citation = re.search(r"^version: (.*)$", (ROOT / "CITATION.cff").read_text(), re.M).group(1)
    changelog = re.search(r"^## (\d+\.\d+\.\d+)", (ROOT / "CHANGELOG.md").read_text(), re.M).group(1)
    card = re.search(r"^\| (\d+\.\d+\.\d+) \|", (ROOT / "docs" / "environments.md").read_text(), re.M).group(1)
    assert cargo == citation == changelog == card == VERSION


@pytest.mark.slow
def test_wheel_is_abi3_and_manylinux_2_17(wheel: Path, wheel_names: list[str]) -> None:
    # maturin writes the PEP 600 tag and its legacy alias (manylinux2014 = manylinux_2_17).
    name = re.escape(f"uav_info_env-{VERSION}-cp310-abi3-")
    assert re.fullmatch(name + r"(manylinux2014_x86_64\.)?manylinux_2_17_x86_64\.whl", wheel.name), wheel.name
    with zipfile.ZipFile(wheel) as archive:
        wheel_file = archive.read(f"uav_info_env-{VERSION}.dist-info/WHEEL").decode()
    tags = re.findall(r"^Tag: (.*)$", wheel_file, re.M)
    assert [f"cp310-abi3-{platform}" for platform in wheel.name.split("-")[-1].removesuffix(".whl").split(".")] == tags
    # The stable-ABI module name: no interpreter tag in it.
    assert "uav_info_env/_core.abi3.so" in wheel_names


@pytest.mark.slow
def test_wheel_contains_only_the_package_and_metadata(wheel_names):
    tops = {name.split("/")[0] for name in wheel_names}
    # hydra_plugins: the Hydra search-path plugin of BenchMARL's command line (a namespace
    # package: no __init__.py at its top).
    assert tops == {"uav_info_env", "hydra_plugins", f"uav_info_env-{VERSION}.dist-info"}, tops
    assert "hydra_plugins/__init__.py" not in wheel_names


def test_auditwheel_finds_the_wheel_consistent_with_manylinux_2_17(wheel: Path) -> None:
    auditwheel = ROOT / ".venv" / "bin" / "auditwheel"  # installed by make wheel
    report = subprocess.run([str(auditwheel), "show", str(wheel)], check=True, capture_output=True, text=True).stdout
    tag = re.search(r'consistent with the following platform tag:\s*"([^"]+)"', report)
    assert tag is not None and tag.group(1) == "manylinux_2_17_x86_64", report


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


@pytest.mark.slow
def test_the_wheel_installs_and_runs_the_quickstart_without_rust(wheel: Path, tmp_path: Path) -> None:
    env = {**os.environ, "PATH": no_rust_path()}
    env.pop("VIRTUAL_ENV", None)
    env.pop("PYTHONPATH", None)  # nothing of the checkout's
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
    # The release workflow's check of every wheel, here on this one.
    smoke = subprocess.run(
        [python, str(ROOT / ".github" / "wheel_smoke.py")], env=env, cwd=tmp_path, capture_output=True, text=True,
    )  # fmt: skip
    assert smoke.returncode == 0, smoke.stderr[-2000:]


def test_a_source_install_without_rust_fails_at_once_saying_what_to_install(tmp_path: Path) -> None:
    env = {**os.environ, "PATH": no_rust_path()}
    run = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-w", str(tmp_path), str(ROOT)],
        env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert run.returncode != 0
    out = run.stdout + run.stderr
    # pip shows the backend's output as "[N lines of output]" followed by those lines: one line.
    shown = re.search(r"\[(\d+) lines? of output\]\n\s*(.*)\n", out)
    assert shown is not None, out[-2000:]
    assert shown.group(1) == "1" and "needs a Rust toolchain" in shown.group(2), out[-2000:]
    assert "prebuilt wheel" in shown.group(2) and "Traceback" not in out, out[-2000:]
    assert not list(tmp_path.glob("*.whl"))


MYPOL = '''
import numpy as np


class Policy:
    """Hover: every UAV commands zero acceleration."""

    def __init__(self, env):
        pass

    def __call__(self, observations):
        return {agent: np.zeros(4, np.float32) for agent in observations}
'''


@pytest.mark.slow
def test_the_installed_benchmark_ranks_a_policy_from_outside_the_checkout(wheel: Path, tmp_path: Path) -> None:
    """The wheel with its stats extra, a policy module on PYTHONPATH in a folder of its own: the
    benchmark's command line writes the board with its row, and --help lists its options."""
    env = {**os.environ, "PATH": no_rust_path()}
    env.pop("VIRTUAL_ENV", None)
    subprocess.run([sys.executable, "-m", "venv", str(tmp_path / "venv")], check=True, env=env)
    python = str(tmp_path / "venv" / "bin" / "python")
    subprocess.run([python, "-m", "pip", "install", "--quiet", f"{wheel}[stats]"], check=True, env=env, cwd=tmp_path)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "mypol.py").write_text(MYPOL)
    env["PYTHONPATH"] = str(tmp_path / "mine")
    shown = subprocess.run([python, "-m", "uav_info_env.benchmark", "--help"], env=env, cwd=tmp_path,
                           capture_output=True, text=True)  # fmt: skip
    assert shown.returncode == 0 and all(o in shown.stdout for o in ("--policy", "--name", "--merge")), shown.stderr
    out = tmp_path / "board"
    run = subprocess.run(
        [python, "-m", "uav_info_env.benchmark", "--policy", "mypol:Policy", "--suite", "v2", "--entries",
         "paper_heterogeneous", "--seeds", "0-3", "--max-steps", "40", "--no-plots", "--no-progress", "--out", str(out)],
        env=env, cwd=tmp_path, capture_output=True, text=True,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    report = json.loads((out / "leaderboard.json").read_text())
    assert [e["seed"] for e in report["episodes"]["Policy"]] == [0, 1, 2, 3]
    assert "| Policy | 4 (1/16 entries) |" in (out / "LEADERBOARD.md").read_text()
