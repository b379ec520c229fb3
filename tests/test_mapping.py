"""The flat's mapping onto the reduced wheel: right by default, the paper one flag away.

The default (time-preserving) mapping turns each flat on the reduced wheel R* = R/2 about its
own centre Phi*/Phi times faster than the wheel, so that it passes the contact in its true
time with its true depth while the wheel keeps phi = x/R and its true circumference; the
paper's mapping (``--preset paper``, ``Model.paper()``) turns the reduced flat with the wheel.
"""

import json
import math

import numpy as np
import pytest

from wheelrail import Flat, Model, simulate
from wheelrail.cli import main
from wheelrail.errors import ConfigError, ParameterError
from wheelrail.model.flats import FlatMapping, angle_scale, flat_geometry
from wheelrail.model.irregularities import ExtraFlat, Irregularities

R = 0.45
KMH = 1 / 3.6

#: the 0.9 mm flats at 150 km/h, impact position 0.2, on the 3D elastic half-space of an
#: independent implementation (the issue's reference: rounded 100 mm, new)
HALFSPACE_150 = {"rounded": 263.8, "new": 301.3}
#: the paper's Figure 7 peaks [kN] (section 5)
PAPER_FIG7 = {50: 207.0, 150: 192.0}


def _peak_kN(model):
    return float(simulate(model).contact_force.max()) / 1e3


# ---------------------------------------------------------------- the mapping's geometry
@pytest.mark.parametrize("kind, depth, length", [("new", 0.9e-3, 0.1), ("rounded", 0.9e-3, 0.1),
                                                 ("new", 2.5e-3, 0.1), ("rounded", 0.3e-3, 0.05),
                                                 ("rounded", 1.4e-3, 0.3)])
def test_each_flat_passes_the_contact_in_its_true_time(kind, depth, length):
    """The reduced flat spans Phi* and turns s = Phi*/Phi times as fast as the wheel: it
    passes the bottom over the distance Phi R (the true flat's angle at the true rate),
    whatever its shape; with the paper's mapping over Phi* R, about sqrt(2) times longer."""
    fl = Flat(kind=kind, depth=depth, length=length)
    true, red = flat_geometry(fl, R, reduced=False), flat_geometry(fl, R)
    assert red.depth == true.depth == depth
    s = angle_scale(fl, R)
    assert 2 * red.half_angle * R / s == pytest.approx(2 * true.half_angle * R, rel=1e-12)
    assert 2 * true.half_angle * R == pytest.approx(2 * R * math.asin(
        (length if kind == "rounded" else true.length) / (2 * R)), rel=1e-12)
    paper = angle_scale(Flat(kind=kind, depth=depth, length=length, mapping="paper"), R)
    assert paper == 1.0
    if length <= 0.1:
        assert s == pytest.approx(math.sqrt(2), rel=2e-3)      # R* = R/2: short flats
    else:
        assert s > math.sqrt(2) * 1.01     # a long chord: the arcsine (1.443 for 0.3 m)
    assert angle_scale(fl, R, reduced=False) == 1.0            # the true wheel's models


def test_the_flat_arrives_in_its_true_time():
    """At 10 km/h a new flat's leading corner first changes the bedding's contact (against
    the round wheel's run on the same grid) s = Phi*/Phi times closer to the impact position
    with the time-preserving mapping than with the paper's: the corner reaches the window
    at the true rate."""
    ref = simulate(Model().replace(kind="none", speed=10 * KMH))
    distances = {}
    for mapping in ("paper", "time-preserving"):
        ds = simulate(Model().replace(kind="new", speed=10 * KMH, mapping=mapping))
        x = ds.x.values
        i0 = int(np.searchsorted(ref.x.values, x[0] - 1e-12))
        assert np.array_equal(ref.x.values[i0:i0 + len(x)], x)
        changed = ds.contact_length.values != ref.contact_length.values[i0:i0 + len(x)]
        distances[mapping] = ds.attrs["x_impact"] - x[np.argmax(changed)]
    s = angle_scale(Flat(kind="new"), R)
    assert distances["paper"] / distances["time-preserving"] == pytest.approx(s, rel=3e-3)


