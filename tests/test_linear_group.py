"""The fast solver in the linear case against the frequency-domain reference of
tests/analytical.py: wheels with a Hertz contact on the closely supported track of
tests/test_moving_load.py (sleepers every 0.2 m: in the moving frame the track is nearly
time-invariant) meet a small harmonic rail roughness r(x) = a cos(2 pi x / lambda); the
dynamic contact forces solve

    (I / k_H + H_W + H_R) f = r,   r_j = a e^(i 2 pi d_j / lambda),

with H_R[i, j] the moving harmonic receptance of the rail at wheel i under wheel j
(xi = d_i - d_j), H_W the vehicle's receptance matrix (2-DOF wheels, with or without a
bogie frame) and k_H = 1.5 P / delta_0 the Hertz law's slope at the preload (analytic,
from tests/analytical.py's Hertz force: 1.617 GN/m at 117.7 kN).

The roughness (10 um) is switched on by a raised cosine over 8 m after a static start, so
that the run starts in equilibrium and the slow modes (the wheel on its suspension near
7 Hz) are hardly excited; F(x) - mean is fitted over 10 m (whole periods and whole bays,
orthogonal to the sleeper passing) after a further 6 m.  Hertz's nonlinearity at these
amplitudes (the dynamic approach is 2e-3 of the static one) leaves below 1e-5 on the
fundamental.

(a) One wheel at 40 m/s (lambda = 0.5 m, 80 Hz) and 80 m/s (1 and 0.5 m, 80 and 160 Hz):
    within 4.6e-4, 4.3e-4 and 1.7e-4 (complex, relative; mostly amplitude, the phase within
    1e-4 rad), asserted 1.5e-3.  The stationary receptance instead of the moving one changes
    the reference by 1.2e-2, 4.8e-2 and 1.3e-2, leaving the wheel out by 0.17, 0.18, 0.11.
    Near the wheel-on-track resonance (40 Hz: 40 m/s, 1 m, not run here) the error grows
    to 9.8e-4.  Closer supports shrink it (80 m/s, 1 m: 1.6e-4 with sleepers every 0.1 m),
    a halved time step hardly (3.8e-4): what is left is mostly the discrete supports
    against the continuous foundation of the reference.
(b) Two wheels 2 m apart (preload frame: coupled through the track only) and the same two
    wheels under a bogie frame: see the tests' docstrings.

The start's transient is waited out for SETTLE_TIME = 0.4 s after the last wheel's
switch-on: 6 m at 40 m/s left 1.7e-3 where the converged error is 1.05e-3.  Each test
computes its own Green's functions (0.6-1 s, not cached) and takes 1-8 s after numba's
first compilation of the kernels.
"""

import time

import numpy as np
import pytest

import analytical as an
import wheelrail
from test_moving_load import DURATION, EI, K_F, KGA, RHOI, _close_track
from wheelrail.solvers.fast import prepare_greens

AMPLITUDE = 1e-5            # m
RAMP, FIT = 8.0, 10.0       # m: the roughness's switch-on, the fitted stretch
SETTLE_TIME = 0.4           # s: the wait after the switch-on (the last wheel's)
N_BAYS = 200                # the track's end reflections (wheelrail.track.ends) at 80 m/s
TOL = 1.5e-3


def _model(speed, vehicle=None):
    settle = SETTLE_TIME * speed + (0.0 if vehicle is None else -min(vehicle.offsets))
    track, m, c = _close_track(0.2, 2, speed)
    track = track.__class__(**{**track.__dict__, "n_bays": N_BAYS})
    run = wheelrail.Run(speed=speed, time_step=4e-5, greens_duration=DURATION, n_positions=4,
                        start="static", run_in=1.0 + RAMP + settle + FIT, run_out=0.01,
                        impact_position=0.0)
    model = wheelrail.Model(track=track, contact=wheelrail.Contact(model="hertz"),
                            flat=wheelrail.Flat(kind="none"), run=run)
    if vehicle is not None:
        model = model.replace(vehicle=vehicle)
    return model, m, c


def _hertz_stiffness(model):
    """dF/d delta at the preload of F = C_H delta^1.5 (tests/analytical.py's Hertz law)."""
    P, ct = model.wheel.preload, model.contact
    c_h = an.hertz_force(ct.youngs_modulus, ct.poisson_ratio, model.wheel.radius, 1.0)
    return 1.5 * P / (P / c_h) ** (2.0 / 3.0)


def _roughness(model, wavelength, back=3.0):
    x0 = -model.run.run_in - back
    x = np.arange(x0, 1.0, 1e-3)
    s = np.clip((x - (-model.run.run_in + 0.5)) / RAMP, 0.0, 1.0)
    return x0, 1e-3, AMPLITUDE * np.cos(2 * np.pi * x / wavelength) * (0.5 - 0.5 * np.cos(np.pi * s))


def _fitted(ds, wavelength):
    """Complex amplitude of each wheel's F(x) - mean at e^(i 2 pi x / lambda), x the
    position of wheel 1, over FIT metres ending 1 m before the run's end."""
    x = ds["x"].values
    F = ds["contact_force"].values
    F = F[:, None] if F.ndim == 1 else F
    end = x[-1] - 1.0
    sel = (x >= end - FIT) & (x < end - 1e-9)
    ph = 2 * np.pi * x[sel] / wavelength
    X = np.column_stack([np.ones(sel.sum()), np.cos(ph), np.sin(ph)])
    co = np.linalg.lstsq(X, F[sel], rcond=None)[0]
    return co[1] - 1j * co[2]


