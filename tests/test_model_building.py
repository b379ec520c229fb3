"""Building a model from what the user types: defaults, config file, options, one validation.

Each test of a command runs it through ``wheelrail.cli.main`` and checks the exit status,
the message and the result.  The cases that only need *a* result run on a cheap model
(short Green's functions, few tabulated positions, short run-in); the numbers asserted come
from the inputs or from physics (flat geometry, the wheel load of an axle), not from the
code's own output.
"""

import dataclasses
import json
import math

import numpy as np
import pytest
import xarray as xr

import wheelrail
from wheelrail import Model, Track, Wheel
from wheelrail.cli import build_parser, main
from wheelrail.cli.build import build_model
from wheelrail.errors import ConfigError, ParameterError, WheelrailWarning
from wheelrail.model.irregularities import ExtraFlat, Irregularities, RailJoint
from wheelrail.model.validation import range_text

from conftest import coarse_model

#: options that make a run cheap where its numbers do not matter
CHEAP = ["--set", "run.greens_duration=0.02", "--set", "run.n_positions=16"]

G = 9.80665            # standard gravity [m/s2]
X_IMPACT = 0.2 * 0.65  # default impact position x L_S [m]


def _err(capsys) -> str:
    return capsys.readouterr().err.strip()


def _one_error_line(err: str) -> str:
    """The one ``wheelrail: error:`` line of ``err`` (notes may precede it)."""
    lines = [ln for ln in err.splitlines() if ln.startswith("wheelrail: error:")]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def _build(*argv):
    """The model and notes that ``wheelrail run ARGV`` would run."""
    args = build_parser().parse_args(["run", *argv])
    return build_model(args)


def _new_flat_half_length(depth, radius):
    """Half-length [m] of a new flat of ``depth`` on the reduced wheel R* = R/2 (paper eq. 1:
    a chord of the circle at depth d)."""
    rs = radius / 2
    return math.sqrt(rs ** 2 - (rs - depth) ** 2)


# ------------------------------------------------------------------ 1. the contact window
def test_deep_new_flat_gets_a_wide_enough_window(capsys, tmp_path):
    """`run --speed 150 --flat new --depth 1.2` stopped with 'half_window too short'."""
    nc = tmp_path / "r.nc"
    assert main(["run", "--speed", "150", "--flat", "new", "--depth", "1.2", "--json",
                 "--out", str(nc)]) == 0
    out = capsys.readouterr()
    s = json.loads(out.out)
    assert s["static_force_kN"] == pytest.approx(117.7)
    assert "contact window widened" in out.err
    with xr.open_dataset(nc) as ds:
        a = ds.attrs["contact_half_window"]
    half = _new_flat_half_length(1.2e-3, 0.45)          # 23.2 mm
    assert half + 2e-3 > 0.025       # the default window cannot hold it with the clearance
    # both corners inside the window with the 2 mm clearance, and not needlessly wide
    assert half + 2e-3 <= a <= half + 11e-3


def test_window_holding_the_flat_is_left_alone():
    """A new flat that fits the default window keeps it (its results do not change)."""
    half = _new_flat_half_length(0.9e-3, 0.45)          # 20.1 mm < 25 - 2 mm
    assert half + 2e-3 < 0.025
    model, notes = _build("--flat", "new", "--depth", "0.9")
    assert model.contact.half_window == 0.025 and notes == []


@pytest.mark.parametrize("how", ["option", "set", "config"])
def test_user_set_short_window_still_fails(how, capsys, tmp_path):
    cfg = tmp_path / "m.toml"
    cfg.write_text("[contact]\nhalf_window = 0.025\n")
    extra = {"option": ["--half-window", "25"],
             "set": ["--set", "contact.half_window=0.025"],
             "config": ["--config", str(cfg)]}[how]
    assert main(["run", "--speed", "150", "--flat", "new", "--depth", "1.2", *extra]) == 2
    line = _one_error_line(_err(capsys))
    # in the terms it was given: the option in mm, --set and the file in the field's SI
    start = {"option": "--half-window 25: is too short",
             "set": "--set contact.half_window=0.025: is too short",
             "config": "Contact.half_window = 0.025 m is too short"}[how]
    assert line.startswith(f"wheelrail: error: {start} for a new flat 1.2 mm deep"), line
    assert ("valid range [25.2" in line) if how == "option" else ("[0.0252" in line)


