"""Figures of the track loads: ``figure track-loads`` (the pad and ballast forces of the
sleepers of one run over x) and ``figure fig6 --quantity`` (a study's track-load maxima over
speed).  What is drawn is checked through the matplotlib objects against the result or
study drawn (its arrays, its static values), and the titles and labels as
tests/test_plotting.py checks them: the wheel, the speed, the points, units on the axes."""

import numpy as np
import pytest
import xarray as xr

import wheelrail
from wheelrail import figures
from wheelrail.figures import study_plots
from wheelrail.results import plotting
from wheelrail.cli import main
from wheelrail.cli.figure import QUANTITIES
from wheelrail.errors import ParameterError
from conftest import coarse_model

pytestmark = pytest.mark.usefixtures("isolated_greens_cache")

MAGIC = {".png": b"\x89PNG", ".pdf": b"%PDF", ".svg": b"<?xml"}
L = 0.65                     # the default sleeper spacing [m]


def loads_model():
    """The coarse test model with the 3 positions per element that track loads need."""
    return coarse_model().replace(n_positions=24)


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    path = tmp_path_factory.mktemp("config") / "coarse24.toml"
    loads_model().to_toml(path)
    return path


@pytest.fixture(autouse=True)
def close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture(scope="module")
def run():
    """Figure 7(a)'s case on the coarse model, with its track loads."""
    return wheelrail.simulate(loads_model(), track_loads=True)


def _inside(fig, artist):
    fig.canvas.draw()
    box = artist.get_window_extent()
    return box.x0 >= -1 and box.x1 <= fig.bbox.x1 + 1 and box.y1 <= fig.bbox.y1 + 1


def _written(path):
    data = path.read_bytes()
    assert data.startswith(MAGIC[path.suffix]), path
    assert len(data) > 5000


# ------------------------------------------------------------------- one run
def test_track_load_figure_draws_each_sleeper_and_its_static_value(run):
    fig = plotting.plot_track_loads(run)
    top, bottom = fig.axes
    assert top.get_title() == ("rounded flat 0.9 mm deep, 100 mm long\n"
                               "50 km/h, impact position 0.2 L_S\n"
                               "Winkler bedding, time-preserving mapping of the flat")
    assert _inside(fig, top.title)
    assert "pad" in top.get_ylabel() and "[kN]" in top.get_ylabel()
    assert "ballast" in bottom.get_ylabel() and "[kN]" in bottom.get_ylabel()
    assert bottom.get_xlabel() == "wheel centre position x [m] (x = 0 at a sleeper)"
    x = run["x"].values
    for ax, name in ((top, "pad_force"), (bottom, "ballast_force")):
        lines = {ln.get_label(): ln for ln in ax.get_lines()}
        for j, xs in enumerate(run["sleeper_x"].values):
            ln = lines[f"sleeper at x = {xs:g} m"]
            np.testing.assert_array_equal(ln.get_xdata(), x)
            np.testing.assert_allclose(ln.get_ydata(), run[name].values[:, j] / 1e3)
        static = lines["static, preload above the sleeper"]
        assert static.get_linestyle() == "--"
        assert static.get_ydata()[0] == pytest.approx(run[f"static_{name}"].values[0] / 1e3)
        # the sleeper lines are distinguishable
        colours = [lines[f"sleeper at x = {xs:g} m"].get_color() for xs in run["sleeper_x"].values]
        assert len(set(colours)) == len(colours)
    impact = [ln for ln in bottom.get_lines() if ln.get_label().startswith("\u03c6 = 0")]
    assert len(impact) == 1
    assert impact[0].get_xdata()[0] == pytest.approx(run.attrs["x_impact"])
    # the x range: half a bay around the sleepers, within the run
    lo, hi = bottom.get_xlim()
    assert lo == pytest.approx(max(x[0], -1.5 * L)) and hi == pytest.approx(min(x[-1], 2.5 * L))


def test_track_load_figure_of_a_result_without_loads_is_refused():
    ds = wheelrail.simulate(loads_model())
    with pytest.raises(ParameterError, match="no track loads"):
        plotting.plot_track_loads(ds)


def test_track_loads_figure_runs_past_every_sleeper(tmp_path):
    """The figure's run goes on half a bay past the last sleeper, so the peak of each
    sleeper's pad force under the passing wheel is in it; its findings are the run's."""
    out = tmp_path / "tl.svg"
    result = figures.track_loads_figure(out, model=loads_model(), sleepers=(0.0, L))
    fig = result.figure
    _written(out)
    x = fig.axes[0].get_lines()[0].get_xdata()
    assert x[-1] >= L + 0.5 * L - 1e-9
    f = result.findings
    assert set(f["sleepers"]) == {"x = 0 m", "x = 0.65 m"}
    assert f["pad_force_factor"] == pytest.approx(f["max_pad_force_kN"]
                                                  / f["static_pad_force_kN"])
    assert f["max_pad_force_kN"] == max(v["max_pad_force_kN"] for v in f["sleepers"].values())
    # the impact (x = 0.13 m) is over the first sleeper's bay: it loads it beyond static
    assert f["sleepers"]["x = 0 m"]["max_pad_force_kN"] > f["static_pad_force_kN"]


