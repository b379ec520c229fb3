"""The documentation's own checks: the site checker (``tests/docs_check.py``) finds what it
is meant to find on small sites made to fail, the API reference lists every public name, and
the command-line reference is the parser's own help.

The built site itself is checked by ``make docs-check`` (Chromium, screenshots); the test
here that opens a page in Chromium is skipped where Chromium is not installed.
"""

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import wheelrail

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("docs_check", ROOT / "tests" / "docs_check.py")
docs_check = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(docs_check)


def _png(path, blank=False):
    from PIL import Image

    im = Image.new("RGB", (40, 30), "white")
    if not blank:
        for x in range(10, 30):
            im.putpixel((x, 15), (0, 0, 0))
    path.parent.mkdir(parents=True, exist_ok=True)
    im.save(path)


def _site(tmp_path, index_body, gallery_img="sphx_glr_plot_a_001.png"):
    root = tmp_path / "html"
    (root / "auto_examples").mkdir(parents=True)
    (root / "index.html").write_text(
        f"<html><body><h1 id='top'>Home</h1>{index_body}</body></html>")
    (root / "page.html").write_text("<html><body><h2 id='part'>Part</h2>"
                                    "<a href='index.html#top'>home</a></body></html>")
    (root / "auto_examples" / "plot_a.html").write_text(
        f"<html><body><h1>Example</h1><img src='../_images/{gallery_img}'></body></html>")
    _png(root / "_images" / "sphx_glr_plot_a_001.png")
    return root


def test_a_good_site_has_no_problems(tmp_path):
    root = _site(tmp_path, "<a href='page.html#part'>p</a> <a href='https://example.org/x'>x</a>"
                           "<a href='#top'>top</a> <a href='mailto:a@b.c'>m</a>")
    assert docs_check.broken_links(root) == []
    assert docs_check.gallery_problems(root) == []


def test_a_missing_file_and_a_missing_anchor_are_broken_links(tmp_path):
    root = _site(tmp_path, "<a href='nothere.html'>a</a> <a href='page.html#gone'>b</a>"
                           "<a href='#nowhere'>c</a> <img src='_images/none.png'>")
    problems = docs_check.broken_links(root)
    assert len(problems) == 4, problems
    assert any("no file" in p and "nothere.html" in p for p in problems)
    assert any("no anchor #gone in page.html" in p for p in problems)
    assert any("no anchor #nowhere in index.html" in p for p in problems)
    assert any("none.png" in p for p in problems)


def test_a_gallery_page_without_its_figure_or_with_a_blank_one_is_a_problem(tmp_path):
    root = _site(tmp_path, "", gallery_img="sphx_glr_plot_a_002.png")     # file not there
    (problem,) = docs_check.gallery_problems(root)
    assert "no file" in problem and "plot_a.html" in problem
    (root / "auto_examples" / "plot_b.html").write_text("<html><body><h1>B</h1></body></html>")
    _png(root / "_images" / "sphx_glr_plot_a_002.png", blank=True)
    problems = docs_check.gallery_problems(root)
    assert any("plot_a.html" in p and "blank" in p for p in problems)
    assert any(p == "plot_b.html: no figure" for p in problems)


def test_no_gallery_at_all_is_a_problem(tmp_path):
    root = _site(tmp_path, "")
    shutil.rmtree(root / "auto_examples")
    assert docs_check.gallery_problems(root) == [f"no gallery pages in {root / 'auto_examples'}"]


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium is not installed")
def test_chromium_renders_a_page_and_finds_one_that_does_not(tmp_path):
    root = _site(tmp_path, "<p>" + "words of the page " * 30 + "</p>")
    # a page whose text a script removes: the built file has it, what a person sees not
    (root / "empty.html").write_text(
        "<html><body><h1>Gone</h1><p>" + "text " * 50 + "</p>"
        "<script>document.body.innerHTML = '';</script></body></html>")
    shots = tmp_path / "shots"
    problems = docs_check.render_problems(root, shots, pages=["index.html", "empty.html",
                                                              "missing.html"])
    assert (shots / "index.png").is_file() and docs_check.png_problem(shots / "index.png") is None
    assert not [p for p in problems if p.startswith("index.html")], problems
    assert any(p.startswith("empty.html") and "heading" in p for p in problems), problems
    assert "missing.html: not built" in problems


def test_the_api_reference_lists_every_public_name():
    text = (ROOT / "docs" / "api" / "index.rst").read_text()
    listed = set(re.findall(r"^   ([A-Za-z_]\w*)$", text, re.M))
    public = set(wheelrail.__all__) - {"__version__"}
    assert public <= listed, sorted(public - listed)
    assert listed <= public | {"irregularities", "track_loads", "spectra", "studies", "results",
                               "plotting", "figures", "html", "extending"}, sorted(listed - public)
    assert "__version__" in text
    for name in re.findall(r"^   ([a-z_]+)$", text, re.M):             # the module pages
        if name not in public:
            assert (ROOT / "docs" / "api" / f"{name}.rst").is_file(), name


def test_the_cli_reference_is_the_parsers_help():
    sys.path.insert(0, str(ROOT / "docs" / "_ext"))
    try:
        import cli_reference
    finally:
        sys.path.remove(str(ROOT / "docs" / "_ext"))
    from wheelrail.cli import build_parser

    texts = cli_reference.help_texts()
    parser = build_parser()
    assert list(texts) == ["wheelrail"] + [f"wheelrail {c}" for c in parser.commands]
    assert {"wheelrail run", "wheelrail sweep", "wheelrail figure"} <= set(texts)
    assert "--speed KMH" in texts["wheelrail run"] and "--vary" in texts["wheelrail sweep"]
    for text in texts.values():      # 80 columns, but for a usage item argparse cannot break
        assert all(len(line) <= 80 or len(re.split(r"\s+(?=\[)", line.strip())) == 1
                   for line in text.splitlines())


def _make_tree(tmp_path):
    for name in ("Makefile", "pyproject.toml", "requirements/lock.txt", "requirements/docs.txt"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, tmp_path / name)
    (tmp_path / ".venv" / "bin").mkdir(parents=True)
    (tmp_path / ".venv" / "bin" / "python").symlink_to(sys.executable)
    later = (tmp_path / "requirements" / "docs.txt").stat().st_mtime + 10
    for stamp in (".installed", ".docs-installed"):
        (tmp_path / ".venv" / stamp).touch()
        os.utime(tmp_path / ".venv" / stamp, (later, later))
    return later


def _plan(tmp_path, target):
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    r = subprocess.run(["make", "--no-print-directory", "-n", target], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
def test_make_docs_installs_the_pinned_tools_once_and_builds_strictly(tmp_path):
    later = _make_tree(tmp_path)
    plan = _plan(tmp_path, "docs")
    assert "pip install" not in plan                            # installed: only the build
    assert "-m sphinx -b html -W" in plan and "docs build/docs/html" in plan
    os.utime(tmp_path / "requirements" / "docs.txt", (later + 10, later + 10))
    plan = _plan(tmp_path, "docs").splitlines()
    install = [i for i, line in enumerate(plan)
               if "pip install --quiet -r requirements/docs.txt" in line]
    build = [i for i, line in enumerate(plan) if "-m sphinx" in line]
    assert install and build and install[0] < build[0]         # a changed pin reinstalls first
    check = _plan(tmp_path, "docs-check")
    assert "tests/docs_check.py build/docs/html build/docs/screenshots" in check
    assert check.index("-m sphinx") < check.index("docs_check.py")   # built before checked