def test_sweep_sizes_the_window_and_takes_half_window_and_run_in(capsys, tmp_path):
    """The sweep of item 1 (new flats up to 2 mm deep) failed and suggested --half-window,
    which sweep did not take."""
    nc = tmp_path / "s.nc"
    common = ["sweep", "--speeds", "100", "--depths", "0.2:2.0:0.1", "--flat", "new,rounded",
              "--length-ratio", "1.76", "--positions", "1", "--workers", "1", "--quiet",
              "--run-in", "1.0", *CHEAP]
    assert main([*common, "--out", str(nc)]) == 0
    capsys.readouterr()
    with xr.open_dataset(nc) as ds:
        a = float(ds.attrs["contact_half_window"])
        assert ds.attrs["run_run_in"] == 1.0
        assert ds.sizes["depth"] == 19 and ds.sizes["flat"] == 2
    half = _new_flat_half_length(2.0e-3, 0.45)          # the deepest flat of the grid
    assert half + 2e-3 <= a <= half + 11e-3
    # the user's window: too short is the error it was; long enough is taken as given
    assert main([*common, "--half-window", "25"]) == 2
    assert "--half-window" in _one_error_line(_err(capsys))
    assert main([*common, "--half-window", "45", "--depths", "2.0", "--out",
                 str(tmp_path / "w.nc")]) == 0
    with xr.open_dataset(tmp_path / "w.nc") as ds:
        assert ds.attrs["contact_half_window"] == 0.045


# ------------------------------------------------------------------ 2. the order of the layers
def test_config_is_validated_with_the_options(capsys, tmp_path):
    """small.toml (R = 0.3 m) is valid only with --run-in 1.3: one revolution is 1.885 m, so
    the default run-in of 2 m would hold a second impact."""
    cfg = tmp_path / "small.toml"
    cfg.write_text("[wheel]\nradius = 0.3\n")
    assert 2 * math.pi * 0.3 - 0.5 < 2.0 and 1.3 < 2 * math.pi * 0.3 - 0.5
    nc = tmp_path / "r.nc"
    assert main(["run", "--config", str(cfg), "--run-in", "1.3", *CHEAP, "--out", str(nc)]) == 0
    capsys.readouterr()
    with xr.open_dataset(nc) as ds:
        assert ds.attrs["wheel_radius"] == 0.3 and ds.attrs["run_run_in"] == 1.3
        assert float(ds.x[0]) == pytest.approx(X_IMPACT - 1.3)
    # the file alone is invalid, and the error is about the file's field, in SI
    assert main(["run", "--config", str(cfg)]) == 2
    assert "Run.run_in = 2.0 m" in _one_error_line(_err(capsys))


def test_model_is_validated_once(monkeypatch, tmp_path):
    cfg = tmp_path / "small.toml"
    cfg.write_text("[wheel]\nradius = 0.3\n")
    calls = []
    original = Model.__post_init__

    def counting(self):
        calls.append(1)
        original(self)

    monkeypatch.setattr(Model, "__post_init__", counting)
    model, notes = _build("--config", str(cfg), "--run-in", "1.3", "--speed", "80")
    assert len(calls) == 1 and notes == []
    assert (model.wheel.radius, model.run.run_in) == (0.3, 1.3)
    assert model.run.speed == pytest.approx(80 / 3.6)


def test_library_layers():
    with pytest.raises(ParameterError, match="Run.run_in"):
        Model.from_dict({"wheel": {"radius": 0.3}})
    m = Model.from_layers({"wheel": {"radius": 0.3}}, {"run.run_in": 1.3, "run.speed": 20})
    assert m == Model().replace(radius=0.3, run_in=1.3, speed=20.0)
    with pytest.raises(ConfigError, match="unknown key 'speeed' in \\[run\\]") as exc:
        Model.from_layers(None, {"run.speeed": 1.0})
    assert exc.value.field == "run.speeed"
    with pytest.raises(ConfigError, match="unknown section 'rail'"):
        Model.from_layers(None, {"rail.speed": 1.0})


