"""mypy on the package (clean, with the stubs of the compiled module, ``_core.pyi``), and the
stubs reject what the engine refuses at run time: a str where numbers go."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mypy")

ROOT = Path(__file__).resolve().parents[2]


def mypy(*args: str, cache: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--cache-dir", str(cache), *args],
        cwd=ROOT, capture_output=True, text=True,
    )  # fmt: skip


@pytest.fixture(scope="module")
def cache(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("mypy_cache")


@pytest.mark.slow
def test_the_package_type_checks(cache: Path) -> None:
    run = mypy("-p", "uav_info_env", cache=cache)
    assert run.returncode == 0, run.stdout
    assert run.stdout.startswith("Success: no issues found")


@pytest.mark.slow
def test_the_stubs_reject_wrong_argument_types(cache: Path, tmp_path: Path) -> None:
    user = tmp_path / "user.py"
    user.write_text(
        "import numpy as np\n"
        "import uav_info_env as uie\n"
        "world = uie.World(uie.load_scenario('paper_single'))\n"
        "world.step(np.zeros((1, 4)))\n"
        "world.step([[0.0, 0.0, 0.0, 1.0]])\n"
        "world.step('nope')\n"  # line 6
        "world.reset('0')\n"  # line 7
        "uie.BatchWorld(uie.load_scenario('paper_single'), 2, autoreset_mode='sometimes')\n"  # line 8
    )
    run = mypy(str(user), cache=cache)
    errors = {int(line.split(":")[1]) for line in run.stdout.splitlines() if ": error:" in line}
    assert errors == {6, 7, 8}, run.stdout
    # The run-time checks agree on what is wrong.
    import uav_info_env as uie

    world = uie.World(uie.load_scenario("paper_single"))
    world.reset(0)
    with pytest.raises(uie.ActionError):
        world.step("nope")  # type: ignore[arg-type]


def test_both_vector_envs_step_to_one_named_type(cache: Path, tmp_path: Path) -> None:
    user = tmp_path / "vector_user.py"
    user.write_text(
        "import numpy as np\n"
        "from uav_info_env.envs.vector import UavBatchEnv, UavVectorEnv, VectorStepResult\n"
        "def play(batch: UavBatchEnv, single: UavVectorEnv, a: np.ndarray) -> None:\n"
        "    both: list[VectorStepResult] = [batch.step(a), single.step(a)]\n"
        "    _, rewards, terminated, _, info = both[1]\n"
        "    reveal_type(rewards)\n"  # line 6
        "    reveal_type(terminated)\n"  # line 7
        "    wrong: int = batch.step(a)\n"  # line 8
    )
    run = mypy(str(user), cache=cache)
    lines = {int(line.split(":")[1]): line for line in run.stdout.splitlines() if line.startswith(str(user))}
    assert "numpy.float64" in lines[6] and "numpy.bool" in lines[7], run.stdout
    # The only error is the deliberate one: both steps fit the one named type.
    assert [n for n, line in lines.items() if ": error:" in line] == [8], run.stdout
