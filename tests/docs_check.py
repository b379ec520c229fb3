"""The built site checked as a person would see it (``make docs-check``).

Usage: ``python tests/docs_check.py build/docs/html build/docs/screenshots``

1. Every internal link of every built HTML page (``href`` and ``src`` to a local file, and
   the ``#anchor`` of a link into a page) resolves: the file exists and holds an element
   with that ``id``.
2. Every gallery page (``auto_examples/plot_*.html``) shows at least one figure, and the
   image file it names exists and is a PNG that is not blank.
3. The main pages open in headless Chromium (Debian's ``chromium``): the DOM Chromium builds
   holds the page's heading and its main text, and a screenshot of each goes to the
   screenshots folder, checked not to be blank.

Exit status 0 when all hold; 1 with one line per failure otherwise.  The checks 1 and 2 need
only the standard library (and Pillow for the PNG check); ``tests/test_docs_check.py`` runs
them on small sites made to fail.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

__all__ = ["PageParser", "parse_page", "broken_links", "gallery_problems", "png_problem",
           "chromium_command", "render_problems", "MAIN_PAGES", "main"]

#: the pages a person opens first, relative to the site's root
MAIN_PAGES = ["index.html", "getting-started.html", "guide/index.html", "guide/studies.html",
              "auto_examples/index.html", "auto_examples/plot_01_figure7.html",
              "auto_examples/plot_04_maintenance_map.html", "api/index.html",
              "api/generated/wheelrail.simulate.html", "api/generated/wheelrail.Model.html",
              "cli.html", "model.html", "validation.html"]


class PageParser(HTMLParser):
    """The links, image sources, element ids, first ``h1`` text and text of a page."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.links, self.images, self.ids = [], [], set()
        self.h1, self.text = "", []
        self._in_h1, self._skip = False, 0

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        for key in ("id", "name"):
            if attrs.get(key):
                self.ids.add(attrs[key])
        if tag in ("a", "link") and attrs.get("href"):
            self.links.append(attrs["href"])
        if tag in ("img", "script") and attrs.get("src"):
            self.links.append(attrs["src"])
        if tag == "img" and attrs.get("src"):
            self.images.append(attrs["src"])
        if tag == "h1":
            self._in_h1 = True
        if tag in ("script", "style"):
            self._skip += 1

    def handle_endtag(self, tag):
        if tag == "h1":
            self._in_h1 = False
        if tag in ("script", "style") and self._skip:
            self._skip -= 1

    def handle_data(self, data):
        if self._in_h1:
            self.h1 += data
        if not self._skip:
            self.text.append(data)


def parse_page(path: Path) -> PageParser:
    """A parsed HTML file.

    Parameters
    ----------
    path : Path
    """
    p = PageParser()
    p.feed(path.read_text(encoding="utf-8", errors="replace"))
    p.close()
    return p


def _local_target(page: Path, link: str):
    """(file, fragment) of a link to a local file, or None for an external link."""
    parts = urlsplit(link)
    if parts.scheme or parts.netloc or link.startswith(("mailto:", "javascript:", "data:")):
        return None
    target = page if not parts.path else (page.parent / unquote(parts.path)).resolve()
    if target.is_dir():
        target = target / "index.html"
    return target, unquote(parts.fragment)


def broken_links(root: Path) -> list[str]:
    """Internal links of every HTML file under ``root`` that do not resolve, as text lines.

    Parameters
    ----------
    root : Path
        The site's folder.
    """
    root = root.resolve()
    pages = {p.resolve(): parse_page(p) for p in sorted(root.rglob("*.html"))
             if "_static" not in p.relative_to(root).parts}     # the theme's templates
    problems = []
    for page, parsed in pages.items():
        for link in parsed.links:
            target = _local_target(page, link)
            if target is None:
                continue
            path, fragment = target
            where = f"{page.relative_to(root)}: link {link!r}"
            if not path.exists():
                problems.append(f"{where}: no file {path}")
            elif fragment and path.suffix == ".html":
                ids = pages[path].ids if path in pages else parse_page(path).ids
                if fragment not in ids:
                    problems.append(f"{where}: no anchor #{fragment} in {path.name}")
    return problems


def png_problem(path: Path) -> str | None:
    """Why a PNG is not a picture (missing, unreadable or blank: one colour), or None.

    Parameters
    ----------
    path : Path
    """
    from PIL import Image

    if not path.is_file():
        return f"no file {path}"
    try:
        with Image.open(path) as im:
            lo, hi = im.convert("L").getextrema()
    except Exception as error:              # noqa: BLE001 - any reason it is no image
        return f"{path.name} is not a readable image ({error})"
    if hi - lo < 16:
        return f"{path.name} is blank (grey levels {lo}..{hi})"
    return None


