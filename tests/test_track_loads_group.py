"""Loads on the track under a vehicle of several wheels (fast solver): every wheel's
contribution, each at its own positions, summed at the fixed points.

(a) Two wheels 30 bays (19.5 m) apart, the flat on either: the loads at the points near the
    flat are the single flat wheel's, those near the round wheel the single round wheel's
    (before the impact's wave reaches it); the neighbour 19.5 m away is beyond the tables'
    reach, and what is left is the difference of the contact forces that the rail carries
    20 m (tests/test_group.py).  A wheel read at the wrong position would double the loads
    near one wheel and leave none near the other.
(b) Statics superpose: at 0.01 m/s the static start's loads at step 0 are the flexibility
    method's static loads (tests/analytical.py) of both wheels of a bogie 2.6 m apart,
    the neighbour's uplift included, and so are the ``static_*`` values (the vehicle
    standing with the main wheel above each point).
(c) The sleepers between the two wheels of a bogie (bogie frame, steady start, round
    wheels at 20 km/h) carry both wheels' loads: every pad force is the static solution of
    the track under both contact forces, at each wheel's position, within the one-wheel
    quasi-static bound, while leaving out either wheel would err by 8 times that or more.
(d) The steady start of a bogie with the flat (the influence lines of each wheel's column
    of the steady state, every wheel's deviation over the stepped span) gives the static
    start's loads after the run-in, at sleepers that both wheels pass.
"""

import numpy as np
import pytest
import scipy.linalg

import analytical as an
import wheelrail as wr
from wheelrail import Model, Track
from wheelrail.errors import ParameterError
from wheelrail.model.vehicle import Vehicle
from wheelrail.track.fe import TrackModel
from wheelrail.track.loads import TrackLoads

L = Track().sleeper_spacing
P = Model().wheel.preload
SLEEPER_Q = ("pad_force", "ballast_force", "sleeper_displacement")
RAIL_Q = ("bending_moment", "shear_force")


# ---------------------------------------------------------------- (a) far apart
#: the loads at the points near each wheel against the single wheel's, of the peak of each
#: quantity; measured for both flat wheels, near the flat and near the round wheel: pad
#: force 8.4e-5 to 2.8e-4, ballast force 6.7e-5 to 2.3e-4, sleeper displacement 6.8e-5 to
#: 1.8e-4, moment 9.9e-5 to 3.0e-4, shear 1.8e-4 to 4.2e-4 (the contact forces differ by
#: 41-75 N of 117.7 kN, tests/test_group.py; near the round wheel 2.5e-3 to 6.4e-3 once the
#: impact has reached it, which is the physics of the rail, not of the loads)
FAR_APART = dict(pad_force=5e-4, ballast_force=4e-4, sleeper_displacement=3.5e-4,
                 bending_moment=6e-4, shear_force=8e-4)


@pytest.fixture(scope="module")
def far_apart():
    """A flat wheel and a round one 30 bays apart (either the flat one), the points near
    both; the single flat and round wheels.  Coarse (40 us, 20 ms, 24 positions): 6 s."""
    base = Model().replace(n_bays=80, n_positions=24, greens_duration=0.02, time_step=4e-5)
    s0, r0 = np.arange(-1, 3) * L, np.arange(-2, 5) * L / 2
    single = wr.simulate(base, track_loads=True)
    round_ = wr.simulate(base.replace(kind="none"), track_loads=True)
    out = {}
    for flat_wheel, rel in ((1, -30 * L), (2, 30 * L)):
        spec = TrackLoads(sleepers=tuple(s0) + tuple(s0 + rel),
                          rail_points=tuple(r0) + tuple(r0 + rel))
        veh = Vehicle(wheels=(0.0, -30 * L), flat_wheel=flat_wheel)
        out[flat_wheel] = wr.simulate(base.replace(vehicle=veh), track_loads=spec)
    return single, round_, out


