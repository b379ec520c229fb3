"""Convergence: observed orders where theory gives one, refinement checks where it does not.

Observed orders (the style of scikit-fem's tests/test_convergence.py): the error e(h) of a
quantity is computed at several values of a discretisation parameter h, a straight line is
fitted to log e against log h, and its slope, the observed order, is checked against the
theoretical order with a tolerance on the slope:

- the discrete bedding's force on the smooth reduced wheel over the spring spacing (order 2,
  Euler-Maclaurin for the trapezoidal sum of a function with kinks);
- the pinned-pinned frequency of the FE track over the element length (order 2 for the shear-
  flexible rail, order 4 in the shear-rigid limit);
- the peak contact force over the time step (order 2, first-order hold / trapezoidal rule).

Settings without a theoretical order (positions per bay, Green's function length, run-in,
and the element count's effect on the peak force) keep the issue's refinement criterion:
refining the default changes the peak force by less than 0.5 %.
"""

import dataclasses

import numpy as np
import pytest
import scipy.linalg

import analytical as an
from conftest import coarse_model
from wheelrail import Contact, Model, Track, simulate, summary
from wheelrail.contact import rules as contact_mod
from wheelrail.plan.checks import max_time_step
from wheelrail.track.greens import NEAR_DURATION, greens_key, moving_greens
from wheelrail.track.fe import TrackModel, pinned_pinned_frequency


def observed_order(h, err):
    """Slope of the least-squares line through (log h, log |err|)."""
    return float(np.polyfit(np.log(h), np.log(np.abs(err)), 1)[0])


# ---------------------------------------------------------------- bedding against Hertz
@pytest.mark.parametrize("theta", [0.0, 0.5])
def test_bedding_force_converges_at_second_order_in_the_spring_spacing(theta):
    """The discrete bedding tends to Hertz contact as dx'^2.

    Theory: the bedding force F_h = sum_j k dx' (delta - z(x'_j))_+ is the trapezoidal rule,
    over the whole line, of f = k (delta - z)_+.  f is smooth except at the two contact
    edges x' = +-c, where its slope jumps by J = k c / sqrt(R*^2 - c^2); by the
    Euler-Maclaurin formula each such kink leaves an error -(h^2 / 2) J B2(theta), with B2 the
    periodic Bernoulli polynomial and theta the edge's position between two springs in
    spacings.  Hence order 2, with a constant that oscillates with theta: a sequence of
    arbitrary spacings gives a scattered error (at 1.0, 0.5, 0.2, 0.1, 0.05 mm: 4.8e-3,
    1.2e-3, 1.6e-4, 2.9e-5, 2.7e-6), so here the spacings h = c / (n + theta) keep theta
    fixed, and the fitted order and the Euler-Maclaurin constant are both checked.

    Reference: the continuous bedding on the circle of radius R* = R/2 (adaptive
    quadrature), which differs from Hertz's F = (4/3) E/(2(1-nu^2)) sqrt(R) delta^1.5 by the
    circle's departure from the parabola, -(3/40) (a/R*)^2 (7e-5 at the preload): checked too.
    """
    m = Model()
    ct0, R = m.contact, m.wheel.radius
    Rs = R / 2
    k = ct0.bedding_stiffness
    P = m.wheel.preload
    delta = (P / an.hertz_force(ct0.youngs_modulus, ct0.poisson_ratio, R, 1.0)) ** (2 / 3)
    F_ref = an.bedding_force_on_circle(k, Rs, delta)
    # the continuous bedding is Hertz up to the circle-versus-parabola term
    assert F_ref / P - 1 == pytest.approx(an.circle_versus_parabola(Rs, delta), rel=1e-3)

    c = np.sqrt(Rs ** 2 - (Rs - delta) ** 2)
    h = c / (np.array([4, 8, 16, 32, 64, 128]) + theta)
    err = np.empty(len(h))
    for i, hi in enumerate(h):
        ct = Contact(spring_spacing=float(hi))
        err[i] = contact_mod.normal_force(ct, delta, contact_mod.round_gap(ct, R)) - F_ref
    # measured: 2.000 at theta = 0 and at theta = 0.5
    assert observed_order(h, err) == pytest.approx(2.0, abs=0.05)
    # and the error is Euler-Maclaurin's leading term (measured within 4e-6 of it at n = 4,
    # the next terms being O(h^4))
    pred = an.spring_sum_error(k, Rs, delta, h, theta)
    np.testing.assert_allclose(err, pred, rtol=1e-4)


