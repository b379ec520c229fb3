"""The Makefile's set-up: a .venv made by an older or a broken Python is rebuilt, not kept.

Each test works on a copy of the Makefile in a temporary folder with stand-in interpreters
(small scripts run by this Python), so nothing is installed and the repository's own .venv
is never touched:

* ``old-python``: answers the version check like Python 3.9;
* ``base-python``: a Python >= 3.11 whose ``-m venv DIR`` writes ``DIR/bin/python``, which
  runs this Python but only records ``-m pip`` calls (no network).
"""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

pytestmark = pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")

OLD_PYTHON = f"""#!{sys.executable}
# stands for a Python 3.9: runs `-c CODE` with sys.version_info of 3.9
import sys
sys.version_info = (3, 9, 18, "final", 0)
assert sys.argv[1] == "-c", sys.argv
exec(sys.argv[2])
"""

VENV_PYTHON = f"""#!{sys.executable}
# the venv's interpreter: records pip calls, runs everything else with the real Python
import os, sys
if sys.argv[1:3] == ["-m", "pip"]:
    with open(os.path.join(os.path.dirname(__file__), "..", "pip.log"), "a") as f:
        f.write(" ".join(sys.argv[3:]) + "\\n")
    sys.exit(0)
os.execv({sys.executable!r}, [{sys.executable!r}] + sys.argv[1:])
"""

BASE_PYTHON = f"""#!{sys.executable}
# a Python >= 3.11 whose `-m venv DIR` makes DIR/bin/python (see VENV_PYTHON)
import os, sys
if sys.argv[1:3] == ["-m", "venv"]:
    bin_dir = os.path.join(sys.argv[3], "bin")
    os.makedirs(bin_dir, exist_ok=True)
    path = os.path.join(bin_dir, "python")
    with open(path, "w") as f:
        f.write({VENV_PYTHON!r})
    os.chmod(path, 0o755)
    sys.exit(0)
os.execv({sys.executable!r}, [{sys.executable!r}] + sys.argv[1:])
"""


def _script(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    path.chmod(0o755)
    return path


@pytest.fixture
def tree(tmp_path):
    """A copy of the Makefile and the files its set-up depends on, with the interpreters."""
    shutil.copy(ROOT / "Makefile", tmp_path / "Makefile")
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    (tmp_path / "requirements").mkdir()
    shutil.copy(ROOT / "requirements" / "lock.txt", tmp_path / "requirements" / "lock.txt")
    _script(tmp_path / "bin" / "old-python", OLD_PYTHON)
    _script(tmp_path / "bin" / "base-python", BASE_PYTHON)
    return tmp_path


def make(tree, *args):
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    return subprocess.run(["make", "--no-print-directory", *args], cwd=tree, env=env,
                          capture_output=True, text=True, timeout=120)


def _venv(tree, python_text):
    """A .venv whose interpreter is ``python_text``, installed (stamp newer than its inputs)."""
    _script(tree / ".venv" / "bin" / "python", python_text)
    (tree / ".venv" / "marker").write_text("the old venv")
    stamp = tree / ".venv" / ".installed"
    stamp.touch()
    later = (tree / "pyproject.toml").stat().st_mtime + 10
    os.utime(stamp, (later, later))


def _base(tree):
    return f"PYTHON={tree / 'bin' / 'base-python'}"


def test_a_good_venv_is_kept(tree):
    _venv(tree, VENV_PYTHON)
    r = make(tree, "-n", "setup", _base(tree))
    assert r.returncode == 0, r.stderr
    assert "venv" not in r.stdout and "pip" not in r.stdout, r.stdout


@pytest.mark.parametrize("python", [OLD_PYTHON, "#!/bin/sh\nexit 127\n"], ids=["python3.9", "broken"])
def test_a_venv_of_a_wrong_or_broken_python_is_rebuilt(tree, python):
    _venv(tree, python)
    plan = make(tree, "-n", "setup", _base(tree))
    assert plan.returncode == 0, plan.stderr
    assert "rm -rf .venv" in plan.stdout and "-m venv .venv" in plan.stdout, plan.stdout
    r = make(tree, "setup", _base(tree))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "rebuilding it" in r.stdout
    assert not (tree / ".venv" / "marker").exists()          # the old venv is gone
    assert (tree / ".venv" / ".installed").exists()
    pip = (tree / ".venv" / "pip.log").read_text().splitlines()
    assert pip == ["install --quiet --upgrade pip", "install --quiet -r requirements/lock.txt",
                   "install --quiet --no-deps -e ."]
    # and from then on it is kept
    again = make(tree, "-n", "setup", _base(tree))
    assert again.returncode == 0 and "venv" not in again.stdout, again.stdout


def test_an_old_base_python_is_refused_before_anything_is_removed(tree):
    _venv(tree, "#!/bin/sh\nexit 127\n")
    r = make(tree, "setup", f"PYTHON={tree / 'bin' / 'old-python'}")
    assert r.returncode != 0
    assert "is not Python >= 3.11" in r.stdout + r.stderr
    assert (tree / ".venv" / "marker").exists()


def test_the_default_python_skips_interpreters_that_do_not_run(tree):
    """On this kind of machine pyenv puts a `python3.13` shim on PATH that only prints an
    error: `command -v` finds it, so a search by name alone picked it and `make demo`
    failed on a fresh clone.  The search must take the first interpreter that runs and is
    >= 3.11, and say so when there is none."""
    shims = tree / "shims"
    _script(shims / "python3.11", "#!/bin/sh\necho 'pyenv: python3.11: command not found' >&2\nexit 127\n")
    _script(shims / "python3.12", OLD_PYTHON)
    _script(shims / "python3.13", BASE_PYTHON)
    env_path = f"{shims}:/usr/bin:/bin"
    env = {k: v for k, v in os.environ.items() if not k.startswith("MAKE")}
    env["PATH"] = env_path
    r = subprocess.run(["make", "--no-print-directory", "-n", "setup"], cwd=tree, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert f"{shims / 'python3.13'} -m venv .venv" in r.stdout, r.stdout
    for name in ("python3.11", "python3.12", "python3.13", "python3"):   # shadow every name
        _script(shims / name, OLD_PYTHON)
    r = subprocess.run(["make", "--no-print-directory", "setup"], cwd=tree, env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode != 0 and "no Python >= 3.11 found" in r.stdout + r.stderr