@pytest.mark.parametrize("flat_wheel", [1, 2])
def test_two_wheels_far_apart_load_the_track_as_two_single_wheels(far_apart, flat_wheel):
    single, round_, groups = far_apart
    g = groups[flat_wheel]
    assert g.contact_force.dims == ("time", "wheel")
    t = g.time.values
    main = g.contact_force.values[:, flat_wheel - 1]
    # before the impact could reach the round wheel (19.5 m / 5.17 km/s = 3.8 ms)
    quiet = t < t[np.argmax(main)] - 0.01
    for q in SLEEPER_Q + RAIL_Q:
        n = 4 if q in SLEEPER_Q else 7
        a, b = single[q].values, round_[q].values
        near_flat = np.abs(g[q].values[:, :n] - a).max() / np.abs(a).max()
        near_round = np.abs(g[q].values[quiet, n:] - b[quiet]).max() / np.abs(b).max()
        assert max(near_flat, near_round) < FAR_APART[q], (q, near_flat, near_round)
        # the impact near the flat (1.2-2.0 times the round wheel's peak), none near the other
        assert np.abs(g[q].values[:, :n]).max() > 1.2 * np.abs(g[q].values[:, n:]).max(), q


# ---------------------------------------------------------------- (b) statics
def _k_eff(t):
    return t.pad_stiffness * t.ballast_stiffness / (t.pad_stiffness + t.ballast_stiffness)


