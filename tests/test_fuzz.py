"""Hostile input for every command: each ends in status 2 with one short message, or in
status 0 where the input is legitimate; never in a traceback, and a failed command writes
nothing.

The cases run in-process through :func:`wheelrail.cli.main` (milliseconds each); a few run
the real entry point in a subprocess.  Every case is counted in :data:`COUNTS` (tried,
handled: ended as expected); the last test checks and prints the counts, so a run of this
module reports how many inputs it tried.
"""

import json
import os
import subprocess
import sys

import pytest

from wheelrail.cli import main

#: what the module tried: inputs ("tried"), those that ended as expected ("handled"), and
#: per command; checked and printed by the last test
COUNTS = {"tried": 0, "handled": 0, "skipped": 0, "commands": {}}


def _tried(kind):
    """Count one input of ``kind`` (a command, "entry point" or "python api") as tried."""
    COUNTS["tried"] += 1
    COUNTS["commands"][kind] = COUNTS["commands"].get(kind, 0) + 1

#: the numeric options that set one model field (run, verify, config) and values none of
#: them takes: not a number, not finite, negative, absurdly large or below the smallest float
_NUMERIC = ["--speed", "--depth", "--length", "--impact-position", "--dt", "--half-window",
            "--radius", "--axle-load", "--preload", "--pad-stiffness", "--distance",
            "--run-in"]
_BAD_NUMBERS = ["nan", "inf", "-inf", "-1", "-1e-5", "1e308", "1e999", "abc", "", "1,2",
                "0x1p3", "--"]
#: values that some options take and others refuse (each checked through ``config``)
_EDGE_NUMBERS = ["0", "1e-320", "-0"]

#: study options and values none of them takes
_LISTS = ["--speeds", "--depths", "--positions"]
_BAD_LISTS = ["", ",", "a,b", "1,,x", "nan", "inf", "1,inf", "-inf:0:1", "0:inf:1", "1:2",
              "1:2:3:4", "200:20:10", "20:200:0", "20:200:-1", "1e308:1.7e308:1e300",
              "0:1e9:1", "1:1e-300:1e-320", "50,50", "1e999", "0x10", "::", "1:2:nan",
              ",".join(str(i) for i in range(1, 1102)), "1 2", "+-1"]