def _reference(model, m, c, wavelength, offsets, bogie=None, stationary=False, wheel=True,
               cross=True):
    v = model.run.speed
    f = v / wavelength
    H_R = an.track_receptance_matrix(EI, KGA, m, RHOI, K_F, c, v, f, offsets,
                                     stationary=stationary)
    if not cross:
        H_R = np.diag(np.diag(H_R))
    w = model.wheel
    H_W = an.vehicle_receptance(w.mass, w.contact_mass, w.suspension_stiffness,
                                w.suspension_damping, w.stiffness, w.damping, f, offsets,
                                bogie=bogie)
    return an.linear_group_forces(H_R, H_W if wheel else 0 * H_W, _hertz_stiffness(model),
                                  offsets, wavelength, AMPLITUDE)


def _errors(got, ref):
    return float(np.max(np.abs(got - ref)) / np.max(np.abs(ref)))


def _cases(model, m, c, wavelengths, offsets, bogie=None):
    """Per wavelength (measured error, and the reference's change with the stationary
    receptance, without the wheel, without the track's cross terms, with the preload frame
    instead of the bogie; the fitted and the reference amplitudes, the result), and the run
    time."""
    t0 = time.perf_counter()
    g = prepare_greens(model, cache=False)
    out = []
    for lam in wavelengths:
        ds = wheelrail.simulate(model, roughness=_roughness(model, lam), greens=g)
        got = _fitted(ds, lam)
        ref = _reference(model, m, c, lam, offsets, bogie)
        out.append((_errors(got, ref),
                    _errors(_reference(model, m, c, lam, offsets, bogie, stationary=True), ref),
                    _errors(_reference(model, m, c, lam, offsets, bogie, wheel=False), ref),
                    _errors(_reference(model, m, c, lam, offsets, bogie, cross=False), ref),
                    _errors(_reference(model, m, c, lam, offsets, None), ref),
                    got, ref, ds))
    return out, time.perf_counter() - t0


@pytest.mark.filterwarnings("ignore::wheelrail.errors.WheelrailWarning")
@pytest.mark.parametrize("speed, wavelengths", [
    pytest.param(40.0, (0.5,), marks=pytest.mark.slow),   # the same code as at 80 m/s
    (80.0, (1.0, 0.5))])
def test_one_wheel_on_a_rough_rail_is_the_frequency_domain_response(speed, wavelengths):
    model, m, c = _model(speed)
    res, _ = _cases(model, m, c, wavelengths, [0.0])
    for err, stationary, no_wheel, *_ in res:
        assert err < TOL
        assert stationary > 5 * TOL and no_wheel > 50 * TOL      # the test can tell


# ---------------------------------------------------------------- (b) several wheels
def _group_result_is_labelled(ds, offsets):
    F = ds["contact_force"]
    assert F.dims == ("time", "wheel")
    assert list(ds["wheel"].values) == list(range(1, len(offsets) + 1))
    np.testing.assert_array_equal(ds["wheel_offset"].values, offsets)


@pytest.mark.filterwarnings("ignore::wheelrail.errors.WheelrailWarning")
def test_two_wheels_coupled_through_the_track_are_the_frequency_domain_response():
    """Wheels at 0 and -2 m, the preload frame: they interact through the rail only.  At
    80 m/s within 4.7e-4 (lambda = 1 m, 80 Hz; per wheel 4.7e-4 and 6.4e-4) and 5.5e-4
    (0.5 m, 160 Hz) of the larger force, asserted 1.5e-3, where the rail's cross terms
    change the forces by 0.38 and 0.55, the stationary receptances by 0.18 and 0.14."""
    from wheelrail.model.vehicle import Vehicle

    offsets = (0.0, -2.0)
    model, m, c = _model(80.0, Vehicle(wheels=offsets))
    res, _ = _cases(model, m, c, (1.0, 0.5), list(offsets))
    for err, stationary, _, no_cross, _, _, _, ds in res:
        _group_result_is_labelled(ds, offsets)
        assert err < TOL
        assert no_cross > 50 * TOL and stationary > 50 * TOL


@pytest.mark.filterwarnings("ignore::wheelrail.errors.WheelrailWarning")
@pytest.mark.parametrize("speed, tol", [(20.0, TOL), (40.0, 2 * TOL)])
def test_a_bogie_on_a_rough_rail_is_the_frequency_domain_response(speed, tol):
    """The two wheels under a bogie frame (bounce and pitch on their primary suspensions,
    the secondary suspension to a fixed car body; wheelrail's Vehicle defaults), lambda =
    1 m.  At 20 Hz (20 m/s) within 9.7e-5 (1.8e-4 after a wait of 0.8 s instead of 0.4 s),
    where the frame changes the forces by 6.3e-2 of the preload frame's; at 40 Hz, the
    resonance of the wheels on the track (|f| / a = 90 MN/m), within 9.9e-4 (a wheel
    alone there: 9.8e-4, mostly phase), asserted 3e-3, where the frame changes them by
    2.45e-2."""
    from wheelrail.model.vehicle import Vehicle

    offsets = (0.0, -2.0)
    vehicle = Vehicle(wheels=offsets, frame="bogie", frame_mass=1307.5,
                      frame_pitch_inertia=738.0, secondary_stiffness=0.43e6,
                      secondary_damping=20e3)
    bogie = (vehicle.frame_mass, vehicle.frame_pitch_inertia, vehicle.secondary_stiffness,
             vehicle.secondary_damping)
    model, m, c = _model(speed, vehicle)
    res, _ = _cases(model, m, c, (1.0,), list(offsets), bogie=bogie)
    for err, _, _, _, preload, _, _, ds in res:
        _group_result_is_labelled(ds, offsets)
        assert err < tol
        assert preload > 8 * tol
