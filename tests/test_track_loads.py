"""Loads on the track: pad, ballast, sleeper, rail moment and shear at fixed points.

Checked against statics (equilibrium, the flexibility method of a beam on discrete springs,
the closed-form moment of the statically determinate reference), against the linearity of
the finite-element model (the nodal tables reproduce every tabulated force position), against
a plain time-domain sum (the FFT convolution), against the direct solver (peaks within 0.5 %
for both flat types at 50 and 150 km/h) and against the static influence line at low speed.
"""

import json

import numpy as np
import pytest
import scipy.fft
import scipy.linalg

import analytical as an
import wheelrail
from wheelrail import Flat, FlatKind, Model, Track, cli
from wheelrail.solvers.direct import simulate_direct
from wheelrail.errors import ParameterError
from wheelrail.track.greens import compute_tables
from wheelrail.plan.timeline import run_time_step
from wheelrail.track.fe import TrackModel, shape_functions
from wheelrail.track.loads import TrackLoads, convolve, static_loads
from wheelrail.track.point_tables import (REACH, nodal_tables, prepare_tables, readout_matrices,
                                          table_kinds)

L = Track().sleeper_spacing
P = Model().wheel.preload


@pytest.fixture(scope="module")
def tm():
    return TrackModel(Track())


def _static(tm, x_load):
    cb = scipy.linalg.cholesky_banded(tm.banded(tm.K, tm.bandwidth))
    return scipy.linalg.cho_solve_banded((cb, False), tm.load_vector([x_load])[:, 0])


