"""The fast solver: the paper's Figure 7 cases, sleeper passing, result layout, error handling."""

import dataclasses
import time

import numpy as np
import pytest
import xarray as xr

import wheelrail
from wheelrail import Flat, Model, Run, simulate, summary
from wheelrail.contact import static_approach
from wheelrail.errors import NumericalInstabilityError, ParameterError
from wheelrail.assembly import max_time_step
from wheelrail.solver import prepare_greens


# ---------------------------------------------------------------- the paper's numbers
@pytest.mark.parametrize("speed, peak_kN", [(50, 207.0), (150, 192.0)])
def test_figure7_peak_force(fig7_results, speed, peak_kN):
    s = summary(fig7_results[speed])
    assert s["max_force_kN"] == pytest.approx(peak_kN, rel=0.03)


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
    n_contact = (ds.spring_force > 0).sum("x_prime") * (ds.x_prime[1] - ds.x_prime[0])
    np.testing.assert_allclose(n_contact.values, ds.contact_length.values, atol=1e-12)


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
    m = Model(flat=Flat(kind="none"), run=Run(speed=v, run_in=2.6, run_out=2.6))
    ds = simulate(m)
    F = ds.contact_force.values
    x = ds.x.values
    sel = x >= x[-1] - 4 * L                   # the last four bays, after the run-in
    f = F[sel][:-1]
    assert f.mean() == pytest.approx(117.7e3, rel=5e-3)
    assert 0.002 < (f.max() - f.min()) / f.mean() < 0.2
    spec = np.abs(np.fft.rfft(f - f.mean()))
    freq = np.fft.rfftfreq(len(f), d=m.run.time_step)
    assert freq[np.argmax(spec)] == pytest.approx(v / L, rel=0.05)


def test_static_contact_length_is_hertzian():
    m = Model(flat=Flat(kind="none"), run=Run(run_in=0.2, run_out=0.01))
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
    for name in ("contact_force", "wheel_displacement", "rail_displacement", "contact_length", "x", "time"):
        assert ds[name].attrs["units"] in ("N", "m", "s")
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


def test_summary_keys(fig7_results):
    s = summary(fig7_results[150])
    for k in ("max_force_kN", "min_force_kN", "loss_of_contact", "static_force_kN",
              "greens_time_s", "wall_time_s"):
        assert k in s
    assert s["loss_of_contact"] is True and s["static_force_kN"] == 117.7


# ---------------------------------------------------------------- errors
def test_too_coarse_time_step_is_rejected_before_any_work():
    m = Model().replace(time_step=2 * max_time_step(Model()))
    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match=r"Run.time_step = .* too coarse .*valid range"):
        simulate(m, cache=False)
    assert time.perf_counter() - t0 < 0.5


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
    with pytest.raises(ParameterError, match="half_window .* too short: the contact reached the edge"):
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


def test_public_api():
    for name in wheelrail.__all__:
        assert getattr(wheelrail, name) is not None
    with pytest.raises(TypeError):
        simulate(Model(), springs=True)


def test_new_flat_too_long_for_the_window_is_rejected_before_any_work():
    # a 3 mm new flat has its corners 36.6 mm from its centre on the reduced wheel
    m = Model().replace(kind="new", depth=3e-3)
    t0 = time.perf_counter()
    with pytest.raises(ParameterError, match=r"half_window = 0.025 .*new flat 3 mm.*36.6 mm"):
        simulate(m, cache=False)
    assert time.perf_counter() - t0 < 0.5
    # with the window it suggests the run goes through
    ds = simulate(m.replace(half_window=0.047, speed=100 / 3.6))
    assert summary(ds)["max_force_kN"] > 150
