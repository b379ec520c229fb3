"""The direct solver (time integration of the FE track) and the fast solver against it.

The direct solver shares the model with the fast solver but none of its approximations
(tabulated and interpolated moving Green's functions, their truncation, the convolution), so
agreement of the two is a cross-method check of the fast solver, for both flat
types at 50, 100 and 150 km/h and two impact positions.  The tolerances are set at about twice
what the two solvers achieve today (worst case of the twelve, in the comments): the issue's
original 1 % and 2 % would hide a regression ten times larger than today's difference.
"""

import json

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse

import wheelrail
from wheelrail import Contact, Flat, FlatKind, Model, Track
from wheelrail import cli
from wheelrail.assembly import assemble as assembly_mod
from wheelrail.wheel import twodof as wheel_mod
from wheelrail.contact.rules import hertz_approach, normal_force, round_gap
from wheelrail.core.direct import banded_cholesky_solve, csr_matvec
from wheelrail.solvers.direct import simulate_direct
from wheelrail.errors import NumericalInstabilityError, ParameterError
from wheelrail.track.fe import TrackModel
from wheelrail.solvers.verification import IMPACT_WINDOW_BEFORE, compare, verify

# fast vs direct, in % of the fast solver's peak force; measured worst case of the 12 cases:
PEAK_TOL_PCT = 0.12      # peak force: 0.066 % (new flat, 50 km/h, position 0.7)
RMS_TOL_PCT = 0.18       # RMS of the difference over the impact window: 0.098 % (rounded, 150, 0.2)
MAX_DIFF_TOL_PCT = 0.6   # largest difference over the impact window: 0.32 % (rounded, 150, 0.2)
MIN_TOL_PCT = 0.05       # minimum force (unloading, loss of contact): 0.025 % (rounded, 150, 0.7)
PEAK_STEPS_TOL = 2       # position of the peak, in steps v dt: 1 step (100 km/h)

KINDS = (FlatKind.ROUNDED, FlatKind.NEW)   # defaults: 0.9 mm deep, rounded 100 mm long
SPEEDS_KMH = (50, 100, 150)
POSITIONS = (0.2, 0.7)
CASES = [(k, v, p) for k in KINDS for v in SPEEDS_KMH for p in POSITIONS]


def _model(kind, kmh, position, **over):
    return Model().replace(flat=Flat(kind=kind, depth=0.9e-3, length=0.1), speed=kmh / 3.6,
                           impact_position=position, **over)


@pytest.fixture(scope="module")
def cases():
    """Fast and direct results of every case, computed once for the module."""
    out = {}
    for kind, kmh, pos in CASES:
        m = _model(kind, kmh, pos)
        fast = wheelrail.simulate(m)
        direct = simulate_direct(m)
        out[kind, kmh, pos] = (fast, direct, compare(fast, direct))
    return out


# ---------------------------------------------------------------- fast against direct
@pytest.mark.parametrize("kind, kmh, pos", CASES,
                         ids=[f"{k.value}-{v}kmh-{p}" for k, v, p in CASES])
def test_fast_peak_force_agrees_with_direct(cases, kind, kmh, pos):
    fast, direct, r = cases[kind, kmh, pos]
    peak_f = fast["contact_force"].values.max()
    peak_d = direct["contact_force"].values.max()
    assert abs(peak_f - peak_d) <= PEAK_TOL_PCT / 100 * peak_f
    # the impact really happened: a substantial dynamic force in both
    assert peak_d > 1.3 * Model().wheel.preload
    assert r["max_force_diff_pct"] == pytest.approx(100 * (peak_f - peak_d) / peak_f)


@pytest.mark.parametrize("kind, kmh, pos", CASES,
                         ids=[f"{k.value}-{v}kmh-{p}" for k, v, p in CASES])