def _cases():
    """(id, argv, status) of every input; ``{in}`` stands for the folder of the input files,
    ``{out}`` for an empty folder of the case's own."""
    cases = []

    def add(status, *argv, name=None):
        cases.append(pytest.param(list(argv), status, id=name or " ".join(argv)[:90]))

    # -------- the command line itself
    add(0, "--version")
    add(0, "--help")
    add(2)                                            # no command: the help, status 2
    add(2, "simulate")
    add(2, "--speed", "50")
    for cmd in ("run", "verify", "sweep", "figure", "config"):
        add(0, cmd, "--help")
        add(2, cmd, "--no-such-option")
        add(2, cmd, "--speed")                        # an option without its value
        add(2, cmd, "positional", "junk")
    # -------- numbers of single fields: run (and a few through verify and config)
    for opt in _NUMERIC:
        for v in _BAD_NUMBERS:
            add(2, "run", opt, v, "--out", "{out}/r.nc")
        for v in _EDGE_NUMBERS:
            ok = (opt, v) in {("--impact-position", "0"), ("--impact-position", "1e-320"),
                              ("--impact-position", "-0"), ("--speed", "1e-320"),
                              ("--dt", "1e-320"), ("--run-in", "1e-320"),
                              ("--pad-stiffness", "1e-320")}
            add(0 if ok else 2, "config", opt, v)
    for opt in ("--speed", "--dt", "--radius", "--depth"):
        for v in ("nan", "-1", "1e999", "x"):
            add(2, "verify", opt, v)
    for opt in ("--max-memory", "--max-time"):
        for v in _BAD_NUMBERS + ["0", "1e-320", "-0"]:
            if (opt, v) != ("--max-time", "1e308"):            # a limit that lets all through
                add(2, "run", opt, v, "--out", "{out}/r.nc")
        for v in ("nan", "0", "-3"):
            add(2, "verify", opt, v)
            add(2, "sweep", "--speeds", "50", opt, v)
            add(2, "figure", "fig7", "--out", "{out}/f.png", opt, v)
    add(2, "run", "--max-memory", "1e6")              # more than this machine has
    add(2, "run", "--max-memory", "0.001")            # the default run needs more
    add(2, "run", "--max-time", "1e-6")               # ... and takes longer
    add(2, "run", "--speed", "1e-320")                # estimates of absurd runs, not overflows
    add(2, "run", "--dt", "1e-320")
    add(2, "run", "--speed", "0.01", "--dt", "1e-9")
    add(2, "verify", "--speed", "0.01")
    add(2, "run", "--solver", "direct", "--dt", "1e-8")
    add(2, "run", "--solver", "magic")
    add(2, "run", "--flat", "square")
    add(2, "run", "--flat", "")
    add(2, "run", "--flat", "NEW")
    add(2, "run", "--seed", "1.5", "--rail-roughness", "spectrum:iso3095")
    add(2, "run", "--seed", "-1", "--rail-roughness", "spectrum:iso3095")
    add(2, "run", "--seed", "99999999999999999999999", "--rail-roughness", "spectrum:iso3095")
    add(2, "run", "--seed", "3")                      # no spectrum uses it
    # -------- --set: keys and values
    for s in ("run.speed", "run.speed=", "=1", "speed=1", "run.speeed=1", "runn.speed=1",
              "run.speed.x=1", "run..speed=1", ".speed=1", "run.speed=fast", "run.speed=[1,2]",
              "run.speed={a=1}", "run.speed=true", "run.speed=nan", "run.speed=inf",
              "run.speed=-inf", "run.speed=1e999", "run.speed='1'", "run.n_positions=1.5",
              "run.n_positions=99999999999999999999", "run.n_positions=-3", "flat.kind=square",
              "flat.kind=3", "flat.kind=[1]", "wheel.radius=0", "track.n_bays=1e9",
              "track.n_bays=3", "contact.poisson_ratio=0.5", "irregularities=1",
              "irregularities.rail_roughness=5", "irregularities.rail_roughness=[5]",
              "irregularities.rail_joints=[{x=1}]", "irregularities.extra_flats=[{angle=nan}]",
              "irregularities.out_of_roundness=7", "irregularities.nothing=1",
              "wheel.contact_mass=1e-320", "wheel.mass=1e-320", "track.shear_stiffness=1e-320",
              "track.mass_per_length=1e-320", "track.sleeper_mass=1e-320",
              "track.bending_stiffness=1e-320", "run.greens_duration=1e-320",
              "contact.spring_spacing=1e-320", "wheel.preload=1e-320"):
        add(2, "run", "--set", s, "--out", "{out}/r.nc")
    add(2, "run", "--set", "run.speed=20", "--speed", "50")      # one field, two options
    add(2, "run", "--axle-load", "20", "--preload", "100")        # exclusive
    add(2, "run", "--flat", "none", "--depth", "1")               # no effect
    add(2, "run", "--flat", "new", "--length", "50")
    add(2, "run", "--springs")
    add(2, "run", "--distance", "3", "--set", "run.run_out=1")
    add(2, "run", "--radius", "60", "--length", "50")             # no run-in fits
    add(2, "run", "--half-window", "5", "--flat", "new", "--depth", "2")
    # -------- loads on the track and contact models
    for opt in ("--sleepers", "--rail-points"):
        for v in ("", ",", "nan", "inf", "abc", "0,x", "1e308", "-1e308", "1e999", "0.1 0.2",
                  "--"):
            add(2, "run", opt, v, "--out", "{out}/r.nc")
    for v in ("0.3", "0.65,0.7", "13", "-6.5"):                   # not sleepers, or too far
        add(2, "run", "--sleepers", v, "--out", "{out}/r.nc")
    add(2, "run", "--rail-points", "30", "--out", "{out}/r.nc")
    add(2, "run", "--track-loads", "--set", "run.n_positions=16", "--out", "{out}/r.nc")
    add(2, "run", "--track-loads", "--max-memory", "0.02", "--out", "{out}/r.nc")
    for opt, v in (("--contact", "bogus"), ("--contact", ""), ("--contact", "Hertz"),
                   ("--mapping", "both"), ("--mapping", "")):
        add(2, "run", opt, v, "--out", "{out}/r.nc")
    # -------- roughness and irregularities
    for src in ("", "spectrum:", "spectrum:nosuch", "sine:", "sine:1", "sine:a,b", "sine:1,2,3",
                "sine:nan,1e-6", "sine:0,1e-6", "sine:-1,1e-6", "sine:1,inf", "sine:1e-320,1",
                "{in}/missing.csv", "{in}", "{in}/junk.csv", "{in}/text.csv", "{in}/nan.csv",
                "{in}/one.csv", "{in}/huge.csv", "{in}/unsorted.csv", "{in}/empty.csv",
                "{in}/columns.csv", "{in}/short.csv"):
        add(2, "run", "--rail-roughness", src, "--out", "{out}/r.nc")
    add(2, "run", "--wheel-roughness", "sine:1e-9,1e-6")
    add(2, "run", "--wheel-roughness", "{in}/junk.csv")
    for j in ("", "x", "x=1", "x=1,length=0.5", "x=1,length=0.5,depth=1e-3,angle=0.01",
              "x=nan,length=0.5,depth=1e-3", "x=1,length=-1,depth=1e-3", "x=1,length=0.5,depth=1",
              "x=1,length=0.5,depth=1e-3,color=red", "x=1e308,length=0.5,depth=1e-3",
              "x=-5,length=0.5,depth=1e-3", "x=500,length=0.5,depth=1e-3", "x==1"):
        add(2, "run", "--flat", "none", "--rail-joint", j)
    for d in ("", "x=1,length=0.02", "x=1,length=0.02,height=nan", "x=1,length=0,height=1e-3",
              "x=1,length=0.02,height=1e-3,shape=square", "x=1,length=0.02,height=1"):
        add(2, "run", "--flat", "none", "--rail-defect", d)
    for e in ("", "angle=", "angle=nan", "angle=100", "angle=1,kind=none", "angle=1,kind=square",
              "angle=1,depth=0", "angle=1,depth=5e-321", "angle=1,depth=1", "angle=1,length=5",
              "angle=1,kind=rounded,length=1e-3", "depth=1e-3"):
        add(2, "run", "--extra-flat", e)
    for o in ("", "2", "x,1e-5", "2,nan", "0,1e-5", "-2,1e-5", "1e9,1e-5", "2,1", "2,1e-5,nan",
              "2,1e-5,0,9", "{in}/missing.csv", "{in}/junk.csv"):
        add(2, "run", "--out-of-roundness", o)
    add(2, "run", "--out-of-roundness", "{in}/one.csv", "--out-of-roundness", "{in}/two.csv")
    # -------- config files
    for f in ("missing.toml", "folder.toml", "syntax.toml", "types.toml", "unknown_key.toml",
              "unknown_section.toml", "not_table.toml", "binary.toml", "nan.toml", "inf.toml",
              "huge_int.toml", "bool.toml", "array.toml", "nested.toml", "irr_type.toml",
              "irr_key.toml", "kind.toml", "kind_int.toml", "utf16.toml", "bad_path.toml",
              "unreadable.toml"):
        for cmd in (["run"], ["verify"], ["config"], ["sweep", "--speeds", "50"],
                    ["figure", "fig7", "--out", "{out}/f.png"]):
            add(2, *cmd, "--config", "{in}/" + f, name=f"{cmd[0]} --config {f}")
    add(0, "config", "--config", "{in}/empty.toml")
    add(0, "config", "--config", "{in}/good.toml")
    # -------- output paths
    for cmd, opt, good in ((["run"], "--out", ".nc"), (["run"], "--plot", ".png"),
                           (["run"], "--spectrum", ".pdf"), (["sweep", "--speeds", "50"], "--out", ".nc"),
                           (["figure", "fig7"], "--out", ".svg")):
        extra = [] if opt == "--out" or cmd[0] != "figure" else []
        for path in ("{out}/missing/x" + good, "{out}", "{out}/", "{out}/x.txt", "{out}/x",
                     "{out}/x.jpg" if good != ".nc" else "{out}/x.png", "{in}/good.toml/x" + good,
                     "", "{in}/readonly/x" + good):
            add(2, *cmd, opt, path, *extra, name=f"{cmd[0]} {opt} {path}")
    add(2, "figure", "fig7")                                      # --out is required
    add(2, "run", "--plot", "{out}/a.png", "--spectrum", "{out}/a.png")
    add(2, "run", "--out", "{out}/a.nc", "--plot", "{out}/a.nc")
    add(2, "figure", "fig6", "--out", "{out}/f.png", "--save", "{out}/s.png")
    add(2, "figure", "fig6", "--out", "{out}/f.png", "--save", "{out}/missing/s.nc")
    for f in ("missing.nc", "run.nc", "junk.nc", "empty.nc", "text.nc", "", "readonly"):
        add(2, "figure", "fig6", "--out", "{out}/f.png", "--from", "{in}/" + f)
        add(2, "figure", "fig9", "--out", "{out}/f.png", "--from", "{in}/" + f)
    add(2, "figure", "fig9", "--out", "{out}/f.png", "--from", "{in}/speeds.nc")
    add(2, "figure", "fig6", "--out", "{out}/f.png", "--from", "{in}/speeds.nc", "--speeds", "50")
    add(2, "figure", "fig7", "--out", "{out}/f.png", "--from", "{in}/speeds.nc")
    add(2, "config", "{out}/m.png")
    add(2, "config", "{out}/missing/m.toml")
    add(2, "config", "{out}")
    add(2, "config", "{in}/good.toml")                            # exists, no --force
    add(2, "config", "--force")                                   # no FILE to overwrite
    add(2, "config", "{in}/readonly/m.toml")
    add(0, "config", "{out}/m.toml")
    # -------- studies: grid, flats, lengths, vary, workers, scheduler
    for opt in _LISTS:
        for v in _BAD_LISTS:
            add(2, "sweep", "--speeds", "50", opt, v, "--out", "{out}/s.nc", name=f"sweep {opt} {v[:40]}")
    for v in ("0", "-1", "1001", "99999999999999999999", "1.5e3", "1,1"):
        add(2, "sweep", "--speeds", "50", "--positions", v)
    for v in ("600", "0", "-50", "50,600"):
        add(2, "sweep", "--speeds", v)
        add(2, "figure", "fig6", "--out", "{out}/f.png", "--speeds", v)
    for v in ("20", "0", "1e-320", "0.5,20"):
        add(2, "sweep", "--speeds", "50", "--flat", "new", "--depths", v)
        add(2, "figure", "fig9", "--out", "{out}/f.png", "--depths", v)
    add(2, "sweep")                                               # --speeds required
    for f in ("", ",", "square", "new,square", "new,new", "NEW", " , "):
        add(2, "sweep", "--speeds", "50", "--flat", f)
    add(2, "sweep", "--speeds", "50", "--flat", "none", "--depths", "0.5,1")
    add(2, "sweep", "--speeds", "50", "--flat", "new", "--length", "50")
    add(2, "sweep", "--speeds", "50", "--length", "50", "--length-ratio", "2")
    for v in ("nan", "0.5", "1", "-2", "inf"):
        add(2, "sweep", "--speeds", "50", "--length-ratio", v)
    for v in ("nan", "0", "5000", "-1"):
        add(2, "sweep", "--speeds", "50", "--positions", "1", "--length", v)
    for v in ("", "x", "=1", "track.pad_stiffness", "track.pad_stiffness=", "track.pad_stiffness=a",
              "track.pad_stiffness=nan", "track.pad_stiffness=-1", "track.pad_stiffnes=1e8",
              "run.speed=10,20", "flat.depth=1e-3", "track.n_bays=13.5", "nosection.x=1",
              "track.pad_stiffness=1e8,1e8", "track.pad_stiffness=0:inf:1"):
        add(2, "sweep", "--speeds", "50", "--positions", "1", "--vary", v)
    add(2, "sweep", "--speeds", "50", "--vary", "track.pad_stiffness=1e8",
        "--vary", "track.pad_stiffness=2e8")
    for w in ("0", "-1", "1.5", "x", "nan"):
        add(2, "sweep", "--speeds", "50", "--workers", w)
    for s in ("not a url", "notaurl", "tcp://", "tcp://host", "http://host:1", "host:99999",
              "host:0", "tcp://h o st:8786", ""):
        add(2, "sweep", "--speeds", "50", "--positions", "1", "--scheduler", s)
        add(2, "figure", "fig6", "--out", "{out}/f.png", "--scheduler", s)
    # -------- figures: names and options a figure does not take
    add(2, "figure", "fig10", "--out", "{out}/f.png")
    add(2, "figure", "", "--out", "{out}/f.png")
    add(2, "figure", "receptance", "--out", "{out}/f.png", "--frequencies", "1")
    add(2, "figure", "receptance", "--out", "{out}/f.png", "--frequencies", "100000000")
    add(2, "figure", "receptance", "--out", "{out}/f.png", "--frequencies", "-5")
    add(2, "figure", "receptance", "--out", "{out}/f.png", "--frequencies", "x")
    add(2, "figure", "receptance", "--out", "{out}/f.png", "--speeds", "50")
    add(2, "figure", "receptance", "--out", "{out}/f.png", "--max-memory", "1")
    add(2, "figure", "fig7", "--out", "{out}/f.png", "--depths", "1")
    add(2, "figure", "fig7", "--out", "{out}/f.png", "--frequencies", "10")
    add(2, "figure", "fig7", "--out", "{out}/f.png", "--save", "{out}/s.nc")
    add(2, "figure", "fig6", "--out", "{out}/f.png", "--impact-position", "0.3")
    add(2, "figure", "fig7", "--out", "{out}/f.png", "--impact-position", "1.5")
    add(2, "figure", "fig7", "--out", "{out}/f.png", "--dt", "1e-9")
    add(2, "figure", "greens", "--out", "{out}/f.png", "--dt", "1e-9")
    add(2, "figure", "fig8", "--out", "{out}/f.png", "--speeds", "0.01")
    add(2, "figure", "fig9", "--out", "{out}/f.png", "--speeds", "50,100")
    return cases


