"""The licence and citation files agree with the package, and the documentation points only
to what the repository holds."""

import re
import tomllib
from pathlib import Path

import pytest

from wheelrail._version import __version__

ROOT = Path(__file__).resolve().parent.parent
PAPER = ("A fast time-domain model for wheel/rail interaction demonstrated for the case of "
         "impact forces caused by wheel flats")


def test_license_is_the_mit_license_that_pyproject_declares():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT"
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License\n")
    assert "Copyright (c) 2026 the wheelrail developers" in text


def test_citation_cites_this_version_and_the_paper():
    yaml = pytest.importorskip("yaml")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0"
    assert cff["type"] == "software"
    assert str(cff["version"]) == __version__
    assert cff["license"] == "MIT"
    (paper,) = cff["references"]
    assert " ".join(paper["title"].split()) == PAPER
    assert [a["family-names"] for a in paper["authors"]] == ["Pieringer", "Kropp", "Nielsen"]


def test_docs_point_only_inside_the_repository():
    """No pointer to the reading notes outside the repository (their content is in
    docs/model.md), and every relative link of the README and docs/ resolves."""
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = path.read_text()
        assert "NOTES.md" not in text and "shared/paper" not in text, path.name
        for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", text):
            assert (path.parent / target).exists(), f"{path.name}: link to {target}"
    for path in sorted((ROOT / "src" / "wheelrail").rglob("*.py")):
        assert "NOTES.md" not in path.read_text(), path