# ---------------------------------------------------------------- pinned-pinned frequency
def fe_pinned_pinned_frequency(track):
    """Lowest eigenfrequency [Hz] of the FE track's rail with its deflection held at every sleeper.

    In the pinned-pinned mode the rail deflects in half sines of alternating sign between the
    sleepers: its nodes sit on the supports, which carry no force, so the mode is the same for
    any support stiffness and is the lowest mode of the rail held at the sleepers.  The FE
    value is the eigenvalue of the assembled stiffness and mass matrices of the track model
    (wheelrail.track.fe.TrackModel) restricted to the rail DOFs without the sleeper deflections.
    """
    tm = TrackModel(track)
    lay = tm.layout
    keep = np.ones(lay.n_dof, dtype=bool)
    keep[lay.sleeper_dof] = False
    keep[lay.rail_dof[lay.sleeper_node, 0]] = False
    K = tm.K.toarray()[np.ix_(keep, keep)]
    M = tm.M.toarray()[np.ix_(keep, keep)]
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True, subset_by_index=[0, 0])[0]
    return float(np.sqrt(w2) / (2 * np.pi))


@pytest.mark.parametrize("rail, epb, order, tol", [
    # shear-flexible UIC60: l_e < sqrt(EI/kGA) = 0.16 m, measured 2.004
    ("timoshenko", [4, 8, 16, 32], 2.0, 0.1),
    # shear-rigid, no rotary inertia (Euler-Bernoulli): measured 3.95
    ("euler-bernoulli", [2, 3, 4, 6, 8], 4.0, 0.2),
])
def test_pinned_pinned_frequency_converges_with_the_element_count(rail, epb, order, tol):
    """The FE span resonance tends to the analytic one at the elements' eigenvalue order.

    Theory: with a consistent mass matrix the eigenvalue error is the square of the energy
    error of the element space (Strang & Fix, ch. 6).  The interdependent-interpolation
    Timoshenko element has cubic deflection, quadratic rotation and a constant shear strain
    per element; the constant shear strain gives an energy error O(h) in the shear term,
    weighted by kGA |gamma'|^2 ~ (EI)^2/kGA |w''''|^2, hence a frequency error O(h^2) for the
    shear-flexible rail (the UIC60 rail's elements are shorter than its shear length
    sqrt(EI/kGA) = 0.16 m, where the element tends to linear w and theta).  For kGA -> inf
    that term vanishes and the element is the Hermite cubic: energy error O(h^2), frequency
    error O(h^4).  Reference: pinned_pinned_frequency, the simply supported
    Rayleigh-Timoshenko span; its Euler-Bernoulli limit is checked in test_analytic.
    """
    over = {} if rail == "timoshenko" else dict(shear_stiffness=1e13, rotary_inertia=0.0)
    f_exact = pinned_pinned_frequency(Track(**over))
    h = Track().sleeper_spacing / np.array(epb)
    err = np.array([fe_pinned_pinned_frequency(Track(n_bays=13, elements_per_bay=n, **over)) - f_exact
                    for n in epb])
    assert np.all(err > 0)       # Rayleigh quotient: the FE frequency is an upper bound
    assert observed_order(h, err) == pytest.approx(order, abs=tol)


# ---------------------------------------------------------------- time step
def _peak(ds):
    """Peak contact force [N] from the parabola through the largest sample and its neighbours
    (the sampled maximum alone would add an O(dt^2) error that oscillates with the grid)."""
    F = ds["contact_force"].values
    i = int(np.argmax(F))
    y0, y1, y2 = F[i - 1:i + 2]
    return y1 - (y0 - y2) ** 2 / (8 * (y0 - 2 * y1 + y2))


FINE_DT = 2.5e-6
DTS = np.array([2e-5, 1e-5, 5e-6, 2.5e-6])


@pytest.fixture(scope="module")
def time_step_series():
    """Peak forces of the Figure 7(b) case (rounded flat, 150 km/h, coarse model) over dt,
    with the track's Green's functions integrated once at FINE_DT and sampled at each dt."""
    base = coarse_model().replace(speed=150 / 3.6)
    r = base.run
    gf = moving_greens(base.track, [r.speed], FINE_DT, r.greens_duration, r.n_positions)[0]
    peaks = []
    for dt in DTS:
        k = int(round(dt / FINE_DT))
        m = base.replace(time_step=float(dt))
        n_near = max(1, int(round(NEAR_DURATION / dt)))
        g = dataclasses.replace(gf, dt=float(dt), g=np.ascontiguousarray(gf.g[..., ::k]),
                                g_near=np.ascontiguousarray(gf.g_near[..., ::k][..., :n_near + 1]),
                                key=greens_key(m.track, r.speed, float(dt), r.greens_duration,
                                               r.n_positions))
        peaks.append(_peak(simulate(m, greens=g)))
    return base, np.array(peaks)


