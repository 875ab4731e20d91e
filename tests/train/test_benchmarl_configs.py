"""The BenchMARL command line's task configs the package ships (``uav_info_env/train/
benchmarl_conf/task/uav_info/``): one per suite-v2 entry with the entry's step limit, and the
Hydra plugin in a ``hydra_plugins`` namespace package (no ``__init__.py``, so that other
distributions' plugins are found too). BenchMARL's own run of them is in tests/benchmarl_venv/
(its virtualenv, from the installed wheel)."""

from __future__ import annotations

from pathlib import Path

import pytest

from uav_info_env.suite import load_suite

yaml = pytest.importorskip("yaml")

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "uav_info_env" / "train" / "benchmarl_conf" / "task" / "uav_info"


def test_every_suite_v2_entry_has_a_task_config_with_its_step_limit() -> None:
    entries = {e["name"]: e for e in load_suite("v2")["entries"]}
    configs = {path.stem: yaml.safe_load(path.read_text()) for path in CONFIGS.glob("*.yaml")}
    assert sorted(configs) == sorted(entries)
    for name, config in configs.items():
        assert config == {
            "suite": "v2", "entry": name, "max_steps": entries[name]["max_steps"], "dynamics": None, "action_kind": None,
        }, name  # fmt: skip


def test_the_hydra_plugin_is_in_a_namespace_package() -> None:
    assert not (ROOT / "hydra_plugins" / "__init__.py").exists()
    plugin = ROOT / "hydra_plugins" / "uav_info_env_searchpath" / "uav_info_env_searchpath.py"
    assert "class UavInfoEnvSearchPathPlugin(SearchPathPlugin)" in plugin.read_text()
