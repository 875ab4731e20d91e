"""Checkpoint files of the training scripts: whether one is whole, saving one atomically, the
newest intact one to resume from, and the logs and sessions trimmed back to it."""

from __future__ import annotations

import csv
import json
import os
import re
import warnings
import zipfile
import zlib
from pathlib import Path
from typing import Any


def newest_checkpoint(out: Path) -> Path | None:
    """The newest intact checkpoint in ``OUT/checkpoints``; a damaged newer one (a run killed
    while saving it, a bad copy) is skipped with a warning."""
    found = [
        (int(m.group(1)), p)
        for p in out.glob("checkpoints/ppo_*.zip")
        if (m := re.fullmatch(r"ppo_(\d+)\.zip", p.name))
    ]
    for _, path in sorted(found, reverse=True):
        damage = checkpoint_damage(path)
        if damage is None:
            return path
        warnings.warn(f"--resume: {path} is damaged ({damage}); skipped", stacklevel=2)
    return None


# What SB3 writes into every checkpoint and reads back.
CHECKPOINT_MEMBERS = ("data", "policy.pth")


def checkpoint_damage(path: Path) -> str | None:
    """Why ``path`` is not a whole SB3 checkpoint (not a zip, a member's checksum wrong, a member
    missing), or None."""
    try:
        with zipfile.ZipFile(path) as archive:
            bad = archive.testzip()
            names = set(archive.namelist())
    except (zipfile.BadZipFile, OSError, EOFError, ValueError, RuntimeError, zlib.error) as error:
        return f"{type(error).__name__}: {error}"
    if bad is not None:
        return f"member {bad!r} fails its checksum"
    missing = [m for m in CHECKPOINT_MEMBERS if m not in names]
    return f"no {missing} member" if missing else None


def write_atomically(path: Path, write: Any, mode: str = "w") -> None:
    """``write(file)`` into a temporary file, synced and renamed over ``path``: a run killed while
    writing leaves the previous file, never part of one. ``mode`` is ``"w"`` (text, CSV-safe
    newlines) or ``"wb"``."""
    partial = path.with_name(path.name + ".partial")
    try:
        with open(partial, mode, **({"newline": ""} if mode == "w" else {})) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


def save_atomically(model: Any, path: Path) -> None:
    """``model.save(path)`` through `write_atomically`."""
    write_atomically(path, model.save, "wb")


def keep_rows_up_to(path: Path, done: int, column: str = "agent_steps") -> None:
    """Drop the rows of ``path`` (a CSV) written after ``done`` agent-steps: a resumed run
    continues from its checkpoint, not from what a later, lost one had logged."""
    if not path.exists():
        return
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or column not in rows[0]:
        return
    index = rows[0].index(column)
    kept = [rows[0]] + [r for r in rows[1:] if len(r) > index and r[index].isdigit() and int(r[index]) <= done]
    if len(kept) != len(rows):
        write_atomically(path, lambda f: csv.writer(f).writerows(kept))


def previous_sessions(out: Path, done: int) -> list[dict[str, Any]]:
    """The training sessions ``OUT/run.json`` records, up to ``done`` agent-steps (a session that
    went past a lost checkpoint ends at ``done``); none if the file is missing or unreadable."""
    path = out / "run.json"
    if not path.exists():
        return []
    try:
        sessions = json.loads(path.read_text()).get("sessions", [])
        kept = [
            dict(s, to_agent_steps=min(int(s["to_agent_steps"]), done))
            for s in sessions
            if int(s["from_agent_steps"]) < done
        ]
    except (ValueError, TypeError, KeyError, AttributeError, OSError) as error:
        warnings.warn(f"--resume: {path} is unreadable ({error}); its sessions are not counted", stacklevel=2)
        return []
    return kept
