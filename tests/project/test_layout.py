"""The package layout: modules live at their subpackage paths only (the old flat paths are
gone); subpackages keep to their layering."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

import uav_info_env

PACKAGE = Path(uav_info_env.__file__).parent


@pytest.mark.parametrize("old", ["parallel", "vector", "sb3", "nets", "batch_apf", "baseline_policies"])
def test_old_flat_module_paths_are_gone(old):
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module(f"uav_info_env.{old}")


def test_unknown_submodule_still_fails():
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("uav_info_env.no_such_module")


def _imported_subpackages(path: Path) -> set[str]:
    """The package's subpackages that a module imports (relative or absolute)."""
    tree = ast.parse(path.read_text())
    here = path.relative_to(PACKAGE).parts[:-1]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = list(here[: len(here) - node.level + 1])
                parts = base + (node.module.split(".") if node.module else [])
            elif node.module and node.module.startswith("uav_info_env"):
                parts = node.module.split(".")[1:]
            else:
                continue
            if parts:
                found.add(parts[0])
            else:
                found.update(alias.name for alias in node.names)
    return found


# What each subpackage may import of the others (its __init__.py says so too).
ALLOWED = {
    "policies": {"policies", "_core", "errors", "deprecation", "agents"},
    "render": {"render", "_core", "errors", "deprecation", "agents", "layout", "optional"},
    "envs": {
        "envs",
        "_core",
        "errors",
        "deprecation",
        "agents",
        "layout",
        "scenario",
        "render",
        "policies",
        "optional",
    },
    "train": {
        "train",
        "_core",
        "errors",
        "deprecation",
        "agents",
        "layout",
        "scenario",
        "suite",
        "envs",
        "render",
        "policies",
        "optional",
    },
    "benchmark": {
        "benchmark",
        "_core",
        "errors",
        "deprecation",
        "agents",
        "layout",
        "scenario",
        "suite",
        "envs",
        "render",
        "policies",
        "optional",
        "train",
        "cli",
    },
}


@pytest.mark.parametrize("subpackage", sorted(ALLOWED))
def test_subpackages_import_only_the_layers_below(subpackage):
    for path in sorted((PACKAGE / subpackage).glob("*.py")):
        extra = _imported_subpackages(path) - ALLOWED[subpackage]
        assert not extra, f"{path.name} imports {extra}"


def test_no_package_file_is_long_without_a_reason():
    for path in PACKAGE.rglob("*.py"):
        lines = path.read_text().count("\n")
        assert lines <= 500, f"{path.relative_to(PACKAGE)} has {lines} lines"