def test_fast_force_history_agrees_with_direct(cases, kind, kmh, pos):
    fast, direct, r = cases[kind, kmh, pos]
    x = fast["x"].values
    w = x >= fast.attrs["x_impact"] - IMPACT_WINDOW_BEFORE
    d = fast["contact_force"].values[w] - direct["contact_force"].values[w]
    peak = fast["contact_force"].values.max()
    rms_pct = 100 * np.sqrt(np.mean(d ** 2)) / peak
    assert rms_pct <= RMS_TOL_PCT
    assert r["rms_diff_pct"] == pytest.approx(rms_pct)
    assert 100 * np.max(np.abs(d)) / peak <= MAX_DIFF_TOL_PCT
    # the peaks occur at the same place, within PEAK_STEPS_TOL time steps of travel; where
    # the force has two local maxima within the peak tolerance of each other (the rounded
    # flat at 50 km/h with the time-preserving mapping: 199.43 and 199.42 kN 0.3 mm apart),
    # each solver's peak lies where the other's force is within that tolerance of its peak
    step = fast.attrs["run_speed"] * fast.attrs["run_time_step"]
    if abs(r["x_max_fast_m"] - r["x_max_direct_m"]) > PEAK_STEPS_TOL * step * (1 + 1e-9):
        Ff, Fd = fast["contact_force"].values, direct["contact_force"].values
        tol = PEAK_TOL_PCT / 100
        assert Fd[np.argmax(Ff)] >= (1 - tol) * Fd.max()
        assert Ff[np.argmax(Fd)] >= (1 - tol) * Ff.max()


def test_loss_of_contact_agrees(cases):
    # where one solver loses contact the other must at least come close to it
    for key, (fast, direct, _) in cases.items():
        Ff, Fd = fast["contact_force"].values, direct["contact_force"].values
        peak = Ff.max()
        assert abs(Ff.min() - Fd.min()) <= MIN_TOL_PCT / 100 * peak, key
        # and both agree on whether contact is lost
        assert (Ff.min() == 0.0) == (Fd.min() == 0.0), key


# ---------------------------------------------------------------- direct solver on its own
def test_round_wheel_oscillates_around_preload_at_sleeper_passing_frequency():
    tr = Track()
    L = tr.sleeper_spacing
    kmh = 100
    m = Model().replace(flat=Flat(kind=FlatKind.NONE), speed=kmh / 3.6, impact_position=0.0,
                        run_in=3.0, run_out=8 * L)
    ds = simulate_direct(m)
    F, x = ds["contact_force"].values, ds["x"].values
    P, v, dt = m.wheel.preload, m.run.speed, m.run.time_step
    sel = x >= x[-1] - 8 * L          # the last 8 bays, after a 3 m run-in
    Fs = F[sel]
    assert abs(Fs.mean() - P) < 0.005 * P
    amp = Fs.max() - Fs.min()
    assert amp > 0.01 * P             # there is a sleeper-passing oscillation
    # periodic with the sleeper-passing period L_S / v
    per = L / (v * dt)
    n = int(round(per))
    assert abs(per - n) < 0.05        # close enough to an integer number of steps
    assert np.max(np.abs(F[-n:] - F[-2 * n:-n])) < 0.01 * amp
    # the spectrum: the fundamental v / L_S dominates, everything else is its harmonics
    spec = np.abs(np.fft.rfft(Fs - Fs.mean())) ** 2
    f = np.fft.rfftfreq(len(Fs), dt)
    f_sp = v / L
    k_fund = int(round(f_sp / (f[1] - f[0])))
    assert int(np.argmax(spec)) == k_fund
    assert f[k_fund] == pytest.approx(f_sp, rel=0.01)
    harmonics = spec[k_fund::k_fund].sum()
    assert harmonics > 0.99 * spec.sum()


def test_start_from_static_equilibrium():
    m = _model(FlatKind.ROUNDED, 100, 0.2, start="static")
    ds = simulate_direct(m)
    tm = TrackModel(m.track)
    P = m.wheel.preload
    x0 = float(ds["x"].values[0])
    assert ds["contact_force"].values[0] == pytest.approx(P, rel=1e-9)
    # rail: the static deflection under P (includes the element-interior compliance)
    assert ds["rail_displacement"].values[0] == pytest.approx(
        P * tm.static_deflection(tm.origin + x0), rel=1e-9)
    # wheel minus rail: the approach at which the discrete bedding carries P ...
    approach = ds["wheel_displacement"].values[0] - ds["rail_displacement"].values[0]
    gap = round_gap(m.contact, m.wheel.radius)
    assert normal_force(m.contact, approach, gap) == pytest.approx(P, rel=1e-9)
    # ... which is Hertz's, F = (4/3) k sqrt(R) delta^1.5 with the true R (NOTES.md), up to
    # the circle's departure from the parabola and the spring spacing: delta changes by 2/3
    # of the force's -(3/40)(a/R*)^2 = -7.3e-5 and -2.9e-5 (measured 6.7e-5 in delta)
    assert approach == pytest.approx(hertz_approach(m.contact, m.wheel.radius, P), rel=1.5e-4)


