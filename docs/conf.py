"""Sphinx configuration of the wheelrail documentation (``make docs``).

Built offline: nothing is fetched (no intersphinx, MathJax not needed: the equations are
plain text as in the Markdown pages).  The API reference comes from the numpydoc docstrings,
the command-line reference from the argument parser (``_ext/cli_reference.py``) and the
examples gallery from running ``examples/*.py`` (sphinx-gallery).
"""

import os
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))
os.environ.setdefault("MPLBACKEND", "Agg")

import wheelrail  # noqa: E402

project = "wheelrail"
author = "wheelrail contributors"
copyright = "wheelrail contributors, MIT licence"
version = release = wheelrail.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "cli_reference",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "**.ipynb_checkpoints", "auto_examples/*.ipynb",
                    "auto_examples/*.py", "auto_examples/*.zip", "auto_examples/*.json",
                    "auto_examples/*.md5"]
templates_path = ["_templates"]   # a class page: its own members, not str's

# Markdown pages (the model, validation and accuracy pages, the guide): GitHub-style heading
# anchors, so that links such as model.md#choices work on GitHub and in the site alike
myst_heading_anchors = 3
myst_enable_extensions = []

autosummary_generate = True
autodoc_default_options = {"members": True, "show-inheritance": False}
autodoc_typehints = "none"              # the numpydoc sections give types and units
numpydoc_show_class_members = False
numpydoc_validation_checks = set()
numpydoc_xref_param_type = False

sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",       # run every example
    "download_all_examples": False,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "plot_gallery": "True",
    "abort_on_example_error": True,
    "min_reported_time": 1,
    "within_subsection_order": "FileNameSortKey",     # plot_01 ... plot_09, as numbered
}

html_theme = "pydata_sphinx_theme"
html_title = f"wheelrail {release}"
html_theme_options = {
    "navbar_align": "left",
    "show_toc_level": 2,
    "navigation_with_keys": False,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_sidebars = {"index": [], "getting-started": [], "cli": []}   # pages with no siblings
html_static_path = ["_static"]
html_css_files = ["wheelrail.css"]
html_show_sourcelink = False


# The docstrings write formulas as plain text, as a terminal shows them: ``|X - X0|`` and
# ``(flat, depth, speed, *vary)``.  For reST those marks would start a substitution or an
# emphasis; they are escaped here, in the text Sphinx reads, not in the sources.
_ABS = re.compile(r"\|([A-Za-z0-9_ ]+ - [A-Za-z0-9_ ]+)\|")
_STAR = re.compile(r"(?<![*\\\w])\*(?=[A-Za-z_]\w*(?![\w*]))")     # *vary, not *emphasis*
_LITERAL = re.compile(r"(``.+?``)")


def _plain_text_formulas(app, what, name, obj, options, lines):
    for i, line in enumerate(lines):
        parts = _LITERAL.split(line)            # the odd parts are literals: kept as they are
        lines[i] = "".join(p if k % 2 else _STAR.sub(r"\\*", _ABS.sub(r"\\|\1\\|", p))
                           for k, p in enumerate(parts))


def setup(app):
    app.connect("autodoc-process-docstring", _plain_text_formulas)
