"""The cross terms of the moving Green's functions (wheelrail.track.coupling): the rail at one
wheel under the load of another, read from the tables' offset axis, against independent
solutions, and how they converge with the tables' duration and the track's length.

(a) Quasi-static, the paper's track at 0.01 m/s (in tests/test_moving_load.py, on the table
    of its load-point test): the moving-load compliance 1.3 m ahead of and 2.5 m behind the
    load (where the neighbour lifts the rail: -3.3 % of the load point's deflection) is the
    static deflection of the beam on discrete springs from the flexibility method
    (tests/analytical.py), with the load at a sleeper, a quarter and the middle of the bay.
    Measured within 2.5e-6 of the load point's compliance (at +-1.3 and +-2.5 m); asserted
    2e-5.
(b) Dynamic, the closely supported track of tests/test_moving_load.py: the deflection at
    +-0.5, +-1 and +-2 m ahead of and behind a load moving at 0.1 to 0.7 of the critical
    speed against the closed form on the infinite beam at those distances.  The damping
    makes it asymmetric (at 0.7 v_cr: 0.19 of the load point's 2 m behind, -0.20 2 m ahead);
    measured within 7.4e-4 of the load point's deflection; asserted 1.5e-3.
(c) Convergence on the paper's track, the cross terms at -+2.5 m (-0.0325 to -0.0344 of the
    load point's compliance over 120 ms of a 110-bay track, at 10 to 200 km/h): within 1 %
    of the load point's compliance after 6.1-7.1 ms and 0.3 % after 11-32 ms (cut_time);
    from 20 ms on within 8.4e-4 of the 120-ms value (at 150 km/h: 5.1e-4 at 20 ms, 1.2e-4
    at 40 ms, the default greens_duration; after it the sum wanders by up to 7.6e-4, as the
    load point's own term does), and the paper's 70 bays change the 40-ms value by 2.6e-4.
    Run here at 63 and 150 km/h; asserted: 3e-3 at 20 ms, 1.5e-3 at 40 and 80 ms, 1e-3 for
    the track length, the cuts below 10 and 40 ms.
"""

import numpy as np
import pytest

import analytical as an
from test_moving_load import DURATION, EI, FRACTIONS, K_F, KGA, RHOI, _close_track, _critical_speed
from wheelrail import Track
from wheelrail.errors import ParameterError
from wheelrail.track.coupling import (cumulative_compliance, cut_time, moving_load_compliance,
                                      pair_offsets)
from wheelrail.track.greens import moving_greens


def test_pair_offsets_of_a_bogie_and_a_car():
    offsets, pair = pair_offsets([0.0, -2.5])
    np.testing.assert_array_equal(offsets, [0.0, -2.5, 2.5])
    # the rail at the leading wheel is 2.5 m ahead of the trailing wheel's load, and back
    assert offsets[pair[0, 1]] == 2.5 and offsets[pair[1, 0]] == -2.5
    assert pair[0, 0] == pair[1, 1] == 0
    car = [0.0, -2.5, -17.5, -20.0]                     # two bogies, 17.5 m between centres
    offsets, pair = pair_offsets(car)
    assert offsets[0] == 0.0 and len(offsets) == 1 + 2 * 4      # +-2.5, 15, 17.5, 20
    for i, xi in enumerate(car):
        for j, xj in enumerate(car):
            assert offsets[pair[i, j]] == xi - xj
    with pytest.raises(ParameterError, match="two wheels at the same place"):
        pair_offsets([0.0, -2.5, -2.5])
    with pytest.raises(ParameterError, match="at least one finite offset"):
        pair_offsets([0.0, float("nan")])


def test_cross_terms_on_a_closely_supported_track_match_the_closed_form(isolated_greens_cache):
    offs = [0.0, -2.0, -1.0, -0.5, 0.5, 1.0, 2.0]
    track, m, c = _close_track(0.2, 4, 0.7 * 600 + max(offs) / DURATION)
    v_cr = _critical_speed(m)
    speeds = [f * v_cr for f in FRACTIONS]
    tables = moving_greens(track, speeds, 5e-5, DURATION, 8, cache=isolated_greens_cache,
                           offsets=offs)
    for v, mg in zip(speeds, tables):
        w0 = an.moving_load_deflection(EI, KGA, m, RHOI, K_F, c, v, 0.0)
        fe = np.array([np.mean([moving_load_compliance(mg, x, o) for x in mg.x0])
                       for o in range(len(offs))])
        ref = np.array([an.moving_load_deflection(EI, KGA, m, RHOI, K_F, c, v, d) for d in offs])
        np.testing.assert_allclose(fe / w0, ref / w0, rtol=0, atol=1.5e-3)
    # at 0.5 v_cr the deflection 1 m behind exceeds that 1 m ahead by far more than the tolerance
    behind, ahead = ref[offs.index(-1.0)] / w0, ref[offs.index(1.0)] / w0
    assert behind - ahead > 0.3