def _two_impacts(mapping, angle=math.pi, kind="rounded"):
    """x [m] of the main flat's and an extra flat's peak force, the extra flat ``angle``
    [rad] on along the circumference."""
    m = Model().replace(kind=kind, mapping=mapping, run_in=0.4, run_out=2.2,
                        irregularities=Irregularities(
        extra_flats=(ExtraFlat(angle=angle, kind=kind),)))
    ds = simulate(m)
    x, F = ds.x.values, ds.contact_force.values
    x_imp = ds.attrs["x_impact"]
    half = x_imp + angle * R / 2
    first = x[np.argmax(np.where(x < half, F, -np.inf))]
    second = x[np.argmax(np.where(x >= half, F, -np.inf))]
    return first, second


@pytest.mark.parametrize("mapping", ["time-preserving", "paper"])
def test_an_extra_flat_half_a_turn_on_is_hit_pi_R_later(mapping):
    """The wheel keeps its circumference with either mapping: the extra flat at pi is hit
    pi R = 1.414 m after the main one (the issue asks within 2 %; the peaks of two equal
    flats lie at the same place relative to their centres, up to the sleeper position)."""
    first, second = _two_impacts(mapping)
    assert second - first == pytest.approx(math.pi * R, rel=0.02)


def test_extra_flats_and_run_in_keep_their_true_spacing():
    """An extra flat a quarter turn on is hit pi R / 2 later, and the default run-in of
    2 m stays valid (one turn is 2 pi R = 2.83 m); a run-in that reaches the previous turn
    is refused with the true circumference."""
    first, second = _two_impacts("time-preserving", angle=math.pi / 2, kind="new")
    assert second - first == pytest.approx(math.pi * R / 2, rel=0.02)
    assert Model().run.run_in == 2.0
    with pytest.raises(ParameterError, match=r"circumference 2\.827 m"):
        Model().replace(run_in=2.5)


# ---------------------------------------------------------------- right by default
def test_the_default_is_within_the_bands_of_the_halfspace_at_150_kmh():
    """With no model options the 0.9 mm flats at 150 km/h lie within 5 % (rounded) and 7 %
    (new) of the 3D half-space of an independent implementation; the paper's mapping is
    27 % and 17 % low there."""
    for kind, tol in (("rounded", 0.05), ("new", 0.07)):
        ref = HALFSPACE_150[kind]
        got = _peak_kN(Model().replace(kind=kind, speed=150 * KMH))
        assert abs(got / ref - 1) < tol, (kind, got)
        paper = _peak_kN(Model.paper(kind=kind, speed=150 * KMH))
        assert paper < 0.85 * ref


def test_the_paper_is_one_flag_away():
    """``--preset paper`` and ``Model.paper()`` give the paper's Figure 7 (207 and 192 kN;
    ours 1.0 % and 0.2 % low), the same run as the paper's mapping set by hand."""
    assert Model().flat.mapping is FlatMapping.TIME_PRESERVING
    assert Model.paper().flat.mapping is FlatMapping.PAPER
    assert Model.paper() == Model().replace(mapping="paper")
    for kmh, paper in PAPER_FIG7.items():
        got = _peak_kN(Model.paper(speed=kmh * KMH))
        assert abs(got / paper - 1) < 0.011, (kmh, got)


