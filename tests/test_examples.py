"""Every example of the gallery and every Python block of the user guide runs, so that none
can rot.

Each script runs in a subprocess with the Agg backend and ``WHEELRAIL_EXAMPLES_QUICK=1``
(the smaller grid the long studies take for the tests), as a user would run it; its output
must hold the numbers it prints.  The Python blocks of ``docs/getting-started.md`` and
``docs/guide/*.md`` run the same way, one script per page.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("plot_*.py"))
PAGES = [ROOT / "docs" / "getting-started.md", *sorted((ROOT / "docs" / "guide").glob("*.md"))]


#: runs a script as ``python SCRIPT`` would (``__name__ == "__main__"``), then reports how
#: many matplotlib figures it left open (``plt.show`` does nothing under Agg)
_RUNNER = """
import runpy, sys
import matplotlib.pyplot as plt
runpy.run_path(sys.argv[1], run_name="__main__")
print("FIGURES", len(plt.get_fignums()))
"""


def _run(path, cwd):
    env = dict(os.environ, MPLBACKEND="Agg", WHEELRAIL_EXAMPLES_QUICK="1")
    env.pop("DISPLAY", None)
    return subprocess.run([sys.executable, "-c", _RUNNER, str(path)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)


def _figures(stdout: str) -> int:
    return int(re.findall(r"^FIGURES (\d+)$", stdout, re.M)[-1])


def test_the_gallery_has_at_least_eight_examples_each_with_a_title_and_a_figure():
    assert len(EXAMPLES) >= 8
    for path in EXAMPLES:
        text = path.read_text()
        doc = text.split('"""')[1].strip().splitlines()
        assert set(doc[1]) == {"="} and len(doc[1]) >= len(doc[0]), path.name   # a title
        assert "import wheelrail as wr" in text, path.name                       # public API
        assert "plt.show()" in text or "plot_" in text, path.name                 # a figure


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs(path, tmp_path):
    r = _run(path, tmp_path)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-4000:]
    assert _figures(r.stdout) >= 1, f"{path.name} drew no figure"
    printed = r.stdout.rsplit("FIGURES", 1)[0]
    assert re.search(r"\d", printed), f"{path.name} printed no number"


def _python_blocks(page: Path) -> str:
    return "\n\n".join(re.findall(r"^```python\n(.*?)^```", page.read_text(), re.S | re.M))


def test_the_guide_pages_have_python_blocks():
    with_code = [p.name for p in PAGES if _python_blocks(p)]
    assert len(with_code) >= 8, with_code


def test_guide_python_blocks_run(tmp_path):
    """One subprocess runs every page's blocks (one script per page, each in a fresh
    namespace): the interpreter starts once, and a failure names its page."""
    scripts = []
    for page in PAGES:
        code = _python_blocks(page)
        if code:
            script = tmp_path / f"{page.stem}.py"
            script.write_text(code)
            scripts.append(script)
    runner = tmp_path / "all_pages.py"
    runner.write_text("import runpy, sys\n"
                      f"for path in {[str(s) for s in scripts]!r}:\n"
                      "    print('PAGE', path, flush=True)\n"
                      "    runpy.run_path(path, run_name='__main__')\n")
    r = _run(runner, tmp_path)
    ran = re.findall(r"^PAGE (.*)$", r.stdout, re.M)
    assert r.returncode == 0, f"{Path(ran[-1]).name if ran else '?'} failed:\n" + r.stderr[-4000:]
    assert len(ran) == len(scripts)
    for i, path in enumerate(ran):             # every page printed something of its own
        after = r.stdout.split(f"PAGE {path}\n", 1)[1]
        own = after.split("PAGE ", 1)[0] if i + 1 < len(ran) else after.rsplit("FIGURES", 1)[0]
        assert own.strip(), f"{Path(path).name} printed nothing"
