"""The periodic steady state of the round wheel (wheelrail.solvers.steady): grid, periodicity, mean,
cache, the Green's functions read within Newmark steps, the rounded flat's contour table.

Reference values: the steady state is checked against itself one bay later (the issue's
periodicity, 1 N), against an independent full run from static equilibrium with a long
round-wheel run-in (no periodic idealisation), against the preload (the mean force, 0.5 %),
and the Green's functions of speeds whose bay is not a whole number of steps against a
Newmark integration at their own step.
"""

import dataclasses
import math

import numpy as np
import pytest

from wheelrail import Flat, Model, simulate
from wheelrail.plan.timeline import run_positions, run_time_step, steps_per_bay
from wheelrail.core.profile import rounded_flat_contour, rounded_profile_table, wheel_profile_below
from wheelrail.core.stepping import run_fast
from wheelrail.model.flats import flat_geometry
from wheelrail.track.greens import compute_moving_greens, greens_key
from wheelrail.solvers.fast import prepare_greens, prepare_steady
from wheelrail.solvers.start import assemble_steady
from wheelrail.solvers.steady import (STEADY_TOLERANCE, read_steady, steady_key, steady_state,
                                      write_steady)

KMH = 1 / 3.6
L = 0.65
P = 117.7e3


def _steady_model(kmh, **over):
    return Model().replace(speed=kmh * KMH, start="steady", **over)


@pytest.fixture(scope="module")
def states():
    """Steady states at 50 km/h (2340 steps per bay at 2e-5 s), 70 km/h (1671.43: 1672 steps
    of a shorter step) and 150 km/h (780 steps, near the wheel-on-track resonance)."""
    out = {}
    for kmh in (50, 70, 150):
        m = _steady_model(kmh)
        g = prepare_greens(m)
        out[kmh] = (m, g, prepare_steady(m, g))
    return out


# ---------------------------------------------------------------- the grid
@pytest.mark.parametrize("kmh, n", [(50, 2340), (70, 1672), (150, 780), (200, 585)])
def test_a_bay_is_a_whole_number_of_steps_no_longer_than_asked(kmh, n):
    m = _steady_model(kmh)
    dt = run_time_step(m)
    assert steps_per_bay(m) == n
    assert dt <= m.run.time_step
    assert n * m.run.speed * dt == pytest.approx(L, rel=1e-12)
    if abs(L / (m.run.speed * m.run.time_step) - n) < 1e-6:
        assert dt == m.run.time_step                 # a whole bay already: the step asked for
    # the static start keeps the step asked for, and its grid starts at x_impact - run_in
    s = m.replace(start="static")
    assert run_time_step(s) == s.run.time_step
    x_impact, x = run_positions(s)
    assert x[0] == x_impact - s.run.run_in
    # the steady start's grid is k L / N, around the same stretch
    x_impact, x = run_positions(m)
    h = L / n
    np.testing.assert_allclose(x / h, np.round(x / h), atol=1e-6)
    assert x[0] <= x_impact - m.run.run_in < x[0] + h
    assert x[-1] - h < x_impact + m.run.run_out <= x[-1]


# ---------------------------------------------------------------- periodicity and mean
@pytest.mark.parametrize("kmh", [50, 70, 150])
def test_steady_state_is_periodic(states, kmh):
    """The force at a step and one bay later differ by less than 1 N (the issue's
    tolerance) when the kernel runs on from the steady state for three bays: the state
    reproduces itself (measured within 0.004 N; convergence criterion 0.01 N)."""
    m, g, st = states[kmh]
    n = st.steps_per_bay
    assert st.residual <= STEADY_TOLERANCE and st.consistency <= STEADY_TOLERANCE
    rm = m.replace(flat=Flat(kind="none"), run_in=0.1, run_out=3 * L)
    asm = assemble_steady(rm, g, st)
    asm = dataclasses.replace(asm, first=0, state=st.history(int(st.phases(asm.x[:1])[0]),
                                                             settle=False),
                              run=asm.run._replace(n_steps=len(asm.x), x_start=float(asm.x[0])))
    status, step = run_fast(*asm.kernel_args())
    assert status == 0 and step == len(asm.x)
    F = asm.out.force[:, 0]
    assert np.max(np.abs(F[n:] - F[:-n])) < 1.0
    assert np.max(np.abs(F - st.contact_force[st.phases(asm.x), 0])) < 1.0
    assert np.ptp(F) > 500.0                         # there is a sleeper-passing response