def test_config_paths_stay_relative_to_the_file_and_options_to_the_cwd(tmp_path, monkeypatch):
    (tmp_path / "cfg").mkdir()
    (tmp_path / "cfg" / "a.csv").write_text("-10,0\n30,1e-6\n")
    (tmp_path / "b.csv").write_text("-10,0\n30,2e-6\n")
    cfg = tmp_path / "cfg" / "m.toml"
    cfg.write_text("[[irregularities.rail_roughness]]\ntype = 'file'\npath = 'a.csv'\n")
    monkeypatch.chdir(tmp_path)
    model, _ = _build("--config", str(cfg), "--rail-roughness", "b.csv")
    paths = [src.path for src in model.irregularities.rail_roughness]
    assert paths == [str(tmp_path / "cfg" / "a.csv"), str(tmp_path / "b.csv")]   # kept absolute


# ------------------------------------------------------------------ messages in the user's units
@pytest.mark.parametrize("argv, expected", [
    (["--speed", "541"], "--speed 541: outside the valid range (0, 540] km/h"),
    (["--radius", "30"], "--radius 30: outside the valid range (50, 2000] mm"),
    (["--pad-stiffness", "0"], "--pad-stiffness 0: outside the valid range (0, 1e+06] MN/m"),
    (["--preload", "-1"], "--preload -1: outside the valid range [1, 10000] kN"),
    (["--set", "run.speed=200"], "--set run.speed=200: outside the valid range (0, 150] m/s"),
])
def test_errors_quote_the_option_in_its_units(argv, expected, capsys):
    """The valid ranges are the fields' (Run.speed (0, 150] m/s, Wheel.radius (0.05, 2] m,
    Track.pad_stiffness (0, 1e12] N/m, Wheel.preload [1e3, 1e7] N) in the option's units."""
    assert main(["run", *argv]) == 2
    assert expected in _one_error_line(_err(capsys))


def test_axle_load_range_in_tonnes(capsys):
    md = Wheel.__dataclass_fields__["preload"].metadata
    lo_t, hi_t = (md[k] / (1e3 * G / 2) for k in ("lo", "hi"))   # wheel load = axle load / 2 * g
    assert main(["run", "--axle-load", "5000"]) == 2
    line = _one_error_line(_err(capsys))
    assert f"--axle-load 5000: outside the valid range [{lo_t:g}, {hi_t:g}] t" in line


def test_cross_field_error_in_the_options_units(capsys):
    """A rounded flat 0.9 mm deep must be longer than the new flat of that depth on the
    R = 0.45 m wheel, l0 = 2 sqrt(R^2 - (R - d)^2) = 56.89 mm, and fit on the reduced wheel
    R/2: l < R l0 / l0*, l0* = 2 sqrt((R/2)^2 - (R/2 - d)^2) (636.7 mm)."""
    R, d = 0.45, 0.9e-3
    l0 = 2 * math.sqrt(R ** 2 - (R - d) ** 2)
    l_max = R * l0 / (2 * math.sqrt((R / 2) ** 2 - (R / 2 - d) ** 2))
    assert main(["run", "--flat", "rounded", "--length", "40"]) == 2
    line = _one_error_line(_err(capsys))
    assert line.startswith("wheelrail: error: --length 40: ")
    assert f"valid range ({l0 * 1e3:g}, {l_max * 1e3:g}) mm" in line


def test_errors_of_config_fields_keep_the_library_words(capsys, tmp_path):
    cfg = tmp_path / "m.toml"
    cfg.write_text("[run]\nspeed = 200.0\n")
    assert main(["run", "--config", str(cfg)]) == 2
    line = _one_error_line(_err(capsys))
    assert "Run.speed = 200.0 is outside the valid range (0, 150] m/s" in line