def test_peak_force_converges_at_second_order_in_the_time_step(time_step_series):
    """The time stepping of the Green's-function model is second order in dt.

    Theory: both convolutions (eqs 17, 18) take the force linear between samples (first-order
    hold): the wheel's is exact for such a force, the track's integrates the product of two
    piecewise-linear functions exactly, so the error is that of the trapezoidal rule,
    O(dt^2), and the contact equation is solved exactly at every step.  The Green's
    functions are held fixed (integrated once at FINE_DT and sampled): recomputed at each dt
    they carry the Newmark integration's own error, dominated by undamped element-scale
    modes that no dt here resolves; that part is not a smooth function of dt: the full
    scheme's peak scatters by some 15 N (1e-4) without a trend below dt = 2e-5 s, so no
    order can be fitted to it (its accuracy is checked in the next test).

    The order is fitted to the successive differences F(dt) - F(dt/2), which need no
    reference (measured 2.07: differences 296, 68, 17 N); the Richardson extrapolation
    F_R = F(dt_min) + (F(dt_min) - F(2 dt_min)) / 3 then gives the errors.
    """
    _, peaks = time_step_series
    diffs = np.diff(peaks)
    assert observed_order(DTS[:-1], diffs) == pytest.approx(2.0, abs=0.15)
    F_R = peaks[-1] + (peaks[-1] - peaks[-2]) / 3
    # the errors against the extrapolated reference, order 2 as well (measured 2.06)
    assert observed_order(DTS[:-1], peaks[:-1] - F_R) == pytest.approx(2.0, abs=0.15)


def test_largest_accepted_time_step_is_accurate(time_step_series):
    """The full scheme (Green's functions recomputed by Newmark at each dt) at the coarse
    model's step and at the largest step check_time_step accepts lies within the issue's
    0.5 % of the Richardson-extrapolated peak (measured 0.013 % at 2e-5 s and 0.062 % at 4.08e-5 s)."""
    base, peaks = time_step_series
    F_R = peaks[-1] + (peaks[-1] - peaks[-2]) / 3
    for dt in (base.run.time_step, max_time_step(base)):
        F = _peak(simulate(base.replace(time_step=dt)))
        assert abs(F - F_R) / F_R < 5e-3, f"dt = {dt:.3g} s: {F:.0f} N against {F_R:.0f} N"


# ---------------------------------------------------------------- refinements without an order
CASES = {
    "rounded-50": Model().replace(speed=50 / 3.6),
    "rounded-150": Model().replace(speed=150 / 3.6),
    "new-150": Model().replace(speed=150 / 3.6, kind="new"),
}

# measured changes of the peak (rounded-50, rounded-150, new-150), in %:
#   elements_per_bay 8 -> 16: -0.03, -0.21, -0.23;  n_positions 32 -> 64: -0.02, -0.02, -0.03;
#   greens_duration -> 0.06 s: +0.002, -0.04, -0.10;  run_in 2.0 -> 2.3 m: +0.015, -0.04, -0.09
REFINEMENTS = {
    # the table of excitation positions refines with the mesh (4 per element)
    "elements_per_bay": dict(elements_per_bay=16, n_positions=64),
    "n_positions": dict(n_positions=64),
    "greens_duration": dict(greens_duration=0.06),
    "run_in": dict(run_in=2.3),
}


def _warm(models):
    """Compute the Green's functions of all speeds of one track/dt setting in one integration."""
    by_setting = {}
    for m in models:
        r = m.run
        by_setting.setdefault((m.track, r.time_step, r.greens_duration, r.n_positions), set()).add(r.speed)
    for (track, dt, dur, npos), speeds in by_setting.items():
        moving_greens(track, sorted(speeds), dt, dur, npos)


@pytest.fixture(scope="module")
def peaks():
    models = {(c, None): m for c, m in CASES.items()}
    for c, m in CASES.items():
        for name, over in REFINEMENTS.items():
            models[(c, name)] = m.replace(**over)
    _warm(models.values())
    return {k: summary(simulate(m))["max_force_kN"] for k, m in models.items()}


@pytest.mark.parametrize("setting", list(REFINEMENTS))
@pytest.mark.parametrize("case", list(CASES))
def test_refinement_changes_peak_by_less_than_half_a_percent(peaks, case, setting):
    base = peaks[(case, None)]
    fine = peaks[(case, setting)]
    assert abs(fine - base) / base < 5e-3, f"{case}: {setting} {base:.2f} -> {fine:.2f} kN"


def test_too_few_positions_per_element_are_rejected():
    from wheelrail.errors import ParameterError

    with pytest.raises(ParameterError, match=r"Run.n_positions = 32 .*per beam element.*valid range \[64"):
        Model().replace(elements_per_bay=32)