def gallery_problems(root: Path) -> list[str]:
    """Gallery pages without a figure, or whose figure file is missing or blank.

    Parameters
    ----------
    root : Path
        The site's folder.
    """
    pages = sorted((root / "auto_examples").glob("plot_*.html"))
    if not pages:
        return [f"no gallery pages in {root / 'auto_examples'}"]
    problems = []
    for page in pages:
        figures = [src for src in parse_page(page).images if "sphx_glr_" in src
                   and "thumb" not in src]
        if not figures:
            problems.append(f"{page.name}: no figure")
        for src in figures:
            why = png_problem((page.parent / unquote(urlsplit(src).path)).resolve())
            if why:
                problems.append(f"{page.name}: {why}")
    return problems


def chromium_command(profile: str) -> list[str]:
    """Chromium headless, offline, for a root user in a container.

    Parameters
    ----------
    profile : str
        A fresh user-data folder.
    """
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        raise SystemExit("docs_check: chromium is not installed (make chromium)")
    return [exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
            "--no-first-run", "--disable-background-networking", "--disable-component-update",
            "--disable-sync", "--hide-scrollbars", f"--user-data-dir={profile}",
            "--window-size=1440,1400"]


def render_problems(root: Path, shots: Path, pages=MAIN_PAGES) -> list[str]:
    """Open each page in headless Chromium: its DOM must hold the page's heading and text,
    and its screenshot (written to ``shots``) must not be blank.

    Parameters
    ----------
    root : Path
        The site's folder.
    shots : Path
        Folder for the screenshots (``index.png``, ``guide_studies.png``, ...).
    pages : sequence of str
        Pages relative to ``root``.
    """
    shots.mkdir(parents=True, exist_ok=True)
    problems = []
    with tempfile.TemporaryDirectory() as profile:
        base = chromium_command(profile)
        for rel in pages:
            page = (root / rel).resolve()
            if not page.is_file():
                problems.append(f"{rel}: not built")
                continue
            static = parse_page(page)
            url = page.as_uri()
            dom = subprocess.run(base + ["--dump-dom", url], capture_output=True, text=True,
                                 timeout=120)
            rendered = PageParser()
            rendered.feed(dom.stdout)
            heading = " ".join(static.h1.replace("\u00b6", "").split())
            if dom.returncode != 0 or not dom.stdout.strip():
                problems.append(f"{rel}: chromium rendered nothing (status {dom.returncode}: "
                                f"{dom.stderr.strip().splitlines()[-1:]})")
                continue
            if heading and heading not in " ".join(rendered.h1.replace("\u00b6", "").split()):
                problems.append(f"{rel}: the rendered page lacks its heading {heading!r}")
            words = len(" ".join(rendered.text).split())
            if words < 0.5 * len(" ".join(static.text).split()):
                problems.append(f"{rel}: the rendered page holds {words} words, less than half "
                                f"of the built page's")
            shot = shots / (rel.removesuffix(".html").replace("/", "_") + ".png")
            shot.unlink(missing_ok=True)
            r = subprocess.run(base + [f"--screenshot={shot}", url], capture_output=True,
                               text=True, timeout=120)
            why = png_problem(shot)
            if r.returncode != 0 or why:
                problems.append(f"{rel}: screenshot failed (status {r.returncode}): {why}")
    return problems


def main(argv=None) -> int:
    """Run the three checks; print the failures; exit status 0 or 1.

    Parameters
    ----------
    argv : list of str, optional
        ``[site_folder, screenshot_folder]``.
    """
    args = sys.argv[1:] if argv is None else argv
    root = Path(args[0] if args else "build/docs/html")
    shots = Path(args[1] if len(args) > 1 else root.parent / "screenshots")
    if not (root / "index.html").is_file():
        print(f"docs_check: no site in {root} (make docs)")
        return 1
    problems = broken_links(root) + gallery_problems(root) + render_problems(root, shots)
    n_pages = len(list(root.rglob("*.html")))
    n_gallery = len(list((root / "auto_examples").glob("plot_*.html")))
    for line in problems:
        print(f"docs_check: {line}")
    print(f"docs_check: {n_pages} pages, {n_gallery} gallery pages, {len(MAIN_PAGES)} opened in "
          f"Chromium, screenshots in {shots}: {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    sys.exit(main())
