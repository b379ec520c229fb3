"""Values with units, unit slips caught, one value per
--set, options that a command sets itself refused, one window policy for the library and
the command line, and the rounded flat's length from the paper's ratio.

Numbers come from the definitions: 1 km/h = 1/3.6 m/s, 1 MN/m = 1e6 N/m, and the new flat's
length l0 = 2 sqrt(2 R d - d^2) (paper eq. 1, a chord at depth d).
"""

import math
import warnings

import numpy as np
import pytest
import xarray as xr

import wheelrail as wr
from wheelrail.plan.checks import check_model, check_plausible, plausibility
from wheelrail.cli import build_parser, main
from wheelrail.cli.build import build_model
from wheelrail.cli.overrides import restate_warning
from wheelrail.cli.sweep import vary_from_args
from wheelrail.errors import ImplausibleValueWarning, ParameterError, WheelrailWarning
from wheelrail.model.irregularities import FileRoughness, Irregularities
from wheelrail.model.parameters import Model, Run
from wheelrail.results.dataset import experience_notes

#: a short, cheap run (the Green's functions' length and table size)
CHEAP = ["--set", "run.greens_duration=0.02", "--set", "run.n_positions=16"]


def _build(*argv, command="run"):
    """The model and notes that ``wheelrail COMMAND ARGV`` would run, and its origins."""
    args = build_parser().parse_args([command, *argv])
    model, notes = build_model(args)
    return model, notes, args


def _chord(depth, radius):
    """Length [m] of a new flat of ``depth`` on a wheel of ``radius`` (paper eq. 1)."""
    return 2 * math.sqrt(2 * radius * depth - depth ** 2)


