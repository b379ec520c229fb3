"""Every figure command produces its file (on a reduced grid and a coarse model), the
findings extracted for docs/validation.md are right on hand-made data, and figures are
written headless without the backend being switched."""

import math
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from wheelrail import Model
from wheelrail import figures
from wheelrail.figures import study_plots
from wheelrail.plan.checks import check_window
from wheelrail.cli import main
from wheelrail.cli.figure import FIGURE_NAMES
from wheelrail.errors import ParameterError
from conftest import coarse_model

MAGIC = {".png": b"\x89PNG", ".pdf": b"%PDF", ".svg": b"<?xml"}


pytestmark = pytest.mark.usefixtures("isolated_greens_cache")


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    """A coarse model in TOML, as the figure commands read it."""
    path = tmp_path_factory.mktemp("config") / "coarse.toml"
    coarse_model().to_toml(path)
    return path


def run_figure(name, out, config, *extra):
    rc = main(["figure", name, "--out", str(out), "--config", str(config), "--quiet", *extra])
    assert rc == 0
    data = out.read_bytes()
    assert data.startswith(MAGIC[out.suffix]), out
    assert len(data) > 5000


@pytest.mark.parametrize("name, ext, extra", [
    ("greens", ".png", ()),
    ("receptance", ".svg", ("--frequencies", "40")),
    ("fig7", ".pdf", ()),
    ("fig8", ".png", ("--speeds", "50,150")),
    ("fig6", ".png", ("--speeds", "60,140", "--positions", "2", "--workers", "1")),
    ("fig9", ".svg", ("--depths", "0.5,1.5", "--positions", "2", "--workers", "2")),
])
def test_figure_command_writes_file(name, ext, extra, config, tmp_path, capsys):
    run_figure(name, tmp_path / f"{name}{ext}", config, *extra)
    text = capsys.readouterr().out
    assert f"figure {name} written" in text


def test_figure_from_saved_study(config, tmp_path, capsys):
    study = tmp_path / "fig6.nc"
    assert main(["sweep", "--config", str(config), "--speeds", "60,140", "--positions", "2",
                     "--flat", "rounded,new", "--out", str(study), "--workers", "1",
                     "--quiet"]) == 0
    run_figure("fig6", tmp_path / "from.png", config, "--from", str(study))
    out = capsys.readouterr().out
    assert "first_loss_kmh" in out
    # a finished study and grid options together are refused
    assert main(["figure", "fig6", "--out", str(tmp_path / "x.png"), "--from", str(study),
                     "--positions", "3"]) == 2
    # options a figure does not take are refused
    assert main(["figure", "greens", "--out", str(tmp_path / "y.png"), "--depths", "1"]) == 2
    assert "does not take" in capsys.readouterr().err


def test_names_and_axis_units(config, tmp_path):
    # the command line's copy (kept there so that --help needs no figures) is complete
    assert FIGURE_NAMES == [f.value for f in figures.FigureName]
    model = Model.from_toml(config)
    result = figures.fig7(model=model)
    fig = result.figure
    labels = [ax.get_ylabel() for ax in fig.axes] + [ax.get_xlabel() for ax in fig.axes]
    assert any("[kN]" in s for s in labels) and any("[mm]" in s for s in labels)
    assert any("[m]" in s for s in labels)
    # the numbers come with the figure, not as attributes patched onto matplotlib's object
    assert isinstance(result, figures.FigureResult) and not hasattr(fig, "findings")
    f7 = result.findings
    assert set(f7) == {"50 km/h", "150 km/h"}
    assert f7["50 km/h"]["max_force_kN"] > model.wheel.preload / 1e3


def test_fig9_window_holds_the_deepest_new_flat():
    m = Model()
    depths = [0.5e-3, 2.0e-3, 1.0e-3]
    d = max(depths)
    # the corners of a new flat d deep on the reduced wheel R* = R/2: l0*/2 = sqrt(2 R* d - d^2)
    # (paper eq. 1), to be held with 2 mm clearance
    R_red = m.wheel.radius / 2
    need = math.sqrt(2 * R_red * d - d * d) + 2e-3
    assert m.contact.half_window < need              # the default window is too short here
    widened = figures.fig9_model(m, depths)
    a = widened.contact.half_window
    assert a >= need and a >= m.contact.half_window
    # the deepest flat alone sets it, whatever the order
    assert figures.fig9_model(m, [d]).contact.half_window == a
    # the study's deepest new-flat run passes the solver's window check; the model's did not
    check_window(widened.replace(kind="new", depth=d))
    with pytest.raises(ParameterError, match="half_window"):
        check_window(m.replace(kind="new", depth=d))
    # a wider window is kept, never narrowed
    wide = m.replace(half_window=0.06)
    assert figures.fig9_model(wide, [d]).contact.half_window == 0.06