def test_cli_figure_track_loads(config, tmp_path, capsys):
    out = tmp_path / "tl.png"
    assert main(["figure", "track-loads", "--out", str(out), "--config", str(config),
                 "--speeds", "80", "--impact-position", "0.5", "--quiet"]) == 0
    _written(out)
    text = capsys.readouterr().out
    assert "figure track-loads written" in text and "max_pad_force_kN" in text
    # one run: one speed; sleepers where sleepers are; one-line errors
    for argv, words in ((["--speeds", "50,150"], "one speed"),
                        (["--sleepers", "0.3"], "--sleepers 0.3: TrackLoads.sleepers"),
                        (["--quantity", "pad_force"], "does not take --quantity")):
        assert main(["figure", "track-loads", "--out", str(tmp_path / "x.png"), "--config",
                     str(config), *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert words in err and "\n" not in err, err


# ------------------------------------------------------------------- a study over speed
@pytest.fixture(scope="module")
def study(config, tmp_path_factory):
    """figure fig6 --quantity pad_force on a small grid, its study saved."""
    folder = tmp_path_factory.mktemp("fig6")
    out, save = folder / "pad.png", folder / "study.nc"
    assert main(["figure", "fig6", "--quantity", "pad_force", "--speeds", "60,140",
                 "--positions", "2", "--workers", "1", "--config", str(config), "--out",
                 str(out), "--save", str(save), "--quiet"]) == 0
    _written(out)
    return xr.load_dataset(save)


def test_fig6_quantity_runs_the_study_with_track_loads(study):
    for name in ("max_pad_force", "min_pad_force", "max_ballast_force", "max_bending_moment"):
        assert study[name].dims == ("flat", "depth", "speed", "position")
    assert list(study["flat"].values) == ["rounded", "new"]


@pytest.mark.parametrize("quantity, ylabel, names, which, static_label", [
    ("pad_force", "rail-seat (pad) force [kN]", ("max_pad_force", "min_pad_force"),
     "max and min", "static, preload above the sleeper"),
    ("ballast_force", "ballast force [kN]", ("max_ballast_force",), "max",
     "static, preload above the sleeper"),
    ("bending_moment", "rail bending moment [kN m]", ("max_bending_moment",), "max",
     "static, preload above the rail point"),
])
def test_fig6_quantity_draws_the_study_maxima(study, quantity, ylabel, names, which,
                                              static_label):
    fig = study_plots.plot_study_speed(study, quantity=quantity)
    ax = fig.axes[0]
    assert ax.get_ylabel() == ylabel
    assert ax.get_xlabel() == "train speed v [km/h]"
    title = ax.get_title()
    where = ("rail points at x = -0.65, -0.325, 0, 0.325, 0.65, 0.975, 1.3 m"
             if quantity == "bending_moment" else "sleepers at x = -0.65, 0, 0.65, 1.3 m")
    assert title.endswith(f"over speed\n2 impact positions per speed, {where}\n"
                          f"Winkler bedding, time-preserving mapping of the flat")
    assert _inside(fig, ax.title)
    _, labels = ax.get_legend_handles_labels()
    assert labels[0] == f"rounded flat 0.9 mm deep, 100 mm long ({which})"
    assert labels[-1] == static_label
    # the markers are the study's numbers, per flat type, every position at its speed [kN]
    lines = ax.get_lines()
    for k, flat in enumerate(study["flat"].values):
        for n, name in enumerate(names):
            ln = lines[k * len(names) + n]
            want = study[name].sel(flat=flat).isel(depth=0).transpose("speed", "position")
            np.testing.assert_allclose(ln.get_ydata(), want.values.ravel() / 1e3)
            np.testing.assert_allclose(ln.get_xdata(), np.repeat(study["speed"].values * 3.6, 2))
    static = [ln for ln in lines if ln.get_label() == static_label]
    assert static[0].get_ydata()[0] == pytest.approx(
        float(study[f"static_{quantity}"]) / 1e3)


def test_fig6_quantity_from_a_finished_study(study, config, tmp_path, capsys):
    saved = tmp_path / "s.nc"
    study.to_netcdf(saved)
    out = tmp_path / "m.png"
    assert main(["figure", "fig6", "--quantity", "bending_moment", "--from", str(saved),
                 "--out", str(out)]) == 0
    _written(out)
    assert "max_bending_moment_kNm" in capsys.readouterr().out
    # a study without track loads cannot show them: one line naming the way to get them
    plain = tmp_path / "plain.nc"
    assert main(["sweep", "--config", str(config), "--speeds", "60,140", "--positions", "2",
                 "--flat", "rounded,new", "--out", str(plain), "--workers", "1",
                 "--quiet"]) == 0
    capsys.readouterr()
    assert main(["figure", "fig6", "--quantity", "pad_force", "--from", str(plain), "--out",
                 str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "no max_pad_force" in err and "--track-loads" in err
    # and the contact force of a track-load study is today's figure
    fig = figures.fig6(study=study).figure
    assert fig.axes[0].get_ylabel() == "contact force [kN]"
    assert fig.axes[0].get_title() == ("maximum and minimum contact force over speed\n"
                                       "2 impact positions per speed\n"
                                       "Winkler bedding, time-preserving mapping of the flat")


def test_bad_quantity_is_a_one_line_error(tmp_path, capsys):
    assert main(["figure", "fig6", "--quantity", "pad", "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "invalid choice: 'pad'" in err and "pad_force" in err
    assert main(["figure", "fig7", "--quantity", "pad_force", "--out",
                 str(tmp_path / "x.png")]) == 2
    assert "does not take --quantity" in capsys.readouterr().err
    with pytest.raises(ParameterError, match="quantity = 'pad'"):
        figures.fig6(study=xr.Dataset(), quantity="pad")
    # the command line's copy of the choices (kept there so that --help needs no figures)
    assert QUANTITIES == list(figures.FIG6_QUANTITIES) == list(study_plots.STUDY_QUANTITIES)


def test_help_states_the_units(capsys):
    with pytest.raises(SystemExit):
        main(["figure", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "track-loads" in text and "[kN m]" in text and "--sleepers" in text
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--track-loads" in text and "[N m in --out, kN m printed]" in text