def _error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("wheelrail: error:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


# ------------------------------------------------------------------ item 2: units, slips
def test_values_with_units_in_the_api_the_config_and_set(tmp_path):
    """A value typed with its unit is converted to the field's SI unit (before: a string was
    'not a number'); bare numbers stay SI."""
    assert Run(speed="50 km/h").speed == pytest.approx(50 / 3.6, rel=1e-15)
    assert Model().replace(pad_stiffness="120 MN/m").track.pad_stiffness == 120e6
    assert Model().replace(speed=20.0).run.speed == 20.0
    cfg = tmp_path / "m.toml"
    cfg.write_text('[run]\nspeed = "80 km/h"\n[flat]\ndepth = "1.2 mm"\n')
    m = Model.from_toml(cfg)
    assert m.run.speed == pytest.approx(80 / 3.6, rel=1e-15)
    assert m.flat.depth == pytest.approx(1.2e-3, rel=1e-15)
    model, _, _ = _build("--set", "track.pad_stiffness=60 MN/m", "--set", "run.speed=90 km/h")
    assert model.track.pad_stiffness == 60e6
    assert model.run.speed == pytest.approx(25.0, rel=1e-15)


@pytest.mark.parametrize("value, words", [
    ("50 kg", "has the wrong dimension: expected a value in m/s"),
    ("50 blorbs", "'blorbs' is not a unit"),
    ("fast", "is not a number with a unit"),
])
def test_a_value_of_the_wrong_dimension_is_one_line_naming_field_value_and_unit(value, words):
    with pytest.raises(ParameterError) as exc:
        Run(speed=value)
    msg = str(exc.value)
    assert msg.startswith(f"Run.speed = {value!r}") and words in msg and "\n" not in msg
    assert "valid range (0, 150] m/s" in msg


def test_vary_takes_a_unit_after_its_values():
    vary = vary_from_args(["track.pad_stiffness=60,120,240 MN/m", "wheel.preload=80:120:20 kN",
                           "run.run_in=1.5,2"])
    assert vary == {"track.pad_stiffness": [60e6, 120e6, 240e6],
                    "wheel.preload": [80e3, 100e3, 120e3], "run.run_in": [1.5, 2.0]}
    with pytest.raises(ParameterError, match="wrong dimension: expected a value in N/m"):
        vary_from_args(["track.pad_stiffness=60,120 km/h"])


def test_pad_stiffness_in_n_per_m_warns_with_the_slip_and_the_cli_quotes_the_option():
    """`--set track.pad_stiffness=120` (N/m for MN/m) ran silently."""
    model, _, args = _build("--set", "track.pad_stiffness=120")
    with pytest.warns(ImplausibleValueWarning) as record:
        check_plausible(model)
    assert [str(w.message) for w in record] == [
        "Track.pad_stiffness = 120 N/m is far below the usual 10-2000 MN/m: did you mean "
        "120 MN/m?"]
    assert restate_warning(record[0].message, args.origins) == (
        "--set track.pad_stiffness=120: Track.pad_stiffness = 120 N/m is far below the usual "
        "10-2000 MN/m: did you mean 120 MN/m? (--set \"track.pad_stiffness=120 MN/m\")")


def test_the_steady_start_failure_of_a_slip_names_the_slip_not_a_static_start(capsys):
    """It advised `--start static`, which then ran a rail sinking by 40 mm."""
    assert main(["run", "--set", "track.pad_stiffness=120"]) == 2
    line = _error_line(capsys)
    assert "Track.pad_stiffness = 120 N/m is far below the usual 10-2000 MN/m: did you mean " \
           "120 MN/m?" in line
    assert "start from static equilibrium" not in line


def test_depth_in_mm_typed_as_m_warns_did_you_mean_1_mm(capsys):
    """`--depth 0.001` (mm on the command line) ran a 1 um flat without a word."""
    assert main(["run", "--flat", "new", "--depth", "0.001", *CHEAP]) == 0
    err = capsys.readouterr().err
    assert ("wheelrail: warning: --depth 0.001: Flat.depth = 0.001 mm is far below the usual "
            "0.05-5 mm: did you mean 1 mm? (--depth 1)") in err.splitlines()


def test_replace_speed_150_in_m_s_warns_540_km_h():
    """`Model().replace(speed=150)` is 540 km/h: a run warns (check_model, which both
    solvers and the studies call first)."""
    with pytest.warns(ImplausibleValueWarning, match=r"^Run.speed = 150 m/s is far above the "
                                                     r"usual 5-400 km/h: did you mean 150 km/h\?$"):
        check_model(Model().replace(speed=150.0))
    # the defaults and the paper's range of speeds are plausible: no warning
    for kmh in (20, 50, 200):
        assert plausibility(Model().replace(speed=kmh / 3.6)) == []


def test_a_config_speed_as_a_bare_number_is_noted_in_km_h(tmp_path):
    """`[run] speed = 50` ran at 180 km/h without a word; 180 km/h is plausible, so the
    command line says the speed in km/h that the file means."""
    cfg = tmp_path / "m.toml"
    cfg.write_text("[run]\nspeed = 50\n")
    model, notes, _ = _build("--config", str(cfg))
    assert model.run.speed == 50.0
    assert any("[run] speed = 50 is in m/s (the file is SI): 180 km/h" in n for n in notes)
    cfg.write_text('[run]\nspeed = "50 km/h"\n')
    model, notes, _ = _build("--config", str(cfg))
    assert model.run.speed == pytest.approx(50 / 3.6, rel=1e-15) and notes == []


def test_roughness_files_in_mm_or_um(tmp_path):
    """A file in mm passed as metres (0.02 mm read as 2 cm); its unit can now be given, and
    a file whose amplitudes exceed the band warns."""
    path = tmp_path / "r.csv"
    path.write_text("-5,0.02\n0,-0.01\n10,0.015\n")
    in_m = FileRoughness(path=str(path))
    in_mm = FileRoughness(path=str(path), units="mm")
    np.testing.assert_array_equal(in_mm.values, np.array([0.02, -0.01, 0.015]) * 1e-3)
    np.testing.assert_array_equal(in_m.values, [0.02, -0.01, 0.015])
    assert in_mm.to_dict() == {"type": "file", "path": str(path), "units": "mm"}
    slips = plausibility(Model(irregularities=Irregularities(rail_roughness=(in_m,))))
    assert len(slips) == 1
    assert "largest |value|) = 0.02 m is far above the usual up to 0.5 mm: did you mean " \
           "0.02 mm?" in str(slips[0]) and "--roughness-units mm" in str(slips[0])
    assert plausibility(Model(irregularities=Irregularities(rail_roughness=(in_mm,)))) == []
    # the command line's option and the config's key
    model, _, _ = _build("--flat", "none", "--rail-roughness", str(path),
                         "--roughness-units", "um")
    np.testing.assert_array_equal(model.irregularities.rail_roughness[0].values,
                                  np.array([0.02, -0.01, 0.015]) * 1e-6)
    irr = Irregularities.from_dict({"rail_roughness": [{"type": "file", "path": str(path),
                                                        "units": "mm"}]})
    np.testing.assert_array_equal(irr.rail_roughness[0].values, in_mm.values)
    with pytest.raises(ParameterError, match="FileRoughness.units = 'inch' is not one of"):
        FileRoughness(path=str(path), units="inch")


def test_results_far_outside_experience_say_so():
    """A rail that sinks 39.6 mm under the static load ran without a word."""
    m = Model().replace(pad_stiffness=120.0, start="static", greens_duration=0.02,
                        n_positions=16)
    with pytest.warns(ImplausibleValueWarning):
        ds = wr.simulate(m, cache=False)
    s = wr.summary(ds)
    sink = float(ds["rail_displacement"].values[0])
    assert sink > 5e-3
    assert s["notes"] == [n for n in s["notes"] if n.startswith(
        f"the rail deflects {sink * 1e3:.3g} mm under the static load")] and len(s["notes"]) == 1
    # the dynamic factor of a flat below one half: the mean force is the static load
    t = np.arange(5)
    fake = xr.Dataset({"contact_force": ("time", [4e4, 5e4, 4.5e4, 5e4, 4e4]),
                       "rail_displacement": ("time", np.full(5, 1e-3)), "x": ("time", t * 1.0)},
                      attrs={"static_force": 117.7e3, "flat_kind": "rounded"})
    notes = experience_notes(fake)
    assert len(notes) == 1 and notes[0].startswith("the largest contact force is 0.42 times")
    fake.attrs["flat_kind"] = "none"
    assert experience_notes(fake) == []


def test_the_default_case_has_no_slip_and_no_note():
    assert plausibility(Model()) == []
    with warnings.catch_warnings():
        warnings.simplefilter("error", WheelrailWarning)
        check_model(Model())


# ------------------------------------------------------------------ item 7: one --set
def test_a_set_with_no_effect_is_refused_as_length_is(capsys):
    """`--flat new --set flat.length=0.2` ran as if the --set were not there."""
    assert main(["config", "--flat", "new", "--set", "flat.length=0.2"]) == 2
    assert _error_line(capsys) == (
        "wheelrail: error: --set flat.length=0.2: would have no effect: a new flat's length "
        "follows from its depth; flat.length is the true length of a rounded flat "
        "(flat.kind = rounded)")
    assert main(["config", "--set", "contact.element_size=5e-4"]) == 2
    assert "the contact model 'winkler' does not use it" in _error_line(capsys)


# ------------------------------------------------------------------ item 8: ignored options
@pytest.mark.parametrize("argv, words", [
    (["sweep", "--speeds", "50", "--set", "run.speed=20"],
     "--set run.speed=20: the study sets run.speed itself (--speeds)"),
    (["sweep", "--speeds", "50", "--vary", "track.pad_stiffness=1e8,2e8", "--set",
      "track.pad_stiffness=1e8"],
     "--set track.pad_stiffness=1e8: the study sets track.pad_stiffness itself (--vary "
     "track.pad_stiffness)"),
    (["sweep", "--speeds", "50", "--depths", "1", "--set", "flat.depth=2e-3"],
     "the study sets flat.depth itself (--depths)"),
    (["figure", "fig7", "--out", "{tmp}/f.png", "--set", "run.speed=20"],
     "--set run.speed=20: figure fig7 sets run.speed itself"),
    (["figure", "contact-models", "--out", "{tmp}/f.png", "--contact", "hertz"],
     "--contact hertz: figure contact-models sets contact.model itself"),
    (["figure", "fig6", "--out", "{tmp}/f.png", "--set", "run.impact_position=0.5"],
     "figure fig6 sets run.impact_position itself"),
])
def test_options_a_command_sets_itself_are_refused(argv, words, capsys, tmp_path):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert main(argv) == 2
    assert words in _error_line(capsys)
    assert not (tmp_path / "f.png").exists()


# ------------------------------------------------------------------ item 14: one policy
def test_the_library_sizes_the_window_as_the_cli_does():
    """`simulate(Model().replace(kind="new", depth=1.2e-3))` failed with advice in CLI
    terms (--half-window), where `wheelrail run --flat new --depth 1.2` ran."""
    cli, notes, _ = _build("--flat", "new", "--depth", "1.2", *CHEAP)
    assert any(n.startswith("contact window widened to a' = 34 mm") for n in notes)
    lib = Model().replace(kind="new", depth=1.2e-3, greens_duration=0.02, n_positions=16)
    with pytest.warns(WheelrailWarning, match="contact window widened to a' = 34 mm .*"
                                              "Contact.half_window sets it"):
        ds = wr.simulate(lib, cache=False)
    # the window the corners need: l0*/2 on R/2 plus 10 mm, in whole mm
    half = _chord(1.2e-3, 0.225) / 2
    assert ds.attrs["contact_half_window"] == cli.contact.half_window == \
        math.ceil((half + 0.01) * 1e3) / 1e3 == 0.034
    # a window the user chose is the user's: too short, an error naming the field only
    with pytest.raises(ParameterError) as exc:
        wr.simulate(lib.replace(half_window=0.022), cache=False)
    assert str(exc.value).startswith("Contact.half_window = 0.022 m is too short")
    assert "--half-window" not in str(exc.value) and exc.value.field == "Contact.half_window"


# ------------------------------------------------------------------ item 16: the length
def test_a_rounded_flat_given_only_a_depth_takes_the_papers_ratio():
    """`--depth 1.2` kept the 100 mm length of the 0.9 mm flat."""
    model, notes, _ = _build("--depth", "1.2")
    assert model.flat.length == pytest.approx(1.76 * _chord(1.2e-3, 0.45), rel=1e-12)
    assert any(n.startswith("rounded flat 1.2 mm deep: length 115.6 mm, the paper's ratio 1.76")
               for n in notes)
    # the default flat stays exactly as it is, with or without --depth 0.9
    for argv in ((), ("--depth", "0.9")):
        model, notes, _ = _build(*argv)
        assert model.flat.length == 0.1 and notes == []
    # a length given wins
    model, notes, _ = _build("--depth", "1.2", "--length", "150")
    assert model.flat.length == pytest.approx(0.15, rel=1e-15) and notes == []


def test_run_takes_length_ratio(capsys):
    model, _, _ = _build("--depth", "1.2", "--length-ratio", "2")
    assert model.flat.length == pytest.approx(2 * _chord(1.2e-3, 0.45), rel=1e-12)
    assert main(["run", "--length-ratio", "0.5"]) == 2
    assert "--length-ratio 0.5: a rounded flat must be longer than the new flat" in \
        _error_line(capsys)
    assert main(["run", "--length", "100", "--length-ratio", "2"]) == 2
    assert "not allowed with argument" in capsys.readouterr().err
