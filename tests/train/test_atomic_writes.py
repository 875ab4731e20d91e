"""The training scripts' files are replaced whole or not at all."""

from __future__ import annotations

import csv

import pytest

from baselines.checkpoints import keep_rows_up_to, write_atomically


def test_a_failed_write_leaves_the_previous_file_and_no_partial(tmp_path):
    path = tmp_path / "imitate.csv"
    path.write_text("round,bits\n0,1.5\n")

    def half_then_fail(f):
        f.write("round,bits\n0,")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        write_atomically(path, half_then_fail)
    assert path.read_text() == "round,bits\n0,1.5\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["imitate.csv"]


def test_a_whole_write_replaces_the_file_in_both_modes(tmp_path):
    path = tmp_path / "out.bin"
    path.write_bytes(b"old")
    write_atomically(path, lambda f: f.write(b"\x00new"), "wb")
    assert path.read_bytes() == b"\x00new"
    text = tmp_path / "rows.csv"
    write_atomically(text, lambda f: csv.writer(f).writerows([["a", "b"], ["1", "2"]]))
    # csv's own line ends, not the platform's translation of them
    assert text.read_bytes() == b"a,b\r\n1,2\r\n"


def test_rows_after_the_checkpoint_are_dropped(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("agent_steps,reward\n100,1\n200,2\n300,3\n")
    keep_rows_up_to(path, 200)
    assert path.read_text().splitlines() == ["agent_steps,reward", "100,1", "200,2"]
