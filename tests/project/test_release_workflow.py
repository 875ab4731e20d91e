"""The release workflow's structure (it cannot run here; actionlint and the workflow schema check
its syntax where they are installed): every platform's abi3 wheel and the sdist are built, every
wheel is installed and run without Rust before anything is published, publishing is trusted
(OIDC, no stored secret), and the manual run goes to the index's test instance only."""

from __future__ import annotations

from pathlib import Path

import pytest

yaml = pytest.importorskip("yaml")

ROOT = Path(__file__).resolve().parents[2]
WORKFLOW = yaml.safe_load((ROOT / ".github" / "workflows" / "release.yml").read_text())
JOBS = WORKFLOW["jobs"]
TEXT = (ROOT / ".github" / "workflows" / "release.yml").read_text()


def needs(job: str) -> set[str]:
    """Every job that ``job`` waits for, directly or not."""
    direct = JOBS[job].get("needs", [])
    direct = [direct] if isinstance(direct, str) else direct
    return set(direct).union(*(needs(d) for d in direct)) if direct else set()


def test_triggers_are_a_version_tag_and_a_manual_run() -> None:
    triggers = WORKFLOW.get("on", WORKFLOW.get(True))  # YAML 1.1 reads a bare `on` as true
    assert triggers["push"]["tags"] == ["v*"] and "workflow_dispatch" in triggers


def test_linux_wheels_are_manylinux_2_17_for_both_architectures() -> None:
    linux = JOBS["linux"]
    assert {entry["target"] for entry in linux["strategy"]["matrix"]["include"]} == {"x86_64", "aarch64"}
    (build,) = [s for s in linux["steps"] if s.get("uses", "").startswith("PyO3/maturin-action")]
    assert build["with"]["manylinux"] == "2_17" and "--compatibility manylinux_2_17" in build["with"]["args"]


def test_every_wheel_is_tested_without_rust_on_two_pythons() -> None:
    matrix = JOBS["test-wheels"]["strategy"]["matrix"]
    artifacts = {entry["artifact"] for entry in matrix["include"]}
    built = {
        "wheels-linux-x86_64",
        "wheels-linux-aarch64",
        "wheels-macos-x86_64",
        "wheels-macos-aarch64",
        "wheels-windows-x64",
    }
    assert artifacts == built and set(matrix["python"]) == {"3.10", "3.13"}
    script = "\n".join(s.get("run", "") for s in JOBS["test-wheels"]["steps"])
    assert "command -v cargo" in script and "wheel_smoke.py" in script
    assert (ROOT / ".github" / "wheel_smoke.py").exists()


@pytest.mark.parametrize("job", ["publish", "publish-test"])
def test_publishing_is_trusted_and_follows_the_tests(job: str) -> None:
    spec = JOBS[job]
    assert spec["permissions"] == {"id-token": "write"}
    assert {"test-wheels", "sdist", "linux", "macos", "windows"} <= needs(job)
    (upload,) = [s for s in spec["steps"] if s.get("uses", "").startswith("pypa/gh-action-pypi-publish")]
    assert not {"password", "user"} & set(upload.get("with", {}))
    assert "secrets." not in TEXT  # no stored token anywhere


def test_the_tag_publishes_and_the_manual_run_goes_to_the_test_instance() -> None:
    assert "refs/tags/v" in JOBS["publish"]["if"] and JOBS["publish"]["environment"]["name"] == "pypi"
    test = JOBS["publish-test"]
    assert test["if"] == "github.event_name == 'workflow_dispatch'" and test["environment"]["name"] == "testpypi"
    (upload,) = [s for s in test["steps"] if s.get("uses", "").startswith("pypa/gh-action-pypi-publish")]
    assert upload["with"]["repository-url"]  # the test instance, never the default index
    assert WORKFLOW["permissions"] == {"contents": "read"}
