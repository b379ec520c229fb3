"""The direct solver's steady start at every speed.

The steady start runs on a grid that makes a sleeper bay a whole number of steps, so at most
speeds its step dt_v = L_S / (v N) is shorter than ``Run.time_step``
(:func:`wheelrail.plan.timeline.run_time_step`).  The direct solver used to factorise its
Newmark matrices K + 4/dt^2 M + 2/dt C (track) and the wheel's at ``Run.time_step`` while the
kernel stepped at dt_v: the scheme was then no longer the average-acceleration scheme, and
``wheelrail verify`` stopped "numerically unstable" at 7 of the 19 Figure 6 speeds (70, 80,
110, 140, 160, 170, 190 km/h) and at 66, 116, 145, 152, 155, 158 km/h; it worked only where
a bay is a whole number of 2e-5 s steps (50, 100, 150 km/h, the speeds of test_direct.py).

The fast/direct agreement is asserted with test_direct.py's tolerances.  The default run
covers speeds whose bay is not a whole number of steps (the code path that failed); the
whole Figure 6 grid and the odd speeds run under the ``slow`` marker.
"""

import numpy as np
import pytest
import scipy.sparse

from wheelrail import Flat, Model
from wheelrail.assembly.assemble import assemble_direct
from wheelrail.solvers.direct import simulate_direct
from wheelrail.plan.timeline import run_time_step
from wheelrail.track.fe import TrackModel
from wheelrail.wheel import twodof as wheel_mod
from wheelrail.solvers.verification import verify

from test_direct import (MAX_DIFF_TOL_PCT, MIN_TOL_PCT, PEAK_STEPS_TOL, PEAK_TOL_PCT,
                         RMS_TOL_PCT)

KINDS = ("rounded", "new")
#: bays that are not a whole number of 2e-5 s steps: the steady start shortens the step
FAST_SPEEDS_KMH = (66, 80, 116, 145)
FIG6_SPEEDS_KMH = tuple(range(20, 201, 10))
ODD_SPEEDS_KMH = (66, 116, 145, 152, 155, 158)

#: measured beyond test_direct.py's tolerances with the default 0.04 s Green's functions
#: (the rail-end reflections and the cut-off, docs/accuracy.md: at 160 km/h 0.08 s brings the rounded flat's peak difference from
#: 0.115 % to 0.011 %); strict, so that a fix shows here
KNOWN_BEYOND = {
    ("rounded", 40): "peak 4 steps apart (flat peak)",
    ("new", 20): "peak 3 steps apart (flat peak)",
    ("rounded", 70): "minimum -0.107 %, peak 4 steps apart",
    ("new", 70): "minimum +0.140 %, largest difference 0.67 %",
    ("rounded", 130): "minimum -0.071 %",
    ("rounded", 140): "peak -0.136 %, minimum -0.052 %",
    ("new", 158): "peak +0.151 %",
    ("rounded", 158): "largest difference 0.69 %",
    ("new", 160): "peak +0.148 %",
    ("rounded", 160): "largest difference 0.75 %",
    ("new", 170): "peak +0.129 %",
    ("rounded", 170): "largest difference 0.62 %",
}


def _model(kind, kmh):
    return Model().replace(flat=Flat(kind=kind, depth=0.9e-3, length=0.1, mapping="paper"),
                           speed=kmh / 3.6)


def _check_agreement(kind, kmh):
    m = _model(kind, kmh)
    r = verify(m)
    peak = r["max_force_fast_kN"]
    assert abs(r["max_force_diff_pct"]) <= PEAK_TOL_PCT, r
    assert r["rms_diff_pct"] <= RMS_TOL_PCT, r
    assert 100 * r["max_abs_diff_kN"] / peak <= MAX_DIFF_TOL_PCT, r
    assert abs(r["min_force_diff_pct"]) <= MIN_TOL_PCT, r
    step = m.run.speed * m.run.time_step
    assert abs(r["x_max_fast_m"] - r["x_max_direct_m"]) <= PEAK_STEPS_TOL * step * (1 + 1e-9), r
    assert r["max_force_direct_kN"] * 1e3 > 1.3 * m.wheel.preload       # an impact happened


def test_direct_newmark_matrices_are_those_of_the_run_time_step():
    """The factorised track matrix and the wheel's inverse Newmark matrix belong to the step
    the kernel takes (80 km/h: a bay is 1462.5 steps of 2e-5 s, the grid's step is shorter)."""
    m = _model("rounded", 80)
    dt = run_time_step(m)
    assert dt < m.run.time_step
    asm = assemble_direct(m, x=np.arange(3) * (m.run.speed * dt))
    assert asm.run.dt == dt
    tm = TrackModel(m.track)
    U = asm.track.U
    bw = U.shape[0] - 1
    n = U.shape[1]
    dense_U = np.zeros((n, n))
    for k in range(bw + 1):                       # LAPACK upper band storage -> dense
        i = np.arange(0, n - (bw - k))
        dense_U[i, i + bw - k] = U[k, bw - k:]
    want = (tm.K + 4 / dt ** 2 * tm.M + 2 / dt * tm.C).toarray()
    np.testing.assert_allclose(dense_U.T @ dense_U, want, rtol=1e-10, atol=1e-6 * abs(want).max())
    Mw, Cw, Kw = wheel_mod.matrices(m.wheel)
    np.testing.assert_allclose(np.linalg.inv(asm.wheel.K_eff_inv),
                               Kw + 4 / dt ** 2 * Mw + 2 / dt * Cw, rtol=1e-9)
    assert scipy.sparse.issparse(tm.K)


@pytest.mark.parametrize("kmh", FAST_SPEEDS_KMH)
@pytest.mark.parametrize("kind", KINDS)
def test_verify_agrees_where_the_steady_grid_shortens_the_step(kind, kmh):
    m = _model(kind, kmh)
    assert run_time_step(m) < m.run.time_step          # the path that used to fail
    _check_agreement(kind, kmh)


def test_direct_steady_start_reports_the_shortened_step():
    m = _model("new", 80)
    ds = simulate_direct(m.replace(run_in=0.3))
    assert ds.attrs["start"] == "steady"
    assert ds.attrs["time_step"] == pytest.approx(run_time_step(m), rel=1e-15)
    assert ds.attrs["steady_steps_per_bay"] == 1463        # ceil(0.65 / (80/3.6 * 2e-5))
    assert ds.attrs["steady_residual_N"] < 10.0


_GRID = sorted(set(FIG6_SPEEDS_KMH) | set(ODD_SPEEDS_KMH))


@pytest.mark.slow
@pytest.mark.parametrize("kind, kmh", [
    pytest.param(k, v, marks=pytest.mark.xfail(strict=True, reason=KNOWN_BEYOND[k, v]))
    if (k, v) in KNOWN_BEYOND else (k, v) for v in _GRID for k in KINDS])
def test_verify_agrees_over_the_whole_speed_range(kind, kmh):
    _check_agreement(kind, kmh)
