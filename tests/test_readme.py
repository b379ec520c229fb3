"""Every command and snippet of README.md runs; a failure names its README line.

What is taken from README.md
----------------------------
* shell commands: every line of the ```sh, ```bash and ```console blocks (in a console block
  the lines after ``$ ``; the lines up to the next ``$ `` are its expected output), joined
  over ``\\`` continuations, ``#`` comments removed; and inline code spans of the prose that
  start with ``wheelrail ``, ``python -m wheelrail ``, ``make `` or ``.ci/run`` (a command
  name alone, such as ``python -m wheelrail``, is not a command);
* Python snippets: every ```python block;
* configurations: every ```toml block.

How they run
------------
Each block runs in a temporary folder of its own (a command may read what an earlier one of
the same block wrote, e.g. ``figure fig6 --from fig6.nc``), every command even after one has
failed; the test then fails with the README line of each failure.

* ``wheelrail ...``: :func:`wheelrail.cli.main` in this process, which must return 0;
* ``python ...``: a subprocess with this interpreter's ``bin`` folder first on the PATH;
* Python snippets: ``exec`` in a fresh namespace (tracebacks show README line numbers);
* TOML blocks: loaded as a model (:meth:`wheelrail.Model.from_toml`), which must succeed;
* a console block's output is compared line by line with what the command printed; numbers
  followed by `` s`` (run times) are not compared.

Set-up commands are not run but checked: ``make TARGET`` must be a target of the Makefile,
``.ci/run`` must be executable and call ``make test``, and ``. .venv/bin/activate`` must name
the venv that the Makefile makes.

The user's own files
--------------------
Files that the README's commands read as the user's own are written first, into the block's
folder: ``mytrack.toml`` (the default model, :meth:`wheelrail.Model.to_toml`) and ``rail.csv``
(a rail roughness profile ``position,value`` [m]: a 2 um sine of 0.05 m wavelength over
X = -3 .. 3 m, which covers the run and its contact window).

Full-size studies on a reduced grid
-----------------------------------
A study command that the README marks with the comment ``# full size: N runs`` (N must be its
number of runs: flat types x depths x speeds x impact positions) runs on a reduced grid:
``--positions 2`` instead of its positions, and only the first and the last value of its
``--speeds`` and of its ``--depths`` (a range ``START:STOP:STEP`` becomes ``START,STOP``).
A study of more than :data:`MAX_UNMARKED_RUNS` runs without that mark fails the test, so that
no full-size study runs here unnoticed.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import re
import shlex
import subprocess
import sys
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"

#: the most runs a study command may have without the ``# full size`` mark
MAX_UNMARKED_RUNS = 100
#: what a full-size study runs with instead
REDUCED_POSITIONS = "2"

SHELL = ("sh", "bash", "console", "shell")


@dataclass
class Command:
    line: int                   # README line number (of the first line)
    text: str                   # the command, continuations joined, comment removed
    comment: str = ""           # its trailing comment
    expected: list = field(default_factory=list)   # console: the output shown


@dataclass
class Block:
    line: int                   # README line of the opening fence (or of the inline span)
    lang: str
    body: str = ""
    commands: list = field(default_factory=list)

    @property
    def id(self):
        return f"README.md:{self.line}:{self.lang}"


def _split_comment(line: str):
    """(command, comment) of a shell line; a # inside quotes is not a comment."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            return line[:i].rstrip(), line[i + 1:].strip()
    return line.rstrip(), ""


def _shell_commands(lines, first_line, console):
    """Commands of a shell block's lines (README numbering from ``first_line``)."""
    out = []
    pending = None
    for k, raw in enumerate(lines):
        n = first_line + k
        if pending is not None:
            text, comment = _split_comment(raw.strip())
            pending.text += " " + text.rstrip("\\").strip()
            pending.comment = (pending.comment + " " + comment).strip()
            if not text.endswith("\\"):
                out.append(pending)
                pending = None
            continue
        if console:
            if raw.startswith("$ "):
                raw = raw[2:]
            else:
                if out and raw.strip():
                    out[-1].expected.append(raw)
                continue
        text, comment = _split_comment(raw.strip())
        if not text:
            continue
        cmd = Command(n, text.rstrip("\\").strip(), comment)
        if text.endswith("\\"):
            pending = cmd
        else:
            out.append(cmd)
    assert pending is None, f"README.md:{pending.line}: a continued line without an end"
    return out


_INLINE = re.compile(r"`((?:wheelrail |python -m wheelrail |make |\.ci/run)[^`]*)`")


