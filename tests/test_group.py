"""Several wheels on one rail (wheelrail.core.group): against one wheel, superposition, the
statics of the flexibility method, the bogie frame's limits, and the refusals.

(a) One wheel is today's model: ``Vehicle(wheels=(0.0,))`` runs the one-wheel kernel, bit
    for bit the default (the hold-out cases of the layout issue were rerun: 54 fast cases
    hash-identical to the commit before the group kernel).
(b) Two round wheels 20 m apart: each is the single round wheel at its own position within
    0.1 % of P once the static start's transient is gone (measured 41 N and 92 N of 117.7 kN
    with the static start, 41 N and 75 N with the steady one: the rail carries the
    neighbour's sleeper-passing vibration 20 m, the cross term's peak is 2.5 % of the load
    point's).  With the 0.9 mm flat on the first wheel the impact reaches the wheel behind
    after the rail's fastest wave could (20 m / 5.17 km/s = 3.9 ms) and moves its force by
    0.86 kN (0.73 % P) 10 ms after the impact.
(c) Statics superpose exactly: at 0.01 m/s the static start's rail displacement under each
    of two wheels 2.6 m apart (four bays: both above a sleeper) is the static deflection of the beam on discrete springs
    under both loads (flexibility method, tests/analytical.py), the neighbour's uplift
    included (-3.0 % of the deflection under a wheel); measured within 3.9e-7 of the
    deflection under a wheel, asserted 1e-5 (the one-wheel quasi-static test's bound).
(d) The bogie frame: with a frame of 1e5 kg and 1e5 kg m2 on a soft secondary suspension the
    frame stands still and the result is the preload's (the suspension tops held) within
    0.05 % of P; with the default frame the trailing wheel's sleeper-passing force differs
    from the preload's by more than that.
(e) Every invalid vehicle is refused before any work, with one line naming it.
"""

import numpy as np
import pytest

import analytical as an
import wheelrail as wr
from wheelrail import Model
from wheelrail.errors import ParameterError
from wheelrail.model.vehicle import Vehicle
from wheelrail.track.fe import TrackModel

P = 117.7e3


def _periodic_at(ds, x):
    """The periodic force [N] of a round wheel's result ``ds`` at the positions ``x`` [m],
    from its last sleeper bay."""
    L = float(ds.attrs["track_sleeper_spacing"])
    xr, F = ds.x.values, ds.contact_force.values
    last = xr > xr[-1] - L
    ph = np.mod(xr[last], L)
    order = np.argsort(ph)
    return np.interp(np.mod(x, L), ph[order], F[last][order], period=L)


def test_one_wheel_vehicle_is_the_one_wheel_model():
    m = Model().replace(run_in=0.5)
    a = wr.simulate(m)
    b = wr.simulate(m.replace(vehicle=Vehicle(wheels=(0.0,))))
    np.testing.assert_array_equal(a.contact_force.values, b.contact_force.values)
    assert a.contact_force.dims == ("time",) and int(b.wheel) == 1


