"""What the figures say: titles that state the wheel (flat type, depth, length) and the speed,
legends for every line that means something, distinguishable curves, the force spectrum's
ranges, and titles that fit on the figure.  Checked through the matplotlib objects."""

import math

import matplotlib
import numpy as np
import pytest
import xarray as xr

import wheelrail
from wheelrail import figures
from wheelrail.figures import study_plots
from wheelrail.results import plotting
from wheelrail.results.spectra import force_spectrum
from conftest import coarse_model

pytestmark = pytest.mark.usefixtures("isolated_greens_cache")

R = 0.45        # the default wheel radius [m] (the paper's)


@pytest.fixture(scope="module")
def runs():
    m = coarse_model()
    return {kind: wheelrail.simulate(m.replace(kind=kind)) for kind in ("rounded", "new", "none")}


@pytest.fixture(autouse=True)
def close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def _inside(fig, artist):
    """The artist's drawn extent lies within the figure."""
    fig.canvas.draw()
    box = artist.get_window_extent()
    return box.x0 >= -1 and box.x1 <= fig.bbox.x1 + 1 and box.y1 <= fig.bbox.y1 + 1


def test_result_figure_states_the_flat_and_the_speed(runs):
    fig = plotting.plot_result(runs["rounded"])
    top, bottom = fig.axes
    assert top.get_title() == ("rounded flat 0.9 mm deep, 100 mm long\n50 km/h, impact position "
                               "0.2 L_S\nWinkler bedding, time-preserving mapping of the flat")
    _, labels = bottom.get_legend_handles_labels()
    assert labels[0] == "contact force"
    assert "static load" in labels
    # the vertical line at x_impact is explained
    impact = [line for line in bottom.get_lines() if line.get_label().startswith("\u03c6 = 0")]
    assert len(impact) == 1
    assert impact[0].get_xdata()[0] == pytest.approx(runs["rounded"].attrs["x_impact"])
    assert "flat's centre at the bottom" in impact[0].get_label()
    assert isinstance(fig.get_layout_engine(), matplotlib.layout_engine.ConstrainedLayoutEngine)
    assert _inside(fig, top.title)


def test_round_wheel_and_new_flat_titles(runs):
    title = plotting.plot_result(runs["none"]).axes[0].get_title()
    assert title.startswith("round wheel\n") and "none" not in title
    # a new flat's length is the chord l0 = 2 sqrt(2 R d - d^2) of its depth (paper eq. 1)
    l0 = 2 * math.sqrt(2 * R * 0.9e-3 - 0.9e-3 ** 2)
    title = plotting.plot_result(runs["new"]).axes[0].get_title()
    assert title.startswith(f"new flat 0.9 mm deep, {l0 * 1e3:.1f} mm long\n")
    assert "50 km/h" in title


def test_greens_figure_curves_are_distinguishable_and_labelled(tmp_path):
    t = np.linspace(0, 0.04, 401)
    curves = [(f"v = {v} km/h", t, np.exp(-t / 0.002) * 1e-6 * (1 + 0.01 * i))
              for i, v in enumerate((50, 100, 150))]
    fig = plotting.plot_greens(t, 1e-6 * t, curves, x0=0.325)
    track = fig.axes[1]
    _, labels = track.get_legend_handles_labels()
    assert labels == ["v = 50 km/h", "v = 100 km/h", "v = 150 km/h"]
    lines = track.get_lines()[:3]
    assert len({line.get_color() for line in lines}) == 3
    assert len({line.get_linestyle() for line in lines}) == 3
    assert track.get_legend().get_title().get_text() == "train speed"
    for ax in fig.axes[:2]:
        assert _inside(fig, ax.title), ax.get_title()


def test_greens_figure_from_the_model_names_its_speeds(tmp_path):
    fig = figures.greens_figure(model=coarse_model()).figure
    _, labels = fig.axes[1].get_legend_handles_labels()
    assert labels == ["v = 50 km/h", "v = 100 km/h", "v = 150 km/h"]


def _synthetic_result(dt, n=4000):
    """A force history with two lines (200 Hz strong, 1.2 kHz weak) on a static load."""
    t = np.arange(n) * dt
    F = 117.7e3 + 5e3 * np.sin(2 * np.pi * 200 * t) + 50 * np.sin(2 * np.pi * 1200 * t)
    return xr.Dataset(dict(contact_force=("time", F)),
                      coords=dict(time=t, x=("time", 10.0 * t)),
                      attrs=dict(x_impact=0.0, run_speed=10.0, flat_kind="none"))