def test_static_start_is_forgotten_after_run_in():
    # the slowest build-up is near 150 km/h (NOTES.md); a 0.3 m longer run-in, i.e. another
    # start state, changes the peak by 0.033 % and the force over the impact by 0.10 % (RMS)
    # of the peak: as much as the fast solver differs from the direct one at 150 km/h
    m = _model(FlatKind.ROUNDED, 150, 0.2, start="static")
    a = simulate_direct(m)
    b = simulate_direct(m.replace(run_in=2.3))
    xa = a["x"].values
    Fa = a["contact_force"].values
    Fb = np.interp(xa, b["x"].values, b["contact_force"].values)
    w = xa >= a.attrs["x_impact"] - IMPACT_WINDOW_BEFORE
    peak = Fa.max()
    assert abs(peak - b["contact_force"].values.max()) < 0.07 / 100 * peak
    assert np.sqrt(np.mean((Fa - Fb)[w] ** 2)) < 0.2 / 100 * peak


def test_direct_dataset_matches_fast_layout(cases):
    fast, direct, _ = cases[FlatKind.ROUNDED, 150, 0.2]
    assert direct.attrs["solver"] == "direct"
    assert fast.attrs["solver"] == "fast"
    assert set(direct.data_vars) == set(fast.data_vars)
    assert set(direct.coords) == set(fast.coords)
    np.testing.assert_array_equal(direct["x"].values, fast["x"].values)
    for name in direct.data_vars:
        assert direct[name].attrs["units"] == fast[name].attrs["units"]
        assert np.all(np.isfinite(direct[name].values))
    assert direct.attrs["x_impact"] == fast.attrs["x_impact"]
    assert direct.wheelrail.summary()["loss_of_contact"]


def test_spring_forces_sum_to_contact_force():
    m = _model(FlatKind.NEW, 100, 0.2, run_in=0.3)
    ds = simulate_direct(m, spring_forces=True)
    total = ds["spring_force"].sum("x_prime").values
    np.testing.assert_allclose(total, ds["contact_force"].values, rtol=1e-9, atol=1e-6)
    assert ds["spring_force"].values.min() >= 0.0


def test_progress_is_reported():
    calls = []
    simulate_direct(_model(FlatKind.NEW, 150, 0.2, run_in=0.3),
                    progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1][0] == calls[-1][1]
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)


# ---------------------------------------------------------------- errors
def test_too_coarse_time_step_is_a_parameter_error():
    with pytest.raises(ParameterError, match="time_step"):
        simulate_direct(Model().replace(time_step=5e-4))


def test_diverging_force_is_an_instability_error(monkeypatch):
    # a force limit below the impact peak stands in for a diverging force
    monkeypatch.setattr(assembly_mod, "FORCE_LIMIT_FACTOR", 1.2)
    with pytest.raises(NumericalInstabilityError, match="time step"):
        simulate_direct(_model(FlatKind.NEW, 100, 0.2, run_in=0.3))


def test_too_short_contact_window_is_a_parameter_error():
    m = _model(FlatKind.NEW, 100, 0.2, run_in=0.3).replace(
        contact=Contact(half_window=0.012))
    with pytest.raises(ParameterError, match="half_window"):
        simulate_direct(m)


def test_run_off_the_track_model_is_a_parameter_error():
    with pytest.raises(ParameterError, match="n_bays"):
        simulate_direct(Model().replace(track=Track(n_bays=10)))