def test_closed_form_ahead_and_behind_is_the_fourier_integral():
    import scipy.integrate
    m = 60.0 + 1.0 / 0.2
    c = 0.3 * 2 * np.sqrt(K_F * m)
    v = 0.5 * _critical_speed(m)
    a = EI - RHOI * v * v

    def f(q):
        return (a * q * q + KGA) / (KGA * a * q ** 4 + (K_F - 1j * c * v * q - m * v * v * q * q)
                                    * (a * q * q + KGA))
    # f(-q) = conj f(q): w(xi) = (1/pi) int_0^inf (Re f cos(q xi) - Im f sin(q xi)) dq, by
    # quadrature for Fourier integrals (QUADPACK's QAWF)
    for xi in (-2.0, -1.0, 1.0, 2.0):
        re = scipy.integrate.quad(lambda q: f(q).real, 0, np.inf, weight="cos", wvar=abs(xi))[0]
        im = scipy.integrate.quad(lambda q: f(q).imag, 0, np.inf, weight="sin", wvar=abs(xi))[0]
        num = (re - np.sign(xi) * im) / np.pi
        w = an.moving_load_deflection(EI, KGA, m, RHOI, K_F, c, v, xi)
        assert w == pytest.approx(num, rel=1e-6)


@pytest.mark.parametrize("kmh", [63, 150])
def test_cross_terms_converge_with_duration_and_track_length(isolated_greens_cache, kmh):
    offs = [0.0, -2.5, 2.5]
    v = kmh / 3.6
    long = moving_greens(Track(n_bays=110), [v], 2e-5, 0.12, 16, cache=isolated_greens_cache,
                         offsets=offs)[0]
    short = moving_greens(Track(), [v], 2e-5, 0.04, 16, cache=isolated_greens_cache,
                          offsets=offs)[0]
    w0 = np.mean([moving_load_compliance(long, x, 0) for x in long.x0])
    for o in (1, 2):
        c = np.mean([cumulative_compliance(long, x, o) for x in long.x0], axis=0) / w0
        at = {T: c[int(round(T / long.dt))] for T in (0.02, 0.04, 0.08)}
        final = c[-1]
        assert abs(at[0.02] - final) < 3e-3
        assert abs(at[0.04] - final) < 1.5e-3 and abs(at[0.08] - final) < 1.5e-3
        # the paper's 70 bays and the default 40 ms against 110 bays over the same time
        w70 = np.mean([moving_load_compliance(short, x, o) for x in short.x0]) / w0
        assert abs(w70 - at[0.04]) < 1e-3
    cuts = {rtol: max(cut_time(long, o, rtol) for o in (1, 2)) for rtol in (1e-2, 3e-3)}
    # more than the near field, less than the default duration
    assert 0.002 < cuts[1e-2] <= 0.010 and cuts[3e-3] < 0.04 and cuts[1e-2] < cuts[3e-3]


def test_an_offset_beyond_the_track_is_refused_with_the_bays_it_needs(isolated_greens_cache,
                                                                      monkeypatch):
    """A car's 20 m between wheels does not fit the paper's 70 bays: refused before the
    track model is built, with the number of bays that does; that number is enough."""
    from wheelrail.track import greens

    monkeypatch.setattr(greens, "TrackModel", lambda *a, **k: pytest.fail("track model built"))
    with pytest.raises(ParameterError, match=r"the point observed 20 m from the moving load "
                                             r"reaches 20 \+ speed \* greens_duration = 21.7 m"
                                             r".*use at least (\d+) bays") as exc:
        moving_greens(Track(), [150 / 3.6], 2e-5, 0.04, 16, cache=isolated_greens_cache,
                      offsets=[0.0, -20.0])
    need = int(__import__("re").search(r"at least (\d+) bays", str(exc.value)).group(1))
    from wheelrail.track.ends import check_reach
    check_reach(Track(n_bays=need), 150 / 3.6, 0.04, 20.0)
    with pytest.raises(ParameterError):
        check_reach(Track(n_bays=need - 1), 150 / 3.6, 0.04, 20.0)


def test_a_neighbour_does_not_feel_this_step_s_force(isolated_greens_cache):
    """Causality: the fastest wave of the Rayleigh-Timoshenko rail travels at
    sqrt(EI / rho I) = 5.17 km/s, so at |d| it cannot arrive before |d| / 5.17 km/s (0.24 ms
    at 1.25 m, 0.48 ms at 2.5 m: 12 and 24 steps).  Before then the cross term is below
    6.7e-4 of its peak (the FE and Newmark's dispersion; asserted 2e-3), and in the first two
    samples, the weights of the current force in the convolution, zero to round-off
    (2.5e-14 of the load point's peak at 1.25 m, 2e-27 at 2.5 m).  So the contact forces of
    several wheels are coupled through their histories only, and each wheel's contact can be
    solved on its own in each step.  The response peaks with the shear wave,
    |d| / sqrt(kGA / m') (2.04 km/s): measured at 0.91-0.98 of that time; asserted within
    15 %."""
    track = Track()
    c_fast = np.sqrt(track.bending_stiffness / track.rotary_inertia)
    c_shear = np.sqrt(track.shear_stiffness / track.mass_per_length)
    offs = [0.0, -2.5, 2.5, -1.25, 1.25]
    mg = moving_greens(track, [150 / 3.6], 2e-5, 0.01, 16, cache=isolated_greens_cache,
                       offsets=offs)[0]
    own = np.abs(mg.g_near[0]).max()
    for o, d in enumerate(offs[1:], start=1):
        a = np.abs(mg.g_near[o]).max(axis=0)
        first = a[:2].max() / own
        assert first < (1e-20 if abs(d) == 2.5 else 1e-12), (d, first)
        before = a[:int(abs(d) / c_fast / mg.dt)].max() / a.max()
        assert before < 2e-3, (d, before)
        peak = a.argmax() * mg.dt
        assert peak == pytest.approx(abs(d) / c_shear, rel=0.15), (d, peak)