def test_one_field_set_twice_is_an_error(capsys):
    assert main(["run", "--speed", "50", "--set", "run.speed=10"]) == 2
    assert "both set run.speed" in _one_error_line(_err(capsys))


# ------------------------------------------------------------------ --set and the field options
def test_set_a_track_field(capsys, tmp_path):
    nc = tmp_path / "r.nc"
    assert main(["run", "--set", "track.ballast_stiffness=70e6", "--run-in", "1.0", *CHEAP,
                 "--out", str(nc)]) == 0
    capsys.readouterr()
    with xr.open_dataset(nc) as ds:
        assert ds.attrs["track_ballast_stiffness"] == 70e6
        assert ds.attrs["run_n_positions"] == 16 and ds.attrs["run_greens_duration"] == 0.02


def test_set_unknown_key_lists_the_sections_keys(capsys):
    assert main(["run", "--set", "track.pad_stifness=1e8"]) == 2
    line = _one_error_line(_err(capsys))
    assert "--set track.pad_stifness=1e8: unknown key 'pad_stifness' in [track]" in line
    for f in dataclasses.fields(Track):
        assert repr(f.name) in line


def test_set_values_are_read_as_in_toml(capsys):
    model, _ = _build("--set", "flat.kind=new", "--set", "run.n_positions=64",
                      "--set", "track.n_bays=60")
    assert model.flat.kind.value == "new" and model.run.n_positions == 64
    assert model.track.n_bays == 60
    quoted, _ = _build("--set", 'flat.kind="none"')
    assert quoted.flat.kind.value == "none"
    assert main(["run", "--set", "run.n_positions=16.5"]) == 2     # TOML: a float, not an int
    assert "--set run.n_positions=16.5: must be an integer" in _one_error_line(_err(capsys))
    assert main(["run", "--set", "run.speed"]) == 2
    assert "SECTION.FIELD=VALUE" in _one_error_line(_err(capsys))


