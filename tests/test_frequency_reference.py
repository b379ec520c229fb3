"""The frequency-domain reference of tests/analytical.py checked on its own: the moving
harmonic receptance of the rail, the vehicle's receptance matrix and the linear system of
several wheels on one rail (used by tests/test_linear_group.py against the fast solver).

* The wavenumber integral (QUADPACK) agrees with the closed form by residues within 1e-9 of
  the load point's receptance (measured 5e-11 over 0-300 m/s, 0-150 Hz, -2 to 5 m).
* At f = 0 it is the constant moving load of tests/test_moving_load.py, ahead of and behind
  the load, at 0.1-0.7 v_cr (measured 5.6e-13 of the load point's deflection; asserted 1e-9).
* At v = 0, stiff in shear and without rotary inertia, it is the closed-form receptance of
  the Euler-Bernoulli beam on a damped Winkler foundation, below and above the cut-on
  frequency (measured 5.9e-9 of the load point's, asserted 1e-8; kGA = 1e16 N leaves
  6e-10 of shear); the Timoshenko beam at rest
  is symmetric in xi, and in motion it is not (by 0.51 of the load point's at 80 Hz, 1 m,
  150 m/s).
* The vehicle: the preload frame is the 2-DOF wheel on every diagonal; a bogie frame on a
  rigid, massive secondary suspension is the preload frame (1e-9); the symmetric and the
  antisymmetric force pair on a bogie are a wheel on the frame's bounce (half its mass and of
  the secondary suspension) and on its pitch (J_B / (2 a^2)), each from a chain of masses
  and springs; the matrix is symmetric; and the library's own receptance matrix
  (src/wheelrail/wheel/vehicle.py, assembled from the full matrices) agrees within 1e-12.
* The system (I / k_H + H_W + H_R) f = r: at 1e-6 Hz the force is the roughness over the
  series compliances, in phase (the signs); wheels 30 m apart are single wheels, each with
  the phase of its own roughness.
"""

import numpy as np
import pytest

import analytical as an
from test_moving_load import EI, FRACTIONS, K_F, KGA, RHOI, _critical_speed

M_TRACK = 60.0 + 1.0 / 0.2                 # the closely supported track's m' [kg/m]
C_TRACK = 0.3 * 2 * np.sqrt(K_F * M_TRACK)  # its foundation damping [N s/m2]
# the paper's wheel (wheelrail.Wheel's defaults) and the bogie of wheelrail's Vehicle
WHEEL = dict(M=592.5, m=3.0, kS=1.12e6, cS=13.2e3, kW=2.4e9, cW=155e3)
BOGIE = (1307.5, 738.0, 0.43e6, 20e3)      # M_B [kg], J_B [kg m2], k_2 [N/m], c_2 [N s/m]
K_H = 1.6174e9                             # N/m, a Hertz contact at 117.7 kN


def _rail(v, f, xi, residues=False):
    fn = an.moving_harmonic_receptance_residues if residues else an.moving_harmonic_receptance
    return fn(EI, KGA, M_TRACK, RHOI, K_F, C_TRACK, v, f, xi)


def _wheel(f, offsets, bogie=None):
    w = WHEEL
    return an.vehicle_receptance(w["M"], w["m"], w["kS"], w["cS"], w["kW"], w["cW"], f,
                                 offsets, bogie=bogie)


# ---------------------------------------------------------------- the rail
def test_wavenumber_integral_is_the_closed_form_by_residues():
    worst = 0.0
    for v, f in ((0.0, 88.0), (50.0, 30.0), (150.0, 150.0), (300.0, 88.0)):
        w0 = abs(_rail(v, f, 0.0, residues=True))
        for xi in (0.0, 0.3, -0.05, 1.0, -2.0, 5.0):
            worst = max(worst, abs(_rail(v, f, xi) - _rail(v, f, xi, residues=True)) / w0)
    assert worst < 1e-9


def test_at_zero_frequency_it_is_the_constant_moving_load():
    for frac in FRACTIONS:
        v = frac * _critical_speed(M_TRACK)
        w0 = an.moving_load_deflection(EI, KGA, M_TRACK, RHOI, K_F, C_TRACK, v, 0.0)
        for xi in (0.0, 0.5, -0.5, 2.0, -2.0):
            ref = an.moving_load_deflection(EI, KGA, M_TRACK, RHOI, K_F, C_TRACK, v, xi)
            got = _rail(v, 0.0, xi)
            assert abs(got - ref) < 1e-9 * w0 and abs(got.imag) < 1e-9 * w0


def test_at_rest_it_is_the_stationary_receptance_of_the_beam_on_foundation():
    # stiff in shear, no rotary inertia: Euler-Bernoulli, closed form; the foundation's
    # cut-on is sqrt(k / m') / 2 pi = 88 Hz
    for f in (0.0, 30.0, 88.0, 400.0):
        w0 = abs(an.winkler_beam_receptance(EI, M_TRACK, K_F, C_TRACK, f, 0.0))
        for x in (0.0, -1.3, 3.0):
            got = an.moving_harmonic_receptance(EI, 1e16, M_TRACK, 0.0, K_F, C_TRACK, 0.0, f, x)
            ref = an.winkler_beam_receptance(EI, M_TRACK, K_F, C_TRACK, f, x)
            assert abs(got - ref) < 1e-8 * w0, (f, x, got, ref)
    # the Timoshenko beam at rest is symmetric; in motion the wave ahead differs
    for f in (30.0, 150.0):
        for xi in (0.5, 2.0):
            assert abs(_rail(0.0, f, xi) - _rail(0.0, f, -xi)) < 1e-9 * abs(_rail(0.0, f, 0.0))
    moving = abs(_rail(150.0, 80.0, 1.0) - _rail(150.0, 80.0, -1.0)) / abs(_rail(150.0, 80.0, 0))
    assert moving > 0.2


