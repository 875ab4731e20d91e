"""The look-ahead's compute-axis script (`baselines/lookahead_compute.py`): a bad config is one
`parser.error` line, exit 2, nothing written; a run pairs each setting with the informative
greedy on the same episodes (rollouts 0 is the greedy, so every pair ties)."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from baselines import lookahead_compute

GOOD = 'suite = "v2"\nentries = ["paper_single"]\nseeds_per_entry = 1\n'
BAD = [
    ("not TOML", "x = [\n", "not TOML"),
    ("a missing key", 'suite = "v2"\n', "expected the keys"),
    ("an unknown entry", GOOD.replace("paper_single", "nope") + "[settings]\n", "nope not in suite v2"),
    ("no seeds", GOOD.replace("= 1", "= 0") + "[settings]\n", "seeds_per_entry: must be >= 1"),
    ("settings not a table", GOOD + "settings = 3\n", "settings must be a table"),
    ("an unknown parameter", GOOD + "[settings]\nbad = { nope = 1 }\n", "settings.bad"),
    ("a value out of range", GOOD + "[settings]\nbad = { candidates = 0 }\n", "settings.bad"),
]


@pytest.mark.parametrize(("what", "text", "named"), BAD, ids=[b[0] for b in BAD])
def test_a_bad_config_is_one_line_and_exit_2_writing_nothing(what, text, named, tmp_path: Path, capsys):
    config = tmp_path / "config.toml"
    config.write_text(text)
    with pytest.raises(SystemExit) as exit_:
        lookahead_compute.main(["--config", str(config), "--out", str(tmp_path / "out")])
    assert exit_.value.code == 2
    message = capsys.readouterr().err.strip().splitlines()[-1]
    assert named in message, message
    assert not (tmp_path / "out").exists()


def test_rollouts_0_ties_the_greedy_on_every_pair(tmp_path: Path):
    config = tmp_path / "config.toml"
    config.write_text(GOOD + '[settings]\n"lookahead[rollouts=0]" = { rollouts = 0 }\n')
    lookahead_compute.main(["--config", str(config), "--out", str(tmp_path / "out")])
    with open(tmp_path / "out" / "summary.csv") as f:
        rows = {row["setting"]: row for row in csv.DictReader(f)}
    assert set(rows) == {"informative_greedy", "lookahead[rollouts=0]"}
    zero = rows["lookahead[rollouts=0]"]
    assert float(zero["paired_difference"]) == 0.0
    assert (zero["ahead"], zero["tied"], zero["behind"]) == ("0", "1", "0")
    assert float(zero["mean_headline"]) == float(rows["informative_greedy"]["mean_headline"]) > 0