@pytest.mark.parametrize("kmh", [50, 150])
def test_steady_state_is_where_a_long_static_start_ends(states, kmh):
    """A full run from static equilibrium above a sleeper, 30 bays of round wheel (the
    fast solver's static start, nothing periodic assumed), ends in the steady state: its
    last bay lies within 1 N of it (measured 0.003 N at 50 km/h, 0.02 N at 150 km/h)."""
    m, g, st = states[kmh]
    s = m.replace(flat=Flat(kind="none"), start="static", impact_position=0.0,
                  run_in=30 * L, run_out=0.01)
    ds = simulate(s, greens=g)
    F, x = ds.contact_force.values, ds.x.values
    n = st.steps_per_bay
    assert ds.attrs["static_wheel_position"] == pytest.approx(st.xi_wheel0, abs=1e-15)
    last = slice(len(F) - n, len(F))
    assert np.max(np.abs(F[last] - st.contact_force[st.phases(x[last]), 0])) < 1.0


@pytest.mark.parametrize("kmh", [50, 70, 150])
def test_mean_force_is_the_preload(states, kmh):
    """Over a bay the suspension carries the preload: the mean force equals P within the
    issue's 0.5 %; it is P within 0.04 % (the suspension top held where P puts it above a
    sleeper, measured -38 to -40 N)."""
    _, _, st = states[kmh]
    assert abs(st.mean_force - P) < 0.005 * P
    assert abs(st.mean_force - P) < 4e-4 * P


def test_steady_state_records_what_it_is(states):
    m, g, st = states[70]
    assert st.dt == run_time_step(m) < m.run.time_step
    assert st.steps_per_bay == 1672
    assert st.key == steady_key(m.replace(flat=Flat(kind="none")), g)
    a = st.attrs()
    assert a["steady_steps_per_bay"] == 1672 and a["steady_tolerance_N"] == STEADY_TOLERANCE
    assert 0 < a["steady_distance_m"] < 100 and a["steady_residual_N"] <= STEADY_TOLERANCE


# ---------------------------------------------------------------- cache
def test_steady_state_cache_round_trip(states, tmp_path):
    m, g, st = states[50]
    path = tmp_path / "s.npz"
    write_steady(st, path)
    back = read_steady(path, st.key)
    for name in ("force", "contact_force", "wheel_displacement", "rail_displacement",
                 "contact_length", "rail_history", "wheel_history"):
        np.testing.assert_array_equal(getattr(back, name), getattr(st, name))
    assert back.xi_wheel0 == st.xi_wheel0 and back.steps_per_bay == st.steps_per_bay
    assert read_steady(path, {**st.key, "tolerance": 1.0}) is None      # another key
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    assert read_steady(path, st.key) is None                             # damaged
    # steady_state keeps a state in memory with its table of Green's functions, writes it
    # beside them and reads it back in a new process (here: for new table objects with the
    # same arrays, which the memory does not know)
    folder = tmp_path / "cache"
    assert steady_state(m, g, cache=folder) is st and not list(folder.glob("*"))
    s1 = steady_state(m, dataclasses.replace(g), cache=folder)
    assert len(list(folder.glob("steady-*.npz"))) == 1 and s1.compute_time > 0
    s2 = steady_state(m, dataclasses.replace(g), cache=folder)
    assert s2 is not s1 and s2.compute_time == 0.0
    np.testing.assert_array_equal(s2.contact_force, s1.contact_force)