CASES = _cases()


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """The folder of the input files: config files, roughness files, NetCDF files."""
    import numpy as np
    import xarray as xr

    d = tmp_path_factory.mktemp("inputs")
    text = {
        "good.toml": "[run]\nspeed = 20.0\n",
        "empty.toml": "",
        "syntax.toml": "[run\nspeed = 1\n",
        "types.toml": "[run]\nspeed = 'fast'\n",
        "unknown_key.toml": "[run]\nspeeed = 1.0\n",
        "unknown_section.toml": "[trak]\nx = 1\n",
        "not_table.toml": "run = 5\n",
        "nan.toml": "[run]\nspeed = nan\n",
        "inf.toml": "[wheel]\nradius = inf\n",
        "huge_int.toml": "[run]\nn_positions = 99999999999999999999\n",
        "bool.toml": "[run]\nspeed = true\n",
        "array.toml": "[run]\nspeed = [1, 2]\n",
        "nested.toml": "[run.speed]\nx = 1\n",
        "irr_type.toml": "[irregularities]\nrail_roughness = 5\n",
        "irr_key.toml": "[irregularities]\nrail_joints = [{x = 1}]\n",
        "kind.toml": "[flat]\nkind = 'square'\n",
        "kind_int.toml": "[flat]\nkind = 3\n",
        "bad_path.toml": "[irregularities]\nrail_roughness = [{type = 'file', path = 'nowhere.csv'}]\n",
        "text.csv": "a,b\nc,d\n",
        "nan.csv": "0,nan\n1,0\n",
        "one.csv": "0,0\n",
        "two.csv": "0,0\n1,0\n",
        "huge.csv": "0,1e300\n1,0\n",
        "unsorted.csv": "1,0\n0,0\n2,0\n",
        "empty.csv": "",
        "columns.csv": "0,1,2\n1,2,3\n",
        "short.csv": "0,0\n0.1,1e-6\n",
        "text.nc": "hello\n",
        "empty.nc": "",
    }
    for name, content in text.items():
        (d / name).write_text(content)
    (d / "utf16.toml").write_text("[run]\nspeed = 20.0\n", encoding="utf-16")
    junk = bytes(range(256)) * 8
    for name in ("binary.toml", "junk.csv", "junk.nc"):
        (d / name).write_bytes(junk)
    (d / "folder.toml").mkdir()
    for name in ("unreadable.toml",):
        (d / name).write_text("[run]\nspeed = 20.0\n")
        (d / name).chmod(0)
    ro = d / "readonly"
    ro.mkdir()
    (ro / "m.toml").write_text("")
    ro.chmod(0o555)
    xr.Dataset({"contact_force": ("time", np.ones(3))}, coords={"time": np.arange(3.0)}).to_netcdf(d / "run.nc")
    shape = (1, 1, 2, 1)
    xr.Dataset({k: (("flat", "depth", "speed", "position"), np.ones(shape))
                for k in ("max_force", "min_force", "x_max_force")},
               coords={"flat": ["rounded"], "depth": [9e-4], "speed": [10.0, 20.0],
                       "position": [0.0]}).to_netcdf(d / "speeds.nc")
    yield d
    ro.chmod(0o755)


