"""The fast solver: the paper's Figure 7 cases, sleeper passing, result layout, error handling."""

import dataclasses

import numpy as np
import pytest
import xarray as xr

from conftest import refuse_heavy_work
from wheelrail import Flat, Model, Run, simulate, simulate_direct, summary
from wheelrail.contact.rules import static_approach
from wheelrail.errors import NumericalInstabilityError, ParameterError
from wheelrail.plan.checks import max_time_step
from wheelrail.solvers.fast import prepare_greens


# ---------------------------------------------------------------- the paper's numbers
@pytest.mark.parametrize("speed, peak_kN", [(50, 207.0), (150, 192.0)])
def test_figure7_peak_force(fig7_results, speed, peak_kN):
    """The paper's peaks (section 5, Fig. 7); ours are 204.9 kN (1.0 % low) and 191.6 kN."""
    s = summary(fig7_results[speed])
    assert s["max_force_kN"] == pytest.approx(peak_kN, rel=0.02)


def test_figure7_unloading_before_the_impact(fig7_results):
    for speed, ds in fig7_results.items():
        F = ds.contact_force.values
        x = ds.x.values
        i_peak = int(np.argmax(F))
        before = (x > ds.attrs["x_impact"] - 0.1) & (np.arange(len(F)) < i_peak)
        f_min = F[before].min() / 1e3
        if speed == 150:
            assert f_min < 5.0                 # contact lost or nearly lost
        else:
            assert 0.0 < f_min < 0.8 * 117.7   # partial unloading only
        # the peak comes after the flat's centre has passed the bottom (phi = 0)
        assert x[i_peak] > ds.attrs["x_impact"]


def test_spring_forces_add_up_to_the_contact_force(fig7_results):
    ds = fig7_results[50]
    total = ds.spring_force.sum("x_prime")
    np.testing.assert_allclose(total.values, ds.contact_force.values, rtol=1e-9, atol=1e-6)
    assert float(ds.spring_force.min()) >= 0.0            # springs carry no tension
    # force without contact length, or contact length without force, is impossible
    F, a = ds.contact_force.values, ds.contact_length.values
    assert np.all((F > 0) == (a > 0))


def test_contact_zone_migrates_under_the_flat(fig7_results):
    """Paper Fig. 8: the contact zone moves behind the wheel centre as the flat enters."""
    ds = fig7_results[50]
    sf = ds.spring_force
    centroid = (sf * ds.x_prime).sum("x_prime") / sf.sum("x_prime").where(sf.sum("x_prime") > 0)
    x = ds.x.values
    x_imp = ds.attrs["x_impact"]
    entering = (x > x_imp - 0.03) & (x < x_imp - 0.005)
    leaving = (x > x_imp + 0.005) & (x < x_imp + 0.03)
    assert float(centroid[entering].mean()) < -1e-3
    assert float(centroid[leaving].mean()) > 1e-3


# ---------------------------------------------------------------- round wheel
def test_round_wheel_oscillates_around_P_at_sleeper_passing_frequency():
    v = 100 / 3.6
    L = 0.65
    m = Model(flat=Flat(kind="none"), run=Run(speed=v, run_in=2.6, run_out=2.6, start="static"))
    ds = simulate(m)
    F = ds.contact_force.values
    x = ds.x.values
    sel = x >= x[-1] - 4 * L                   # the last four bays, after the run-in
    f = F[sel][:-1]
    # in the mean the suspension carries P: the mean force differs from it only by k_S times
    # the shift of the mean wheel position (a few um, 1e-5 P; measured 2.4e-5)
    assert f.mean() == pytest.approx(117.7e3, rel=1e-4)
    assert 0.002 < (f.max() - f.min()) / f.mean() < 0.2
    spec = np.abs(np.fft.rfft(f - f.mean()))
    freq = np.fft.rfftfreq(len(f), d=m.run.time_step)
    assert freq[np.argmax(spec)] == pytest.approx(v / L, rel=0.05)


def test_static_contact_length_is_hertzian():
    m = Model(flat=Flat(kind="none"), run=Run(run_in=0.2, run_out=0.01, start="static"))
    ds = simulate(m)
    delta = static_approach(m.contact, m.wheel.radius, m.wheel.preload)
    a = np.sqrt(m.wheel.radius * delta)         # half-length on R* = R/2: a^2 = 2 R* delta
    assert ds.contact_length.values[0] == pytest.approx(2 * a, abs=2 * m.contact.spring_spacing)
    assert ds.contact_force.values[0] == pytest.approx(m.wheel.preload, rel=1e-9)


# ---------------------------------------------------------------- result layout
def test_result_dataset_is_labelled(fig7_results, tmp_path):
    ds = fig7_results[50]
    assert ds.contact_force.dims == ("time",)
    assert ds.spring_force.dims == ("time", "x_prime")
    units = dict(contact_force="N", wheel_displacement="m", rail_displacement="m",
                 contact_length="m", spring_force="N", x="m", time="s", x_prime="m")
    for name, unit in units.items():
        assert ds[name].attrs["units"] == unit, name
        assert ds[name].attrs["long_name"]
    assert ds.attrs["wheel_preload"] == 117.7e3 and ds.attrs["flat_kind"] == "rounded"
    for v in ds.data_vars.values():
        assert np.all(np.isfinite(v.values))
    p = tmp_path / "r.nc"
    ds.wheelrail.to_netcdf(p)
    back = xr.open_dataset(p)
    np.testing.assert_array_equal(back.contact_force.values, ds.contact_force.values)
    assert back.attrs["run_speed"] == ds.attrs["run_speed"]
    back.close()