def test_wheel_and_pad_options_in_their_units(capsys, tmp_path):
    """Axle load 22 t: each of its two wheels carries P = 22e3 kg * g / 2 = 107.87 kN."""
    nc = tmp_path / "r.nc"
    assert main(["run", "--radius", "460", "--axle-load", "22", "--pad-stiffness", "200",
                 "--run-in", "1.0", *CHEAP, "--json", "--out", str(nc)]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["static_force_kN"] == pytest.approx(22e3 * G / 2 / 1e3, rel=1e-12)
    with xr.open_dataset(nc) as ds:
        assert ds.attrs["wheel_radius"] == pytest.approx(0.46, rel=1e-15)
        assert ds.attrs["wheel_preload"] == pytest.approx(22e3 * G / 2, rel=1e-15)
        assert ds.attrs["track_pad_stiffness"] == pytest.approx(200e6, rel=1e-15)
    model, _ = _build("--preload", "100")
    assert model.wheel.preload == pytest.approx(100e3, rel=1e-15)


def test_help_states_the_units_of_the_new_options(capsys):
    for command in (["run"], ["verify"], ["sweep"], ["figure"], ["config"]):
        with pytest.raises(SystemExit):
            main([*command, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        for words in ("--set SECTION.FIELD=VALUE", "--radius MM", "wheel radius R [mm]",
                      "axle load [t]", "[kN]", "[MN/m]", "--half-window MM", "--run-in M"):
            assert words in text, (command, words)


# ------------------------------------------------------------------ 3. irregularities beyond the run
def test_rail_joint_after_the_run_extends_it(capsys, tmp_path):
    """A dipped joint at 5 m lay beyond the default run (it ends 0.3 m after x_impact =
    0.13 m) and had no effect.  Now the run passes it, and the force responds at the joint:
    the dip (1 mm over 0.5 m, a dip angle of 8 mrad) unloads and then hits the wheel, far
    more than the sleeper passing of a round wheel elsewhere."""
    nc = tmp_path / "r.nc"
    assert main(["run", "--flat", "none", "--rail-joint", "x=5.0,length=0.5,depth=1e-3",
                 "--run-in", "1.0", *CHEAP, "--out", str(nc)]) == 0
    assert "run-out raised" in capsys.readouterr().err
    with xr.open_dataset(nc) as ds:
        x, F = ds.x.values, ds.contact_force.values
    assert x[-1] >= 5.25
    P = 117.7e3
    at_joint = np.abs(F[(x > 4.7) & (x < x[-1])] - P).max()
    elsewhere = np.abs(F[(x > -0.5) & (x < 4.5)] - P).max()
    assert at_joint > 5 * elsewhere and at_joint > 0.1 * P


def test_second_flat_after_the_run_extends_it(capsys, tmp_path):
    """A second flat half a revolution on hits at x_impact + R pi = 1.544 m, after the
    default run's end; now the run passes it, and its impact is as strong as the first one
    (the same flat, at another position in the bay)."""
    nc = tmp_path / "r.nc"
    assert main(["run", "--extra-flat", "angle=3.14159", "--run-in", "0.9", *CHEAP,
                 "--out", str(nc)]) == 0
    capsys.readouterr()
    with xr.open_dataset(nc) as ds:
        x, F = ds.x.values, ds.contact_force.values
    x2 = X_IMPACT + 0.45 * 3.14159
    assert x[-1] >= x2 + 0.3 - 1e-9
    first = F[np.abs(x - X_IMPACT) < 0.15].max()
    second = F[np.abs(x - x2) < 0.15].max()
    assert 0.8 < second / first < 1.25 and second > 1.3 * 117.7e3


@pytest.mark.parametrize("argv, words", [
    (["--rail-joint", "x=-5,length=0.5,depth=1e-3"],
     ["rail joint #1 (x = -5.25 .. -4.75 m) lies before the run's start",
      f"x = {X_IMPACT - 2:.4g} .. "]),
    (["--rail-defect", "x=5,length=0.1,height=1e-4", "--distance", "3"],
     ["rail defect #1 (x = 4.95 .. 5.05 m) lies after the run's end", "--distance"]),
    (["--rail-joint", "x=50,length=0.5,depth=1e-3"],
     ["rail joint #1 (x = 49.75 .. 50.25 m) lies after the run's end", "more than the 20 m"]),
])
def test_irregularity_the_run_cannot_cover_is_an_error(argv, words, capsys):
    assert main(["run", "--flat", "none", *argv]) == 2
    line = _one_error_line(_err(capsys))
    for w in words:
        assert w in line


def test_library_warns_about_irregularities_outside_the_run():
    model = coarse_model().replace(kind="none", irregularities=Irregularities(
        rail_joints=[RailJoint(position=50.0, length=0.5, depth=1e-3)]))
    with pytest.warns(WheelrailWarning, match="rail joint #1 .* lies after the run's end"):
        ds = wheelrail.simulate(model)
    assert float(ds.x[-1]) < 50.0          # it ran as asked


# ------------------------------------------------------------------ 4. no silent no-ops
@pytest.mark.parametrize("argv, words", [
    (["--flat", "new", "--length", "20"], "--length 20: a new flat's length follows from its depth"),
    (["--flat", "none", "--length", "20"], "--length 20: a round wheel (--flat none) has no flat"),
    (["--flat", "none", "--depth", "1.2"], "--depth 1.2: a round wheel"),
    (["--springs"], "--springs stores the force of every contact spring"),
    (["--seed", "3"], "--seed 3: no spectrum:NAME source"),
])
def test_options_without_effect_are_errors(argv, words, capsys):
    assert main(["run", *argv]) == 2
    assert words in _one_error_line(_err(capsys))


def test_length_used_by_an_extra_flat_is_not_a_no_op():
    """With a new main flat, --length still sets an extra rounded flat that names no length."""
    model, _ = _build("--flat", "new", "--length", "120", "--run-in", "0.9",
                      "--extra-flat", "angle=3.14159,kind=rounded")
    assert model.irregularities.extra_flats[0].length == pytest.approx(0.12)


def test_length_of_a_new_flat_from_the_config_is_an_error(capsys, tmp_path):
    cfg = tmp_path / "m.toml"
    cfg.write_text("[flat]\nkind = 'new'\n")
    assert main(["run", "--config", str(cfg), "--length", "20"]) == 2
    assert "--length 20" in _one_error_line(_err(capsys))


def test_sweep_length_without_rounded_flats_is_an_error(capsys):
    assert main(["sweep", "--speeds", "100", "--flat", "new", "--length-ratio", "1.76"]) == 2
    assert "--length-ratio 1.76: the study has no rounded flats" in _one_error_line(_err(capsys))


# ------------------------------------------------------------------ 5. `wheelrail config`
def test_config_writes_the_defaults_with_units_and_ranges(capsys, tmp_path):
    path = tmp_path / "model.toml"
    assert main(["config", str(path)]) == 0
    assert Model.from_toml(path) == Model()
    lines = path.read_text().splitlines()
    for section in ("wheel", "track", "contact", "flat", "run"):
        for f in dataclasses.fields(getattr(Model(), section)):
            line = next(ln for ln in lines if ln.startswith(f"{f.name} = "))
            if "unit" in f.metadata:
                assert f"[{f.metadata['unit']}]" in line and range_text(f.metadata) in line
    # to stdout, the same text; an existing file is not overwritten without --force
    capsys.readouterr()
    assert main(["config"]) == 0
    assert capsys.readouterr().out == path.read_text()
    assert main(["config", str(path)]) == 2
    assert "--force" in _one_error_line(_err(capsys))


def test_config_writes_the_model_the_options_describe(capsys, tmp_path):
    """The file holds what `run` would run with the same options (window and run length
    adjusted included), so `run --config FILE` runs that model."""
    argv = ["--speed", "100", "--flat", "new", "--depth", "1.5", "--radius", "460",
            "--set", "track.ballast_stiffness=70e6", "--rail-joint", "x=3,length=0.5,depth=1e-3",
            "--run-in", "1.5"]
    path = tmp_path / "m.toml"
    assert main(["config", str(path), *argv]) == 0
    expected, _ = _build(*argv)
    assert Model.from_toml(path) == expected
    assert expected.run.speed == 100 / 3.6 and expected.wheel.radius == 0.46
    assert expected.irregularities.rail_joints[0].position == 3.0
    again, notes = _build("--config", str(path))
    assert again == expected and notes == []


def test_toml_text_round_trip_of_odd_values(tmp_path):
    m = Model().replace(speed=100 / 3.6, time_step=1.7e-5, n_bays=61, kind="none",
                        irregularities=Irregularities(
                            rail_joints=[RailJoint(position=1.0, length=0.3, dip_angle=0.01)],
                            extra_flats=[ExtraFlat(angle=2.0, kind="new", depth=5e-4)]),
                        run_in=0.9)
    p = tmp_path / "m.toml"
    p.write_text(m.to_toml_text())
    assert Model.from_toml(p) == m


# ------------------------------------------------------------------ Model.from_dataset
def test_model_from_dataset_round_trip(tmp_path):
    model = coarse_model().replace(
        radius=0.46, pad_stiffness=200e6,
        irregularities=Irregularities(
            rail_joints=[RailJoint(position=0.5, length=0.4, depth=5e-4)],
            extra_flats=[ExtraFlat(angle=3.0, kind="new", depth=5e-4)]),
        run_in=0.9, run_out=1.8)
    ds = wheelrail.simulate(model)
    assert Model.from_dataset(ds) == model
    nc = tmp_path / "r.nc"
    ds.wheelrail.to_netcdf(nc)
    with xr.open_dataset(nc) as back:
        assert Model.from_dataset(back) == model
        assert Model.from_dataset(back.attrs) == model
    with pytest.raises(ConfigError, match="wheel_radius"):
        Model.from_dataset({k: v for k, v in ds.attrs.items() if k != "wheel_radius"})
