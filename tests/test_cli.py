"""The command line: the default case, options in the field's units, errors without tracebacks."""

import json
import subprocess
import sys

import pytest
import xarray as xr

from wheelrail.cli import main
from wheelrail.cli.format import format_findings
from wheelrail.cli.values import parse_positions, parse_values


def _run(*args):
    """``python -m wheelrail ARGS`` in a fresh interpreter (exit status, one-line errors)."""
    return subprocess.run([sys.executable, "-m", "wheelrail", *args], capture_output=True, text=True)


def test_default_run_json(capsys):
    assert main(["run", "--preset", "paper", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for k in ("max_force_kN", "min_force_kN", "loss_of_contact", "static_force_kN",
              "greens_time_s", "wall_time_s"):
        assert k in out
    assert out["max_force_kN"] == pytest.approx(207, rel=0.03)
    assert out["static_force_kN"] == pytest.approx(117.7)


def test_options_are_in_field_units(capsys, tmp_path):
    nc = tmp_path / "r.nc"
    png = tmp_path / "r.png"
    assert main(["run", "--speed", "150", "--flat", "new", "--depth", "0.9",
                 "--impact-position", "0.5", "--out", str(nc), "--plot", str(png)]) == 0
    out = capsys.readouterr().out
    assert "maximum force" in out and "150 km/h" in out
    ds = xr.open_dataset(nc)
    assert ds.attrs["run_speed"] == pytest.approx(150 / 3.6)
    assert ds.attrs["flat_kind"] == "new" and ds.attrs["flat_depth"] == pytest.approx(0.9e-3)
    assert ds.attrs["run_impact_position"] == 0.5
    ds.close()
    assert png.stat().st_size > 10_000


def test_config_file_and_override(capsys, tmp_path):
    cfg = tmp_path / "m.toml"
    cfg.write_text("[run]\nspeed = 25.0\n[flat]\nkind = 'none'\n")
    assert main(["run", "--config", str(cfg), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["speed_kmh"] == pytest.approx(90.0)
    assert out["max_force_kN"] < 130   # round wheel: sleeper passing only
    # an option overrides the file's value and leaves the rest of the file in force
    assert main(["run", "--config", str(cfg), "--speed", "50", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["speed_kmh"] == pytest.approx(50.0)
    assert out["max_force_kN"] < 130   # still the file's round wheel, not the default flat


@pytest.mark.parametrize("args, words", [
    (["run", "--speed", "-5"], "Run.speed"),
    (["run", "--flat", "rounded", "--length", "40"], "Flat.length"),
    (["run", "--dt", "1e-3"], "Run.time_step"),
    (["run", "--config", "/nonexistent.toml"], "does not exist"),
])
def test_bad_options_exit_2_with_one_line(args, words):
    r = _run(*args)
    assert r.returncode == 2
    err = r.stderr.strip()
    assert words in err
    assert "Traceback" not in err and len(err.splitlines()) == 1


def test_unknown_toml_key(tmp_path):
    cfg = tmp_path / "m.toml"
    cfg.write_text("[run]\nspeeed = 25.0\n")
    r = _run("run", "--config", str(cfg))
    assert r.returncode == 2 and "speeed" in r.stderr and "Traceback" not in r.stderr


def test_python_m_wheelrail_is_the_command():
    from wheelrail import __version__

    r = _run("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"wheelrail {__version__}"
    assert _run().returncode == 2          # no command: the help, status 2


def test_help_states_units():
    r = _run("run", "--help")
    assert r.returncode == 0
    for unit in ("km/h", "mm", "[s]"):
        assert unit in r.stdout


def test_help_does_not_load_the_plotting_or_cluster_stack():
    code = ("import sys\n"
            "from wheelrail.cli import main\n"
            "for argv in (['--help'], ['run', '--help'], ['figure', '--help']):\n"
            "    try:\n"
            "        main(argv)\n"
            "    except SystemExit:\n"
            "        pass\n"
            "heavy = ('matplotlib', 'dask', 'distributed', 'wheelrail.figures', 'wheelrail.results.plotting')\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in heavy or m in heavy))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "[]"


def test_value_lists():
    assert parse_values("20:200:10", "--speeds") == [float(v) for v in range(20, 201, 10)]
    depths = parse_values("0.2:2.0:0.1", "--depths")     # STOP included despite rounding
    assert len(depths) == 19 and depths[0] == 0.2 and depths[-1] == 2.0
    assert parse_values(" 50, 150 ", "--speeds") == [50.0, 150.0]
    assert parse_values("0.9", "--depths") == [0.9]
    assert parse_positions("40") == 40 and isinstance(parse_positions("40"), int)
    assert parse_positions("0.1,0.6") == [0.1, 0.6]
    for bad in ("200:20:10", "20:200:0", "20:200", "a,b", "", ","):
        with pytest.raises(ValueError, match="--speeds"):
            parse_values(bad, "--speeds")


@pytest.mark.parametrize("command", [["sweep"], ["figure", "fig6", "--out", "never.png"]])
def test_sweep_and_figure_read_the_grid_alike(command, capsys):
    """The study-grid options are shared: a bad list is refused the same way by both."""
    assert main([*command, "--speeds", "200:20:10"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("wheelrail: error: --speeds '200:20:10': give START:STOP:STEP")
    assert len(err.splitlines()) == 1
    assert main([*command, "--speeds", "50", "--depths", "1,x"]) == 2
    assert "--depths '1,x'" in capsys.readouterr().err


def test_findings_for_a_person():
    lines = format_findings({"rounded": {"max_force_kN": [150.0, 160.0], "first_loss_kmh": 60.0,
                                         "local_max_kmh": [40.0, 125.0]},
                             "crossings_kmh": [], "increasing": True})
    assert lines == ["  rounded:", "    first_loss_kmh: 60", "    local_max_kmh: 40, 125",
                     "  crossings_kmh: none", "  increasing: True"]


def test_deep_new_flat_runs_as_typed():
    """The issue's command: a new flat 1.2 mm deep needs more than the default 25 mm window;
    it is sized automatically (a note on stderr), the JSON on stdout stays clean."""
    r = _run("run", "--speed", "150", "--flat", "new", "--depth", "1.2", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["speed_kmh"] == pytest.approx(150.0) and out["static_force_kN"] == pytest.approx(117.7)
    assert r.stderr.startswith("wheelrail: note: contact window widened")


@pytest.mark.parametrize("args, words", [
    (["run", "--speed", "541"], "--speed 541: outside the valid range (0, 540] km/h"),
    (["run", "--set", "run.speeed=1"], "--set run.speeed=1: unknown key 'speeed' in [run]"),
    (["run", "--flat", "new", "--length", "20"], "--length 20: a new flat's length follows"),
    (["run", "--springs"], "give --out FILE.nc"),
    (["run", "--flat", "none", "--rail-joint", "x=-5,length=0.5,depth=1e-3"],
     "lies before the run's start"),
    (["sweep", "--speeds", "100", "--flat", "new", "--length", "20"],
     "--length 20: the study has no rounded flats"),
])
def test_new_errors_exit_2_with_one_line(args, words):
    r = _run(*args)
    assert r.returncode == 2
    err = r.stderr.strip()
    assert words in err
    assert "Traceback" not in err and len(err.splitlines()) == 1


def test_config_command_writes_a_model_that_reads_back(tmp_path):
    from wheelrail import Model

    r = _run("config")
    assert r.returncode == 0, r.stderr
    p = tmp_path / "m.toml"
    p.write_text(r.stdout)
    assert Model.from_toml(p) == Model()
    assert "# [m/s] train speed v; valid range (0, 150] m/s" in r.stdout


# ------------------------------------------------------------------ the size of a run first
@pytest.mark.parametrize("args", [
    ["run", "--dt", "1e-9"],
    ["run", "--dt", "1e-7"],
    ["run", "--speed", "0.01"],
    ["run", "--flat", "none", "--speed", "15", "--distance", "100", "--springs", "--out", "X.nc"],
])
def test_too_large_runs_are_refused_at_once(args, capsys, tmp_path, monkeypatch, no_heavy_work):
    """Each would need gigabytes or hours; it is refused before any work (no factorisation,
    table or time step is started), in one line that gives the estimate, the limit and the
    option that raises it."""
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert "more than the limit of" in err
    assert ("GiB of memory" in err and "--max-memory" in err) or (" s on one core" in err and "--max-time" in err)
    assert not (tmp_path / "X.nc").exists()


def test_limits_options_raise_and_lower_the_limits(capsys, monkeypatch):
    """A run 20 m long needs about 11 MB: on a machine of 16 MiB (so a default limit of
    8 MiB) it is refused, and --max-memory 0.014 [GiB] lets it through; --max-time refuses
    it below its estimate (the Green's functions and 72,000 steps: about 3.4 s) and lets it
    through above."""
    import wheelrail.plan.resources as resources

    run = ["run", "--flat", "none", "--distance", "20", "--json"]
    monkeypatch.setattr(resources, "physical_memory", lambda: 0.016 * 2 ** 30)
    assert main(run) == 2
    err = capsys.readouterr().err
    assert "more than the limit of 0.008 GiB" in err and "--max-memory" in err
    assert main([*run, "--max-memory", "0.014"]) == 0
    assert json.loads(capsys.readouterr().out)["max_force_kN"] > 100
    assert main([*run, "--max-memory", "0.02"]) == 2            # more than the machine has
    assert "this machine's memory" in capsys.readouterr().err
    monkeypatch.undo()
    assert main([*run, "--max-time", "1"]) == 2
    assert "more than the limit of 1 s" in capsys.readouterr().err
    assert main([*run, "--max-time", "10"]) == 0
    capsys.readouterr()


# ------------------------------------------------------------------ messages in the units typed
@pytest.mark.parametrize("option, value, unit", [
    ("--speed", "541", "km/h"), ("--depth", "11", "mm"), ("--length", "2000", "mm"),
    ("--impact-position", "1", ")"), ("--dt", "-1e-5", "s"), ("--half-window", "500", "mm"),
    ("--radius", "10", "mm"), ("--axle-load", "0.1", "t"), ("--preload", "0.5", "kN"),
    ("--pad-stiffness", "-120", "MN/m"), ("--run-in", "200", "m"), ("--distance", "1e3", "m"),
])
def test_every_field_option_is_answered_in_its_units(option, value, unit, capsys):
    """The message quotes the option as typed and the valid range in the option's unit
    (not the SI value: --speed 541 is not '150.28 m/s'); negative values parse as values."""
    assert main(["config", option, value]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"wheelrail: error: {option} {value}: ") and len(err.splitlines()) == 1
    rng = err.split("valid range ")[1]
    assert rng.split(" (")[0].endswith(unit), err


def test_study_values_are_answered_in_their_units(capsys):
    """A depth of a study was refused as 'depth 0.5 m ... (0, 0.45) m': now in mm, with the
    real limit of Flat.depth."""
    assert main(["sweep", "--speeds", "100", "--flat", "new", "--depths", "0.5,500"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("wheelrail: error: --depths '0.5,500': 500 is outside the valid range "
                   "[0.001, 10] mm (Flat.depth)")
    assert main(["sweep", "--speeds", "50,600"]) == 2
    assert "600 is outside the valid range (0, 540] km/h" in capsys.readouterr().err


def test_no_run_in_fits_on_a_small_wheel(capsys):
    """It said '(0, -0.123] m' for the run-in; now: the wheel is too small, and the radius
    that is needed, in mm."""
    assert main(["config", "--radius", "60", "--length", "50"]) == 2
    err = capsys.readouterr().err
    assert "--radius 60: the wheel is too small for a flat" in err
    assert "valid range (79.5775, 2000] mm" in err and "-0." not in err


def test_contact_mass_above_the_wheel_mass_warns_in_one_line(capsys):
    assert main(["config", "--set", "wheel.contact_mass=1000"]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wheelrail: warning: Wheel.contact_mass = 1000 kg")


def test_outputs_are_checked_before_the_study(tmp_path, capsys):
    """sweep --out DIR.nc failed after the whole study; now at once, with the reason."""
    folder = tmp_path / "study.nc"
    folder.mkdir()
    assert main(["sweep", "--speeds", "50,100", "--out", str(folder)]) == 2
    assert "is a folder" in capsys.readouterr().err
    assert main(["run", "--out", str(tmp_path / "missing" / "r.nc")]) == 2
    assert f"folder '{tmp_path / 'missing'}' does not exist" in capsys.readouterr().err


def test_start_option_sets_how_the_run_starts(capsys, tmp_path):
    """``--start static`` and ``--start steady`` give the same peak for the default case
    (within 0.1 %), and the result's attribute ``start`` says which start was taken."""
    import xarray as xr

    peaks = {}
    for start in ("static", "steady"):
        out = tmp_path / f"{start}.nc"
        assert main(["run", "--start", start, "--json", "--out", str(out)]) == 0
        peaks[start] = json.loads(capsys.readouterr().out)["max_force_kN"]
        assert xr.load_dataset(out).attrs["start"] == start
    assert peaks["static"] == pytest.approx(peaks["steady"], rel=1e-3)
    # the study commands take it too, as the field run.start
    from wheelrail.cli import build_parser
    from wheelrail.cli.build import build_model

    for command in (["sweep", "--speeds", "100"], ["figure", "fig6", "--out", "x.png"],
                    ["verify"], ["run"]):
        args = build_parser().parse_args([*command, "--start", "static"])
        assert str(build_model(args)[0].run.start.value) == "static", command
