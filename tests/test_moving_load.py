"""A constant load moving on the track: the time integral of the moving Green's functions
against independent solutions.

A constant force F moving at speed v gives, once its start has died out, the rail deflection
under it (the fast solver's convolution of F with the moving Green's function)

    w(x) = F [ int_0^T g_R,v^(x - v t)(t) dt + c_int(x) ],

the impulses of all the earlier positions x - v t read at the load's present position x,
with the element-interior compliance c_int that the solver adds at the contact point.  It is
evaluated here as the solver reads the tables: the near-field table for the first
NEAR_DURATION, the coarse one after, linear interpolation over the excitation position.

(a) Quasi-static: at 0.01 m/s on the paper's track, w(x) / F is the static deflection of the
    beam on discrete springs (pads in series with the ballast) under the load, from the
    flexibility method with the closed-form Timoshenko flexibility (tests/analytical.py), at
    sleeper, mid-element, quarter- and mid-bay positions, where it varies by 6.5 % (7.39 to
    7.87 nm/kN).  Measured within 5.3e-6 (midspan; the sum over the time steps and the
    0.3 s of the functions); asserted within 1e-5.
    (test_greens checks the speed 0, at two nodes, against the FE's own static solve.)

(b) Dynamic: a closely supported track (sleepers every 0.2 m, 4 elements per bay, stiff pads
    1e11 N/m, sleeper mass 1 kg, ballast k = 20 MN/m2 and damping 30 % of critical per metre)
    against the closed-form steady deflection under a load moving on an infinite
    Rayleigh-Timoshenko beam on a damped Winkler foundation (residues of the characteristic
    equation in the moving frame; the sleeper mass smeared into m'), at 0.1, 0.3, 0.5 and 0.7
    of v_cr = (4 k EI / m'^2)^(1/4) (590 m/s).  The dynamic amplification grows to 1.11 at
    0.5 v_cr and 1.22 at 0.7 v_cr; the FE deflection is within 7.3e-4 of the closed form,
    the amplification within 4.8e-4 (asserted: 1.5e-3 and 1e-3).  What is left comes from
    the discrete supports and the time step; the quasi-static deflection of this track
    converges to the continuous one as the spacing shrinks: 8.6e-4, 2.4e-4, 4.7e-5 at
    0.4, 0.2, 0.1 m.
"""

import numpy as np
import pytest

import analytical as an
from wheelrail import Track
from wheelrail.track.coupling import moving_load_compliance
from wheelrail.track.greens import moving_greens
from wheelrail.track.fe import TrackModel


def steady_deflection(mg, x):
    """w(x) / F [m/N] of a constant load at ``x`` (from a sleeper) read from table ``mg``
    (:func:`wheelrail.track.coupling.moving_load_compliance` at the load point)."""
    return moving_load_compliance(mg, x, 0)


# ---------------------------------------------------------------- (a) quasi-static
def test_slowly_moving_load_gives_the_static_deflection_over_the_bay(isolated_greens_cache):
    """Under the load over the bay, and at its neighbours (tests/test_coupling.py: 1.3 m
    ahead and 2.5 m behind, where the rail lifts, read from the same table's offsets)."""
    track = Track()
    offsets = [0.0, -2.5, 1.3]
    mg = moving_greens(track, [0.01], 2e-5, 0.3, 16, cache=isolated_greens_cache,
                       offsets=offsets)[0]
    tm = TrackModel(track)
    L = track.sleeper_spacing
    k_eff = track.pad_stiffness * track.ballast_stiffness / (track.pad_stiffness
                                                             + track.ballast_stiffness)
    err, refs = [], []
    for local in (0.0, tm.le / 2, 0.25 * L, 0.5 * L, 0.75 * L + tm.le / 2):
        ref = an.discretely_supported_static(track.bending_stiffness, track.shear_stiffness,
                                             k_eff, L, track.n_bays, tm.origin + local,
                                             tm.origin + local)[0]
        refs.append(ref)
        err.append(steady_deflection(mg, local) / ref - 1)
    assert np.max(np.abs(err)) < 1e-5
    assert np.ptp(refs) > 0.05 * np.min(refs)              # the bay's variation is resolved
    # the neighbours: within 2e-5 of the load point's compliance (measured 2.5e-6), with the
    # load at tabulated positions (a sleeper, a quarter and the middle of the bay)
    cross = []
    for local in (0.0, 0.25 * L, 0.5 * L):
        w0 = moving_load_compliance(mg, local, 0)
        for o, d in enumerate(offsets[1:], start=1):
            ref = an.discretely_supported_static(track.bending_stiffness, track.shear_stiffness,
                                                 k_eff, L, track.n_bays, tm.origin + local,
                                                 tm.origin + local + d)[0]
            cross.append((moving_load_compliance(mg, local, o) - ref) / w0)
            if d == -2.5:
                assert ref < -0.02 * w0                  # the neighbour's uplift is resolved
    assert np.max(np.abs(cross)) < 2e-5, cross


