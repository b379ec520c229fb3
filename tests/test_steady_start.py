"""Runs that start from the periodic steady state (Run.start = "steady", the default)
against runs from static equilibrium, for both flat types at 50, 100 and 150 km/h and three
impact positions.

Two references, both full time stepping from static equilibrium (the fast kernel's static
start, no steady state involved):

* the *settled* static start: static equilibrium above a sleeper 25 m before the run, a
  round wheel up to the run's first step, then the model's wheel; the run-in is long enough
  for the start transient to have died out (to 0.01 N).  The steady start is this run, with
  the periodic solution for its first 25 m: they agree to 0.005 N (2e-8 of the peak).
* the default static start, 2 m of run-in: the issue's comparison.  At 50 and 100 km/h the
  two starts agree within 0.043 % (peak and minimum force) and 0.037 % RMS over the impact;
  at 150 km/h the static start's 2 m have not let the sleeper-passing response build up (its
  last bay before the flat still differs from the bay before by about 1 kN), and the two
  differ by up to 0.37 % (peak) and 0.30 % (RMS); the steady start is the settled one there.
"""

import dataclasses
import math

import numpy as np
import pytest

from wheelrail import Flat, FlatKind, Model, simulate
from wheelrail.assembly.assemble import assemble_fast
from wheelrail.plan.timeline import run_positions
from wheelrail.core.stepping import run_fast
from wheelrail.model.irregularities import Irregularities
from wheelrail.solvers.fast import prepare_greens, prepare_steady
from wheelrail.solvers.start import assemble_steady, fill_steady
from wheelrail.solvers.steady import SETTLE_FORCE
from wheelrail.solvers.verification import IMPACT_WINDOW_BEFORE

KMH = 1 / 3.6
L = 0.65
KINDS = (FlatKind.ROUNDED, FlatKind.NEW)
SPEEDS_KMH = (50, 100, 150)
POSITIONS = (0.2, 0.5, 0.7)
CASES = [(k, v, p) for k in KINDS for v in SPEEDS_KMH for p in POSITIONS]
IDS = [f"{k.value}-{v}kmh-{p}" for k, v, p in CASES]

# steady start against the settled static start [N]: measured 0.005 N at most
SETTLED_TOL_N = 0.05
# ... against the default static start (2 m run-in), 50 and 100 km/h, in % of the peak:
PEAK_TOL_PCT = 0.05      # the issue's; measured 0.043 % (rounded, 100 km/h, 0.2)
MIN_TOL_PCT = 0.05       # measured 0.043 % (rounded, 100 km/h, 0.5)
RMS_TOL_PCT = 0.1        # the issue's; measured 0.037 % (rounded, 100 km/h, 0.7)


def _model(kind, kmh, pos, **over):
    return Model().replace(flat=Flat(kind=kind, depth=0.9e-3, length=0.1), speed=kmh * KMH,
                           impact_position=pos, start="steady", **over)


