"""The direct solver for a vehicle of several wheels (core/direct_group.py), checked against
the one-wheel direct solver, the statics of the finite-element track and the fast group
solver.

All runs start from static equilibrium with a short run-in (0.3 m before the impact, 0.3 m
after it) at the default 50 km/h.  Measured on the day these tests were written, relative to
each wheel's own peak in the fast result (two wheels 2.56 m apart, the default rounded flat
0.9 mm deep, run-in 0.3 m; remeasured after the cross terms moved to the main table):

================  =====  ========  =======  ===========  =======
frame, flat        wheel  peak      RMS      max |diff|   minimum
================  =====  ========  =======  ===========  =======
preload, wheel 1   1      -0.022 %  0.022 %  0.111 %      0.001 %
preload, wheel 1   2      +0.003 %  0.030 %  0.114 %      0.027 %
bogie, wheel 1     1      -0.022 %  0.022 %  0.111 %      0.002 %
bogie, wheel 1     2      +0.002 %  0.030 %  0.113 %      0.028 %
preload, wheel 2   1      +0.066 %  0.032 %  0.123 %      0.020 %
preload, wheel 2   2      -0.038 %  0.022 %  0.105 %      0.012 %
bogie, wheel 2     1      +0.067 %  0.032 %  0.124 %      0.018 %
bogie, wheel 2     2      -0.038 %  0.022 %  0.105 %      0.012 %
================  =====  ========  =======  ===========  =======

(one wheel with the same run-in: -0.025 %, 0.015 %, 0.101 %, 0.004 %).
"""

import math

import numpy as np
import pytest

import wheelrail
from wheelrail import Flat, FlatKind, Model, Track
from wheelrail.assembly.assemble import assemble_direct
from wheelrail.assembly.direct_group import assemble_direct_group
from wheelrail.core.contact_models import contact_force, contact_geometry
from wheelrail.core.direct import run_direct
from wheelrail.core.direct_group import SWEEP_TOLERANCE, coupling_ratio, solve_coupled
from wheelrail.core.stepping import STATUS_OK
from wheelrail.model.vehicle import Vehicle
from wheelrail.solvers.direct import simulate_direct
from wheelrail.solvers.verification import IMPACT_WINDOW_BEFORE, compare, verify
from wheelrail.track.fe import TrackModel

BOGIE = 2.56                       # m, the wheelbase of the Manchester bogie
PEAK_TOL_PCT = 0.1                 # peak force: 0.067 % at worst (table above)
RMS_TOL_PCT = 0.06                 # RMS over the impact window: 0.032 %
MAX_DIFF_TOL_PCT = 0.3             # largest difference over the impact window: 0.124 %
MIN_TOL_PCT = 0.06                 # minimum force: 0.028 %

NAMES = ("contact_force", "wheel_displacement", "rail_displacement")
CASES = [(frame, fw) for frame in ("preload", "bogie") for fw in (1, 2)]


def _base(**over):
    return Model().replace(**{"start": "static", "run_in": 0.3, "run_out": 0.3, **over})


def _group(frame="preload", flat_wheel=1, wheels=(0.0, -BOGIE), **over):
    return _base(vehicle=Vehicle(wheels=wheels, frame=frame, flat_wheel=flat_wheel), **over)


class _Pairs(dict):
    """Fast and direct results of a two-wheel case, computed when first asked for."""

    def __missing__(self, case):
        self[case] = (wheelrail.simulate(_group(*case)), simulate_direct(_group(*case)))
        return self[case]


@pytest.fixture(scope="module")
def pairs():
    """The two-wheel cases' results, each computed once for the module."""
    return _Pairs()


#: both frames and both flat wheels run by default; the other two combinations, the same
#: code, are marked slow
_DEFAULT = {("preload", 1), ("bogie", 2)}


# ---------------------------------------------------------------- fast against direct
@pytest.mark.parametrize("frame, flat_wheel", [
    pytest.param(f, w, marks=() if (f, w) in _DEFAULT else pytest.mark.slow)
    for f, w in CASES], ids=[f"{f}-flat{w}" for f, w in CASES])
def test_fast_group_agrees_with_direct_group_per_wheel(pairs, frame, flat_wheel):
    fast, direct = pairs[frame, flat_wheel]
    assert fast["contact_force"].dims == direct["contact_force"].dims == ("time", "wheel")
    Ff, Fd = fast["contact_force"].values, direct["contact_force"].values
    w = fast["x"].values >= fast.attrs["x_impact"] - IMPACT_WINDOW_BEFORE
    for k in range(2):
        peak = Ff[:, k].max()
        d = Ff[w, k] - Fd[w, k]
        assert abs(peak - Fd[:, k].max()) <= PEAK_TOL_PCT / 100 * peak, k
        assert np.sqrt(np.mean(d ** 2)) <= RMS_TOL_PCT / 100 * peak, k
        assert np.abs(d).max() <= MAX_DIFF_TOL_PCT / 100 * peak, k
        assert abs(Ff[:, k].min() - Fd[:, k].min()) <= MIN_TOL_PCT / 100 * peak, k
    # the flat hit where the vehicle says: the flat wheel's peak is the impact's, the round
    # wheel's far below it
    main = flat_wheel - 1
    assert Fd[:, main].max() > 1.5 * Model().wheel.preload
    assert Fd[:, 1 - main].max() < 0.7 * Fd[:, main].max()