def _study(values_max, values_min, speeds=None, depths=None, flats=("rounded", "new")):
    """A hand-made study with one position: max/min forces [N] per (flat, depth, speed)."""
    mx = np.asarray(values_max, dtype=float)[..., None]
    mn = np.asarray(values_min, dtype=float)[..., None]
    dims = ("flat", "depth", "speed", "position")
    return xr.Dataset(
        dict(max_force=(dims, mx), min_force=(dims, mn), loss_of_contact=(dims, mn <= 0)),
        coords=dict(flat=list(flats), depth=depths or [0.9e-3], speed=speeds, position=[0.0]))


def test_fig6_findings_on_synthetic_data():
    v = np.array([20, 30, 40, 50, 60, 70]) / 3.6
    rounded = [100, 150, 200, 180, 170, 175]     # max at 40, min at 60
    new = [120, 130, 150, 190, 210, 230]         # no extrema, below rounded at 30, 40
    mins = [[[50, 40, 30, 20, 0, 0]], [[50, 40, 0, 0, 0, 0]]]
    ds = _study([[rounded], [new]], mins, speeds=v)
    f = figures.fig6_findings(ds)
    assert f["rounded"]["local_max_kmh"] == pytest.approx([40])
    assert f["rounded"]["local_min_kmh"] == pytest.approx([60])
    assert f["new"]["local_max_kmh"] == [] and f["new"]["local_min_kmh"] == []
    assert f["rounded"]["first_loss_kmh"] == pytest.approx(60)
    assert f["new"]["first_loss_kmh"] == pytest.approx(40)
    assert f["new_below_rounded_kmh"] == pytest.approx([30, 40])
    # new - rounded: 20, -20, -50, 10 -> crossings between 20/30 and 40/50 km/h
    assert f["crossings_kmh"] == pytest.approx([25.0, 40 + 10 * 50 / 60])


def test_fig9_findings_on_synthetic_data():
    d = [0.5e-3, 1.0e-3, 1.5e-3, 2.0e-3]
    rounded = [[[150]], [[180]], [[230]], [[300]]]
    new = [[[170]], [[200]], [[220]], [[240]]]
    mx = np.array([np.array(rounded)[:, 0, 0], np.array(new)[:, 0, 0]])[:, :, None]
    ds = _study(mx, np.full_like(mx, 50.0), speeds=[100 / 3.6], depths=d)
    f = figures.fig9_findings(ds)
    # rounded - new: -20, -20, 10, 60 -> crossing 1.0 + 0.5 * 20/30 mm
    assert f["crossings_mm"] == pytest.approx([1.0 + 0.5 * 20 / 30])
    assert f["rounded_above_mm"] == pytest.approx([1.5, 2.0])
    assert f["rounded"]["increasing"] and f["new"]["increasing"]


@pytest.mark.parametrize("backend", ["ps", None])
def test_figures_are_written_headless_and_the_backend_is_left_alone(backend, tmp_path):
    """Without a display a figure is still written; a backend chosen through MPLBACKEND (here
    the non-interactive PostScript one, standing for e.g. Jupyter's inline backend) is kept,
    not switched to Agg; with none chosen matplotlib picks one itself."""
    png = tmp_path / "r.png"
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MPLBACKEND")}
    if backend is not None:
        env["MPLBACKEND"] = backend
    code = ("import sys, numpy as np, matplotlib\n"
            "from wheelrail.results import plotting\n"
            "f = np.geomspace(20.0, 3000.0, 30)\n"
            "plotting.plot_receptance(f, [('track', 1e-9 / (1 + 1j * f / 500))], path=sys.argv[1])\n"
            "print(matplotlib.get_backend())\n")
    r = subprocess.run([sys.executable, "-c", code, str(png)], capture_output=True, text=True,
                       env=env)
    assert r.returncode == 0, r.stderr
    assert png.read_bytes().startswith(MAGIC[".png"])
    if backend is not None:
        assert r.stdout.strip().splitlines()[-1].lower() == backend