# ---------------------------------------------------------------- the vehicle
def _chain(f, masses, springs):
    """Receptance [m/N] of the first of masses in a chain m_0 - s_0 - m_1 - ... - s_last -
    ground (springs complex k + i w c), by the continued fraction of the dynamic stiffness."""
    w = 2 * np.pi * f
    z = springs[-1]                         # the last spring to the ground
    for mass, s in zip(masses[:0:-1], springs[-2::-1]):
        z = 1.0 / (1.0 / s + 1.0 / (z - w * w * mass))   # mass on z, in series with s
    return 1.0 / (z - w * w * masses[0])


def test_vehicle_receptance_from_independent_chains_and_the_library():
    w = WHEEL
    MB, JB, k2, c2 = BOGIE
    offs = [0.0, -2.56]
    a = 1.28
    for f in (3.0, 8.0, 40.0, 120.0):
        om = 2 * np.pi * f
        zW, zS, z2 = w["kW"] + 1j * om * w["cW"], w["kS"] + 1j * om * w["cS"], k2 + 1j * om * c2
        single = an.wheel_receptance_2dof(w["M"], w["m"], w["kS"], w["cS"], w["kW"], w["cW"], f)
        H = _wheel(f, offs)
        np.testing.assert_allclose(H, np.diag([single, single]), rtol=1e-14, atol=0)
        # a rigid, massive frame holds the suspensions' tops: the preload frame
        stiff = _wheel(f, offs, bogie=(1e18, 1e18, 1e20, 0.0))
        np.testing.assert_allclose(stiff, H, rtol=0, atol=1e-9 * abs(single))
        # the pair (1, 1) moves the frame in bounce only, (1, -1) in pitch only
        Hb = _wheel(f, offs, bogie=BOGIE)
        bounce = _chain(f, [w["m"], w["M"], MB / 2], [zW, zS, z2 / 2])
        pitch = _chain(f, [w["m"], w["M"], JB / (2 * a * a)], [zW, zS, 1e-300])
        assert Hb[0, 0] + Hb[0, 1] == pytest.approx(bounce, rel=1e-10)
        assert Hb[0, 0] - Hb[0, 1] == pytest.approx(pitch, rel=1e-10)
        np.testing.assert_allclose(Hb, Hb.T, rtol=1e-12)
        assert abs(Hb[0, 1]) > 1e-3 * abs(Hb[0, 0]) if f < 50 else True
        # the library's (src/wheelrail/wheel/vehicle.py), from the assembled matrices
        import wheelrail
        from wheelrail.model.vehicle import Vehicle
        from wheelrail.wheel.vehicle import receptance_matrix
        lib = receptance_matrix(wheelrail.Wheel(), Vehicle(wheels=tuple(offs), frame="bogie",
                                                            frame_mass=MB, frame_pitch_inertia=JB,
                                                            secondary_stiffness=k2,
                                                            secondary_damping=c2), f)[0]
        np.testing.assert_allclose(lib, Hb, rtol=1e-12, atol=1e-12 * abs(Hb[0, 0]))


# ---------------------------------------------------------------- the coupled system
def test_the_linear_system_signs_and_distant_wheels():
    # quasi-static: the roughness over the compliances in series, in phase (an asperity
    # pushes the wheel up and the rail down: the force grows)
    f, v, lam = 1e-6, 1e-6, 1.0
    H_R = an.track_receptance_matrix(EI, KGA, M_TRACK, RHOI, K_F, C_TRACK, v, f, [0.0])
    F = an.linear_group_forces(H_R, _wheel(f, [0.0]), K_H, [0.0], lam, 1e-5)[0]
    series = 1 / K_H + 1 / WHEEL["kW"] + 1 / WHEEL["kS"] + an.moving_load_deflection(
        EI, KGA, M_TRACK, RHOI, K_F, C_TRACK, v)
    assert F == pytest.approx(1e-5 / series, rel=1e-6)
    # wheels 30 m apart are single wheels
    offs = [0.0, -30.0, -60.0]
    v, lam = 40.0, 1.0               # 40 Hz: the rail 30 m away moves by 2e-11 of the load's
    f = v / lam
    H_R = an.track_receptance_matrix(EI, KGA, M_TRACK, RHOI, K_F, C_TRACK, v, f, offs)
    F = an.linear_group_forces(H_R, _wheel(f, offs), K_H, offs, lam, 1e-5)
    one = an.linear_group_forces(H_R[:1, :1], _wheel(f, [0.0]), K_H, [0.0], lam, 1e-5)[0]
    np.testing.assert_allclose(F, one * np.exp(2j * np.pi * np.array(offs) / lam),
                               rtol=1e-9)
