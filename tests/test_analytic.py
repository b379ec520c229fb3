"""Analytic references: Hertz contact, the 2-DOF wheel, beams on discrete and continuous supports."""

import numpy as np
import pytest

import analytical as an
from wheelrail import Model, Track, Wheel
from wheelrail.contact import rules as contact_mod
from wheelrail.wheel import twodof as wheel_mod
from wheelrail.track.fe import (TrackModel, element_matrices, interior_compliance, pinned_pinned_frequency,
                             receptance_peaks)


# ---------------------------------------------------------------- Hertz contact
def _hertz_bound(ct, R, delta):
    """Analytic deviation of the discrete bedding from Hertz: the circle-versus-parabola term
    -(3/40)(a/R*)^2 and the bound h^2 J / 6 (|B2| <= 1/6) of the spring-sum error relative to
    the force (see test_convergence for the order of the latter)."""
    Rs = R / 2
    circle = an.circle_versus_parabola(Rs, delta)
    F = an.hertz_force(ct.youngs_modulus, ct.poisson_ratio, R, delta)
    spacing = abs(an.spring_sum_error(ct.bedding_stiffness, Rs, delta, ct.spring_spacing, 0.0)) / F
    return circle, spacing


@pytest.mark.parametrize("force", [117.7e3, 50e3, 250e3])
def test_bedding_reproduces_hertz(force):
    """F = (4/3) E/(2(1-nu^2)) sqrt(R) delta^1.5 from the springs on the reduced wheel R/2,
    within the analytic deviation (measured -1.0e-4, -1.4e-5, -1.4e-4 of the force: the circle
    term -7.3e-5, -4.1e-5, -1.2e-4 plus spring-sum errors inside their bounds)."""
    m = Model()
    ct, R = m.contact, m.wheel.radius
    delta = (force / an.hertz_force(ct.youngs_modulus, ct.poisson_ratio, R, 1.0)) ** (2 / 3)
    gap = contact_mod.round_gap(ct, R)
    F = contact_mod.normal_force(ct, delta, gap)
    circle, spacing = _hertz_bound(ct, R, delta)
    assert abs(F / force - 1 - circle) <= spacing


def test_static_approach_is_hertzian():
    """The approach at which the bedding carries P: in equilibrium with P, and Hertz's force
    at that approach is P within the same analytic deviation (measured 1.0e-4)."""
    m = Model()
    ct, R, P = m.contact, m.wheel.radius, m.wheel.preload
    d_bed = contact_mod.static_approach(ct, R, P)
    assert contact_mod.normal_force(ct, d_bed, contact_mod.round_gap(ct, R)) == pytest.approx(P, rel=1e-12)
    F_hertz = an.hertz_force(ct.youngs_modulus, ct.poisson_ratio, R, d_bed)
    circle, spacing = _hertz_bound(ct, R, d_bed)
    assert abs(P / F_hertz - 1 - circle) <= spacing
    # hertz_approach is the inverse of Hertz's law
    assert contact_mod.hertz_approach(ct, R, P) == pytest.approx(
        (P / an.hertz_force(ct.youngs_modulus, ct.poisson_ratio, R, 1.0)) ** (2 / 3), rel=1e-12)


def test_contact_patch_is_hertzian_and_springs_lift_off():
    """The springs in compression span the contact length 2a of the wheel of radius R/2,
    a^2 = 2 (R/2) delta (within a spacing at each edge); a lifted wheel carries nothing."""
    m = Model()
    ct, R = m.contact, m.wheel.radius
    gap = contact_mod.round_gap(ct, R)
    x = ct.positions
    for P in (50e3, 117.7e3, 250e3):
        delta = contact_mod.hertz_approach(ct, R, P)
        a = np.sqrt(R * delta)
        f = contact_mod.spring_forces(ct, delta, gap)
        loaded = x[f > 0]
        assert loaded.min() == pytest.approx(-a, abs=ct.spring_spacing)
        assert loaded.max() == pytest.approx(a, abs=ct.spring_spacing)
        # the springs' forces and the kernel's total are two computations of eq. (19)
        assert f.sum() == pytest.approx(contact_mod.normal_force(ct, delta, gap), rel=1e-12)
    # loss of contact: the wheel lifted by 1 um off the rail
    assert contact_mod.normal_force(ct, -1e-6, gap) == 0.0
    assert np.all(contact_mod.spring_forces(ct, -1e-6, gap) == 0.0)


# ---------------------------------------------------------------- 2-DOF wheel
def _wheel_args(w):
    return (w.mass, w.contact_mass, w.suspension_stiffness, w.suspension_damping, w.stiffness, w.damping)


def test_wheel_greens_function_matches_ode_integration():
    w = Wheel()
    t, g = wheel_mod.greens_function(w, 1e-5, 0.05)
    ref = an.wheel_impulse_response_ivp(*_wheel_args(w), t)
    assert np.max(np.abs(g - ref)) < 1e-4 * np.max(np.abs(ref))