def _map_study(ratio=1.76):
    """A hand-made speed-by-depth study: 3 speeds x 2 depths x 2 positions x 2 flat types."""
    rng = np.random.default_rng(1)
    dims = ("flat", "depth", "speed", "position")
    mx = 150e3 + 200e3 * rng.random((2, 2, 3, 2))
    ds = xr.Dataset(
        dict(max_force=(dims, mx), min_force=(dims, mx / 4), loss_of_contact=(dims, mx < 0)),
        coords=dict(flat=["new", "rounded"], depth=[0.5e-3, 1.5e-3],
                    speed=[50 / 3.6, 100 / 3.6, 150 / 3.6], position=[0.0, 0.5],
                    length=(("flat", "depth"), [[0.04, 0.07], [0.05, 0.09]])))
    return ds.assign_attrs(length_ratio=ratio) if ratio else ds


def test_map_figure_draws_the_envelope_maxima_over_speed_and_depth(tmp_path):
    import matplotlib.pyplot as plt
    from wheelrail import envelopes

    ds = _map_study()
    ds.to_netcdf(tmp_path / "map.nc")
    result = figures.make_figure("map", tmp_path / "map.png", study=tmp_path / "map.nc",
                                 limit=250e3)
    fig = result.figure
    assert (tmp_path / "map.png").read_bytes().startswith(MAGIC[".png"])
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(panels) == ds.sizes["flat"] == 2
    assert len(fig.axes) == 3                                # one shared colour bar
    assert "[kN]" in fig.axes[-1].get_ylabel()
    data = result.data
    assert not hasattr(fig, "map_data")
    assert data["speed_kmh"] == pytest.approx([50, 100, 150])
    assert data["depth_mm"] == pytest.approx([0.5, 1.5])
    env = envelopes(ds)["max_force"]
    for flat in ("new", "rounded"):
        want = env.sel(flat=flat).transpose("depth", "speed").values / 1e3
        assert data["max_force_kN"][flat] == pytest.approx(want)
        # the filled contours span the forces, on levels shared by both panels
        levels = data["filled"][flat].levels
        assert levels[0] <= want.min() and levels[-1] >= want.max()
        assert list(levels) == list(data["filled"]["new"].levels)
        if want.min() < 250 < want.max():
            line = data["limit_lines"][flat]
            assert list(line.levels) == [250.0]
            ax = panels[["new", "rounded"].index(flat)]
            assert ax.get_legend_handles_labels()[1] == ["limit 250 kN"]
            assert {t.get_text() for t in line.labelTexts} <= {"limit 250 kN"}
    assert data["limit_lines"]                               # the limit lies inside the data
    titles = [ax.get_title() for ax in panels]
    assert titles == ["new flat, l = l0 of its depth", "rounded flat, l = 1.76 l0"]
    assert "2 impact positions" in fig.get_suptitle()
    plt.close(fig)
    # without a length ratio the rounded flats' lengths are stated
    fig = study_plots.plot_study_map(_map_study(ratio=None)).figure
    assert fig.axes[1].get_title() == "rounded flat, l = 50-90 mm"
    plt.close(fig)


def test_map_figure_errors(tmp_path, capsys):
    ds = _map_study()
    few = tmp_path / "few.nc"
    ds.isel(depth=[0]).to_netcdf(few)
    with pytest.raises(ParameterError, match="1 depth; figure map draws a study over at least 2"):
        figures.map_figure(study=few)
    with pytest.raises(ParameterError, match="1 speed"):
        study_plots.plot_study_map(ds.isel(speed=[1]))
    with pytest.raises(ParameterError, match="limit"):
        study_plots.plot_study_map(ds, limit=-1.0)
    out = str(tmp_path / "m.png")
    cases = [(["figure", "map", "--out", out], "give --from FILE.nc"),
             (["figure", "map", "--out", out, "--from", str(few)], "1 depth"),
             (["figure", "map", "--out", out, "--from", str(few), "--limit", "0"],
              "--limit 0: outside the valid range"),
             (["figure", "map", "--out", out, "--from", str(few), "--dt", "1e-4"],
              "model options"),
             (["figure", "map", "--out", out, "--from", str(few), "--workers", "2"],
              "does not take --workers"),
             (["figure", "fig6", "--out", out, "--from", str(few), "--limit", "250"],
              "does not take --limit")]
    for argv, words in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert words in err and len(err.splitlines()) == 1, (argv, err)
    good = tmp_path / "good.nc"
    ds.to_netcdf(good)
    assert main(["figure", "map", "--out", out, "--from", str(good), "--limit", "250"]) == 0
    assert "figure map written" in capsys.readouterr().out