def settled_static(model, greens, distance=25.0):
    """The fast solver's static start ``distance`` (whole bays) before the run's first step,
    above a sleeper, a round wheel up to that step and the model's wheel from there on
    (kernel runs chained through their history): contact force [N] over the run's x [m]."""
    _, x = run_positions(model)
    n = int(round(L / (x[1] - x[0])))
    h = L / n
    k0 = int(round(x[0] / h))
    k_start = (k0 // n - int(math.ceil(distance / L))) * n
    rm = model.replace(flat=Flat(kind="none"), irregularities=Irregularities())
    a = assemble_fast(rm, greens, x=np.arange(k_start, k0) * h)
    assert run_fast(*a.kernel_args())[0] == 0
    n_g = a.track.W.shape[2]
    past = np.concatenate([np.full(n_g, model.wheel.preload), a.out.force[:, 0]])[-n_g:]
    hist = a.state._replace(pre_force=past, wheel_state=a.out.state[:4].copy(),
                            wheel_input=float(a.out.state[4]), xi_wheel0=float(a.out.xi_wheel0[0]))
    b = assemble_fast(model, greens, x=x, history=hist)
    assert run_fast(*b.kernel_args())[0] == 0
    return x, b.out.force[:, 0].copy()


@pytest.fixture(scope="module")
def runs():
    out = {}
    for kind, kmh, pos in CASES:
        m = _model(kind, kmh, pos)
        g = prepare_greens(m)
        steady = simulate(m, greens=g)
        static = simulate(m.replace(start="static"))
        out[kind, kmh, pos] = (m, g, steady, static)
    return out


def _window(ds):
    return ds["x"].values >= ds.attrs["x_impact"] - IMPACT_WINDOW_BEFORE


@pytest.mark.parametrize("kind, kmh, pos", CASES, ids=IDS)
def test_steady_start_is_the_settled_static_start(runs, kind, kmh, pos):
    m, g, steady, _ = runs[kind, kmh, pos]
    x, F_ref = settled_static(m, g)
    np.testing.assert_allclose(steady["x"].values, x, rtol=0, atol=1e-12)
    F = steady["contact_force"].values
    assert np.max(np.abs(F - F_ref)) < SETTLED_TOL_N
    assert F.max() > 1.3 * m.wheel.preload                   # the impact is there


@pytest.mark.parametrize("kind, kmh, pos", [c for c in CASES if c[1] < 150],
                         ids=[i for c, i in zip(CASES, IDS) if c[1] < 150])
def test_steady_start_agrees_with_the_default_static_start(runs, kind, kmh, pos):
    _, _, steady, static = runs[kind, kmh, pos]
    # the same grid: the static start's x_impact - run_in lies on the steady grid here
    np.testing.assert_allclose(steady["x"].values, static["x"].values, rtol=0, atol=1e-9)
    Fa, Fb = steady["contact_force"].values, static["contact_force"].values
    peak = Fb.max()
    assert abs(Fa.max() - peak) <= PEAK_TOL_PCT / 100 * peak
    assert abs(Fa.min() - Fb.min()) <= MIN_TOL_PCT / 100 * peak
    w = _window(steady)
    assert np.sqrt(np.mean((Fa - Fb)[w] ** 2)) <= RMS_TOL_PCT / 100 * peak
    assert (Fa.min() == 0.0) == (Fb.min() == 0.0)            # loss of contact alike


def test_at_150_kmh_the_default_run_in_has_not_settled(runs):
    """At 150 km/h the steady start differs from the default static start by what 2 m of
    run-in leave of the start transient: the settled static start differs from the
    default one by the same amount (to 0.005 N), and by more than the issue's 0.05 % in at
    least one case (measured up to 0.37 %)."""
    worst = 0.0
    for kind in KINDS:
        for pos in POSITIONS:
            m, g, steady, static = runs[kind, 150, pos]
            _, F_ref = settled_static(m, g)
            Fs, Fb = steady["contact_force"].values, static["contact_force"].values
            np.testing.assert_allclose(Fs - Fb, F_ref - Fb, rtol=0, atol=SETTLED_TOL_N)
            worst = max(worst, abs(Fs.max() - Fb.max()) / Fb.max())
    assert 5e-4 < worst < 5e-3


def test_steady_start_result_covers_the_asked_stretch(runs):
    m, _, ds, static = runs[FlatKind.ROUNDED, 50, 0.2]
    assert ds.attrs["start"] == "steady" and static.attrs["start"] == "static"
    x = ds["x"].values
    assert x[0] <= ds.attrs["x_impact"] - m.run.run_in and x[-1] >= ds.attrs["x_impact"] + m.run.run_out
    assert ds.attrs["time_step"] == ds.attrs["run_time_step"] == 2e-5    # 2340 steps per bay
    assert ds.attrs["steady_steps_per_bay"] == 2340
    np.testing.assert_allclose(ds["time"].values, np.arange(len(x)) * 2e-5)
    # only the flat's passage is stepped (entry of the window to the end of the run-out)
    assert 0 < ds.attrs["stepped_steps"] < 0.2 * len(x)
    for v in ds.data_vars.values():
        assert np.all(np.isfinite(v.values))


def test_steady_start_at_a_speed_without_a_whole_bay_of_steps():
    """70 km/h: the bay is 1671.4 steps of 2e-5 s; the steady start steps at L / (1672 v)
    and says so."""
    m = _model(FlatKind.ROUNDED, 70, 0.3)
    ds = simulate(m)
    dt = ds.attrs["time_step"]
    assert dt < m.run.time_step and ds.attrs["steady_steps_per_bay"] == 1672
    assert 1672 * m.run.speed * dt == pytest.approx(L, rel=1e-12)
    assert "whole number of steps" in ds.attrs["time_step_note"]
    np.testing.assert_allclose(np.diff(ds["time"].values), dt, rtol=1e-9)
    static = simulate(m.replace(start="static"))
    # another time grid: the peaks agree within the time discretisation (measured 0.04 %)
    assert ds.contact_force.values.max() == pytest.approx(static.contact_force.values.max(),
                                                          rel=2e-3)


def test_run_stops_once_settled_and_the_rest_is_the_steady_state():
    """With a long run-out at 20 km/h the deviation from the steady state decays below
    1 N and 1e-9 m some 1.3 m after the impact; the kernel stops there, and the periodic
    solution it is filled with differs from stepping on by less than 1 N (measured 0.38 N)."""
    m = _model(FlatKind.ROUNDED, 20, 0.2, run_out=2.6)
    g = prepare_greens(m)
    st = prepare_steady(m, g)
    ds = simulate(m, greens=g)
    n_out = ds.sizes["time"]
    assert ds.attrs["stepped_steps"] < 0.5 * n_out
    asm = assemble_steady(m, g, st)
    asm = dataclasses.replace(asm, state=asm.state._replace(settle_force=-1.0))
    status, step = run_fast(*asm.kernel_args())
    assert status == 0 and step == n_out - asm.first
    fill_steady(asm, st, step)
    assert np.max(np.abs(ds.contact_force.values - asm.out.force[:, 0])) < SETTLE_FORCE


def test_spring_forces_of_the_steady_start_add_up():
    m = _model(FlatKind.NEW, 100, 0.2, run_in=0.3)
    ds = simulate(m, spring_forces=True)
    total = ds.spring_force.sum("x_prime").values
    np.testing.assert_allclose(total, ds.contact_force.values, rtol=1e-9, atol=1e-6)
    assert float(ds.spring_force.min()) >= 0.0
    assert ds.attrs["stepped_steps"] < ds.sizes["time"]      # part of it filled


def test_roughness_falls_back_to_the_static_start():
    """Roughness is not periodic over a bay: no steady state; the run starts from static
    equilibrium, says so, and is the static start's result."""
    irr = Irregularities.from_dict({"rail_joints": [{"position": 0.3, "depth": 1e-4,
                                                     "length": 0.02}]})
    m = _model(FlatKind.ROUNDED, 50, 0.2).replace(irregularities=irr)
    ds = simulate(m)
    assert ds.attrs["start"] == "static" and "not periodic" in ds.attrs["start_note"]
    ref = simulate(m.replace(start="static"))
    np.testing.assert_array_equal(ds.contact_force.values, ref.contact_force.values)


def test_extra_flats_start_before_the_first_and_settle_after_the_last():
    """A second flat a quarter turn on: the steady start steps both impacts and agrees with
    the settled static start."""
    irr = Irregularities.from_dict({"extra_flats": [{"angle": math.pi / 2, "kind": "new",
                                                     "depth": 0.5e-3}]})
    m = _model(FlatKind.ROUNDED, 100, 0.2, run_in=1.0, run_out=1.2).replace(irregularities=irr)
    g = prepare_greens(m)
    ds = simulate(m, greens=g)
    x, F_ref = settled_static(m, g)
    F = ds["contact_force"].values
    assert np.max(np.abs(F - F_ref)) < SETTLED_TOL_N
    second = np.abs(x - (ds.attrs["x_impact"] + m.wheel.radius * math.pi / 2)) < 0.05
    assert F[second].max() > 1.2 * m.wheel.preload           # the second impact is there


# ---------------------------------------------------------------- the direct solver
def test_direct_solver_accepts_both_starts():
    """The direct solver's steady start rolls a round wheel from static equilibrium (0.4 s
    of travel, as far as the track model allows) to where the fast solver starts stepping:
    on the same grid it agrees with the fast steady start as the two static starts agree
    with each other (tests/test_direct.py's tolerances), and at 50 km/h with its own static
    start within the issue's 0.05 %."""
    from wheelrail.solvers.direct import simulate_direct
    from wheelrail.solvers.verification import compare

    m = _model(FlatKind.NEW, 50, 0.7)
    fast, direct = simulate(m), simulate_direct(m)
    assert direct.attrs["start"] == "steady" and direct.attrs["steady_steps_per_bay"] == 2340
    assert direct.attrs["steady_residual_N"] < 10.0          # measured 1.3 N
    r = compare(fast, direct)
    assert abs(r["max_force_diff_pct"]) < 0.12 and r["rms_diff_pct"] < 0.18
    static = simulate_direct(m.replace(start="static"))
    assert static.attrs["start"] == "static"
    Fs, Fd = static["contact_force"].values, direct["contact_force"].values
    assert abs(Fd.max() - Fs.max()) < 5e-4 * Fs.max()


# ---------------------------------------------------------------- studies
def test_a_study_computes_one_steady_state_per_speed(monkeypatch):
    """A sweep shares the steady state of a speed across impact positions and flat types
    (serially: exactly one computation per speed), also at a speed whose bay is not a whole
    number of steps (70 km/h), and its numbers are those of single runs."""
    import wheelrail.solvers.steady as steady_mod
    from wheelrail import sweep

    calls = []
    real = steady_mod.compute_steady_state

    def counting(model, greens, **kw):
        calls.append(model.run.speed)
        return real(model, greens, **kw)

    monkeypatch.setattr(steady_mod, "compute_steady_state", counting)
    base = Model().replace(greens_duration=0.02, n_positions=16, run_in=1.0, run_out=0.2)
    speeds = [50 * KMH, 70 * KMH]
    ds = sweep(base, speeds=speeds, positions=2, flats=("rounded", "new"), workers=1,
               progress=False, cache=False)
    assert sorted(calls) == sorted(speeds)
    for a, kind in enumerate(("rounded", "new")):
        for c, v in enumerate(speeds):
            for d, pos in enumerate((0.0, 0.5)):
                one = simulate(base.replace(kind=kind, speed=v, impact_position=pos), cache=False)
                assert float(ds.max_force[a, 0, c, d]) == one.contact_force.values.max()
                assert float(ds.min_force[a, 0, c, d]) == one.contact_force.values.min()


def test_worker_processes_share_the_steady_states_they_compute_first():
    """With worker processes the steady state of each table is computed once, first, and
    written beside the table for the runs; the study's numbers are the serial study's."""
    from wheelrail import sweep

    base = Model().replace(greens_duration=0.02, n_positions=16, run_in=1.0, run_out=0.2)
    kw = dict(speeds=[60 * KMH, 70 * KMH], positions=2, flats=("rounded", "new"),
              progress=False, cache=False)
    serial = sweep(base, workers=1, **kw)
    pooled = sweep(base, workers=2, **kw)
    assert pooled.attrs["backend"] == "processes"
    for name in ("max_force", "min_force", "x_max_force"):
        np.testing.assert_array_equal(pooled[name].values, serial[name].values)