def test_wheel_greens_function_integral_is_static_receptance():
    w = Wheel()
    t, g = wheel_mod.greens_function(w, 1e-5, 3.0)   # the suspension mode decays in ~1 s
    integral = np.trapezoid(g, t)
    assert integral == pytest.approx(1 / w.suspension_stiffness + 1 / w.stiffness, rel=1e-4)
    assert wheel_mod.static_receptance(w) == pytest.approx(integral, rel=1e-4)


def test_wheel_receptance_matches_dynamic_stiffness():
    w = Wheel()
    f = np.array([1.0, 7.0, 50.0, 500.0, 3000.0])
    H = wheel_mod.receptance(w, f)
    ref = an.wheel_receptance_2dof(*_wheel_args(w), f)
    np.testing.assert_allclose(H, ref, rtol=1e-9)


def test_wheel_discretisation_equals_convolution_with_greens_function():
    """The recursive first-order-hold update is the convolution of eq. (17)."""
    w = Wheel()
    dt = 2e-5
    n = 3000
    rng = np.random.default_rng(1)
    F = np.cumsum(rng.normal(size=n))
    Phi, G0, G1, C = wheel_mod.discretise(w, dt)
    x = np.zeros(4)
    y = np.zeros(n)
    for k in range(1, n):
        x = Phi @ x + G0 * F[k - 1] + G1 * F[k]
        y[k] = C @ x
    # convolution with g sampled at dt/20 and F interpolated linearly
    fine = 20
    t, g = wheel_mod.greens_function(w, dt / fine, (n - 1) * dt)
    Ff = np.interp(t, np.arange(n) * dt, F)
    k = n - 1
    conv = np.trapezoid(Ff[: k * fine + 1] * g[k * fine::-1], dx=dt / fine)
    assert y[k] == pytest.approx(conv, rel=1e-5)


# ---------------------------------------------------------------- beam elements
def test_element_stiffness_is_exact_timoshenko():
    t = Track()
    le = 0.08125
    EI, kGA = t.bending_stiffness, t.shear_stiffness
    K, M = element_matrices(EI, kGA, t.mass_per_length, t.rotary_inertia, le)
    phi = 12 * EI / (kGA * le ** 2)
    ref = EI / ((1 + phi) * le ** 3) * np.array([
        [12, 6 * le, -12, 6 * le],
        [6 * le, (4 + phi) * le ** 2, -6 * le, (2 - phi) * le ** 2],
        [-12, -6 * le, 12, -6 * le],
        [6 * le, (2 - phi) * le ** 2, -6 * le, (4 + phi) * le ** 2]])
    np.testing.assert_allclose(K, ref, rtol=1e-10, atol=1e-6 * np.abs(ref).max())
    # rigid translation carries the element's mass
    one = np.array([1.0, 0.0, 1.0, 0.0])
    assert one @ M @ one == pytest.approx(t.mass_per_length * le, rel=1e-12)


def test_interior_compliance_midelement():
    t = Track()
    le = 0.08125
    c = interior_compliance(0.5, le, t.bending_stiffness, t.shear_stiffness)
    # clamped-clamped Timoshenko beam, central load: L^3/(192 EI) + L/(4 kGA)
    ref = le ** 3 / (192 * t.bending_stiffness) + le / (4 * t.shear_stiffness)
    assert c == pytest.approx(ref, rel=1e-9)
    assert interior_compliance(0.0, le, t.bending_stiffness, t.shear_stiffness) == pytest.approx(0, abs=1e-20)


# ---------------------------------------------------------------- static track
@pytest.fixture(scope="module")
def track_model():
    return TrackModel(Track())


@pytest.mark.parametrize("where", ["midspan", "sleeper", "mid-element", "quarter-bay"])
def test_static_deflection_matches_flexibility_method(track_model, where):
    tm = track_model
    t = tm.track
    L = t.sleeper_spacing
    local = {"midspan": 0.5 * L, "sleeper": 0.0, "mid-element": tm.le / 2,
             "quarter-bay": 0.25 * L + 0.3 * tm.le}[where]
    k_eff = t.pad_stiffness * t.ballast_stiffness / (t.pad_stiffness + t.ballast_stiffness)
    x = tm.origin + local
    ref = an.discretely_supported_static(t.bending_stiffness, t.shear_stiffness, k_eff, L,
                                         t.n_bays, x, x)[0]
    fe = tm.static_deflection(x)
    # the element stiffness is exact and the interior compliance restores the deflection
    # inside the element, so FE and flexibility method agree to round-off (measured 4e-11)
    assert fe == pytest.approx(ref, rel=1e-8)


