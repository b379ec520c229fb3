"""The run plan (:mod:`wheelrail.plan.runplan`) and the start strategies (:mod:`wheelrail.solvers.start`).

The plan must give what the timeline's building blocks give (:mod:`wheelrail.plan.timeline`)
for every speed and both starts, bit for bit, and hold the properties that define it (the
steady grid makes a bay a whole number of steps, the positions cover run_in .. run_out); the
strategies must agree with each other where they should (the steady start is the settled
static start, within the tolerance ``test_steady_start`` documents); and a run must plan
itself once.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import wheelrail.plan.runplan as runplan_mod
from wheelrail import Flat, FlatKind, Model, simulate, simulate_direct
from wheelrail.model.irregularities import Irregularities
from wheelrail.core.stepping import run_fast
from wheelrail.model.parameters import Start
from wheelrail.plan.runplan import ROUGHNESS_TABLE_NOTE, RunPlan, plan_run, stepped_range
from wheelrail.plan.timeline import run_positions, run_time_step, steps_per_bay, uses_steady_start
from wheelrail.solvers.fast import contact_forces, prepare_greens
from wheelrail.solvers.start import STARTS, StaticStart, SteadyStart, start_for

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_steady_start import SETTLED_TOL_N, settled_static  # noqa: E402

KMH = 1 / 3.6
SPEEDS_KMH = (20, 35, 50, 72, 80, 100, 130, 160, 200)
STARTS_ASKED = ("steady", "static")


def _model(kmh, start, pos=0.2, **over):
    return Model().replace(flat=Flat(kind=FlatKind.NEW, depth=0.9e-3, length=0.1),
                           speed=kmh * KMH, impact_position=pos, start=start, **over)


@pytest.mark.parametrize("start", STARTS_ASKED)
@pytest.mark.parametrize("kmh", SPEEDS_KMH)
def test_the_plan_is_what_the_timeline_gives(kmh, start):
    m = _model(kmh, start)
    p = plan_run(m)
    steady, note = uses_steady_start(m)
    x_impact, x = run_positions(m)
    assert p.steady is steady and p.start is (Start.STEADY if steady else Start.STATIC)
    assert p.note == note and p.model is m
    assert p.dt == run_time_step(m)
    assert p.x_impact == x_impact
    assert p.n_steps == len(x) and np.array_equal(p.x, x)
    assert p.x_start == x[0] and p.x_end == x[-1]            # bit for bit, without building x
    assert (p.run_in, p.run_out) == (m.run.run_in, m.run.run_out)
    if steady:
        assert p.steps_per_bay == steps_per_bay(m)
        assert p.stepped == stepped_range(m, x)
    else:
        assert p.steps_per_bay is None and p.stepped == (0, len(x))


@pytest.mark.parametrize("start", STARTS_ASKED)
@pytest.mark.parametrize("kmh", SPEEDS_KMH)
def test_the_plan_covers_the_run_on_its_grid(kmh, start):
    m = _model(kmh, start)
    p, r, L = plan_run(m), m.run, m.track.sleeper_spacing
    x = p.x
    np.testing.assert_allclose(np.diff(x), p.spacing, rtol=1e-9)
    if p.steady:
        N = p.steps_per_bay
        assert p.dt <= r.time_step
        assert N == math.ceil(L / (r.speed * r.time_step) - 1e-9 * N)
        assert p.dt * r.speed * N == pytest.approx(L, rel=1e-12)   # a bay is N whole steps
        assert p.spacing == L / N
        assert x[0] <= p.x_impact - r.run_in + 1e-9 < x[0] + p.spacing
        assert x[-1] - p.spacing < p.x_impact + r.run_out - 1e-9 <= x[-1]
        first, last = p.stepped
        i_impact = int(np.argmin(np.abs(x - p.x_impact)))
        assert 0 < first < i_impact < last <= len(x)             # the flat's passage is stepped
    else:
        assert p.dt == r.time_step and p.spacing == r.speed * r.time_step
        assert x[0] == p.x_impact - r.run_in
        assert x[-1] >= p.x_impact + r.run_out - 1e-9 > x[-2]


def test_what_has_no_steady_state_gets_the_static_start():
    m = _model(50, "steady")
    table = (-5.0, 1e-3, np.zeros(10001))
    p = plan_run(m, table)
    assert not p.steady and p.note == ROUGHNESS_TABLE_NOTE
    assert p.model.run.start is Start.STATIC and p.dt == m.run.time_step
    assert type(start_for(p)) is StaticStart
    joint = m.replace(irregularities=Irregularities.from_dict(
        {"rail_joints": [{"position": 0.3, "depth": 1e-4, "length": 0.2}]}))
    q = RunPlan.of(joint)
    assert not q.steady and q.note == uses_steady_start(joint)[1] != ""
    assert q.model is joint                      # the model keeps the start it asked for
    assert type(start_for(plan_run(m))) is SteadyStart
    assert {k: c.kind for k, c in STARTS.items()} == {Start.STATIC: Start.STATIC,
                                                     Start.STEADY: Start.STEADY}


def test_an_explicit_roughness_table_runs_the_static_start():
    m = _model(50, "steady", run_in=1.0, run_out=0.3)
    table = (-3.0, 1e-3, 1e-6 * np.sin(np.arange(8001) * 0.01))
    ds = simulate(m, roughness=table)
    ref = simulate(m.replace(start="static"), roughness=table)
    assert ds.attrs["start"] == "static" and ds.attrs["start_note"] == ROUGHNESS_TABLE_NOTE
    assert np.array_equal(ds["contact_force"].values, ref["contact_force"].values)


def test_the_steady_start_of_a_round_wheel_is_the_static_start_after_a_long_run_in():
    """SteadyStart against StaticStart with a run-in of 39.2 bays (25.5 m), on the same grid
    (50 km/h at 2e-5 s: 2340 steps per bay, x_impact - run_in on it); a round wheel, whose
    run-in is not bounded by the wheel's turn.  The static start begins above a sleeper, as
    the steady state's march does: the wheel's static position is taken there, and a start
    elsewhere settles to a mean force some 35 N away."""
    m = _model(50, "steady").replace(flat=Flat(kind="none"))
    L = m.track.sleeper_spacing
    g = prepare_greens(m)
    steady = simulate(m, greens=g)
    long = m.replace(start="static", run_in=39 * L + m.run.impact_position * L)
    assert plan_run(long).dt == plan_run(m).dt == m.run.time_step
    static = simulate(long, greens=g)
    xs, xt = steady["x"].values, static["x"].values
    i0 = int(np.argmin(np.abs(xt - xs[0])))
    n = len(xs)
    assert len(xt) >= i0 + n
    np.testing.assert_allclose(xt[i0:i0 + n], xs, rtol=0, atol=1e-9)
    F = steady["contact_force"].values
    d = np.abs(F - static["contact_force"].values[i0:i0 + n])
    assert d.max() < SETTLED_TOL_N
    assert F.max() - F.min() > 100 * SETTLED_TOL_N          # the sleeper passing is there
    assert steady.attrs["stepped_steps"] == 0               # nothing to step: all periodic


def test_the_steady_start_strategy_is_the_settled_static_start():
    """SteadyStart's assembly and finish, driven by hand, against the static start chained
    25 m before the run (``test_steady_start.settled_static``)."""
    m = _model(50, "steady")
    g = prepare_greens(m)
    plan = plan_run(m)
    start = start_for(plan)
    asm = start.assemble_fast(g)
    assert asm.first == plan.stepped[0] > 0
    status, step = run_fast(*asm.kernel_args())
    assert status == 0 and 0 < step <= plan.n_steps - asm.first
    start.finish_fast(asm, step)
    x, F_ref = settled_static(m, g)
    np.testing.assert_allclose(asm.x, x, rtol=0, atol=1e-12)
    F = asm.out.force[:, 0]                                  # the one wheel
    assert np.max(np.abs(F - F_ref)) < SETTLED_TOL_N
    assert F.max() > 1.3 * m.wheel.preload       # the impact is there
    attrs = start.attrs(step)
    assert attrs["start"] == "steady" and attrs["stepped_steps"] == step
    assert attrs["time_step"] == plan.dt and attrs["steady_steps_per_bay"] == plan.steps_per_bay


class _Count:
    def __init__(self, monkeypatch):
        self.n = 0
        wrapped = runplan_mod.uses_steady_start

        def counting(model):
            self.n += 1
            return wrapped(model)

        monkeypatch.setattr(runplan_mod, "uses_steady_start", counting)


CHEAP = dict(greens_duration=0.02, n_positions=32, run_in=1.0, run_out=0.2)


@pytest.mark.parametrize("start", STARTS_ASKED)
def test_simulate_plans_its_run_once(start, monkeypatch, tmp_path):
    m = _model(50, start, **CHEAP)
    g = prepare_greens(m, cache=tmp_path)
    count = _Count(monkeypatch)
    ds = simulate(m, greens=g, cache=tmp_path)             # the steady state computed here
    assert ds.attrs["start"] == start and count.n == 1
    count.n = 0
    simulate(m, greens=g, cache=tmp_path, track_loads=True)
    assert count.n == 1
    count.n = 0
    list(contact_forces([m, m.replace(flat=Flat(kind="rounded", depth=0.5e-3))], g))
    assert count.n == 2                                    # one plan per run


@pytest.mark.parametrize("start", STARTS_ASKED)
def test_simulate_direct_plans_its_run_once(start, monkeypatch):
    m = _model(50, start, run_in=0.3, run_out=0.1)
    count = _Count(monkeypatch)
    ds = simulate_direct(m)
    assert ds.attrs["start"] == start and count.n == 1