def readme_blocks(path: Path = README):
    """The blocks of the README that run, in order."""
    lines = path.read_text().splitlines()
    blocks = []
    i = 0
    while i < len(lines):
        m = re.match(r"^```(\w*)\s*$", lines[i])
        if m:
            j = i + 1
            while not lines[j].startswith("```"):
                j += 1
            lang, body = m.group(1), lines[i + 1:j]
            if lang in SHELL + ("python", "toml"):
                b = Block(i + 1, lang, "\n".join(body))
                if lang in SHELL:
                    b.commands = _shell_commands(body, i + 2, console=lang == "console")
                blocks.append(b)
            i = j + 1
            continue
        for m in _INLINE.finditer(lines[i]):
            blocks.append(Block(i + 1, "inline", commands=[Command(i + 1, m.group(1))]))
        i += 1
    return blocks


# ------------------------------------------------------------------------ study grid size
def _values(text: str) -> list:
    """Values of a command-line list: ``a,b,c`` or ``START:STOP:STEP`` (STOP included)."""
    if ":" in text:
        a, b, s = (float(v) for v in text.split(":"))
        n = int(math.floor((b - a) / s + 1e-9)) + 1
        return [a + k * s for k in range(n)]
    return [v for v in text.split(",") if v.strip()]


def _option(argv, name):
    for k, a in enumerate(argv):
        if a == name and k + 1 < len(argv):
            return argv[k + 1]
        if a.startswith(name + "="):
            return a.split("=", 1)[1]
    return None


def study_runs(argv) -> int | None:
    """Number of runs of a ``sweep`` or a study-figure command (None: not a study)."""
    if not argv:
        return None
    if argv[0] == "sweep":
        speeds, depths, flats = "", "0.9", "rounded"
    elif argv[:2] in (["figure", "fig6"], ["figure", "fig9"]) and _option(argv, "--from") is None:
        speeds, depths, flats = (("20:200:10", "0.9", "rounded,new") if argv[1] == "fig6"
                                 else ("100", "0.2:2.0:0.1", "rounded,new"))
    else:
        return None
    speeds = _option(argv, "--speeds") or speeds
    depths = _option(argv, "--depths") or depths
    flats = _option(argv, "--flat") or flats
    pos = _option(argv, "--positions") or "40"
    n_pos = int(pos) if re.fullmatch(r"\d+", pos) else len(_values(pos))
    return len(_values(speeds)) * len(_values(depths)) * len(_values(flats)) * n_pos


def _first_and_last(text: str) -> str:
    v = _values(text)
    if len(v) <= 2:
        return text
    fmt = (lambda x: f"{x:g}") if ":" in text else str
    return f"{fmt(v[0])},{fmt(v[-1])}"


def reduced(argv) -> list:
    """The reduced grid of a full-size study (see the module docstring)."""
    out = list(argv)
    for k, a in enumerate(out[:-1]):
        if a == "--positions":
            out[k + 1] = REDUCED_POSITIONS
        elif a in ("--speeds", "--depths"):
            out[k + 1] = _first_and_last(out[k + 1])
    return out


def test_the_reduction_rule():
    argv = shlex.split("sweep --speeds 20:200:10 --positions 40 --flat new,rounded")
    assert study_runs(argv) == 19 * 40 * 2
    small = reduced(argv)
    assert small == shlex.split("sweep --speeds 20,200 --positions 2 --flat new,rounded")
    assert study_runs(small) == 2 * 2 * 2
    argv = shlex.split("sweep --speeds 100 --depths 0.2:2.0:0.1 --flat new,rounded")
    assert study_runs(argv) == 19 * 40 * 2
    assert _option(reduced(argv), "--depths") == "0.2,2"
    assert study_runs(["figure", "fig6", "--from", "x.nc"]) is None


def test_the_extraction_finds_the_readme_examples():
    """The README's examples are all found (a change of the extraction cannot drop them)."""
    blocks = readme_blocks()
    langs = {b.lang for b in blocks}
    assert {"sh", "console", "python", "toml", "inline"} <= langs
    commands = [c.text for b in blocks for c in b.commands]
    assert "wheelrail run" in commands
    assert "make demo" in commands and "make test" in commands
    assert any(c.startswith("wheelrail sweep") for c in commands)
    continued = [c for b in blocks for c in b.commands if "--rail-joint" in c.text]
    assert continued and "--distance 20" in continued[0].text


# ---------------------------------------------------------------------------- running them
def _write_user_files(folder: Path) -> None:
    import wheelrail

    wheelrail.Model().to_toml(folder / "mytrack.toml")
    x = np.arange(-3.0, 3.0 + 1e-9, 1e-3)
    np.savetxt(folder / "rail.csv", np.column_stack([x, 2e-6 * np.sin(2 * np.pi * x / 0.05)]),
               delimiter=",", header="position,value", comments="")


def _makefile_targets() -> set:
    text = (ROOT / "Makefile").read_text()
    return set(re.findall(r"^([A-Za-z][\w.-]*)\s*:(?!=)", text, flags=re.M))