@pytest.mark.parametrize("xi", [0.5, 0.3])
def test_nodal_interpolation_misses_exactly_the_clamped_element_deflection(track_model, xi):
    """Under a load inside an element the nodal interpolation misses the deflection of that
    element clamped at both ends (NOTES.md: the shear kink, about F l_e / (4 kGA) at
    mid-element): exact minus nodally interpolated deflection is the clamped-clamped
    Timoshenko beam's, which at mid-element is l_e^3/(192 EI) + l_e/(4 kGA), 1.1 % of the total."""
    tm = track_model
    t = tm.track
    EI, kGA, le = t.bending_stiffness, t.shear_stiffness, tm.le
    x = tm.origin + xi * le
    k_eff = t.pad_stiffness * t.ballast_stiffness / (t.pad_stiffness + t.ballast_stiffness)
    ref = an.discretely_supported_static(EI, kGA, k_eff, t.sleeper_spacing, t.n_bays, x, x)[0]
    nodal_only = tm.static_deflection(x, x_read=x)
    # clamped-clamped Timoshenko beam, load at a = xi le, b = le - a:
    # bending a^3 b^3 / (3 EI le^3), shear a b / (kGA le)
    a, b = xi * le, (1 - xi) * le
    clamped = a ** 3 * b ** 3 / (3 * EI * le ** 3) + a * b / (kGA * le)
    assert ref - nodal_only == pytest.approx(clamped, rel=1e-6)
    assert clamped / ref > 5e-3      # not negligible


def test_closely_supported_beam_tends_to_winkler_foundation():
    """Supports every 10 cm (beta s < 0.1), stiff in shear: a beam on a continuous foundation."""
    s = 0.1
    k_eff = 2e6   # per support [N/m]
    track = Track(sleeper_spacing=s, n_bays=300, elements_per_bay=2, shear_stiffness=1e13,
                  pad_stiffness=2 * k_eff, ballast_stiffness=2 * k_eff)
    tm = TrackModel(track)
    k_f = k_eff / s
    x = tm.origin
    for dx in (0.0, 0.3, 0.8):
        fe = tm.static_deflection(x, x_read=x + dx)
        ref = an.winkler_beam_deflection(track.bending_stiffness, k_f, dx)
        # measured within 7e-7 of the Winkler deflection
        assert fe == pytest.approx(ref, rel=1e-5, abs=1e-5 * an.winkler_beam_deflection(track.bending_stiffness, k_f, 0))


# ---------------------------------------------------------------- receptance
def _peaks(f, a):
    i = np.where((a[1:-1] > a[:-2]) & (a[1:-1] > a[2:]))[0] + 1
    return f[i], a[i]


@pytest.mark.parametrize("rotary", [False, True])
def test_pinned_pinned_frequency_has_the_shear_rigid_limits(rotary):
    """Without shear deformation the Timoshenko span frequency is the Rayleigh beam's,
    w^2 = EI k^4 / (rhoA + rhoI k^2), and without rotary inertia the Euler-Bernoulli beam's,
    (pi/L)^2 sqrt(EI/rhoA) / (2 pi); at kGA = 1e13 N within the shear term EI k^2 / kGA.
    (Its convergence with the FE track is checked in test_convergence.)"""
    t = Track(shear_stiffness=1e13, **({} if rotary else dict(rotary_inertia=0.0)))
    ref = an.pinned_pinned_euler_bernoulli(t.bending_stiffness, t.mass_per_length,
                                           t.sleeper_spacing, t.rotary_inertia)
    shear = t.bending_stiffness * (np.pi / t.sleeper_spacing) ** 2 / t.shear_stiffness
    assert pinned_pinned_frequency(t) == pytest.approx(ref, rel=shear)
    assert pinned_pinned_frequency(t) < ref          # shear can only soften


def test_receptance_peaks(track_model):
    tm = track_model
    f = np.arange(20.0, 1500.0, 2.0)
    mid = np.abs(tm.receptance(tm.origin + 0.325, f))
    slp = np.abs(tm.receptance(tm.origin, f))
    fp, ap = _peaks(f, mid)
    # the largest peak near 1 kHz at midspan is the pinned-pinned resonance
    band = (fp > 700) & (fp < 1200)
    f_pp = fp[band][np.argmax(ap[band])]
    # measured 942 Hz on the 2 Hz grid against 943.1 Hz: the peak of the damped track
    assert f_pp == pytest.approx(pinned_pinned_frequency(tm.track), rel=5e-3)
    # above a sleeper the pinned-pinned frequency is an anti-resonance: far smaller response
    j = np.argmin(np.abs(f - f_pp))
    assert slp[j] < 0.5 * mid[j]
    # low-frequency peaks: sleeper on ballast (~100 Hz) and rail on pads (~300 Hz)
    low = fp[(fp < 600)]
    assert np.any((low > 70) & (low < 160))
    assert np.any((low > 200) & (low < 450))
    # quasi-static limit equals the static deflection: inertia enters as (f / f_1)^2 ~ 1e-8
    assert np.abs(tm.receptance(tm.origin + 0.325, [0.01])[0]) == pytest.approx(
        tm.static_deflection(tm.origin + 0.325), rel=1e-6)


def test_reported_resonances():
    peaks = receptance_peaks(Track())
    f_sb, f_rp, f_pp = (peaks[k][0] for k in ("sleeper_on_ballast", "rail_on_pads", "pinned_pinned"))
    assert 70 < f_sb < 160 and 200 < f_rp < 450
    assert f_pp == pytest.approx(pinned_pinned_frequency(Track()), rel=5e-3)
    # a rail on stiffer pads has a higher rail-on-pads resonance
    stiff = receptance_peaks(Track(pad_stiffness=480e6))
    assert stiff["rail_on_pads"][0] > f_rp * 1.2
