"""The batch engine against its own committed traces (tests/support/data/batch_trace.json):
every observation, reward and flag of many batched episodes hashed, so that work on the engine's
speed keeps its results bit for bit. Regenerate the file only for an intended change of
behaviour: `python tests/support/batch_trace.py > tests/support/data/batch_trace.json`."""

from __future__ import annotations

import json
from pathlib import Path

import batch_trace

EXPECTED = json.loads((Path(__file__).parents[1] / "support" / "data" / "batch_trace.json").read_text())


def test_batched_episodes_are_bit_identical_to_the_committed_traces():
    assert batch_trace.digests() == EXPECTED
