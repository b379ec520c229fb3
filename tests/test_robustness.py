"""Hostile numbers end in a clear error, never in a hang or a silently wrong result."""

import math
import subprocess
import sys

import numpy as np
import pytest

from wheelrail import ConfigError, Model, ParameterError, simulate
from wheelrail.core.winkler import approach_for_force, bedding_force, solve_contact
from wheelrail.model.irregularities import FileRoughness, Irregularities


def _bisect(fun, lo, hi, n=200):
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        if fun(mid) > 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def test_contact_solve_with_many_springs_matches_bisection():
    """200,001 springs (a' = 20 mm at 0.2 um) on a rough profile: the root of
    delta - delta_hist + c F(delta) = 0 must equal an independent bisection (the iteration
    bound is now the number of candidate springs, not a fixed 200)."""
    rng = np.random.default_rng(5)
    xp = np.linspace(-0.02, 0.02, 200_001)
    s = xp ** 2 / (2 * 0.225) + 1e-7 * rng.standard_normal(xp.size)
    kdx = 1.15e11 * 2e-7
    delta_hist, c = 2e-4, 5e-10
    F, delta, n = solve_contact(delta_hist, c, s, kdx, np.empty_like(s))
    assert n > 0
    root = _bisect(lambda d: d - delta_hist + c * bedding_force(d, s, kdx)[0], s.min(), delta_hist)
    assert delta == pytest.approx(root, rel=1e-9, abs=1e-15)
    assert F == pytest.approx(bedding_force(root, s, kdx)[0], rel=1e-6)


def test_static_approach_terminates_on_absurd_gaps():
    """The bracket search used to add 1 m to min(s) and double the difference, which never
    grows once 1 m is below the spacing of floats there (|s| near 1e16 m): now bounded."""
    xp = np.linspace(-0.01, 0.01, 201)
    s = 1e3 + xp ** 2 / 0.45               # a round profile 1 km away: still exact
    d = approach_for_force(1e5, s, 1e7)
    assert bedding_force(d, s, 1e7)[0] == pytest.approx(1e5, rel=1e-6)
    d = approach_for_force(1e5, np.full(11, -1e16), 1e7)   # returns at once
    assert d == -1e16 or math.isnan(d)
    assert math.isnan(approach_for_force(1e5, np.full(5, np.nan), 1e7))


_HUGE = """
import numpy as np
from wheelrail import Model, simulate
m = Model().replace(kind="none", run_in=0.5, run_out=0.1)
x = np.linspace(-1, 2, 3001)
v = np.full_like(x, 1e16)
v[::2] += 1.0
try:
    simulate(m, roughness=(x[0], x[1] - x[0], v))
except Exception as e:
    print(type(e).__name__, e)
"""


def test_huge_roughness_values_are_refused_not_hung():
    out = subprocess.run([sys.executable, "-c", _HUGE], capture_output=True, text=True,
                         timeout=120, check=True).stdout
    assert out.startswith("ParameterError") and "outside the valid range [-0.05, 0.05] m" in out


@pytest.mark.parametrize("value", ["1e16", "1e10", "nan", "0.06"])
def test_profile_file_values_are_range_checked(tmp_path, value):
    f = tmp_path / "rail.csv"
    f.write_text("position_m,roughness_m\n0.0,0.0\n1.0," + value + "\n2.0,0.0\n")
    with pytest.raises(ConfigError, match=r"rail.csv', line 3"):
        Model(irregularities=Irregularities(rail=(FileRoughness(path=str(f)),)))


def test_non_finite_gap_stops_the_run_with_a_message():
    m = Model().replace(kind="none", run_in=0.5, run_out=0.1)
    x = np.linspace(-1, 2, 3001)
    v = np.zeros_like(x)
    with pytest.raises(ParameterError, match="must be finite"):
        simulate(m, roughness=(float("nan"), 1e-3, v))


def test_track_too_short_is_refused_before_any_work_with_a_bays_count_that_works():
    """The moving load travels v T during a Green's function and must stay 5 bays from the
    model's end; the message's suggestion must itself pass, one bay fewer must not."""
    import re

    from wheelrail.plan.checks import check_model

    m = Model().replace(n_bays=20, speed=100.0)          # v T = 4 m, 6.2 bays
    with pytest.raises(ParameterError, match=r"Track.n_bays = 20 is too few") as exc:
        check_model(m)
    need = int(re.search(r"use at least (\d+) bays", str(exc.value)).group(1))
    assert (need // 2 + 1) * 0.65 + 4.0 <= (need - 5) * 0.65 + 1e-12
    check_model(m.replace(n_bays=need))
    with pytest.raises(ParameterError):
        check_model(m.replace(n_bays=need - 1))


def test_fewest_bays_accepted_by_the_model_can_run():
    """n_bays = 13, the lowest value Track accepts, works for a slow, short run (it used to
    be 10, which no run could use)."""
    # 13 bays of the paper's track send a third of the waves back from the rail ends within
    # 0.01 s (greens.check_ends refuses it); pads of 100 kN s/m damp them to 3 %
    m = Model().replace(n_bays=13, kind="none", run_in=0.3, run_out=0.1, speed=1.0,
                        greens_duration=0.01, pad_damping=100e3)
    F = simulate(m, cache=False)["contact_force"].values
    assert abs(F.mean() / m.wheel.preload - 1) < 0.01
    with pytest.raises(ParameterError, match=r"valid range \[13, 1000\]"):
        m.replace(n_bays=12)


def test_rounded_flat_range_is_the_range_that_runs():
    """On the reduced wheel R* = R/2 the flat's length becomes l* = l l0*/l0, which must stay
    below 2 R*: l < R l0 / l0* = R sqrt(2 R d - d^2) / sqrt(R d - d^2) (0.6367 m for the
    paper's wheel and 0.9 mm).  Model used to accept up to 0.9 m, and the solver failed."""
    R, d = 0.45, 0.9e-3
    l_max = R * math.sqrt(2 * R * d - d * d) / math.sqrt(R * d - d * d)
    ok = Model().replace(length=0.99 * l_max, run_in=1.0, run_out=0.2)
    assert simulate(ok)["contact_force"].max() > 0
    with pytest.raises(ParameterError, match=rf"valid range \(0.0568925, {l_max:.6g}\) m"):
        Model().replace(length=1.01 * l_max)