@pytest.mark.parametrize("dt, f_top", [(2e-5, plotting.SPECTRUM_F_MAX), (1 / 6000, 3000.0)])
def test_force_spectrum_ranges(dt, f_top):
    spec = force_spectrum(_synthetic_result(dt))
    assert float(spec["frequency"][-1]) == pytest.approx(0.5 / dt)      # Nyquist
    fig = plotting.plot_force_spectrum(spec)
    psd_ax, band_ax = fig.axes
    # x: from the lowest band to 5 kHz or the Nyquist frequency, whichever is lower
    assert band_ax.get_xlim()[1] == pytest.approx(f_top)
    assert band_ax.get_xlim()[0] == pytest.approx(float(spec["band_lower"][0]))
    # y: 80 dB below the peak
    f = spec["frequency"].values
    shown = (f >= band_ax.get_xlim()[0]) & (f <= f_top)
    peak = float(spec["psd"].values[shown].max())
    lo, hi = psd_ax.get_ylim()
    assert lo == pytest.approx(peak * 1e-8) and hi > peak
    top = float(np.nanmax(spec["band_level"].values))
    assert band_ax.get_ylim()[0] == pytest.approx(top - 80.0)
    assert psd_ax.get_title().startswith("contact force spectrum: round wheel, 36 km/h")
    assert _inside(fig, psd_ax.title)


def test_spectrum_of_a_run_states_its_flat(runs):
    fig = plotting.plot_force_spectrum(force_spectrum(runs["rounded"]))
    assert "rounded flat 0.9 mm deep, 100 mm long, 50 km/h" in fig.axes[0].get_title()


def test_side_by_side_and_spring_force_figures_state_the_flat(runs):
    ds = runs["rounded"]
    fig = plotting.plot_results_side_by_side([ds, ds], titles=["(a) 50 km/h", "(b) 50 km/h"])
    assert fig.get_suptitle() == ("rounded flat 0.9 mm deep, 100 mm long, impact position 0.2 L_S; "
                                  "Winkler bedding, time-preserving mapping of the flat")
    assert [ax.get_title() for ax in fig.axes[:2]] == ["(a) 50 km/h", "(b) 50 km/h"]
    panel = dict(x=ds["x"].values, x_prime=np.linspace(-0.01, 0.01, 5),
                 q=np.ones((ds.sizes["time"], 5)), x_impact=ds.attrs["x_impact"], title="(a)")
    fig = plotting.plot_spring_forces([panel], title="rounded flat 0.9 mm deep, 100 mm long")
    assert fig.get_suptitle() == "rounded flat 0.9 mm deep, 100 mm long"
    assert fig.axes[0].get_legend_handles_labels()[1] == ["\u03c6 = 0 (flat's centre at the bottom)"]


def _study(n_depths):
    depths = [0.9e-3] if n_depths == 1 else [0.5e-3, 1.5e-3]
    dims = ("flat", "depth", "speed", "position")
    shape = (2, len(depths), 2, 1)
    mx = np.full(shape, 200e3)
    l0 = [2 * math.sqrt(2 * R * d - d * d) for d in depths]
    return xr.Dataset(
        dict(max_force=(dims, mx), min_force=(dims, mx / 4), loss_of_contact=(dims, mx < 0)),
        coords=dict(flat=["rounded", "new"], depth=depths, speed=[50 / 3.6, 100 / 3.6],
                    position=[0.0], length=(("flat", "depth"), [[0.1] * len(depths), l0])),
        attrs=dict(static_force=117.7e3))


def test_study_figures_state_depth_and_length():
    ds = _study(1)
    fig = study_plots.plot_study_speed(ds)
    _, labels = fig.axes[0].get_legend_handles_labels()
    l0 = 2 * math.sqrt(2 * R * 0.9e-3 - 0.9e-3 ** 2) * 1e3
    assert labels[:2] == ["rounded flat 0.9 mm deep, 100 mm long (max and min)",
                          f"new flat 0.9 mm deep, {l0:.3g} mm long (max and min)"]
    assert _inside(fig, fig.axes[0].title)
    fig = study_plots.plot_study_depth(_study(2).isel(speed=[1]).assign_attrs(length_ratio=1.76))
    title = fig.axes[0].get_title()
    assert "100 km/h" in title and "1.76 times as long as a new flat" in title
    assert _inside(fig, fig.axes[0].title)