def test_the_other_wheel_changes_each_force_alike_in_both_solvers():
    """The interaction itself (group minus one wheel) is the same in both solvers: the
    round wheel 2.56 m behind the flat feels the impact through the rail by up to 12.6 kN
    (9.5 % of its peak), the flat wheel the round one by 4.8 kN, and fast and direct agree on
    that over the impact window within 3.5e-4 of the flat wheel's peak and 5.6e-4 of the
    round wheel's (70 and 74 N; about half of what the two solvers differ by with one
    wheel, 1.1e-3 of its peak)."""
    group = _group()
    one = _base()
    behind = _base(flat=Flat(kind=FlatKind.NONE), run_in=0.3 + BOGIE)   # wheel 2's path
    effect = {}
    for name, sim in (("fast", wheelrail.simulate), ("direct", simulate_direct)):
        g = sim(group)
        n = g.sizes["time"]
        F = g["contact_force"].values
        effect[name] = np.stack([F[:, 0] - sim(one)["contact_force"].values,
                                 F[:, 1] - sim(behind)["contact_force"].values[:n]], axis=1)
        x, x_impact = g["x"].values, g.attrs["x_impact"]
        peak = F.max(axis=0)
    w = x >= x_impact - IMPACT_WINDOW_BEFORE
    assert np.abs(effect["direct"][w, 1]).max() > 0.05 * peak[1]      # it is there
    diff = np.abs(effect["fast"][w] - effect["direct"][w]).max(axis=0)
    assert np.all(diff <= np.array([8e-4, 1.2e-3]) * peak)


# ---------------------------------------------------------------- the direct group itself
def test_far_apart_wheels_are_single_wheels_until_the_other_is_heard():
    """Two wheels 20 m apart: each runs exactly as one wheel alone until the first wave from
    the other wheel's start can reach it, d / sqrt(EI / rho I) = 3.9 ms (measured 2.3e-13 of
    the peak before; the first difference above 1e-9 of the peak at 5.1 ms)."""
    D = 20.0
    track = Track(n_bays=110)
    g = simulate_direct(_group(wheels=(0.0, -D), track=track))
    one = simulate_direct(_base(track=track))
    # the round wheel alone on wheel 2's path (the one-wheel kernel at x - D)
    behind = assemble_direct(_base(track=track, flat=Flat(kind=FlatKind.NONE)),
                             x=g["x"].values - D)
    assert run_direct(0, len(behind.x), *behind.kernel_args()) == (STATUS_OK, len(behind.x))
    alone = [{name: one[name].values for name in NAMES},
             dict(zip(NAMES, (behind.out.force[:, 0], behind.out.xi_wheel[:, 0],
                              behind.out.xi_rail[:, 0])))]
    t = g["time"].values
    heard = D / math.sqrt(track.bending_stiffness / track.rotary_inertia)
    before = t < heard
    for k in range(2):
        F, F1 = g["contact_force"].values[:, k], alone[k]["contact_force"]
        d = np.abs(F - F1)
        assert d[before].max() <= 1e-11 * F1.max(), k
        assert t[np.argmax(d > 1e-9 * F1.max())] >= heard, k
        for name in NAMES[1:]:
            a, b = g[name].values[:, k], alone[k][name]
            assert np.abs(a - b)[before].max() <= 1e-12 * np.abs(b).max(), (k, name)


@pytest.mark.parametrize("frame", ["preload", "bogie"])
def test_static_start_superposes_both_preloads(frame):
    """Step 0: the rail under each wheel deflects by the sum of both static deflections
    (the flexibility method on the finite-element track), the forces are P, the vehicle
    at rest (the bogie frame's static deviation is zero when both forces are P)."""
    m = _group(frame, run_out=0.05)
    ds = simulate_direct(m)
    tm = TrackModel(m.track)
    P = m.wheel.preload
    x = ds["x"].values[0] + np.array(m.vehicle.relative_offsets) + tm.origin
    for i in range(2):
        j = 1 - i
        expect = P * (tm.static_deflection(x[i]) + tm.static_deflection(x[j], x[i]))
        assert ds["rail_displacement"].values[0, i] == pytest.approx(expect, rel=1e-9)
        assert ds["contact_force"].values[0, i] == pytest.approx(P, rel=1e-9)
    # the neighbour is felt: 2.56 m away it lifts the rail by 3.1 % of a wheel's own
    # deflection (the beam on its foundation; measured -0.0314)
    assert tm.static_deflection(x[1], x[0]) < -0.02 * tm.static_deflection(x[0])