def _flexibility(t, x_loads, x_read):
    """Spring reactions (n_bays + 1) and moments at ``x_read`` [per N] of unit loads at
    ``x_loads`` (track positions, x = 0 at a sleeper), superposed (flexibility method)."""
    origin = (t.n_bays // 2) * t.sleeper_spacing
    R, M = 0.0, 0.0
    for x in x_loads:
        r, m = an.discretely_supported_static_loads(t.bending_stiffness, t.shear_stiffness,
                                                    _k_eff(t), t.sleeper_spacing, t.n_bays,
                                                    origin + x, origin + np.asarray(x_read))
        R, M = R + r, M + m
    return R, M


#: the static start's loads at step 0 against the flexibility method, of the largest
#: static value of each quantity: measured 5.0e-4 (pad force), 5.0e-5 (ballast force),
#: 1.1e-5 (sleeper displacement), 2.6e-3 (bending moment): what the point tables' 40 ms
#: leave out of the static influence line (4.4e-4 of the peak for the pad force under the
#: load, up to 1.8e-3 for the bending moment, at every distance within the reach); the
#: neighbour's share is 1.03 (pad) and 1.01 (moment) of the largest value
STATIC = dict(pad_force=1e-3, ballast_force=1.5e-4, sleeper_displacement=5e-5,
              bending_moment=4e-3)


@pytest.mark.filterwarnings("ignore::wheelrail.errors.ImplausibleValueWarning")
def test_statics_of_a_bogie_superpose():
    t = Track()
    d = -4 * L                                    # both wheels above a sleeper (a node)
    sleepers = tuple(np.arange(-6, 3) * L)
    rails = tuple(np.arange(-8, 5) * L / 2)
    model = Model().replace(speed=0.01, start="static", kind="none", run_in=2e-4,
                            impact_position=2e-4 / L, run_out=1e-4,
                            vehicle=Vehicle(wheels=(0.0, d)))
    ds = wr.simulate(model, track_loads=TrackLoads(sleepers=sleepers, rail_points=rails))
    x0 = float(ds.x[0])
    R, M = _flexibility(t, [x0, x0 + d], rails)
    j = t.n_bays // 2 + np.rint(np.array(sleepers) / L).astype(int)
    want = dict(pad_force=P * R[j], ballast_force=P * R[j],
                sleeper_displacement=P * R[j] / t.ballast_stiffness, bending_moment=P * M)
    R1, M1 = _flexibility(t, [x0], rails)
    alone = dict(pad_force=P * R1[j], bending_moment=P * M1)
    for q, w in want.items():
        got = ds[q].values[0]
        err = np.abs(got - w).max() / np.abs(w).max()
        assert err < STATIC[q], (q, err)
        if q in alone:                            # the neighbour's share is seen
            assert np.abs(alone[q] - w).max() > 10 * STATIC[q] * np.abs(w).max(), q
    # static_*: the vehicle standing with the main wheel above each point
    for q, pts in (("pad_force", sleepers), ("bending_moment", rails)):
        ref = []
        for p in pts:
            Rp, Mp = _flexibility(t, [p, p + d], [p])
            ref.append(Rp[t.n_bays // 2 + int(round(p / L))] if q == "pad_force" else Mp[0])
        ref = P * np.array(ref)
        assert np.allclose(ds[f"static_{q}"].values, ref, rtol=1e-7, atol=1e-9 * P), q


# ---------------------------------------------------------------- (c) a bogie
#: the pad forces at the sleepers between the wheels against the static solution under both
#: contact forces, of P: measured 1.64e-3 with the steady start (1.64e-3 with the static
#: one, and with the preload frame; one wheel 1.08e-3, tests/test_track_loads.py: each
#: wheel's inertia at 20 km/h adds its share); either wheel left out: 0.44 P and 0.48 P
QUASI_STATIC = 2.5e-3


def test_the_sleepers_between_a_bogies_wheels_carry_both():
    d = -2.56
    model = Model().replace(speed=20 / 3.6, kind="none", vehicle=Vehicle.from_dict(
        {"preset": "bogie"}))
    sleepers = tuple(np.arange(-3, 1) * L)        # between the wheels over the whole run
    ds = wr.simulate(model, track_loads=TrackLoads(sleepers=sleepers, rail_points=(0.0,)))
    assert ds.attrs["start"] == "steady"
    x, F = ds.x.values, ds.contact_force.values
    sel = np.arange(0, len(x), 211)
    tm = TrackModel(model.track)
    cb = scipy.linalg.cholesky_banded(tm.banded(tm.K, tm.bandwidth))
    D = tm.readout("pad_force", tm.origin + np.array(sleepers))[0]
    parts = []
    for j, o in enumerate((0.0, d)):
        u = scipy.linalg.cho_solve_banded((cb, False),
                                          tm.load_vector(tm.origin + x[sel] + o) * F[sel, j])
        parts.append((D @ u).T)
    pads = ds.pad_force.values[sel]
    err = np.abs(pads - parts[0] - parts[1]).max()
    assert err < QUASI_STATIC * P, err
    for j in (0, 1):                               # either wheel alone would err
        assert np.abs(pads - parts[j]).max() > 8 * QUASI_STATIC * P, j


#: steady against static start after the run-in, of the peak of each quantity: measured
#: 2.2e-5 (shear) to 4.4e-5 (sleeper displacement); the peaks 1.1e-5 to 2.2e-5 apart
STEADY_STATIC = 2e-4


def test_steady_start_of_a_bogie_gives_the_static_starts_loads():
    m = Model().replace(vehicle=Vehicle.from_dict({"preset": "bogie"}))
    spec = TrackLoads(sleepers=tuple(np.arange(-5, 3) * L))      # the trailing wheel's too
    a = wr.simulate(m, track_loads=spec)
    b = wr.simulate(m.replace(start="static"), track_loads=spec)
    assert a.attrs["start"] == "steady" and 0 < a.attrs["stepped_steps"] < len(a.x) // 2
    late = a.x.values > -0.3
    for q in SLEEPER_Q + RAIL_Q:
        d = np.abs(a[q].values[late] - b[q].values[late]).max()
        assert d < STEADY_STATIC * np.abs(b[q].values).max(), q


def test_a_point_out_of_every_wheels_reach_is_refused_before_any_work(monkeypatch):
    from conftest import refuse_heavy_work

    refuse_heavy_work(monkeypatch)
    m = Model().replace(n_bays=80, vehicle=Vehicle(wheels=(0.0, -30 * L)))
    # 8.53 m behind the wheel with the flat's run, 8.67 m ahead of the other's
    with pytest.raises(ParameterError, match="the point at -10.4 m is 8.53 m from the run "
                       r"\(the wheel with the main flat goes from -1.87 to 0.43 m, the "
                       r"others at -19.5 m from it\); .* of a wheel"):
        wr.simulate(m, track_loads=TrackLoads(sleepers=(-16 * L,)), cache=False)
