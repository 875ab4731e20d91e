"""MkDocs hook: after the build, every relative link and image of every page must reach a file
of the built site, or the build fails. mkdocs' own link validation misses a page's image that is
in docs/ but excluded from the site (``exclude_docs``), and links written as raw HTML."""

from __future__ import annotations

import posixpath
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

from mkdocs.exceptions import PluginError

ATTRIBUTES = {"a": "href", "img": "src", "link": "href", "script": "src", "source": "src", "iframe": "src"}


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        wanted = ATTRIBUTES.get(tag)
        for name, value in attrs:
            if name == wanted and value:
                self.links.append(value)


def broken_links(site: Path) -> list[str]:
    """``page: link`` for every relative link or image of the HTML files under ``site`` whose
    target is not a file of ``site`` (a folder counts through its index.html)."""
    broken = []
    for page in sorted(site.rglob("*.html")):
        parser = _Links()
        parser.feed(page.read_text(encoding="utf-8", errors="replace"))
        for link in parser.links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or not parts.path:  # external, or an anchor on the page
                continue
            base = site if parts.path.startswith("/") else page.parent  # 404.html links from the root
            target = Path(posixpath.normpath(str(base / unquote(parts.path).lstrip("/"))))
            if target.is_dir():
                target = target / "index.html"
            if not target.is_file():
                broken.append(f"{page.relative_to(site)}: {link}")
    return broken


def on_post_build(config) -> None:
    broken = broken_links(Path(config["site_dir"]))
    if broken:
        raise PluginError("links or images that reach no file of the site:\n  " + "\n  ".join(broken))
