"""The docs build's hooks: the link check (docs/_hooks/site_links.py, run by mkdocs after every
build), by which a relative link or image that reaches no file of the built site fails the build,
and the results' pages and figures put on the site (docs/_hooks/results_files.py)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest
from mkdocs.exceptions import Abort

HOOK = Path(__file__).resolve().parents[2] / "docs" / "_hooks" / "site_links.py"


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


def build_site(root: Path, hooks: list[str]) -> Path:
    """A strict MkDocs build of ``root/docs`` with ``hooks`` (paths of this repository's hooks)."""
    from mkdocs.commands.build import build
    from mkdocs.config import load_config

    (root / "mkdocs.yml").write_text(
        "site_name: t\nstrict: true\nnav:\n  - Home: index.md\n  - Board: ../results/leaderboard/LEADERBOARD.md\n"
        "hooks:\n" + "".join(f"  - {hook}\n" for hook in hooks)
    )
    build(load_config(str(root / "mkdocs.yml")))
    return root / "site"


def test_results_pages_and_figures_are_on_the_site_where_the_repository_has_them(tmp_path: Path) -> None:
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "index.md").write_text(
        "[board](../results/leaderboard/LEADERBOARD.md)\n\n![curve](../results/training_runs/run/curve.png)\n"
    )
    board = tmp_path / "results" / "leaderboard"
    (board / "v1").mkdir(parents=True)
    (board / "LEADERBOARD.md").write_text("# Board\n")
    (board / "v1" / "LEADERBOARD.md").write_text("# Board v1\n")
    (board / "leaderboard.json").write_text("{}")
    (tmp_path / "results" / "training_runs" / "run").mkdir(parents=True)
    (tmp_path / "results" / "training_runs" / "run" / "curve.png").write_bytes(b"png")
    (tmp_path / "results" / "training_runs" / "run" / "notes.md").write_text("# a run's notes\n")
    hooks = [str(HOOK.with_name("results_files.py")), str(HOOK)]

    site = build_site(tmp_path, hooks)  # strict, with the link check: every link reaches a file
    published = sorted(p.relative_to(site).as_posix() for p in (site / "results").rglob("*") if p.is_file())
    assert published == [
        "results/leaderboard/LEADERBOARD/index.html",
        "results/leaderboard/v1/LEADERBOARD/index.html",
        "results/training_runs/run/curve.png",
    ]
    assert "<h1" in (site / "results" / "leaderboard" / "LEADERBOARD" / "index.html").read_text()
    page = (site / "index.html").read_text()
    assert 'href="results/leaderboard/LEADERBOARD/"' in page and 'src="results/training_runs/run/curve.png"' in page

    # Without the hook, the same links reach nothing: the strict build fails.
    with pytest.raises(Abort):
        build_site(tmp_path, [str(HOOK)])