@pytest.mark.parametrize("start", ["static", "steady"])
def test_two_round_wheels_far_apart_are_two_single_wheels(start):
    base = Model().replace(n_bays=80, start=start, kind="none")
    group = wr.simulate(base.replace(vehicle=Vehicle(wheels=(0.0, -20.0))))
    assert group.contact_force.dims == ("time", "wheel")
    np.testing.assert_array_equal(group.wheel_offset.values, [0.0, -20.0])
    single = wr.simulate(base.replace(start="steady"))
    F = group.contact_force.values
    late = slice(len(F) // 2, None)               # the static start's transient is gone
    for k, d in enumerate((0.0, -20.0)):
        err = np.abs(F[late, k] - _periodic_at(single, group.x.values[late] + d)).max()
        assert err < 1e-3 * P, (k, err)


def test_an_impact_reaches_the_wheel_20_m_behind_no_sooner_than_the_fastest_wave():
    base = Model().replace(n_bays=80)
    group = wr.simulate(base.replace(vehicle=Vehicle(wheels=(0.0, -20.0))))
    t, F = group.time.values, group.contact_force.values
    rnd = _periodic_at(wr.simulate(base.replace(kind="none")), group.x.values - 20.0)
    dev = np.abs(F[:, 1] - rnd)
    t_impact = t[np.argmax(F[:, 0])]
    before = dev[t < t_impact].max()              # the neighbour's sleeper passing (75 N)
    t_first = t[np.argmax((dev > before + 2e-4 * P) & (t > t_impact - 2e-3))]
    assert t_first - t_impact > 0.9 * 20.0 / 5170.0, t_first - t_impact  # sqrt(EI / rho I)
    assert dev.max() > 3e-3 * P                   # and then it does: 0.86 kN, 10 ms after


@pytest.mark.filterwarnings("ignore::wheelrail.errors.ImplausibleValueWarning")
def test_statics_of_two_wheels_superpose(isolated_greens_cache):
    track = wr.Track()
    d = -4 * track.sleeper_spacing                 # both wheels above a sleeper, tabulated
    model = Model().replace(speed=0.01, start="static", kind="none", run_in=2e-4,
                            impact_position=2e-4 / track.sleeper_spacing, run_out=1e-4,
                            greens_duration=0.3, n_positions=16,
                            vehicle=Vehicle(wheels=(0.0, d)))
    ds = wr.simulate(model, cache=isolated_greens_cache)
    tm = TrackModel(track)
    L = track.sleeper_spacing
    k_eff = track.pad_stiffness * track.ballast_stiffness / (track.pad_stiffness
                                                             + track.ballast_stiffness)
    x = float(ds.x[0])
    pos = np.array([x, x + d])
    w = np.zeros(2)
    for xl in pos:                                 # both loads, superposed
        w += P * an.discretely_supported_static(track.bending_stiffness, track.shear_stiffness,
                                                k_eff, L, track.n_bays, tm.origin + xl,
                                                tm.origin + pos)
    got = ds.rail_displacement.values[0]
    single = P * an.discretely_supported_static(track.bending_stiffness, track.shear_stiffness,
                                                k_eff, L, track.n_bays, tm.origin + x,
                                                tm.origin + pos)
    assert single[1] < -0.02 * single[0]           # the neighbour lifts the rail
    np.testing.assert_allclose(got, w, rtol=0, atol=1e-5 * w[0])


def test_a_still_bogie_frame_is_the_preload():
    base = Model().replace(n_bays=80, run_in=1.0, start="static")
    wheels = (0.0, -2.56)
    held = wr.simulate(base.replace(vehicle=Vehicle(wheels=wheels))).contact_force.values
    still = wr.simulate(base.replace(vehicle=Vehicle(
        wheels=wheels, frame="bogie", frame_mass=1e5, frame_pitch_inertia=1e5,
        secondary_stiffness=1e4))).contact_force.values
    free = wr.simulate(base.replace(vehicle=Vehicle(wheels=wheels, frame="bogie"))
                       ).contact_force.values
    late = slice(len(held) // 2, None)
    assert np.abs(still - held)[late].max() < 5e-4 * P, np.abs(still - held)[late].max()
    assert np.abs(free - held)[late].max() > 2e-3 * P, np.abs(free - held)[late].max()


@pytest.mark.parametrize("vehicle, match", [
    (dict(wheels=(0.0, -0.5)), "overlap"),
    (dict(wheels=(0.0, 2.0)), "behind"),
    (dict(wheels=(-1.0, -3.0)), "first wheel stands at 0"),
    (dict(wheels=(0.0, -2.5), flat_wheel=3), "flat_wheel = 3"),
    (dict(wheels=(0.0, -2.5, -5.0), frame="bogie"), "even number of wheels"),
    (dict(axles=3), "1, 2 or 4"),
    (dict(axles=4, wheelbase=2.5, bogie_spacing=3.0), "closer than"),
])
def test_invalid_vehicles_are_refused_with_one_line(vehicle, match):
    with pytest.raises(ParameterError, match=match) as exc:
        Vehicle(**vehicle)
    assert "\n" not in str(exc.value)


def test_a_group_too_long_for_the_track_is_refused_before_any_work(no_heavy_work):
    model = Model().replace(vehicle=Vehicle(axles=4))        # 21.56 m on 70 bays
    with pytest.raises(ParameterError, match="Track.n_bays = 70 is too few") as exc:
        wr.simulate(model)
    assert "21.6 m from the moving load" in str(exc.value)
    with pytest.raises(ParameterError, match="Track.n_bays"):
        wr.simulate_direct(model)


def test_a_cars_front_bogie_is_a_lone_bogie_within_a_tenth_of_a_percent():
    """Four wheels on two bogies (the car preset): the front bogie with the flat is the lone
    bogie within 0.1 % of P (the rear bogie, 16.4 m and more behind, reaches it with its
    sleeper-passing vibration only; measured 0.040 % and 0.045 % of P on wheels 1 and 2),
    and the rear bogie feels the impact."""
    base = Model().replace(n_bays=85, start="static", run_in=0.6, run_out=0.3)
    car = wr.simulate(base.replace(vehicle=Vehicle(axles=4, frame="bogie")))
    bogie = wr.simulate(base.replace(vehicle=Vehicle(axles=2, frame="bogie")))
    assert car.contact_force.shape[1] == 4
    np.testing.assert_array_equal(car.wheel_offset.values, [0.0, -2.56, -19.0, -21.56])
    F, Fb = car.contact_force.values, bogie.contact_force.values
    late = slice(len(F) // 3, None)
    err = np.abs(F[late, :2] - Fb[late]).max(axis=0)
    assert np.all(err < 1e-3 * P), err
    assert F[:, 0].max() > 1.6 * P and F[:, 1:].max() < 1.2 * P
