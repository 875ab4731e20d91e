"""The env a checkpoint was trained in: the training scripts' env-option flags reach every
scenario of the training distribution, the checkpoint records them, and the leaderboard plays
the checkpoint in that env (an old checkpoint, without the record, plays exactly as before)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from baseline_scripts import load_baseline  # noqa: E402
from test_imitate import tiny_config  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.benchmark import load_suite  # noqa: E402
from uav_info_env.benchmark.cli import main as benchmark_main  # noqa: E402
from uav_info_env.suite import layout_seed, scenario_of  # noqa: E402
from uav_info_env.train.checkpoint_env import (  # noqa: E402
    EnvOptions,
    IncompatibleCheckpointError,
    read_env_options,
)

ROOT = Path(__file__).resolve().parents[2]
OPTIONS = ["--action-kind", "tracked_velocity", "--budget-distance", "40", "--relative-scale", "150",
           "--uav-slots", "4", "--target-line-of-sight"]  # fmt: skip
RECORD = {"version": 1, "action_kind": "tracked_velocity", "budget_distance": 40.0, "relative_scale": 150.0,
          "uav_slots": 4, "target_line_of_sight": True}  # fmt: skip
TINY_IMITATION = [
    "--steps-per-round", "12", "--epochs", "1", "--batch-size", "64", "--eval-seeds", "0",
    "--validation-fraction", "0", "--entity-hidden", "8", "--max-steps", "60",
]  # fmt: skip


def uav_fields(scenario) -> list[tuple[str, str]]:
    return [(u["action"], u["command"]) for u in scenario.to_dict()["uavs"]]


def test_options_set_every_field_and_keep_the_rest() -> None:
    base = uie.load_scenario("paper_heterogeneous")
    applied = EnvOptions.from_record(RECORD).apply(base)
    spec = applied.to_dict()
    assert spec["budget"]["distance"] == 40.0
    assert spec["observation"]["relative_scale"] == 150.0 and spec["observation"]["uav_slots"] == 4
    assert spec["observation"]["target_line_of_sight"] is True
    assert [a for a, _ in uav_fields(applied)] == ["tracked_velocity"] * len(spec["uavs"])
    assert [c for _, c in uav_fields(applied)] == [c for _, c in uav_fields(base)]  # own command kinds kept
    # A command kind given sets that kind on every UAV; no option changes nothing.
    assert set(uav_fields(EnvOptions(action_kind="velocity").apply(base))) == {("command", "velocity")}
    assert EnvOptions().apply(base).to_dict() == base.to_dict()
    assert EnvOptions().record() == {"version": 1}


@pytest.mark.parametrize(
    ("flag", "value"),
    [("--budget-distance", "-1"), ("--budget-distance", "nan"), ("--relative-scale", "inf"),
     ("--relative-scale", "1e-9"), ("--uav-slots", "-1"), ("--uav-slots", "100000"), ("--target-slots", "0")],
)  # fmt: skip
@pytest.mark.parametrize("script", ["ppo", "imitate"])
def test_a_bad_env_option_is_refused_naming_its_flag(script: str, flag: str, value: str, capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        load_baseline(script).parse_args([flag, value])
    assert exit_info.value.code == 2 and flag in capsys.readouterr().err.strip().splitlines()[-1]


def test_a_malformed_record_is_refused() -> None:
    for record in ({"version": 2}, {"version": 1, "typo": 1}, {"version": 1, "uav_slots": 2.5}, [1], None,
                   {"version": 1, "budget_distance": -3.0}, {"version": 1, "action_kind": "teleport"},
                   {"version": 1, "target_line_of_sight": 1}):  # fmt: skip
        with pytest.raises(uie.ParameterError, match="uav_info_env_env"):
            EnvOptions.from_record(record)


@pytest.mark.parametrize("script", ["ppo", "imitate"])
def test_the_options_reach_every_part_of_the_training_distribution(tmp_path: Path, script: str) -> None:
    """Built-in and generated parts alike train with the head, budget, scale and slots."""
    ppo = load_baseline("ppo")
    argv = ["--config", str(tiny_config(tmp_path)), "--policy", "entity", *OPTIONS]
    args = ppo.parse_args(argv) if script == "ppo" else load_baseline("imitate").ppo_args(
        load_baseline("imitate").parse_args(argv))  # fmt: skip
    env = ppo.training_env(args)
    assert len(env.parts) == 2
    for part in env.parts:
        spec = part.env.scenario.to_dict()
        assert {u["action"] for u in spec["uavs"]} == {"tracked_velocity"}
        assert spec["budget"]["distance"] == 40.0
        assert (spec["observation"]["relative_scale"], spec["observation"]["uav_slots"]) == (150.0, 4)
        assert spec["observation"]["target_line_of_sight"] is True
    env.close()


def played_alone(checkpoint: Path, entry_name: str, seed: int, scenario, max_steps: int) -> dict:
    """One episode of the checkpoint on a suite entry, in the env built here by hand."""
    from uav_info_env.benchmark.play import run_episode
    from uav_info_env.train.sb3 import PPOPolicy

    entry = next(e for e in load_suite()["entries"] if e["name"] == entry_name)
    env = uie.parallel_env(scenario=scenario, max_steps=min(max_steps, entry["max_steps"]))
    return run_episode(env, PPOPolicy(env, checkpoint), seed, entry.get("distance_budget", 100.0))


@pytest.mark.slow
def test_a_tracked_velocity_dagger_checkpoint_plays_every_suite_entry_with_its_head(tmp_path: Path) -> None:
    imitate = load_baseline("imitate")
    out = tmp_path / "run"
    imitate.main(["--config", str(tiny_config(tmp_path)), "--rounds", "2", "--beta", "0", "--out", str(out),
                  *OPTIONS, *TINY_IMITATION])  # fmt: skip
    assert read_env_options(out / "model.zip") == EnvOptions.from_record(RECORD)
    assert json.loads((out / "run.json").read_text())["options"]["action_kind"] == "tracked_velocity"

    board = tmp_path / "board"
    assert benchmark_main(["--policy", str(out / "model.zip"), "--seeds-per-entry", "1", "--max-steps", "20",
                           "--out", str(board), "--no-plots", "--no-progress"]) == 0  # fmt: skip
    report = json.loads((board / "leaderboard.json").read_text())
    assert report["rows"]["ppo:model"]["incompatible"] == {}
    episodes = report["episodes"]["ppo:model"]
    assert [e["entry"] for e in episodes] == [e["name"] for e in load_suite()["entries"]]
    assert all(e["env_options"] == RECORD for e in episodes)
    assert "tracked_velocity" in (board / "LEADERBOARD.md").read_text()
    # The leaderboard's episode is the one played in the env built with the head, budget, scale
    # and slots by hand: what the UAVs flew and removed.
    heldout = next(e for e in episodes if e["entry"] == "heldout_16uav")  # generated, 16 UAVs
    for e in (episodes[0], heldout):
        suite_entry = next(x for x in load_suite()["entries"] if x["name"] == e["entry"])
        scenario = scenario_of(suite_entry, layout_seed(suite_entry, e["seed"]))
        by_hand = uie.load_scenario(scenario, budget__distance=40.0, observation__relative_scale=150.0,
                                    observation__uav_slots=4, observation__target_line_of_sight=True)  # fmt: skip
        alone = played_alone(out / "model.zip", e["entry"], e["seed"],
                             uie.parallel_env(by_hand, action_kind="tracked_velocity").scenario, 20)  # fmt: skip
        for key in ("distance_m", "entropy_removed_bits", "budget_removed_pct"):
            assert e[key] == pytest.approx(alone[key], rel=1e-9, abs=1e-12), (e["entry"], key)


def test_a_checkpoint_is_refused_in_an_env_of_another_head(tmp_path: Path, capsys) -> None:
    imitate = load_baseline("imitate")
    out = tmp_path / "run"
    imitate.main(["--scenario", "paper_single", "--num-worlds", "1", "--rounds", "1", "--out", str(out), *OPTIONS,
                  *TINY_IMITATION])  # fmt: skip
    from uav_info_env.train.sb3 import PPOPolicy

    with pytest.raises(IncompatibleCheckpointError, match=r"uavs\[0\]"):
        PPOPolicy(uie.parallel_env("paper_single", observation__relative_scale=150.0), out / "model.zip")
    with pytest.raises(IncompatibleCheckpointError, match="relative_scale"):
        PPOPolicy(uie.parallel_env("paper_single", action_kind="tracked_velocity"), out / "model.zip")
    with pytest.raises(IncompatibleCheckpointError, match="target_line_of_sight"):
        PPOPolicy(uie.parallel_env("paper_single", action_kind="tracked_velocity", observation__relative_scale=150.0),
                  out / "model.zip")  # fmt: skip
    # Fine-tuning with other env options is refused before any work, naming the flag.
    with pytest.raises(SystemExit) as exit_info:
        load_baseline("ppo").main(["--scenario", "paper_single", "--policy", "entity", "--entity-hidden", "8",
                                   "--init-from", str(out / "model.zip"), "--total-timesteps", "8", "--max-steps", "60",
                                   "--eval-max-steps", "5",
                                   "--eval-seeds", "1", "--out", str(tmp_path / "ft"), "--no-progress"])  # fmt: skip
    assert exit_info.value.code == 2 and "--action-kind" in capsys.readouterr().err.strip().splitlines()[-1]
    assert not (tmp_path / "ft").exists()


@pytest.mark.slow
def test_a_tiny_ppo_run_records_its_env_and_the_leaderboard_plays_it(tmp_path: Path) -> None:
    ppo = load_baseline("ppo")
    out = tmp_path / "ppo"
    ppo.main(["--config", str(tiny_config(tmp_path)), "--policy", "entity", "--entity-hidden", "8",
              "--total-timesteps", "64", "--n-steps", "8", "--batch-size", "64", "--n-epochs", "1",
              "--eval-every", "100000", "--eval-seeds", "1", "--eval-max-steps", "5", "--max-steps", "60",
              "--out", str(out), "--no-progress", *OPTIONS])  # fmt: skip
    assert read_env_options(out / "model.zip") == EnvOptions.from_record(RECORD)
    board = tmp_path / "board"
    assert benchmark_main(["--policy", str(out / "model.zip"), "--entries", "paper_heterogeneous,procedural_8uav",
                           "--seeds", "0", "--max-steps", "20", "--out", str(board), "--no-plots", "--no-progress"]) == 0  # fmt: skip
    episodes = json.loads((board / "leaderboard.json").read_text())["episodes"]["ppo:model"]
    assert [e["entry"] for e in episodes] == ["paper_heterogeneous", "procedural_8uav"]
    heterogeneous = uie.load_scenario("paper_heterogeneous", budget__distance=40.0,
                                      observation__relative_scale=150.0, observation__uav_slots=4,
                                      observation__target_line_of_sight=True)  # fmt: skip
    alone = played_alone(out / "model.zip", "paper_heterogeneous", 0,
                         uie.parallel_env(heterogeneous, action_kind="tracked_velocity").scenario, 20)  # fmt: skip
    assert episodes[0]["distance_m"] == pytest.approx(alone["distance_m"], rel=1e-9)
    assert episodes[0]["env_options"] == RECORD


@pytest.mark.slow
def test_an_old_checkpoint_plays_its_committed_leaderboard_episode(tmp_path: Path) -> None:
    """A checkpoint without the record: every entry's env as the entry defines it, so the
    committed suite-v2 figures are reproduced (paper_single, seed 0, full step limit)."""
    checkpoint = ROOT / "results" / "checkpoints" / "dagger_entity_r2_s0.zip"
    assert read_env_options(checkpoint) is None
    committed = json.loads((ROOT / "results" / "leaderboard" / "leaderboard.json").read_text())
    old = next(
        e for e in committed["episodes"]["ppo:dagger_entity_r2_s0"] if (e["entry"], e["seed"]) == ("paper_single", 0)
    )
    assert benchmark_main(["--policy", str(checkpoint), "--entries", "paper_single", "--seeds", "0",
                           "--out", str(tmp_path), "--no-plots", "--no-progress"]) == 0  # fmt: skip
    (new,) = json.loads((tmp_path / "leaderboard.json").read_text())["episodes"]["ppo:dagger_entity_r2_s0"]
    assert "env_options" not in new
    for key in ("budget_removed_pct", "distance_m", "entropy_removed_bits", "collisions"):
        assert new[key] == pytest.approx(old[key], rel=1e-6, abs=1e-9), key
    assert not math.isnan(new["budget_removed_pct"]) and np.isfinite(new["distance_m"])


@pytest.mark.parametrize("script", ["ppo", "imitate"])
def test_target_slots_with_parts_are_refused(tmp_path: Path, script: str, capsys) -> None:
    """A mixture observes its largest target count: a --target-slots it would not train with is refused."""
    with pytest.raises(SystemExit) as exit_info:
        load_baseline(script).parse_args(["--config", str(tiny_config(tmp_path)), "--target-slots", "5"])
    assert exit_info.value.code == 2 and "--target-slots" in capsys.readouterr().err.strip().splitlines()[-1]


def test_the_board_notes_only_records_that_set_an_option() -> None:
    """A record with no option set (ppo.py writes one for every run) plays the entries as they
    are, so the board notes nothing for it; a record that sets options is noted with them."""
    from uav_info_env.benchmark import Board, Row
    from uav_info_env.benchmark.report import _notes

    board = Board(load_suite())
    for name, episode in (
        ("greedy", {}),
        ("ppo:plain", {"env_options": {"version": 1}}),
        ("ppo:velocity", {"env_options": {"version": 1, "action_kind": "tracked_velocity", "uav_slots": 7}}),
    ):
        board.add(Row(name, "built-in greedy" if name == "greedy" else f"built-in {name}",
                      [dict(episode, entry="paper_single", seed=0)]))  # fmt: skip
    notes = [line for line in _notes(board) if line]
    assert len(notes) == 1
    assert notes[0].startswith("ppo:velocity played every entry")
    assert "action_kind = tracked_velocity, uav_slots = 7" in notes[0]


def _zip_with_data(path: Path, data: bytes, name: str = "data") -> Path:
    import zipfile

    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr(name, data)
    return path


def test_a_malformed_checkpoint_record_is_a_parameter_error_naming_the_file(
    tmp_path: Path, ppo_checkpoint: Path
) -> None:
    truncated = tmp_path / "truncated.zip"
    truncated.write_bytes(ppo_checkpoint.read_bytes()[: ppo_checkpoint.stat().st_size // 2])
    cases = {
        "truncated": truncated,
        "no data": _zip_with_data(tmp_path / "nodata.zip", b"{}", name="other"),
        "not UTF-8": _zip_with_data(tmp_path / "latin.zip", b'{"a": "\xe9"}'),
        "not JSON": _zip_with_data(tmp_path / "text.zip", b"not json"),
        "a list": _zip_with_data(tmp_path / "list.zip", b"[1, 2]"),
        "deep nesting": _zip_with_data(tmp_path / "deep.zip", b"[" * 100_000 + b"]" * 100_000),
        "version true": _zip_with_data(
            tmp_path / "true.zip", json.dumps({"uav_info_env_env": {"version": True}}).encode()
        ),
        "a string field": _zip_with_data(
            tmp_path / "str.zip", json.dumps({"uav_info_env_env": {"version": 1, "uav_slots": "7"}}).encode()
        ),
        "not a file": tmp_path / "missing.zip",
    }
    for what, path in cases.items():
        with pytest.raises(uie.ParameterError) as exc:
            read_env_options(path)
        assert str(path) in str(exc.value), what


def test_reading_the_record_runs_no_code_from_the_checkpoint(tmp_path: Path) -> None:
    """SB3's data entry holds pickled values (":serialized:"): the record is read as JSON, so a
    pickle that would write a file when loaded is never loaded."""
    import base64
    import pickle

    marker = tmp_path / "ran"

    class Payload:
        def __reduce__(self):
            return (Path.write_text, (marker, "code ran"))

    data = {"policy_class": {":serialized:": base64.b64encode(pickle.dumps(Payload())).decode()},
            "uav_info_env_env": {"version": 1, "uav_slots": 3}}  # fmt: skip
    path = _zip_with_data(tmp_path / "evil.zip", json.dumps(data).encode())
    assert read_env_options(path) == EnvOptions(uav_slots=3)
    assert not marker.exists()


@pytest.mark.slow
def test_the_line_of_sight_checkpoint_replays_its_committed_leaderboard_entry(tmp_path: Path) -> None:
    """The board's row trained with `target_line_of_sight`: its record sets the option on every
    entry, and an entry among obstacles replays the committed episodes. The whole entry, as the
    board played it: the network's batched forward pass rounds differently for another batch."""
    checkpoint = ROOT / "results" / "checkpoints" / "dagger_lookahead_sight_velocity_s2.zip"
    assert read_env_options(checkpoint).target_line_of_sight is True
    committed = json.loads((ROOT / "results" / "leaderboard" / "leaderboard.json").read_text())
    name = "dagger_lookahead_sight_velocity_s2"
    old = [e for e in committed["episodes"][name] if e["entry"] == "clutter_3"]
    assert benchmark_main(["--policy", str(checkpoint), "--name", name, "--entries", "clutter_3",
                           "--out", str(tmp_path), "--no-plots", "--no-progress"]) == 0  # fmt: skip
    new = json.loads((tmp_path / "leaderboard.json").read_text())["episodes"][name]
    assert [e["seed"] for e in new] == [e["seed"] for e in old] and len(new) == 20
    assert all(e["env_options"]["target_line_of_sight"] is True for e in new)
    for key in ("budget_removed_pct", "distance_m", "entropy_removed_bits", "collisions"):
        assert [e[key] for e in new] == [e[key] for e in old], key
