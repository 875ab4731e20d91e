"""The leaderboard's batched play of learned policies: the same episodes as one at a time, and
one forward pass per step whatever the episodes' lengths."""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np

from baseline_scripts import load_baseline


def test_batched_episodes_equal_the_one_at_a_time_episodes(ppo_checkpoint: Path) -> None:
    lb = load_baseline("leaderboard")
    suite = lb.load_suite(lb.DEFAULT_SUITE)
    # Its own layout and two played with refitted target slots (other target counts).
    names = {"paper_heterogeneous", "procedural_4uav", "paper_single"}
    suite["entries"] = [e for e in suite["entries"] if e["name"] in names]
    policies = [("ppo:tiny", str(ppo_checkpoint))]
    batched = lb.evaluate(suite, policies, 3, max_steps=80, batched_learned=True)
    sequential = lb.evaluate(suite, policies, 3, max_steps=80, batched_learned=False)
    assert batched[1] == sequential[1]  # the same skips, with the same reasons
    episodes, reference = batched[0]["ppo:tiny"], sequential[0]["ppo:tiny"]
    assert len(episodes) == len(reference) >= 6
    for a, b in zip(episodes, reference):
        assert a.keys() == b.keys()
        for key in a:
            if isinstance(a[key], (str, dict)) or a[key] is None:  # names, counts by kind
                assert a[key] == b[key], key
            else:
                # A batch of other rows may round the network's last bits differently (BLAS
                # blocking depends on the batch size): equal to float rounding, NaN alike.
                np.testing.assert_allclose(a[key], b[key], rtol=1e-6, atol=1e-9, equal_nan=True,
                                           err_msg=f"{a['entry']} seed {a['seed']}: {key}")  # fmt: skip


def test_one_forward_pass_per_step_over_episodes_of_different_lengths() -> None:
    lb = load_baseline("leaderboard")
    calls: list[int] = []

    def act(x: np.ndarray) -> np.ndarray:
        calls.append(len(x))
        return 2.0 * x

    lengths = [3, 5, 1]
    shared = lb._SharedForward(act, len(lengths))
    got: dict[int, list[np.ndarray]] = {k: [] for k in range(len(lengths))}

    def play(k: int) -> None:
        try:
            for step in range(lengths[k]):
                rows = np.full((k + 1, 4), 10.0 * k + step, dtype=np.float32)
                got[k].append(shared.submit(k, rows))
        finally:
            shared.leave()

    threads = [threading.Thread(target=play, args=(k,), daemon=True) for k in range(len(lengths))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=10)
    assert not any(t.is_alive() for t in threads)
    # One call per step of the longest episode, over the rows of the episodes still running.
    assert calls == [6, 3, 3, 2, 2]
    for k, length in enumerate(lengths):
        assert [float(a[0, 0]) for a in got[k]] == [2.0 * (10.0 * k + s) for s in range(length)]
        assert all(a.shape == (k + 1, 4) for a in got[k])


def test_a_failing_forward_pass_fails_every_episode_instead_of_hanging() -> None:
    lb = load_baseline("leaderboard")

    def act(x: np.ndarray) -> np.ndarray:
        raise ValueError("broken network")

    shared = lb._SharedForward(act, 3)
    failures: list[BaseException] = []

    def play(k: int) -> None:
        try:
            shared.submit(k, np.zeros((1, 4), dtype=np.float32))
        except BaseException as exc:  # noqa: BLE001 (recorded for the assertion)
            failures.append(exc)
        finally:
            shared.leave()

    threads = [threading.Thread(target=play, args=(k,), daemon=True) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=10)
    assert not any(t.is_alive() for t in threads)
    assert len(failures) == 3
