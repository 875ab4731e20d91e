"""Every committed training and compute-axis config parses and passes its script's checks: a
config that names an option the script no longer has, or a value out of range, fails here
instead of an hour into a reproduction."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest
import tomllib

from baselines import imitate, ppo

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ROOT / "baselines" / "configs"
# The fine-tune ablation's arms start from a warm-up of this committed checkpoint, given on the
# command line (``--init-from``) as their headers show; it has the same env options.
ARMS_START = ROOT / "results" / "checkpoints" / "dagger_velocity_entity_r4_s2.zip"
SCRIPTS = {"baselines.imitate": imitate, "baselines.ppo": ppo}


def script_of(config: Path) -> str | None:
    """The script a config's header runs (``python -m baselines.X``), or None."""
    found = re.search(r"python -m (baselines\.\w+)", config.read_text())
    return found.group(1) if found else None


TRAINING = sorted(c for c in CONFIGS.rglob("*.toml") if script_of(c) in SCRIPTS)


def test_the_training_configs_are_found():
    assert len(TRAINING) >= 10, [c.name for c in TRAINING]


@pytest.mark.parametrize("config", TRAINING, ids=[str(c.relative_to(CONFIGS).with_suffix("")) for c in TRAINING])
def test_a_committed_config_parses_and_is_applied(config, tmp_path):
    argv = ["--config", str(config), "--out", str(tmp_path / "out")]
    if "--init-from" in config.read_text().split("\nscenario", 1)[0]:
        argv += ["--init-from", str(ARMS_START)]
    args = SCRIPTS[script_of(config)].parse_args(argv)
    options = {k: v for k, v in tomllib.loads(config.read_text()).items() if k not in ("parts", "out")}
    assert options
    for name, value in options.items():
        read = getattr(args, name)
        if isinstance(read, Path):  # resolved: the config's path is its tail
            assert read.parts[-len(Path(value).parts) :] == Path(value).parts, name
        else:
            assert read == (pytest.approx(value) if isinstance(value, float) else value), name


def test_a_config_with_an_unknown_option_is_refused(tmp_path, capsys):
    config = tmp_path / "bad.toml"
    config.write_text((CONFIGS / "imitate_entity.toml").read_text().replace("policy =", "polcy =", 1))
    with pytest.raises(SystemExit) as exit_:
        imitate.parse_args(["--config", str(config), "--out", str(tmp_path / "out")])
    assert exit_.value.code == 2 and "polcy" in capsys.readouterr().err


COMPUTE_AXIS = sorted(CONFIGS.glob("lookahead_compute*.toml"))


@pytest.mark.parametrize("config", COMPUTE_AXIS, ids=[c.stem for c in COMPUTE_AXIS])
def test_a_compute_axis_config_reads(config):
    from baselines import lookahead_compute

    entries, settings = lookahead_compute.read_settings(argparse.ArgumentParser(), config, None)
    table = tomllib.loads(config.read_text())
    assert [e["name"] for e in entries] == table["entries"]
    assert all(len(e["seeds"]) == table["seeds_per_entry"] for e in entries)
    assert set(settings) == {lookahead_compute.BASE, *table["settings"]}
