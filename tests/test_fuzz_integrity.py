"""Hostile input to stored results, files and messages: each ends in status 2 with one line and
no traceback, and writes nothing.

The inputs that were tracebacks (a ``--set`` into a list of irregularities, a track without
pad support, ``figure contact-models --from`` a text or empty file), that replaced files
without asking (``run --out``/``--plot``/``--spectrum`` of an existing file), that ran over
another study (a locked ``sweep --out``) or that misled (``--limit 1e308``,
``--extra-flat angle=-1``, ``--preload 10000``, an undamped track).  They run in-process
through :func:`wheelrail.cli.main`.
"""

import os

import pytest

from wheelrail.cli import main

pytestmark = pytest.mark.usefixtures("isolated_greens_cache")

#: (argv, words the one line must hold); ``{in}`` is the folder of the input files,
#: ``{out}`` an empty folder of the case's own
CASES = [
    (["run", "--flat", "none", "--rail-roughness", "spectrum:iso3095", "--set",
      "irregularities.rail_roughness.level_offset=-5"], "is a list of items"),
    (["run", "--flat", "none", "--rail-joint", "x=1,length=0.1,depth=1e-3", "--set",
      "irregularities.rail_joints.depth=1"], "--rail-joint"),
    (["run", "--track-loads", "--start", "static", "--set", "track.pad_stiffness=1e-300",
      "--out", "{out}/r.nc"], "no static equilibrium"),
    (["figure", "contact-models", "--from", "{in}/text.nc", "--out", "{out}/f.png"],
     "not a NetCDF file"),
    (["figure", "contact-models", "--from", "{in}/empty.nc", "--out", "{out}/f.png"],
     "not a NetCDF file"),
    (["figure", "fig6", "--from", "{in}/empty.nc", "--out", "{out}/f.png"], "not a NetCDF file"),
    (["figure", "map", "--from", "{in}/text.nc", "--limit", "1e308", "--out", "{out}/f.png"],
     "kN"),
    (["run", "--flat", "none", "--out", "{in}/existing.nc"], "give --overwrite"),
    (["run", "--flat", "none", "--plot", "{in}/existing.png"], "give --overwrite"),
    (["run", "--flat", "none", "--spectrum", "{in}/existing.png"], "give --overwrite"),
    (["run", "--overwrite"], "--overwrite"),
    (["run", "--extra-flat", "angle=-1"], "extra_flats[0].angle"),
    (["run", "--preload", "10000", "--out", "{out}/r.nc"], "Wheel.preload = 1e+07 N"),
    (["run", "--set", "track.pad_damping=0", "--set", "track.ballast_damping=0", "--out",
      "{out}/r.nc"], "no damping"),
    (["sweep", "--speeds", "50", "--positions", "1", "--workers", "1", "--quiet", "--out",
      "{in}/locked.nc"], "another study"),
]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("inputs")
    (folder / "text.nc").write_text("not NetCDF\n")
    (folder / "empty.nc").write_bytes(b"")
    (folder / "existing.nc").write_bytes(b"a finished study")
    (folder / "existing.png").write_bytes(b"a figure")
    # a study of this very process writes to locked.nc
    (folder / ".locked.nc.lock").write_text(f"{os.getpid()}\n")   # store.lock_path
    return folder


@pytest.mark.parametrize("argv, words", CASES, ids=[" ".join(a)[:80] for a, _ in CASES])
def test_hostile_input_is_one_line(argv, words, inputs, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    argv = [a.replace("{in}", str(inputs)).replace("{out}", str(out)) for a in argv]
    before = {p.name: p.read_bytes() for p in inputs.iterdir()}
    assert main(argv) == 2
    captured = capsys.readouterr()
    # a warning about a likely unit slip may come before the error, each on one line, and
    # the note that a kernel compiles (the first run of a process with numba's cache cold)
    err = "\n".join(line for line in captured.err.strip().splitlines()
                    if not line.startswith(("wheelrail: warning: ", "wheelrail: compiling")))
    assert len(err.splitlines()) == 1 and "Traceback" not in captured.err, captured.err
    assert err.startswith("wheelrail: error: ") and words in err, err
    assert not list(out.iterdir())
    assert {p.name: p.read_bytes() for p in inputs.iterdir()} == before
