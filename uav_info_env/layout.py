"""The named fields of the engine's flat vectors (observations, the global state), as exported
by ``_core.observation_layout`` / ``_core.state_layout``: shared by the envs, the renderers and
the training stacks."""

from __future__ import annotations

import numpy as np
from gymnasium import spaces


class LayoutField:
    """One named part of a flat observation: ``values[start:stop]``, each in ``[low, high]``."""

    __slots__ = ("name", "start", "stop", "low", "high")

    def __init__(self, name: str, start: int, stop: int, low: float, high: float) -> None:
        self.name, self.start, self.stop, self.low, self.high = name, start, stop, low, high

    @property
    def slice(self) -> slice:
        return slice(self.start, self.stop)

    def __repr__(self) -> str:
        return f"LayoutField({self.name!r}, {self.start}:{self.stop}, [{self.low}, {self.high}])"


class Layout:
    """The named fields of a flat vector, in order, as exported by the Rust engine."""

    def __init__(self, fields: list[tuple[str, int, int, float, float]]) -> None:
        self.fields = [LayoutField(*f) for f in fields]
        self._by_name = {f.name: f for f in self.fields}
        self.size = self.fields[-1].stop if self.fields else 0

    def __getitem__(self, name: str) -> LayoutField:
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(
                f"{name!r}: no such observation field; fields look like {[f.name for f in self.fields[:6]]} …"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __iter__(self):
        return iter(self.fields)

    def __len__(self) -> int:
        return len(self.fields)

    def names(self) -> list[str]:
        return [f.name for f in self.fields]

    def low(self) -> np.ndarray:
        return np.concatenate([np.full(f.stop - f.start, f.low, np.float32) for f in self.fields])

    def high(self) -> np.ndarray:
        return np.concatenate([np.full(f.stop - f.start, f.high, np.float32) for f in self.fields])

    def box(self) -> spaces.Box:
        return spaces.Box(self.low(), self.high(), dtype=np.float32)

    def dict_space(self) -> spaces.Dict:
        return spaces.Dict(
            {f.name: spaces.Box(f.low, f.high, shape=(f.stop - f.start,), dtype=np.float32) for f in self.fields}
        )

    def split(self, values: np.ndarray) -> dict[str, np.ndarray]:
        """``values`` (flat along the last axis) as a dict of named views."""
        return {f.name: values[..., f.start : f.stop] for f in self.fields}
