"""The docs build's link check (docs/_hooks/site_links.py, run by mkdocs after every build): a
relative link or image that reaches no file of the built site fails the build."""

from __future__ import annotations

import importlib.util
from pathlib import Path

HOOK = Path(__file__).resolve().parents[1] / "docs" / "_hooks" / "site_links.py"


def load_hook():
    spec = importlib.util.spec_from_file_location("site_links", HOOK)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_missing_images_and_links_are_reported_and_present_ones_are_not(tmp_path: Path) -> None:
    site = tmp_path / "site"
    (site / "training").mkdir(parents=True)
    (site / "images").mkdir()
    (site / "images" / "frame.png").write_bytes(b"png")
    (site / "index.html").write_text(
        '<a href="training/">ok</a> <img src="images/frame.png"> <a href="#top">anchor</a>'
        ' <a href="https://example.org/x.png">external</a> <img src="images/gone.png">'
    )
    (site / "training" / "index.html").write_text(
        '<img src="../training_runs/final/learning_curves.png"> <a href="../index.html#x">ok</a>'
        ' <link href="/images/frame.png"> <script src="/assets/missing.js"></script>'
    )
    assert load_hook().broken_links(site) == [
        "index.html: images/gone.png",
        "training/index.html: ../training_runs/final/learning_curves.png",
        "training/index.html: /assets/missing.js",
    ]