def test_steady_state_depends_on_the_table():
    """Another table with the same key (changed by hand) is not taken for the cached one."""
    m = _steady_model(150, greens_duration=0.02, n_positions=16, run_in=1.0)
    g = prepare_greens(m)
    bad = dataclasses.replace(g, g=1.01 * g.g)
    assert steady_key(m, bad)["greens_checksum"] != steady_key(m, g)["greens_checksum"]


# ---------------------------------------------------------------- Green's functions
def test_tables_read_within_newmark_steps_match_an_integration_at_their_step():
    """A speed whose bay is not a whole number of steps (70 km/h: 1671.4 at 2e-5 s) is
    sampled at dt_v = L / (v N) from the one Newmark integration at 2e-5 s, with the
    average-acceleration displacement within the step.  Against a table integrated at dt_v
    itself, the static start's peak force differs by 0.0002 % and its force over the last
    0.35 m by 0.0003 % RMS of the peak (default model; here a coarse one, measured
    0.0004 % and 0.0003 %).  A speed sampled at the integration step gets the table it
    always had, bit for bit."""
    base = Model().replace(greens_duration=0.02, n_positions=16, run_in=1.0)
    r = base.run
    v = 70 * KMH
    n = steps_per_bay(base.replace(speed=v))
    dtv = L / (v * n)
    mixed = compute_moving_greens(base.track, [50 * KMH, v], r.time_step, r.greens_duration,
                                  r.n_positions, sample_dts=[r.time_step, dtv])
    alone = compute_moving_greens(base.track, [50 * KMH], r.time_step, r.greens_duration,
                                  r.n_positions)[0]
    np.testing.assert_array_equal(mixed[0].g, alone.g)
    np.testing.assert_array_equal(mixed[0].g_near, alone.g_near)
    assert mixed[0].key == alone.key == greens_key(base.track, 50 * KMH, r.time_step,
                                                   r.greens_duration, r.n_positions)
    assert mixed[1].key["integration_dt"] == r.time_step and mixed[1].dt == dtv
    exact = compute_moving_greens(base.track, [v], dtv, r.greens_duration, r.n_positions)[0]
    m = base.replace(speed=v, time_step=dtv, kind="new")
    Fa = simulate(m, greens=dataclasses.replace(mixed[1], key=exact.key)).contact_force.values
    Fb = simulate(m, greens=exact).contact_force.values
    peak = Fb.max()
    assert abs(Fa.max() - peak) < 5e-5 * peak
    tail = slice(len(Fb) - int(0.35 / (v * dtv)), len(Fb))
    assert np.sqrt(np.mean((Fa - Fb)[tail] ** 2)) < 5e-5 * peak


# ---------------------------------------------------------------- rounded flat's contour
@pytest.mark.parametrize("depth, length", [(0.2e-3, None), (0.9e-3, 0.1), (2e-3, None)])
def test_rounded_flat_contour_table_gives_the_exact_profile(depth, length):
    """The steady start reads a rounded flat's profile from its rotated contour table
    (cubic Hermite between 257 nodes); against the exact profile (Newton's method per
    spring) it errs by less than 1e-11 m (measured 4e-13 m at 0.9 mm) at every spring and
    every wheel angle of the flat's passage."""
    from wheelrail import new_flat_length
    R = 0.45
    length = 1.76 * new_flat_length(depth, R) if length is None else length   # Fig. 9's
    fl = Flat(kind="rounded", depth=depth, length=length)
    geom = flat_geometry(fl, R)
    xp = np.arange(-250, 251) * 1e-4
    base = geom.radius - np.sqrt(geom.radius ** 2 - xp ** 2)
    table = np.empty((257, 4))
    rounded_flat_contour(geom.radius, geom.depth, geom.half_angle, 256, table)
    a, b = np.empty_like(xp), np.empty_like(xp)
    worst = 0.0
    for phi in np.linspace(-0.3, 0.3, 241):
        rounded_profile_table(phi, xp, geom.radius, table, base, math.inf, a)
        wheel_profile_below(phi, xp, geom.radius, geom.code, geom.depth, geom.half_angle, base,
                            math.inf, b)
        worst = max(worst, float(np.max(np.abs(a - b))))
    assert worst < 1e-11