# ---------------------------------------------------------------- building blocks
def test_banded_cholesky_solve_matches_dense_solve():
    rng = np.random.default_rng(1)
    n, bw = 40, 3
    A = np.zeros((n, n))
    for k in range(1, bw + 1):
        d = rng.normal(size=n - k)
        A += np.diag(d, k) + np.diag(d, -k)
    A += np.diag(2.0 * bw + 1.0 + rng.random(n) * 5)       # diagonally dominant: SPD
    ab = np.zeros((bw + 1, n))
    for k in range(bw + 1):
        ab[bw - k, k:] = np.diag(A, k)
    U = scipy.linalg.cholesky_banded(ab)
    for first in (0, 17):
        b = rng.normal(size=n)
        b[:first] = 0.0
        out = np.empty(n)
        banded_cholesky_solve(U, b, first, out)
        np.testing.assert_allclose(out, np.linalg.solve(A, b), rtol=1e-10, atol=1e-12)


def test_csr_matvec_matches_scipy():
    rng = np.random.default_rng(2)
    A = scipy.sparse.random(30, 30, density=0.2, random_state=3, format="csr")
    x = rng.normal(size=30)
    out = np.empty(30)
    csr_matvec(A.indptr.astype(np.int64), A.indices.astype(np.int64), A.data, x, out)
    np.testing.assert_allclose(out, A.toarray() @ x, rtol=1e-12, atol=1e-14)


def test_wheel_matrices_against_the_two_dof_closed_form():
    """The wheel's matrices (used by the direct solver and the state space) against the
    2-DOF chain's closed forms: static compliance 1/k_S + 1/k_W at the contact mass, and
    the undamped natural frequencies, roots of
    M m w^4 - (M k_W + m (k_S + k_W)) w^2 + k_S k_W = 0."""
    w = Model().wheel
    M, C, K = wheel_mod.matrices(w)
    assert np.linalg.inv(K)[1, 1] == pytest.approx(1 / w.suspension_stiffness + 1 / w.stiffness,
                                                   rel=1e-12)
    Mw, m, kS, kW = w.mass, w.contact_mass, w.suspension_stiffness, w.stiffness
    a, b, c = Mw * m, -(Mw * kW + m * (kS + kW)), kS * kW
    w2 = np.sort([(-b - np.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)])
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real), w2, rtol=1e-10)
    # damping: zero net force for a rigid-body velocity of the wheel against the contact mass
    np.testing.assert_allclose(C @ [1.0, 1.0], [w.suspension_damping, 0.0], rtol=1e-12)


def test_contact_path_equals_load_vector():
    tm = TrackModel(Track())
    x = tm.origin + np.array([-1.3, -0.2, 0.0, 0.0405, 0.08125, 0.3, 0.64])
    dofs, Nw, cint = tm.contact_path(x)
    dense = tm.load_vector(x)
    for i in range(len(x)):
        col = np.zeros(tm.layout.n_dof)
        np.add.at(col, dofs[i], Nw[i])
        np.testing.assert_allclose(col, dense[:, i], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(cint, tm.interior_compliance(x), rtol=1e-14)


# ---------------------------------------------------------------- verify and CLI
def test_verify_reports_both_solvers():
    m = _model(FlatKind.NEW, 150, 0.7)
    r = verify(m)
    for key in ("max_force_fast_kN", "max_force_direct_kN", "max_force_diff_pct",
                "min_force_fast_kN", "min_force_direct_kN", "t_max_fast_s", "t_max_direct_s",
                "x_max_fast_m", "x_max_direct_m", "rms_diff_pct"):
        assert np.isfinite(r[key]), key
    assert r["window_start_m"] == pytest.approx(0.7 * 0.65 - IMPACT_WINDOW_BEFORE)
    assert r["max_force_diff_kN"] == pytest.approx(
        r["max_force_fast_kN"] - r["max_force_direct_kN"])
    assert abs(r["max_force_diff_pct"]) <= PEAK_TOL_PCT


def test_cli_verify_json(capsys):
    assert cli.main(["verify", "--flat", "new", "--speed", "150", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["flat"] == "new" and r["speed_kmh"] == pytest.approx(150)
    assert abs(r["max_force_diff_pct"]) <= PEAK_TOL_PCT


def test_cli_verify_table_and_run_direct(capsys):
    assert cli.main(["verify", "--speed", "150"]) == 0
    out = capsys.readouterr().out
    assert "maximum force" in out and "RMS" in out and "direct" in out
    assert cli.main(["run", "--solver", "direct", "--speed", "150", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["max_force_kN"] > 117.7
    assert cli.main(["verify", "--dt", "1e-3"]) == 2