def test_steady_start_rolls_the_round_group():
    """The steady start of the direct solver rolls the round vehicle before the take-over:
    the same forces as a static start 2 m before the impact (measured 0.005 % of the peak
    at worst with the bogie, 0.020 % with the preload); the main wheel's spring forces sum
    to its force over the rolling too; and the fast solver's steady start of the group
    agrees per wheel (peak -0.047 % and -0.007 %, RMS 0.022 % and 0.029 %)."""
    m = _group("bogie").replace(start="steady")
    steady = simulate_direct(m, spring_forces=True)
    static = simulate_direct(m.replace(start="static", run_in=2.0))
    assert steady.attrs["start"] == "steady"
    n = steady.sizes["time"]
    np.testing.assert_allclose(steady["x"].values, static["x"].values[-n:], atol=1e-9)
    F, Fs = steady["contact_force"].values, static["contact_force"].values[-n:]
    assert np.all(np.abs(F - Fs).max(axis=0) <= 5e-4 * F.max(axis=0))
    np.testing.assert_allclose(steady["spring_force"].sum("x_prime").values, F[:, 0],
                               rtol=1e-9, atol=1e-6)
    # and the fast solver's steady start of the group (its periodic steady state)
    fast = compare(wheelrail.simulate(m), steady)
    assert fast["worst_wheel"] in (1, 2)
    for w in fast["per_wheel"]:
        assert abs(w["max_force_diff_pct"]) <= PEAK_TOL_PCT, w["wheel"]
        assert w["rms_diff_pct"] <= RMS_TOL_PCT, w["wheel"]


def test_gauss_seidel_solves_strongly_coupled_contacts():
    """The sweeps converge for any symmetric positive definite compliance matrix, here
    with cross terms up to 0.9 of the diagonal (rho = 0.9; a run's are below 1e-10), to
    the solution of the coupled equations F_i = f_i(dh_i - sum_j C_ij F_j)."""
    asm = assemble_direct_group(_group())
    c0 = 1e-9                                    # m/N, of the order of a step's compliance
    for a in (0.0, 0.5, 0.9):
        Cm = np.array([[c0, a * c0], [a * c0, 1.3 * c0]])
        assert coupling_ratio(Cm) == pytest.approx(a)
        for i in range(2):
            contact_geometry(asm.contact, asm.wss[i], 0.3, 0.1, math.inf, asm.profiles[i],
                             asm.roughnesses[i])
        dh = np.array([2.5e-4, 1.8e-4]) + asm.group.static_approach
        F, dl = np.full(2, 1e5), np.zeros(2)
        nc = np.zeros(2, dtype=np.int64)
        status, wheel, sweeps = solve_coupled(asm.contact, asm.wss, dh, Cm, F, dl, nc)
        assert status == STATUS_OK and wheel == -1
        assert sweeps <= {0.0: 2, 0.5: 20, 0.9: 35}[a]      # measured 2, 14, 25
        np.testing.assert_allclose(dl, dh - Cm @ F, rtol=0, atol=1e-15)
        for i in range(2):
            f = contact_force(asm.contact, asm.wss[i], dl[i])[0]
            assert f == pytest.approx(F[i], abs=10 * SWEEP_TOLERANCE)
    # a default step's compliance: track cross terms 2.56 m apart vanish in one Newmark
    # step, the bogie's are 1e-11 of the diagonal: two sweeps per step
    asm = assemble_direct_group(_group("bogie"))
    K = asm.vehicle.K_eff_inv
    assert abs(K[1, 3]) / K[1, 1] < 1e-10


# ---------------------------------------------------------------- verify and the layout
def test_verify_compares_every_wheel(pairs):
    m = _group("bogie", 2)
    r = verify(m)
    assert [w["wheel"] for w in r["per_wheel"]] == [1, 2]
    assert [w["wheel_offset"] for w in r["per_wheel"]] == [0.0, -BOGIE]
    worst = max(r["per_wheel"], key=lambda w: abs(w["max_force_diff_pct"]))
    assert r["worst_wheel"] == worst["wheel"]
    assert r["max_force_diff_pct"] == worst["max_force_diff_pct"]
    for w in r["per_wheel"]:
        assert abs(w["max_force_diff_pct"]) <= PEAK_TOL_PCT
    # the same numbers as the per-wheel check of the fixture's runs
    fast, direct = pairs["bogie", 2]
    again = compare(fast, direct)
    assert again["per_wheel"][1]["max_force_fast_kN"] == pytest.approx(
        r["per_wheel"][1]["max_force_fast_kN"], rel=1e-12)


def test_direct_group_dataset_matches_fast_group_layout(pairs):
    fast, direct = pairs["preload", 1]
    assert direct.attrs["solver"] == "direct"
    assert set(direct.data_vars) == set(fast.data_vars)
    assert set(direct.coords) == set(fast.coords)
    for name in direct.data_vars:
        assert direct[name].dims == fast[name].dims
        assert direct[name].attrs["units"] == fast[name].attrs["units"]
    np.testing.assert_array_equal(direct["wheel_offset"].values, [0.0, -BOGIE])
    assert direct.attrs["flat_wheel"] == 1
    assert len(direct.attrs["static_wheel_positions"]) == 2