# ---------------------------------------------------------------- (b) dynamic
EI, KGA, RHOA, RHOI = 6.4e6, 250e6, 60.0, 0.239     # the paper's rail (Track's defaults)
K_F, ZETA, M_SL = 20e6, 0.3, 1.0                    # foundation [N/m2], damping ratio, [kg]
FRACTIONS = (0.1, 0.3, 0.5, 0.7)                    # of the critical speed
DURATION = 0.06                                     # s: exp(-c/(2m') T) = 5e-5


def _close_track(spacing, epb, speed_max):
    m = RHOA + M_SL / spacing
    c = ZETA * 2 * np.sqrt(K_F * m)
    n_bays = int(2 * (speed_max * DURATION / spacing + 7))       # the load stays on the model
    track = Track(sleeper_spacing=spacing, elements_per_bay=epb, pad_stiffness=1e11,
                  pad_damping=0.0, sleeper_mass=M_SL, ballast_stiffness=K_F * spacing,
                  ballast_damping=c * spacing, n_bays=n_bays)
    return track, m, c


def _critical_speed(m):
    return (4 * K_F * EI / m ** 2) ** 0.25


def _bay_mean(mg):
    return np.mean([steady_deflection(mg, x) for x in mg.x0])


def test_closed_form_is_the_fourier_integral():
    """The residues against a direct quadrature of the Fourier integral (measured 2e-5,
    the quadrature's own accuracy) and, at rest and stiff in shear, against Winkler."""
    import scipy.integrate
    m = RHOA + M_SL / 0.2
    c = ZETA * 2 * np.sqrt(K_F * m)
    for frac in FRACTIONS:
        v = frac * _critical_speed(m)
        a = EI - RHOI * v * v

        def f(q, a=a, v=v):
            return (a * q * q + KGA) / (KGA * a * q ** 4 + (K_F - 1j * c * v * q
                                                           - m * v * v * q * q) * (a * q * q + KGA))
        num = scipy.integrate.quad(lambda q: f(q).real, -np.inf, np.inf, limit=500)[0] / (2 * np.pi)
        assert an.moving_load_deflection(EI, KGA, m, RHOI, K_F, c, v) == pytest.approx(num, rel=1e-4)
    rest = an.moving_load_deflection(EI, 1e15, m, 0.0, K_F, c, 1e-6)
    assert rest == pytest.approx(an.winkler_beam_deflection(EI, K_F, 0.0), rel=1e-9)


def test_moving_load_on_a_closely_supported_track_matches_the_closed_form(isolated_greens_cache):
    track, m, c = _close_track(0.2, 4, 0.7 * 600)
    v_cr = _critical_speed(m)
    speeds = [0.01] + [f * v_cr for f in FRACTIONS]
    tables = moving_greens(track, speeds, 5e-5, DURATION, 8, cache=isolated_greens_cache)
    fe = np.array([_bay_mean(mg) for mg in tables])
    ref = np.array([an.moving_load_deflection(EI, KGA, m, RHOI, K_F, c, v) for v in speeds])
    np.testing.assert_allclose(fe, ref, rtol=1.5e-3, atol=0)
    amp_fe, amp_ref = fe[1:] / fe[0], ref[1:] / ref[0]
    np.testing.assert_allclose(amp_fe, amp_ref, rtol=1e-3, atol=0)
    assert amp_ref[2] > 1.1 and amp_ref[3] > 1.2           # a dynamic effect well above the tolerance


def test_quasi_static_deflection_converges_as_the_supports_close_up(isolated_greens_cache):
    err = []
    for spacing, epb in ((0.4, 4), (0.2, 4), (0.1, 2)):
        track, m, c = _close_track(spacing, epb, 0.7 * 600)      # the models of the test above
        mg = moving_greens(track, [0.01], 5e-5, DURATION, 2 * epb, cache=isolated_greens_cache)[0]
        ref = an.moving_load_deflection(EI, KGA, m, RHOI, K_F, c, 0.01)
        err.append(abs(_bay_mean(mg) / ref - 1))
    assert err[0] > 3 * err[1] > 9 * err[2]
    assert err[2] < 1e-4
