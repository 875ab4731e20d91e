"""Headless Chromium for the tests; they skip, saying how to install it, when it is missing."""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np
import pytest

from uav_info_env.render.headless_chromium import INSTALL_HINT, console_errors, find_chromium, screenshot  # noqa: F401 (for the tests)
from uav_info_env.render.headless_chromium import chromium as launch


@contextmanager
def chromium(width: int = 1280, height: int = 900):
    try:
        import selenium  # noqa: F401
    except ImportError:
        pytest.skip(INSTALL_HINT)
    if find_chromium() is None:
        pytest.skip(INSTALL_HINT)
    with launch(width, height) as session:
        yield session


def assert_not_blank(image: np.ndarray, min_colours: int = 64) -> None:
    """More than a flat page: many distinct colours and a good share of non-background pixels."""
    colours = np.unique(image.reshape(-1, 3), axis=0)
    assert len(colours) >= min_colours, f"only {len(colours)} colours: blank page?"
    background = np.median(image.reshape(-1, 3), axis=0)
    drawn = (np.abs(image.astype(int) - background).sum(axis=2) > 30).mean()
    assert drawn > 0.02, f"only {drawn:.1%} of the pixels differ from the background"
