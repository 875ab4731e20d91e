"""Forging snapshot bytes as a hostile user would: edit the payload and reseal it with a correct
CRC-32, following the documented header (rust_core/src/snapshot.rs): magic, format version, the
crate version's length and text, the kind byte, the payload length (u64 LE), the CRC-32 of all
that and the payload (u32 LE), then the postcard payload."""

from __future__ import annotations

import struct
import zlib

import numpy as np


def _header_length(genuine: bytes) -> int:
    return 13 + genuine[12] + 1  # up to and including the kind byte


def payload_of(genuine: bytes) -> bytes:
    return genuine[_header_length(genuine) + 12 :]


def reseal(genuine: bytes, payload: bytes) -> bytes:
    """``genuine``'s header (same version and kind) around ``payload``, with a correct checksum."""
    header = genuine[: _header_length(genuine)] + struct.pack("<Q", len(payload))
    return header + struct.pack("<I", zlib.crc32(header + payload)) + payload


def varint(n: int) -> bytes:
    """``n`` as postcard writes an unsigned integer (LEB128)."""
    out = bytearray()
    while True:
        byte, n = n & 0x7F, n >> 7
        out.append(byte | (0x80 if n else 0))
        if not n:
            return bytes(out)


def episode_totals_tail(world) -> bytes:
    """The last part of ``world``'s snapshot payload: its episode totals, as postcard writes the
    engine's ``EpisodeTotals`` (four float64 vectors, then two unsigned-integer vectors)."""
    totals = world.episode_totals()
    floats = ("information_gain", "distance_flown", "thrust_impulse", "episode_return")
    out = b"".join(_floats(totals[name], "<d") for name in floats)
    for name in ("collisions", "measurements"):
        out += varint(totals[name].size) + b"".join(varint(int(v)) for v in totals[name])
    return out


def split_totals(world, payload: bytes) -> tuple[bytes, bytes]:
    """``payload`` (``world``'s snapshot payload) as what comes before its episode totals, and
    the totals' bytes."""
    tail = episode_totals_tail(world)
    assert payload.endswith(tail), "the payload ends with the episode totals"
    return payload[: len(payload) - len(tail)], tail


def _floats(array: np.ndarray, fmt: str) -> bytes:
    return varint(array.size) + b"".join(struct.pack(fmt, v) for v in array.ravel())


def _bools(array: np.ndarray) -> bytes:
    return varint(array.size) + bytes(int(v) for v in array.ravel())


def batch_buffers(batch, **replace: np.ndarray) -> bytes:
    """The pickled buffers of ``batch`` (its ``__reduce__`` state) with arrays in ``replace``
    (by buffer name) put in, postcard-encoded and resealed."""
    arrays = {
        "observations": batch.observations,
        "final_observations": batch.final_observations,
        "rewards": batch.rewards,
        "terminated": batch.terminated,
        "active": batch.active,
        "truncated": batch.truncated,
        "episode_over": batch.episode_over,
        "reset": batch.reset_mask,
        "states": batch.state(),
    }
    arrays.update(replace)
    payload = b"".join(
        _bools(a) if a.dtype == bool else _floats(a, "<d" if a.dtype == np.float64 else "<f") for a in arrays.values()
    )
    return reseal(batch.__reduce__()[2], payload)