def _files(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.mark.parametrize("argv, status", CASES)
def test_hostile_input(argv, status, inputs, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    argv = [a.replace("{in}", str(inputs)).replace("{out}", str(out)) for a in argv]
    if os.geteuid() == 0 and any("readonly" in a or "unreadable" in a for a in argv):
        COUNTS["skipped"] += 1
        pytest.skip("root reads and writes everything")
    _tried(argv[0] if argv and not argv[0].startswith("-") else "(no command)")
    before = _files(inputs)
    try:
        code = main(argv)
    except SystemExit as exc:              # --help and --version exit, as argparse does
        code = exc.code
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert "Traceback" not in captured.err + captured.out
    assert code == status, (argv, code, err)
    if status == 2:
        assert 1 <= len(err.splitlines()) <= 2, err            # one line (and maybe a note)
        assert err.splitlines()[-1].startswith("wheelrail"), err
        assert _files(out) == [], "a failed command wrote " + str(_files(out))
    assert _files(inputs) == before
    COUNTS["handled"] += 1


# ------------------------------------------------------------------ the real entry point
@pytest.mark.parametrize("argv", [
    ["run", "--dt", "-1e-5"],
    ["sweep", "--speeds", "0:inf:1"],
    ["run", "--depth", "5e-321"],
    ["sweep", "--speeds", "50", "--scheduler", "not a url"],
    ["run", "--config", "/"],
])
def test_entry_point_gives_one_line(argv):
    """The installed command itself (``python -m wheelrail``): status 2, one line."""
    _tried("entry point")
    r = subprocess.run([sys.executable, "-m", "wheelrail", *argv], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    COUNTS["handled"] += 1


def test_entry_point_figure_from_a_single_run(tmp_path):
    """``figure fig6 --from`` a file of ``wheelrail run --out``: one line naming the file
    and what it holds (it was a KeyError)."""
    _tried("entry point")
    nc = tmp_path / "single_run.nc"
    assert main(["run", "--flat", "none", "--run-in", "0.3", "--out", str(nc)]) == 0
    r = subprocess.run([sys.executable, "-m", "wheelrail", "figure", "fig6", "--from", str(nc),
                        "--out", str(tmp_path / "f.png")], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert str(nc) in r.stderr and "a single run" in r.stderr and "not a study" in r.stderr
    assert not (tmp_path / "f.png").exists()
    COUNTS["handled"] += 1


# ------------------------------------------------------------------ legitimate inputs
@pytest.mark.parametrize("argv", [
    ["run", "--dt", "1e-5", "--flat", "none", "--run-in", "0.5", "--json"],
    ["run", "--max-memory", "0.5", "--max-time", "30", "--json"],
    ["run", "--impact-position", "-0", "--speed", "1e2", "--json"],
])
def test_legitimate_input_runs(argv, capsys):
    _tried(argv[0])
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["max_force_kN"] > 100
    assert "Traceback" not in captured.err
    COUNTS["handled"] += 1


# ------------------------------------------------------------------ the Python API
def test_numpy_numbers_are_numbers():
    """np.int64(70) and np.float32(10) were rejected as 'must be a number'."""
    import numpy as np

    from wheelrail import Model, Track

    _tried("python api")
    m = Model().replace(speed=np.float32(10), n_positions=np.int64(64))
    assert m.run.speed == pytest.approx(10.0) and type(m.run.speed) is float
    assert m.run.n_positions == 64 and type(m.run.n_positions) is int
    assert Track(n_bays=np.int64(70)).n_bays == 70
    COUNTS["handled"] += 1


@pytest.mark.parametrize("call", ["simulate", "simulate_direct", "verify"])
def test_a_model_that_is_not_one_is_a_type_error(call):
    """simulate('x') raised AttributeError deep inside; now a TypeError that names it."""
    import wheelrail
    from wheelrail.solvers.direct import simulate_direct
    from wheelrail.solvers.verification import verify

    _tried("python api")
    fn = {"simulate": wheelrail.simulate, "simulate_direct": simulate_direct, "verify": verify}[call]
    with pytest.raises(TypeError, match="str"):
        fn("x")
    COUNTS["handled"] += 1


def test_library_bounds_of_absurd_values():
    """Values that the validation let through and that then crashed: a flat of 5e-321 m
    (ZeroDivisionError), a preload of 1e-320 N (ZeroDivisionError), a massless rail or
    sleeper (LinAlgError, ValueError), a speed of 1e-320 m/s (ZeroDivisionError in the
    estimate), limits that are not positive."""
    from wheelrail import Flat, Model, ParameterError, Track, Wheel
    from wheelrail.plan.resources import Limits, check_resources
    from wheelrail.model.irregularities import ExtraFlat

    for make in (lambda: Flat(depth=5e-321), lambda: ExtraFlat(angle=1.0, depth=5e-321),
                 lambda: Wheel(preload=1e-320), lambda: Wheel(mass=1e-320),
                 lambda: Wheel(contact_mass=1e-320), lambda: Track(mass_per_length=1e-320),
                 lambda: Track(sleeper_mass=1e-320), lambda: Track(shear_stiffness=1e-320),
                 lambda: Track(bending_stiffness=1e-320), lambda: Limits(memory=-1.0),
                 lambda: Limits(seconds=float("nan")),
                 lambda: check_resources(Model().replace(speed=1e-320))):
        _tried("python api")
        with pytest.raises(ParameterError):
            make()
        COUNTS["handled"] += 1


def test_contact_mass_above_the_wheel_mass_warns():
    from wheelrail import Wheel
    from wheelrail.errors import WheelrailWarning

    _tried("python api")
    with pytest.warns(WheelrailWarning, match="contact_mass = 600 kg is larger than the wheel mass"):
        Wheel(contact_mass=600.0)
    COUNTS["handled"] += 1


def test_round_wheel_at_the_window_edge_gets_a_window_that_holds():
    """Steep roughness on a round wheel was told about 'the flat (reduced length 0 mm)' and a
    window +10 mm that failed again.  Now the message says what is wrong, and with the run's
    roughness it suggests a window the wheel clears over it: that window runs."""
    import re

    from wheelrail import Model, ParameterError, simulate
    from wheelrail.assembly.assemble import shared_records
    from wheelrail.plan.runplan import plan_run
    from wheelrail.plan.checks import raise_for_status
    from wheelrail.core.stepping import STATUS_EDGE
    from wheelrail.model.irregularities import Irregularities, RailDefect

    _tried("python api")
    m = Model().replace(kind="none", run_out=0.7, irregularities=Irregularities(
        rail_defects=(RailDefect(position=0.5, length=0.02, height=2e-3),)))
    with pytest.raises(ParameterError) as info:
        simulate(m)
    msg = str(info.value)
    assert "reduced length 0" not in msg and "roughness" in msg and "edge" in msg
    sh = shared_records(m, plan_run(m), None, False)
    with pytest.raises(ParameterError) as info:
        raise_for_status(STATUS_EDGE, 10, sh["x"], m.run.time_step, 20 * m.wheel.preload,
                         m.contact, sh["geometry"], "time stepping", roughness=sh["roughness"])
    a = float(re.search(r"half_window = ([0-9.]+) m \(--half-window", str(info.value)).group(1))
    assert 0.03 < a < 0.05
    ds = simulate(m.replace(half_window=a))
    assert float(ds["contact_force"].max()) > m.wheel.preload
    COUNTS["handled"] += 1


def test_zz_counts(capsys):
    """The counts of this module (run last): every input tried was handled."""
    if COUNTS["tried"] == 0:
        pytest.skip("run with the cases of this module")
    assert COUNTS["handled"] == COUNTS["tried"], COUNTS
    with capsys.disabled():
        print(f"\nfuzz: {COUNTS['tried']} inputs tried, {COUNTS['handled']} handled "
              f"({COUNTS['skipped']} skipped: permissions mean nothing to root); by kind "
              f"{COUNTS['commands']}")