def test_summary_reports_the_papers_findings(fig7_results):
    """Fig. 7: partial unloading at 50 km/h, loss of contact at 150 km/h; P = 117.7 kN."""
    for speed, lost in ((50, False), (150, True)):
        ds = fig7_results[speed]
        s = summary(ds)
        F = ds.contact_force.values
        assert s["loss_of_contact"] is lost
        assert s["max_force_kN"] == pytest.approx(F.max() / 1e3, rel=1e-12)
        assert s["min_force_kN"] == pytest.approx(F.min() / 1e3, rel=1e-12, abs=1e-12)
        assert s["x_max_force_m"] == pytest.approx(ds.x.values[np.argmax(F)])
        assert s["static_force_kN"] == pytest.approx(117.7)


# ---------------------------------------------------------------- errors
def test_the_heavy_work_probe_catches_a_run(no_heavy_work):
    """The probe the "before any work" tests use does stop a valid run, with or without
    the Green's-function cache, and of both solvers."""
    with pytest.raises(no_heavy_work):
        simulate(Model(), cache=False)
    with pytest.raises(no_heavy_work):
        simulate(Model())
    with pytest.raises(no_heavy_work):
        simulate_direct(Model())


def test_too_coarse_time_step_is_rejected_before_any_work(no_heavy_work):
    m = Model().replace(time_step=2 * max_time_step(Model()))
    with pytest.raises(ParameterError, match=r"Run.time_step = .* too coarse .*valid range"):
        simulate(m, cache=False)


def test_divergence_is_reported_not_returned_as_nan():
    m = Model().replace(run_in=0.5)
    g = prepare_greens(m)
    # a track with negative compliance feeds the force back on itself: the run must diverge
    bad = dataclasses.replace(g, g=-30.0 * g.g, g_near=-30.0 * g.g_near)
    with pytest.raises(NumericalInstabilityError, match="unstable.*Reduce the time step"):
        simulate(m, greens=bad)


def test_contact_window_too_short_for_the_flat():
    # the rounded flat's contact zone migrates behind and ahead of the wheel centre (Fig. 8)
    m = Model().replace(kind="rounded", half_window=0.010)
    with pytest.raises(ParameterError, match="half_window .* too short: the contact patch spread to the edge"):
        simulate(m)


def test_greens_for_another_model_are_rejected():
    """A table of another speed, time step or track must not be used silently."""
    m = Model()
    g = prepare_greens(m)
    with pytest.raises(ParameterError, match=r"another model: speed 13.88.* \(the model's: 20.0\)"):
        simulate(m.replace(speed=20.0), greens=g)
    with pytest.raises(ParameterError, match=r"another model: track.pad_stiffness 120000000.0"):
        simulate(m.replace(pad_stiffness=200e6), greens=g)
    with pytest.raises(ParameterError, match=r"another model: .*n_positions 32 \(the model's: 64\)"):
        simulate(m.replace(n_positions=64), greens=g)


def test_new_flat_too_long_for_the_window_is_rejected_before_any_work(monkeypatch):
    # a 3 mm new flat has its corners 36.6 mm from its centre on the reduced wheel; a window
    # the user chose (not the default, which is sized automatically) is checked
    m = Model().replace(kind="new", depth=3e-3, half_window=0.030)
    with monkeypatch.context() as mp:
        refuse_heavy_work(mp)
        with pytest.raises(ParameterError, match=r"half_window = 0.03 m .*new flat 3 mm.*36.6 mm"):
            simulate(m, cache=False)
    # with the window it suggests the run goes through, and (paper Fig. 9) the deeper new
    # flat gives the higher force
    wide = m.replace(half_window=0.047, speed=100 / 3.6)
    deep = summary(simulate(wide))["max_force_kN"]
    shallow = summary(simulate(wide.replace(depth=0.9e-3)))["max_force_kN"]
    assert deep > shallow > 117.7


def test_warnings_point_at_the_callers_line():
    """A warning raised deep in the package (the half-space's window widened for a new
    flat, a value outside its plausibility band) names the line that called the library,
    not a line of the library: here, this file."""
    from wheelrail.errors import ImplausibleValueWarning, WheelrailWarning

    with pytest.warns(WheelrailWarning, match="contact window widened") as rec:
        simulate(Model().replace(kind="new", depth=0.9e-3, speed=150 / 3.6, model="halfspace"))
    assert {w.filename for w in rec if "widened" in str(w.message)} == {__file__}
    with pytest.warns(ImplausibleValueWarning, match="Wheel.preload") as rec:
        simulate(Model().replace(preload=1e6, speed=150 / 3.6))
    assert {w.filename for w in rec if "Wheel.preload" in str(w.message)} == {__file__}