def _check_setup(argv) -> str | None:
    """Check a set-up command instead of running it; an error message or None."""
    if argv[0] == "make":
        missing = [t for t in argv[1:] if not t.startswith("-") and "=" not in t
                   and t not in _makefile_targets()]
        return f"no Makefile target {missing}" if missing else None
    if argv[0] == ".ci/run":
        path = ROOT / ".ci" / "run"
        if not (path.exists() and os.access(path, os.X_OK)):
            return ".ci/run is missing or not executable"
        return None if "make test" in path.read_text() else ".ci/run does not call make test"
    if argv[0] in (".", "source"):
        venv = re.search(r"^VENV\s*:?=\s*(\S+)", (ROOT / "Makefile").read_text(), flags=re.M)
        ok = venv and argv[1:] == [f"{venv.group(1)}/bin/activate"]
        return None if ok else f"{argv[1:]} is not the activate script of the Makefile's venv"
    return f"{argv[0]} is not a set-up command the README test knows"


SETUP = ("make", ".ci/run", ".", "source", "git", "pip")


def _normalise(line: str) -> str:
    return re.sub(r"\d+(\.\d+)?(?= s\b)", "<t>", line.rstrip())


def _run_wheelrail(argv, folder):
    from wheelrail.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.chdir(folder), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as exc:               # argparse: --help (0) or a usage error (2)
            rc = exc.code if isinstance(exc.code, int) else 1
        except Exception:
            err.write(traceback.format_exc())
            rc = 1
    import matplotlib.pyplot as plt

    plt.close("all")
    return rc, out.getvalue(), err.getvalue()


def _run_python(argv, folder):
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    r = subprocess.run(argv, cwd=folder, env=env, capture_output=True, text=True, timeout=600)
    return r.returncode, r.stdout, r.stderr


def run_command(cmd: Command, folder: Path) -> str | None:
    """Run one README command in ``folder``; an error message or None."""
    argv = shlex.split(cmd.text)
    if argv[0] in SETUP:
        return _check_setup(argv)
    if argv[0] == "wheelrail":
        args = argv[1:]
        runs = study_runs(args)
        mark = re.search(r"full size: (\d+) runs", cmd.comment)
        if mark:
            if runs != int(mark.group(1)):
                return f"marked '# full size: {mark.group(1)} runs' but it has {runs} runs"
            args = reduced(args)
        elif runs is not None and runs > MAX_UNMARKED_RUNS:
            return (f"a study of {runs} runs without the comment '# full size: {runs} runs' "
                    f"(the README test would run it whole)")
        rc, out, err = _run_wheelrail(args, folder)
    elif argv[0] == "python":
        rc, out, err = _run_python([sys.executable, *argv[1:]], folder)
    else:
        return f"the README test does not know how to run {argv[0]!r}"
    if rc != 0:
        tail = (err.strip() or out.strip()).splitlines()[-3:]
        return f"exit status {rc}: " + " | ".join(tail)
    if cmd.expected:
        shown = [_normalise(s) for s in cmd.expected]
        got = [_normalise(s) for s in out.splitlines() if s.strip()]
        if got != shown:
            return "printed\n    " + "\n    ".join(got) + "\n  the README shows\n    " + \
                   "\n    ".join(shown)
    return None


def run_python_block(block: Block, folder: Path) -> str | None:
    code = compile("\n" * block.line + block.body, str(README), "exec")
    with contextlib.chdir(folder):
        try:
            exec(code, {"__name__": "__readme__"})
        except Exception as exc:
            tb = traceback.extract_tb(exc.__traceback__)
            lines = [f.lineno for f in tb if f.filename == str(README)]
            where = lines[-1] if lines else block.line
            return f"line {where}: {type(exc).__name__}: {exc}"
        finally:
            import matplotlib.pyplot as plt

            plt.close("all")
    return None


def run_toml_block(block: Block, folder: Path) -> str | None:
    from wheelrail import Model

    path = folder / "readme.toml"
    path.write_text(block.body + "\n")
    try:
        Model.from_toml(path)
    except Exception as exc:
        return f"{type(exc).__name__}: {exc}"
    return None


BLOCKS = readme_blocks()


@pytest.mark.parametrize("block", BLOCKS, ids=[b.id for b in BLOCKS])
def test_readme_block_runs(block, tmp_path):
    _write_user_files(tmp_path)
    failures = []
    if block.lang == "python":
        msg = run_python_block(block, tmp_path)
        if msg:
            failures.append(f"README.md:{block.line + 1}: python block: {msg}")
    elif block.lang == "toml":
        msg = run_toml_block(block, tmp_path)
        if msg:
            failures.append(f"README.md:{block.line + 1}: TOML block: {msg}")
    else:
        for cmd in block.commands:
            msg = run_command(cmd, tmp_path)
            if msg:
                failures.append(f"README.md:{cmd.line}: {cmd.text}\n  {msg}")
    assert not failures, "\n".join(failures)