def test_the_command_line_names_the_model_and_takes_the_preset(capsys):
    assert main(["run", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert (s["contact_model"], s["flat_mapping"]) == ("winkler", "time-preserving")
    assert main(["run", "--preset", "paper", "--json"]) == 0
    p = json.loads(capsys.readouterr().out)
    assert p["flat_mapping"] == "paper"
    assert abs(p["max_force_kN"] / PAPER_FIG7[50] - 1) < 0.011
    assert main(["run", "--preset", "paper", "--speed", "150"]) == 0
    out = capsys.readouterr().out
    assert "the paper's mapping of the flat (--preset paper)" in out
    assert main(["run"]) == 0
    assert "time-preserving mapping of the flat (default; the paper's: --preset paper)" in (
        capsys.readouterr().out)


def test_presets_in_a_config_file(tmp_path, capsys):
    cfg = tmp_path / "paper.toml"
    cfg.write_text('preset = "paper"\n[run]\nspeed = 41.666666666666664\n')
    m = Model.from_toml(cfg)
    assert m.flat.mapping is FlatMapping.PAPER and m.run.speed == 150 / 3.6
    # the file's own values lie above its preset, the options above the file
    assert main(["run", "--config", str(cfg), "--mapping", "time-preserving", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["flat_mapping"] == "time-preserving"
    bad = tmp_path / "bad.toml"
    bad.write_text('preset = "fast"\n')
    with pytest.raises(ConfigError, match=r"preset = 'fast': not one of \['default', 'paper'\]"):
        Model.from_toml(bad)
    assert main(["run", "--config", str(cfg), "--preset", "default"]) == 2
    assert "--preset default and the config file's preset = 'paper' disagree" in (
        capsys.readouterr().err)


def test_the_paper_mapping_needs_the_bedding(capsys):
    """The paper's mapping is a rule of the reduced wheel: on the true wheel of the Hertz
    springs and the half-space every flat passes in its true time."""
    with pytest.raises(ParameterError, match="Flat.mapping = 'paper'.*'hertz'"):
        Model().replace(model="hertz", mapping="paper")
    assert Model().replace(model="halfspace").flat.mapping is FlatMapping.TIME_PRESERVING
    assert main(["run", "--preset", "paper", "--contact", "hertz"]) == 2
    assert "maps the flat onto the reduced wheel of the Winkler bedding" in (
        capsys.readouterr().err)


# ---------------------------------------------------------------- the model's reach
@pytest.mark.parametrize("args, says", [
    (["--speed", "100"], None),
    (["--speed", "250"], "the speed 250 km/h lies outside 20-200 km/h"),
    (["--speed", "10"], "the speed 10 km/h lies outside 20-200 km/h"),
    (["--depth", "2"], "the flat depth 2 mm lies outside 0.3-1.5 mm"),
    (["--flat", "none", "--speed", "250"], None),
])
def test_a_run_outside_the_compared_range_says_so(capsys, args, says):
    assert main(["run", "--json", *args]) == 0
    s = json.loads(capsys.readouterr().out)
    if says is None:
        assert "reach_note" not in s
    else:
        assert says in s["reach_note"]
        assert main(["run", *args]) == 0
        assert f"note: {says}" in capsys.readouterr().out


def test_titles_and_the_paper_figures_name_the_model(tmp_path, capsys):
    """A result's figure names its model; `figure fig7` says it runs the paper's preset and
    reproduces its peaks."""
    import matplotlib

    matplotlib.use("Agg")
    from wheelrail.results.plotting import plot_result

    fig = plot_result(simulate(Model()))
    assert "time-preserving mapping" in fig.axes[0].get_title()
    assert main(["figure", "fig7", "--out", str(tmp_path / "f7.png")]) == 0
    out, err = capsys.readouterr()
    assert "figure fig7 reproduces the paper: it ran the paper's mapping" in err
    assert "204.9" in out and "191.6" in out
    # a mapping or a true-wheel contact model the user chose is kept, and nothing is claimed
    assert main(["figure", "fig7", "--mapping", "time-preserving", "--out",
                 str(tmp_path / "tp.png")]) == 0
    out, err = capsys.readouterr()
    assert "reproduces the paper" not in err and "256.9" in out
    assert main(["figure", "fig7", "--contact", "hertz", "--out", str(tmp_path / "h.png")]) == 0
    assert "reproduces the paper" not in capsys.readouterr().err


def test_the_command_line_hits_an_extra_flat_half_a_turn_on_pi_R_later(tmp_path, capsys):
    """`wheelrail run --extra-flat angle=3.14159265` with the default model: the run-in is
    shortened (the extra flat's previous impact lies pi R = 1.41 m before the main one, inside
    the default 2 m) and the run-out raised over the second impact, each with a note; the
    second impact comes pi R after the first (the issue asks within 2 %)."""
    import xarray as xr

    out = tmp_path / "two.nc"
    assert main(["run", "--extra-flat", "angle=3.14159265", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "run-in shortened to 0.9 m (from 2 m)" in err and "run-out raised" in err
    ds = xr.load_dataset(out)
    x, F = ds.x.values, ds.contact_force.values
    half = ds.attrs["x_impact"] + math.pi * R / 2
    first = x[np.argmax(np.where(x < half, F, -np.inf))]
    second = x[np.argmax(np.where(x >= half, F, -np.inf))]
    assert second - first == pytest.approx(math.pi * R, rel=0.02)
    # a run-in the user chose is kept, and refused when an impact falls into it
    assert main(["run", "--extra-flat", "angle=3.14159265", "--run-in", "1.5"]) == 2
    assert ("--run-in 1.5: no flat impact may fall into the run-in" in
            capsys.readouterr().err)