# ---------------------------------------------------------------- statics of the readouts
@pytest.mark.parametrize("where", [0.0, 0.5 * L, 0.3 * L + 0.01])
def test_pad_forces_balance_the_load_and_match_the_flexibility_method(tm, where):
    """Under a static unit load all pad forces and all ballast forces sum to the load, and
    each pad force is the reaction of the flexibility method (springs of the pad and the
    ballast in series, a closed-form Timoshenko beam)."""
    t = tm.track
    u = _static(tm, tm.origin + where)
    xs = np.arange(t.n_bays + 1) * L
    pads = tm.readout("pad_force", xs)[0] @ u
    ballast = tm.readout("ballast_force", xs)[0] @ u
    assert pads.sum() == pytest.approx(1.0, abs=1e-9)
    assert ballast.sum() == pytest.approx(1.0, abs=1e-9)
    k_eff = t.pad_stiffness * t.ballast_stiffness / (t.pad_stiffness + t.ballast_stiffness)
    R, _ = an.discretely_supported_static_loads(t.bending_stiffness, t.shear_stiffness, k_eff,
                                                L, t.n_bays, tm.origin + where, [0.0])
    near = slice(t.n_bays // 2 - 6, t.n_bays // 2 + 7)
    assert np.max(np.abs(pads[near] - R[near])) < 1e-8 * R.max()
    assert R[near].max() > 0.3                    # the sleepers near the load carry most of it


@pytest.mark.parametrize("where, read", [(0.0, 0.0), (0.5 * L, 0.5 * L), (0.5 * L, 0.0),
                                         (0.25 * L, 0.75 * L)])
def test_bending_moment_matches_the_closed_form(tm, where, read):
    """The moment of the statically determinate reference (simply supported span with the
    load and the spring reactions of the flexibility method) equals the FE readout."""
    t = tm.track
    u = _static(tm, tm.origin + where)
    fe = float((tm.readout("bending_moment", [tm.origin + read])[0] @ u)[0])
    k_eff = t.pad_stiffness * t.ballast_stiffness / (t.pad_stiffness + t.ballast_stiffness)
    _, M = an.discretely_supported_static_loads(t.bending_stiffness, t.shear_stiffness, k_eff,
                                                L, t.n_bays, tm.origin + where,
                                                [tm.origin + read])
    assert fe == pytest.approx(M[0], rel=1e-7)
    if where == read:
        assert fe > 0.1                           # sagging under the load: positive, m per N


def test_shear_force_is_the_derivative_of_the_moment(tm):
    u = _static(tm, tm.origin + 0.5 * L)
    x = tm.origin + np.array([0.1, 0.21, 0.44, 0.6]) * L      # inside elements, off the load
    h = 1e-5
    q = tm.readout("shear_force", x)[0] @ u
    dm = (tm.readout("bending_moment", x + h)[0] @ u
          - tm.readout("bending_moment", x - h)[0] @ u) / (2 * h)
    assert np.allclose(q, dm, rtol=1e-6, atol=1e-9)
    # the jump under the load is the load, at a sleeper the load minus the pad force
    x0 = tm.origin + 0.5 * L
    left = tm.readout("shear_force", [x0 - 1e-7])[0] @ u
    right = tm.readout("shear_force", [x0 + 1e-7])[0] @ u
    assert float(left[0] - right[0]) == pytest.approx(1.0, rel=1e-5)


# ---------------------------------------------------------------- the tables
@pytest.fixture(scope="module")
def small_tables():
    """Point tables of a short track (2 REACH + 1 bays) and short Green's functions, straight
    from the integration."""
    tr = Track(n_bays=2 * REACH + 1)
    kinds = [("pad_force", 0.0), ("bending_moment", 0.0), ("shear_force", 0.5)]
    _, raw = compute_tables(tr, [20.0], 2e-5, 0.01, 32, readout=readout_matrices(tr, kinds))
    return tr, kinds, raw.reshape(len(kinds), 2 * REACH + 1, 33, -1)


def test_nodal_tables_reproduce_every_tabulated_force_position(small_tables):
    """The FE model is linear in the load vector N(xi), so the response to a force inside an
    element is N(xi) . H of the nodal responses; the nodal tables, derived from the
    positions, give back all of them (to round-off), including the inner positions they were
    fitted to by least squares (a check of the readouts' linearity and of the layout)."""
    tr, kinds, raw = small_tables
    H = nodal_tables(raw, tr, 32)
    le = L / tr.elements_per_bay
    phi = 12 * tr.bending_stiffness / (tr.shear_stiffness * le * le)
    Nw = shape_functions(np.arange(5) / 4, le, phi)[0]
    rec = np.zeros_like(raw)
    for e in range(tr.elements_per_bay):
        for j in range(5):
            rec[:, :, 4 * e + j] = sum(Nw[j, c] * H[:, :, e + c // 2, c % 2] for c in range(4))
    scale = np.abs(raw).max(axis=(1, 2, 3))
    assert np.all(np.abs(rec - raw).max(axis=(1, 2, 3)) < 1e-10 * scale)


def test_fft_convolution_equals_the_time_domain_sum(monkeypatch, tmp_path):
    """convolve() (FFT blocks over nodal input sequences) against a plain double loop over
    steps and lags with the same weights, for a random force crossing several elements and
    longer than one FFT block."""
    m = Model().replace(greens_duration=0.01, speed=30.0, start="static")
    kinds = table_kinds([0.0, 0.5 * L], L)
    _, tab = prepare_tables(m, kinds, run_time_step(m), cache=tmp_path)
    W = scipy.fft.irfft(tab.S.astype(complex), tab.n_fft, axis=-1)[..., :tab.n_g]
    rng = np.random.default_rng(1)
    n = 3 * tab.n_fft // 2
    F = 1e5 + 2e4 * rng.standard_normal(n)
    xs = -0.31 + np.arange(n) * 30.0 * 2e-5
    kind = np.array([0, 3, 4], dtype=np.int64)
    base = np.array([0.0, 0.0, L])
    got = convolve(tab, F, xs, kind, base, 0, n)
    E, le = tab.nodes_per_bay, tab.element_length
    ref = np.zeros_like(got)
    for k in range(n):
        mm = int(np.floor(xs[k] / le + 1e-9))
        Nw = shape_functions([xs[k] / le - mm], le, tab.shear_parameter)[0][0]
        for c in range(len(kind)):
            for side in (0, 1):
                node = mm + side
                bay = mm // E
                row = (bay - int(round(base[c] / L)) + REACH) * (E + 1) + (node - bay * E)
                for d in (0, 1):
                    w = W[kind[c], row, d]
                    t1 = min(n, k + tab.n_g)
                    ref[k:t1, c] += F[k] * Nw[2 * side + d] * w[:t1 - k]
    # the spectra are stored in single precision: a noise floor of 3.5e-8 of the peak
    # (measured); an error in the layout or the blocks would be of the order of the loads
    assert np.max(np.abs(got - ref)) < 1e-6 * np.max(np.abs(ref))


# ---------------------------------------------------------------- runs
def _peaks(ds):
    return {q: float(ds[q].values.max()) for q in ("pad_force", "ballast_force", "bending_moment")}


@pytest.fixture(scope="module")
def fast_direct():
    out = {}
    for kind in (FlatKind.ROUNDED, FlatKind.NEW):
        for kmh in (50, 150):
            m = Model().replace(flat=Flat(kind=kind, depth=0.9e-3, length=0.1), speed=kmh / 3.6)
            out[kind, kmh] = (wheelrail.simulate(m, track_loads=True),
                              simulate_direct(m, track_loads=True))
    return out


# measured worst case of the four: pad force 0.10 % (rounded, 150 km/h), ballast force 0.13 %
# (new, 150 km/h), bending moment 0.40 % (new, 50 km/h; the midspan moment is the most
# sensitive to the truncation of the Green's functions at Run.greens_duration)
@pytest.mark.parametrize("kind", [FlatKind.ROUNDED, FlatKind.NEW])
@pytest.mark.parametrize("kmh", [50, 150])
def test_peak_track_loads_agree_with_the_direct_solver(fast_direct, kind, kmh):
    fast, direct = fast_direct[kind, kmh]
    pf, pd = _peaks(fast), _peaks(direct)
    for q in pf:
        assert abs(pf[q] - pd[q]) <= 0.005 * pd[q], (q, pf[q], pd[q])
    # an impact: the pad force under it well above its static value
    assert pd["pad_force"] > 1.5 * float(direct["static_pad_force"].values.max())


def test_track_load_histories_agree_with_the_direct_solver(fast_direct):
    fast, direct = fast_direct[FlatKind.ROUNDED, 150]
    for q in ("pad_force", "ballast_force", "sleeper_displacement"):
        a, b = fast[q].values, direct[q].values
        assert np.max(np.abs(a - b)) < 0.005 * np.max(np.abs(b)), q


def test_round_wheel_at_low_speed_follows_the_static_influence_line(tm):
    """At 20 km/h a round wheel loads the sleepers quasi-statically: every pad force is the
    static influence line times the contact force, and the 13 sleepers nearest the wheel
    together carry what the static solution gives them (both measured within 0.11 % of P:
    the inertia of rail and sleepers at 20 km/h)."""
    m = Model().replace(flat=Flat(kind=FlatKind.NONE), speed=20 / 3.6, start="static",
                        run_in=0.65, run_out=0.65, impact_position=0.0)
    sleepers = tuple(np.arange(-6, 7) * L)          # within the untapered reach
    ds = wheelrail.simulate(m, track_loads=TrackLoads(sleepers=sleepers, rail_points=(0.0,)))
    x, F = ds.x.values, ds.contact_force.values
    sel = np.arange(0, len(x), 97)
    cb = scipy.linalg.cholesky_banded(tm.banded(tm.K, tm.bandwidth))
    u = scipy.linalg.cho_solve_banded((cb, False), tm.load_vector(tm.origin + x[sel]) * F[sel])
    static = (tm.readout("pad_force", tm.origin + np.array(sleepers))[0] @ u).T
    pads = ds.pad_force.values[sel]
    assert np.max(np.abs(pads - static)) < 2.5e-3 * P
    assert np.max(np.abs(pads.sum(axis=1) - static.sum(axis=1))) < 2.5e-3 * P
    # the pad under the wheel carries about 40 % of it, the one two bays away nearly nothing
    assert 0.3 * P < pads.max() < 0.6 * P


def test_steady_start_gives_the_static_starts_loads():
    """The steady start (influence lines of the periodic state plus the deviation over the
    stepped part) and the static start (the whole history convolved) agree after the
    run-in."""
    m = Model()
    a = wheelrail.simulate(m, track_loads=True)
    b = wheelrail.simulate(m.replace(start="static"), track_loads=True)
    assert a.attrs["start"] == "steady" and b.attrs["start"] == "static"
    for q, v in _peaks(a).items():
        assert v == pytest.approx(_peaks(b)[q], rel=5e-4)
    late = a.x.values > -0.3
    for q in ("pad_force", "bending_moment"):
        d = np.abs(a[q].values[late] - b[q].values[late]).max()
        assert d < 2e-3 * np.abs(b[q].values).max(), q


# ---------------------------------------------------------------- results, summary, CLI
@pytest.fixture(scope="module")
def default_loads():
    return wheelrail.simulate(Model(), track_loads=True)


def test_dataset_holds_the_loads_with_units_and_coordinates(default_loads, tmp_path):
    ds = default_loads
    assert ds.sleeper_x.values.tolist() == pytest.approx([-L, 0.0, L, 2 * L])
    assert ds.rail_point_x.values.tolist() == pytest.approx(list(np.arange(-2, 5) * L / 2))
    for name, dims, units in [("pad_force", ("time", "sleeper"), "N"),
                              ("ballast_force", ("time", "sleeper"), "N"),
                              ("sleeper_displacement", ("time", "sleeper"), "m"),
                              ("bending_moment", ("time", "rail_point"), "N m"),
                              ("shear_force", ("time", "rail_point"), "N")]:
        assert ds[name].dims == dims
        assert ds[name].attrs["units"] == units and ds[name].attrs["long_name"]
        assert np.all(np.isfinite(ds[name].values))
    st = static_loads(Model(), TrackLoads())
    assert np.allclose(ds.static_pad_force.values, st["pad_force"])
    # every sleeper's static pad force is the flexibility method's reaction of the sleeper
    # under the wheel (periodic track: the same for each)
    t = Track()
    k_eff = t.pad_stiffness * t.ballast_stiffness / (t.pad_stiffness + t.ballast_stiffness)
    R, _ = an.discretely_supported_static_loads(t.bending_stiffness, t.shear_stiffness, k_eff,
                                                L, t.n_bays, (t.n_bays // 2) * L, [0.0])
    assert np.allclose(ds.static_pad_force.values, P * R[t.n_bays // 2], rtol=1e-7)
    path = tmp_path / "loads.nc"
    ds.wheelrail.to_netcdf(path)
    import xarray as xr
    with xr.open_dataset(path) as back:
        assert np.array_equal(back.pad_force.values, ds.pad_force.values)
        assert back.bending_moment.attrs["units"] == "N m"


def test_summary_gives_peaks_static_values_and_dynamic_factors(default_loads, fast_direct):
    ds = default_loads
    s = wheelrail.summary(ds)
    assert s["max_pad_force_kN"] == pytest.approx(ds.pad_force.values.max() / 1e3)
    assert s["min_pad_force_kN"] == pytest.approx(ds.pad_force.values.min() / 1e3)
    assert s["max_ballast_force_kN"] == pytest.approx(ds.ballast_force.values.max() / 1e3)
    assert s["max_bending_moment_kNm"] == pytest.approx(ds.bending_moment.values.max() / 1e3)
    assert s["pad_force_factor"] == pytest.approx(s["max_pad_force_kN"] / s["static_pad_force_kN"])
    # the default case is the rounded flat at 50 km/h: the direct solver's factors agree
    d = wheelrail.summary(fast_direct[FlatKind.ROUNDED, 50][1])
    for q in ("pad_force", "ballast_force", "bending_moment"):
        assert s[f"{q}_factor"] == pytest.approx(d[f"{q}_factor"], rel=5e-3)


def test_cli_run_track_loads(capsys):
    assert cli.main(["run", "--track-loads", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    for key in ("max_pad_force_kN", "min_pad_force_kN", "max_ballast_force_kN",
                "max_bending_moment_kNm"):
        assert np.isfinite(s[key])
    assert cli.main(["run", "--sleepers", "0,0.65"]) == 0
    out = capsys.readouterr().out
    assert "pad force" in out and "dynamic factor" in out and "kN m" in out


@pytest.mark.parametrize("argv, needle", [
    (["run", "--sleepers", "0.3"], "TrackLoads.sleepers: 0.3 m is not a sleeper position"),
    (["run", "--rail-points", "a,b"], "--rail-points a,b: positions in m"),
])
def test_cli_bad_points_are_one_line_errors(capsys, argv, needle):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err


def test_bad_track_loads_argument_is_a_parameter_error():
    with pytest.raises(ParameterError, match="track_loads = 'yes'"):
        wheelrail.simulate(Model(), track_loads="yes")
    with pytest.raises(ParameterError, match="TrackLoads.rail_points"):
        wheelrail.simulate(Model(), track_loads=TrackLoads(rail_points=(float("nan"),)))


@pytest.mark.parametrize("spec, needle", [
    (TrackLoads(sleepers=(30 * L,)), "TrackLoads.sleepers: the point at 19.5 m is"),
    (TrackLoads(rail_points=(-9.0,)), "TrackLoads.rail_points: the point at -9 m is"),
])
def test_points_out_of_reach_are_refused_before_any_work(spec, needle):
    with pytest.raises(ParameterError, match=needle):
        wheelrail.simulate(Model(), track_loads=spec, cache=False)


def test_too_few_positions_per_element_are_refused():
    m = Model().replace(n_positions=16)
    with pytest.raises(ParameterError, match="Run.n_positions .* at least 3 positions per"):
        wheelrail.simulate(m, track_loads=True, cache=False)


def test_point_tables_beyond_the_memory_limit_are_refused_before_any_work():
    from wheelrail.plan.resources import Limits, estimate
    from wheelrail.track.loads import points_memory

    m = Model()
    need = estimate(m).memory + points_memory(m, TrackLoads())
    # the estimate covers the tables a run really keeps (spectra and their two parts)
    _, tab = prepare_tables(m, table_kinds(TrackLoads().resolve(m)[1], L), run_time_step(m))
    kept = tab.S.nbytes + tab.S_re.nbytes + tab.S_im.nbytes
    assert kept <= points_memory(m, TrackLoads()) < 4 * kept
    with pytest.raises(ParameterError, match="the run with its track loads needs about"):
        wheelrail.simulate(m, track_loads=True, limits=Limits(memory=0.9 * need), cache=False)
    wheelrail.simulate(m, limits=Limits(memory=0.9 * need), cache=False)   # without: fine
