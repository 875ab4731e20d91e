"""Merging rows onto a board: the result equals a full recompute, a row is one policy, replacing
needs --replace, a malformed board JSON is refused before anything is played, and an interrupted
write leaves the previous board as it was."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from uav_info_env import benchmark
from uav_info_env.benchmark import Board, BoardError, Row, load_suite, output
from uav_info_env.benchmark.cli import main

CAP = ["--max-steps", "40", "--no-plots", "--no-progress"]


def files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


@pytest.mark.slow
def test_a_merge_equals_a_full_recompute(tmp_path: Path) -> None:
    """A board of three rows with a fourth merged onto it (its statistics, pairs and bounds
    computed from the stored ones) is the board of all four computed from their episodes."""
    three = benchmark.evaluate(
        ["random", "greedy", "apf_plus"], entries="paper_single,procedural_2uav", seeds="0-2", max_steps=40
    )
    three.write(tmp_path / "three", plots=False)
    fourth = benchmark.evaluate("informative_greedy", entries="paper_single,procedural_2uav", seeds="0-2", max_steps=40)
    merged = fourth.merge_into(tmp_path / "three" / "leaderboard.json")
    # From scratch: the same rows, no cached statistic, pair or bound.
    scratch = Board(load_suite(), 40)
    for board in (three, fourth):
        for row in board.rows.values():
            scratch.add(Row(row.name, row.source, row.episodes, row.incompatible))
    assert merged.to_json() == scratch.to_json()
    # The merge reused what was stored: only the new row's pairs are computed again.
    assert len(merged._pairs) == 6 and len(merged._bounds) == 6


@pytest.mark.slow
def test_merging_in_place_replaces_only_what_it_says(tmp_path: Path) -> None:
    board = tmp_path / "a"
    assert main(["--policy", "random", "--entries", "paper_single", "--seeds", "0-1", *CAP, "--out", str(board)]) == 0
    old = str(board / "leaderboard.json")
    # A new policy on a new entry: added; the random row is untouched.
    assert (
        main(
            [
                "--policy",
                "greedy",
                "--entries",
                "paper_single,procedural_2uav",
                "--seeds",
                "0",
                *CAP,
                "--merge",
                old,
                "--out",
                str(board),
            ]
        )
        == 0
    )
    merged = json.loads((board / "leaderboard.json").read_text())
    assert [(e["entry"], e["seed"]) for e in merged["episodes"]["random"]] == [("paper_single", 0), ("paper_single", 1)]
    assert [(e["entry"], e["seed"]) for e in merged["episodes"]["greedy"]] == [
        ("paper_single", 0),
        ("procedural_2uav", 0),
    ]
    pair = merged["paired"]["greedy - random"]
    assert pair["ahead"] + pair["tied"] + pair["behind"] == 1  # the one (entry, seed) both played
    assert [(b["entry"], b["seed"]) for b in merged["upper_bound"]["episodes"]] == [
        ("paper_single", 0), ("paper_single", 1), ("procedural_2uav", 0)
    ]  # fmt: skip
    # random's seed 1 again: refused without --replace (exit 2, nothing written) ...
    before = files(board)
    with pytest.raises(SystemExit) as exc:
        main(
            [
                "--policy",
                "random",
                "--entries",
                "paper_single",
                "--seeds",
                "1",
                *CAP,
                "--merge",
                old,
                "--out",
                str(board),
            ]
        )
    assert exc.value.code == 2 and files(board) == before
    # ... and replaced with it: the same episode, deterministic.
    assert (
        main(
            [
                "--policy",
                "random",
                "--entries",
                "paper_single",
                "--seeds",
                "1",
                *CAP,
                "--merge",
                old,
                "--replace",
                "--out",
                str(board),
            ]
        )
        == 0
    )
    again = json.loads((board / "leaderboard.json").read_text())
    assert again["episodes"] == merged["episodes"]


def test_a_row_is_one_policy(tmp_path: Path, ppo_checkpoint: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Two checkpoints with the same file name: one row name, two sources, refused naming both.
    from stable_baselines3 import PPO

    other = tmp_path / "b" / ppo_checkpoint.name
    other.parent.mkdir()
    model = PPO.load(ppo_checkpoint, device="cpu")
    model.policy.action_net.bias.data += 1.0  # another policy
    model.save(other)
    with pytest.raises(SystemExit) as exc:
        main(
            [
                "--policy",
                str(ppo_checkpoint),
                "--policy",
                str(other),
                "--entries",
                "paper_single",
                *CAP,
                "--out",
                str(tmp_path / "x"),
            ]
        )
    assert exc.value.code == 2
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert "'ppo:tiny'" in message and message.count("sha256:") == 2, message
    assert not (tmp_path / "x").exists()
    # A board's row merged under its name from another policy: refused, then --replace swaps it.
    board = tmp_path / "board"
    assert (
        main(
            [
                "--policy",
                "greedy",
                "--name",
                "mine",
                "--entries",
                "paper_single",
                "--seeds",
                "0",
                *CAP,
                "--out",
                str(board),
            ]
        )
        == 0
    )
    with pytest.raises(SystemExit) as exc:
        main(["--policy", "random", "--name", "mine", "--entries", "paper_single", "--seeds", "1", *CAP,
              "--merge", str(board / "leaderboard.json"), "--out", str(board)])  # fmt: skip
    assert exc.value.code == 2
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert "built-in greedy" in message and "built-in random" in message
    assert main(["--policy", "random", "--name", "mine", "--entries", "paper_single", "--seeds", "1", *CAP,
                 "--merge", str(board / "leaderboard.json"), "--replace", "--out", str(board)]) == 0  # fmt: skip
    report = json.loads((board / "leaderboard.json").read_text())
    assert report["rows"]["mine"]["source"] == "built-in random"
    assert [e["seed"] for e in report["episodes"]["mine"]] == [1]
    # The same policy under two names is two rows; the same policy twice is one.
    board2 = benchmark.evaluate(["greedy", "greedy"], entries="paper_single", seeds=[0], max_steps=5)
    assert list(board2.rows) == ["greedy"]
    with pytest.raises(BoardError, match="built-in random"):
        board2.add(Row("greedy", "built-in random", []))


def good_board(tmp_path: Path) -> Path:
    out = tmp_path / "good"
    assert main(["--policy", "greedy", "--entries", "paper_single", "--seeds", "0-1", *CAP, "--out", str(out)]) == 0
    return out / "leaderboard.json"


def broken(report: dict, how: str) -> str:
    """The text of a board JSON broken in one way."""
    report = json.loads(json.dumps(report))
    episode = report["episodes"]["greedy"][0]
    if how == "truncated":
        return json.dumps(report)[:500]
    if how == "a list":
        return json.dumps([report])
    if how == "no episodes":
        del report["episodes"]
    elif how == "another suite":
        report["suite"] = "v1"
    elif how == "another format":
        report["format"] = 99
    elif how == "a string NaN":
        episode["distance_m"] = "NaN"
    elif how == "a NaN literal":
        return json.dumps(report).replace('"distance_m": ', '"distance_m": NaN, "x": ', 1)
    elif how == "a missing field":
        del episode["accuracy"]
    elif how == "an unknown entry":
        episode["entry"] = "gone"
    elif how == "a seed the entry lacks":
        episode["seed"] = 999
    elif how == "a duplicate episode":
        report["episodes"]["greedy"].append(dict(episode))
    elif how == "a bad curve":
        episode["removed_at_distance_bits"] = [0.0]
    elif how == "a boolean number":
        episode["collisions"] = True
    elif how == "deep nesting":
        return '{"episodes": ' + "[" * 100_000 + "]" * 100_000 + "}"
    return json.dumps(report)


CASES = ["truncated", "a list", "no episodes", "another suite", "another format", "a string NaN", "a NaN literal",
         "a missing field", "an unknown entry", "a seed the entry lacks", "a duplicate episode", "a bad curve",
         "a boolean number", "deep nesting"]  # fmt: skip


@pytest.mark.slow
def test_a_malformed_board_is_refused_before_anything_is_played(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    report = json.loads(good_board(tmp_path).read_text())
    for how in CASES:
        path = tmp_path / f"{how.replace(' ', '_')}.json"
        path.write_text(broken(report, how))
        out = tmp_path / "out"
        with pytest.raises(SystemExit) as exc:
            main(
                [
                    "--policy",
                    "random",
                    "--entries",
                    "paper_single",
                    "--seeds",
                    "0",
                    *CAP,
                    "--merge",
                    str(path),
                    "--out",
                    str(out),
                ]
            )
        assert exc.value.code == 2, how
        err = capsys.readouterr().err.strip().splitlines()
        assert err[-1].startswith("usage:") is False and str(path) in err[-1], (how, err[-1])
        assert not out.exists(), how  # nothing written
        with pytest.raises(BoardError):
            Board.load(path, load_suite(), 40)


@pytest.mark.slow
def test_an_interrupted_write_leaves_the_previous_board(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "board"
    assert (
        main(
            [
                "--policy",
                "greedy",
                "--entries",
                "paper_single",
                "--seeds",
                "0",
                "--max-steps",
                "40",
                "--no-progress",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    before = files(out)

    def interrupted(*args: object, **kwargs: object) -> list[Path]:
        raise KeyboardInterrupt

    monkeypatch.setattr(output, "write_plots", interrupted)
    with pytest.raises(KeyboardInterrupt):
        main(["--policy", "random", "--entries", "paper_single", "--seeds", "0", "--max-steps", "40", "--no-progress",
              "--merge", str(out / "leaderboard.json"), "--out", str(out)])  # fmt: skip
    assert files(out) == before
    assert not [p for p in out.iterdir() if p.name.startswith(".writing-")]  # no temporary left
