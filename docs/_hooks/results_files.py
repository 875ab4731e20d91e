"""MkDocs hook: the leaderboard's pages and the figures of ``results/`` (beside ``docs/``, not in
it) become files of the site under ``results/``. Pages link them as ``../results/...``, which
also resolves in the repository, so each page and figure has one copy."""

from __future__ import annotations

from pathlib import Path

from mkdocs.structure.files import File, Files, InclusionLevel

#: What of ``results/`` the site publishes (globs relative to it): the boards' pages and every figure.
MOUNTED = ("leaderboard/**/*.md", "**/*.png")


def results_files(results: Path, docs_dir: str, site_dir: str, use_directory_urls: bool) -> list[File]:
    """A site file for every file of ``results`` that ``MOUNTED`` names: its source ``../results/<path>``
    relative to ``docs_dir`` (how pages link it), its place in the site ``results/<path>``."""
    paths = sorted({p for pattern in MOUNTED for p in results.glob(pattern) if p.is_file()})
    files = []
    for path in paths:
        inside = f"results/{path.relative_to(results).as_posix()}"
        dest_uri = File(inside, None, site_dir, use_directory_urls).dest_uri
        files.append(
            File(
                f"../{inside}",
                docs_dir,
                site_dir,
                use_directory_urls,
                dest_uri=dest_uri,
                inclusion=InclusionLevel.INCLUDED,
            )
        )
    return files


def on_files(files: Files, config) -> Files:
    results = Path(config["docs_dir"]).parent / "results"  # what "../results/" from docs_dir reaches
    for file in results_files(results, config["docs_dir"], config["site_dir"], config["use_directory_urls"]):
        files.append(file)
    return files
