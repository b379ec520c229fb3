"""Roughness and discrete irregularities of rail and wheel, against independent results.

* Linear regime: a small sinusoidal rail roughness r = A sin(2 pi X / lambda) on a round
  wheel gives a force amplitude |F| = A |H| / |alpha_W + alpha_R + alpha_C| (the linear
  frequency-domain solution) at f = v / lambda, with alpha_W the wheel receptance
  (:func:`wheelrail.wheel.twodof.receptance`), alpha_R the track point receptance of the
  finite-element model (``TrackModel.receptance``, element-interior compliance included,
  averaged over 16 positions of a bay), alpha_C = 1 / k_C the compliance of the discrete
  bedding at P and H the contact filter (below).  None of these is computed by the solver's
  own numerics (Green's functions, convolution, contact iteration).
* Contact filter of the Winkler bedding, derived: under the smooth reduced wheel the springs
  in contact span |x'| < a, a^2 = 2 R* delta_P = R delta_P.  With a small roughness r the
  bedding force F = k sum dx' max(0, delta - x'^2 / (2 R*) + r(x + x')) changes, to first
  order, by dF = k [2 a d(delta) + integral_{-a}^{a} r(x + x') dx'] (the integrand vanishes
  at the edges, so the edges' motion is of second order).  The incremental stiffness of
  every spring in contact is the same k: the Winkler bedding weights the roughness
  uniformly over the contact length, not with its (parabolic) pressure distribution.  Hence
  k_C = dF/d(delta) = 2 k a (the discrete bedding: k dx' times the springs in contact) and
  the equivalent roughness is the contact-length average, for r = A sin(kappa X):
      H(lambda) = sin(kappa a) / (kappa a),   kappa = 2 pi / lambda.
  The pressure-weighted average, 3 (sin u - u cos u) / u^3 (u = kappa a), would be the filter
  of a bedding whose stiffness grew with its compression; it is checked not to fit.
* Reproducibility of the spectrum realisation against a fixture committed once
  (tests/data/iso3095_seed2024.csv), and its one-third-octave levels against the input,
  analysed here with base-two band edges (independent of the generator's base-ten bands).
* CSV parsing, the file and sine sources, the wheel convention, joints and defects by their
  closed forms, several flats against the rotated-contour construction of the paper and
  against single-flat runs, fast against direct solver, the force spectrum of a known
  sinusoid, the command line.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import analytical as an
import wheelrail as wr
from wheelrail import Flat, Model, Run, Track
from wheelrail.wheel import twodof as wheel_mod
from wheelrail.cli import main
from wheelrail.contact.rules import round_gap, static_approach
from wheelrail.core.profile import extra_flats_below, round_profile, wheel_profile
from wheelrail.errors import ConfigError, ParameterError
from wheelrail.model.flats import contour, flat_geometry
from wheelrail.track.greens import moving_greens
from wheelrail.model.irregularities import (ExtraFlat, FileRoughness, Irregularities, OutOfRoundness,
                                      RailDefect, RailJoint, SineRoughness, SpectrumRoughness,
                                      combined_roughness, read_profile_csv)
from wheelrail.results.spectra import force_spectrum
from wheelrail.track.fe import TrackModel

DATA = Path(__file__).resolve().parent / "data"
L = Track().sleeper_spacing
R = wr.Wheel().radius
V_LOW = 50 / 3.6      # 50 km/h: wavelengths >= 35 mm up to 400 Hz
V_HIGH = 100.0        # 360 km/h: wavelengths >= 33 mm up to 3 kHz
AMPLITUDE = 1e-6      # m: 1 % of the static approach, deep in the linear regime
RUN_IN = 3.0          # m, round wheel: no one-revolution limit
N_BAYS = 16           # analysis window: an even number of bays
N_POS_BAY = 16        # positions in a bay for the receptance and its variation
VARIATION_LIMIT = 0.10
LINEAR_TOL = 0.05


def _round(speed, **run):
    return Model(flat=Flat(kind="none"),
                 run=Run(speed=speed, impact_position=0.0, **run))


@pytest.fixture(scope="module")
def greens():
    """Green's functions of both speeds from one integration of the track."""
    g = moving_greens(Track(), [V_LOW, V_HIGH], 2e-5, 0.04, 32)
    return {V_LOW: g[0], V_HIGH: g[1]}


@pytest.fixture(scope="module")
def frequency_domain():
    """Receptances over a bay and the bedding's own stiffness and contact half-length at P."""
    m = Model()
    ct, w = m.contact, m.wheel
    tm = TrackModel(m.track)
    delta_p = static_approach(ct, w.radius, w.preload)
    n_contact = int(np.sum(delta_p - round_gap(ct, w.radius) > 0))
    k_c = ct.bedding_stiffness * ct.spring_spacing * n_contact   # dF/d(delta) of the bedding
    a = math.sqrt(w.radius * delta_p)                           # a^2 = 2 R* delta, R* = R / 2
    xs = tm.origin + np.arange(N_POS_BAY) * L / N_POS_BAY

    def receptances(f):
        f = np.atleast_1d(f)
        aR = np.array([tm.receptance(x, f) for x in xs])        # (positions, frequencies)
        aW = wheel_mod.receptance(w, f)
        return aR, aW

    return dict(k_c=k_c, a=a, receptances=receptances, preload=w.preload)


def _lock_in(ds, f, x_from, phasor=False):
    """Amplitude [N] of the force at f by least squares over x >= x_from (integer periods).

    ``phasor``: return the complex amplitude F^ of F = Re(F^ exp(i 2 pi f t)) instead.

    The fit holds the mean, f and the harmonics m v / L_S (m = 1 .. 60) of the sleeper-periodic
    response of a round wheel (sleeper passing, element passing at 8 v / L_S and the ripple of
    the Green's-function interpolation at 32 v / L_S are all among them); f is a half-integer
    multiple of v / L_S and the window an even number of bays, so all are orthogonal to f.
    """
    t, x, F = ds.time.values, ds.x.values, ds.contact_force.values
    sel = x >= x_from
    t, F = t[sel], F[sel]
    fs = ds.attrs["run_speed"] / L
    cols = [np.ones_like(t)]
    for ff in [f] + [k * fs for k in range(1, 61)]:
        cols += [np.cos(2 * np.pi * ff * t), np.sin(2 * np.pi * ff * t)]
    c, *_ = np.linalg.lstsq(np.array(cols).T, F, rcond=None)
    return complex(c[1], -c[2]) if phasor else float(np.hypot(c[1], c[2]))


def _sine_run(greens, v, wavelength, amplitude=AMPLITUDE):
    irr = Irregularities(rail_roughness=[SineRoughness(wavelength=wavelength, amplitude=amplitude)])
    m = _round(v, run_in=RUN_IN, run_out=N_BAYS * L).replace(irregularities=irr)
    return wr.simulate(m, greens=greens[v])


def _candidates():
    """f = (m + 1/2) v / L_S: 53-395 Hz at 50 km/h, 538-3000 Hz at 360 km/h."""
    out = [(V_LOW, (k + 0.5) * V_LOW / L) for k in range(2, 19)]
    out += [(V_HIGH, (k + 0.5) * V_HIGH / L) for k in range(3, 20)]
    return out


@pytest.fixture(scope="module")
def linear_cases(greens, frequency_domain):
    """Simulated and frequency-domain force amplitudes at the selected frequencies.

    Selection: the linear time-invariant solution holds only where the receptance does not
    change much with the wheel's position in the bay.  A frequency is used when the variation
    (max - min) / mean over the bay of |alpha_R| is below 10 %, or when that of the total
    receptance |alpha_W + alpha_R + alpha_C|, on which the force amplitude depends, is below
    10 % (above about 1.5 kHz the contact compliance dominates, so a larger variation of the
    rail receptance hardly changes the force).  This leaves out the band around the
    pinned-pinned resonance (about 700-1100 Hz) and the sleeper/rail-on-pad region
    (about 250-550 Hz) where the receptance changes by 11-110 % over a bay.
    """
    fd = frequency_domain
    cases = {}
    for v, f in _candidates():
        aR, aW = fd["receptances"](f)
        aR, aW = aR[:, 0], aW[0]
        var_r = np.ptp(np.abs(aR)) / np.mean(np.abs(aR))
        tot = aW + aR + 1.0 / fd["k_c"]
        var_t = np.ptp(np.abs(tot)) / np.mean(np.abs(tot))
        if not (var_r < VARIATION_LIMIT or var_t < VARIATION_LIMIT):
            continue
        lam = v / f
        u = 2 * np.pi * fd["a"] / lam
        H = np.sin(u) / u
        ds = _sine_run(greens, v, lam)
        # r = A sin(kappa x) under the wheel centre, x = x_start + v t: phasor of H r
        r_hat = H * AMPLITUDE * np.exp(1j * (2 * np.pi / lam * float(ds.x[0]) - np.pi / 2))
        F_lin = r_hat / (aW + np.mean(aR) + 1.0 / fd["k_c"])
        F_sim = _lock_in(ds, f, 0.0, phasor=True)
        cases[round(f, 1)] = dict(speed=v, wavelength=lam, H=H, var_r=var_r, var_t=var_t,
                                  simulated=abs(F_sim), linear=abs(F_lin),
                                  error=abs(F_sim) / abs(F_lin) - 1,
                                  complex_error=abs(F_sim - F_lin) / abs(F_lin))
    return cases


# ---------------------------------------------------------------- linear regime
def test_linear_regime_force_equals_frequency_domain_solution(linear_cases):
    lines = [f"{'f [Hz]':>8s} {'v [m/s]':>8s} {'lambda [mm]':>11s} {'H':>6s} {'var aR':>7s} "
             f"{'var sum':>7s} {'F sim [N]':>10s} {'F lin [N]':>10s} {'error':>7s} "
             f"{'|dF^|/|F^|':>10s}"]
    for f, c in sorted(linear_cases.items()):
        lines.append(f"{f:8.1f} {c['speed']:8.2f} {c['wavelength'] * 1e3:11.2f} {c['H']:6.3f} "
                     f"{100 * c['var_r']:6.1f}% {100 * c['var_t']:6.1f}% {c['simulated']:10.2f} "
                     f"{c['linear']:10.2f} {100 * c['error']:+6.2f}% {100 * c['complex_error']:9.2f}%")
    print("\n" + "\n".join(lines))
    freqs = sorted(linear_cases)
    # the selection spans the range asked for: 50 Hz to 3 kHz, low and high frequencies
    assert freqs[0] < 60 and freqs[-1] > 2900
    assert sum(f < 250 for f in freqs) >= 3 and sum(f > 1500 for f in freqs) >= 3
    for f, c in linear_cases.items():
        assert abs(c["error"]) < LINEAR_TOL, f"{f} Hz: {100 * c['error']:+.2f} %"
        # the phase too: the complex amplitudes agree within the same tolerance
        assert c["complex_error"] < LINEAR_TOL, f"{f} Hz: complex {100 * c['complex_error']:.2f} %"


def test_bedding_stiffness_is_the_hertz_stiffness(frequency_domain):
    """The discrete bedding's dF/d(delta) at P against Hertz 1.5 P / delta (within 1 %)."""
    m = Model()
    k_hertz = wr.contact.rules.linear_contact_stiffness(m.contact, m.wheel.radius, m.wheel.preload)
    assert frequency_domain["k_c"] == pytest.approx(k_hertz, rel=0.01)


@pytest.mark.parametrize("bays_per_wavelength", [70.5, 55.5])
def test_short_wavelength_is_attenuated_by_the_bedding_filter(greens, frequency_domain,
                                                              bays_per_wavelength):
    """lambda = L_S / 70.5 = 9.2 mm and L_S / 55.5 = 11.7 mm, shorter than the contact
    length 2a = 14 mm: past the first zero of H, the force is 5-7 times smaller than without
    the filter and in antiphase.  50 km/h: f = 1506 and 1186 Hz, where |alpha_R| varies by
    about 9 % over a bay (checked, the criterion of the linear test)."""
    fd = frequency_domain
    lam = L / bays_per_wavelength
    f = V_LOW / lam
    aR, aW = fd["receptances"](f)
    assert np.ptp(np.abs(aR[:, 0])) / np.mean(np.abs(aR[:, 0])) < VARIATION_LIMIT
    amp = 2e-6
    unfiltered = amp / abs(aW[0] + np.mean(aR[:, 0]) + 1.0 / fd["k_c"])
    u = 2 * np.pi * fd["a"] / lam
    H_uniform = np.sin(u) / u
    H_pressure = 3 * (np.sin(u) - u * np.cos(u)) / u ** 3
    assert 2 * fd["a"] > lam and H_uniform < -0.1
    ds = _sine_run(greens, V_LOW, lam, amp)
    F_sim = _lock_in(ds, f, 0.0)
    print(f"\nlambda {lam * 1e3:.2f} mm, f {f:.1f} Hz: F_sim {F_sim:.1f} N, unfiltered "
          f"{unfiltered:.1f} N, uniform filter {abs(H_uniform) * unfiltered:.1f} N "
          f"(H = {H_uniform:.4f}), pressure-weighted {abs(H_pressure) * unfiltered:.1f} N "
          f"(H = {H_pressure:.4f})")
    assert F_sim == pytest.approx(abs(H_uniform) * unfiltered, rel=LINEAR_TOL)
    # amplitude and phase: r = A sin(kappa x) under the wheel centre, x = x_start + v t, so
    # the filtered roughness has the phasor H A exp(i (kappa x_start - pi/2)) and
    # F^ = r^ / (alpha_W + alpha_R + alpha_C); past the zero of H the force is in antiphase
    phasor = _lock_in(ds, f, 0.0, phasor=True)
    kappa = 2 * np.pi / lam
    r_hat = amp * np.exp(1j * (kappa * float(ds.x[0]) - np.pi / 2))
    total = aW[0] + np.mean(aR[:, 0]) + 1.0 / fd["k_c"]
    for H, ok in ((H_uniform, True), (H_pressure, False)):
        err = abs(phasor - H * r_hat / total) / abs(phasor)
        assert bool(err < LINEAR_TOL) == ok, f"H = {H:.4f}: complex error {100 * err:.1f} %"


# ---------------------------------------------------------------- spectrum realisation
def test_same_seed_reproduces_the_committed_realisation():
    data = np.loadtxt(DATA / "iso3095_seed2024.csv", delimiter=",", comments="#", skiprows=6)
    src = SpectrumRoughness(name="iso3095", seed=2024)
    np.testing.assert_allclose(src.evaluate(data[:, 0]), data[:, 1], rtol=1e-9, atol=1e-16)
    header = (DATA / "iso3095_seed2024.csv").read_text().splitlines()[4]
    first = [float(p) for p in header.split(":")[1].split()]
    np.testing.assert_allclose(src.realisation().phase[:4], first, rtol=1e-14)


def test_same_seed_same_realisation_different_seed_another():
    X = np.linspace(0.0, 20.0, 20001)
    a = SpectrumRoughness(name="iso3095", seed=7).evaluate(X, spacing=1e-4)
    b = SpectrumRoughness(name="iso3095", seed=7).evaluate(X, spacing=1e-4)
    c = SpectrumRoughness(name="iso3095", seed=8).evaluate(X, spacing=1e-4)
    np.testing.assert_array_equal(a, b)
    assert abs(np.corrcoef(a, c)[0, 1]) < 0.2
    # the FFT grid used for tables equals the exact sum (0.5 % of the rms)
    exact = SpectrumRoughness(name="iso3095", seed=7).evaluate(X[::997])
    assert np.max(np.abs(exact - a[::997])) < 5e-3 * np.std(a)


def _base2_band_levels(dx, r, wavelengths):
    """One-third-octave band levels [dB re 1 um] of one period of r sampled at dx (FFT).

    Base-two bands about the nominal wavelengths, edges 2^(-+1/6) x centre wavenumber.
    """
    N = len(r)
    spec = np.fft.rfft(r) / N
    power = 2.0 * np.abs(spec) ** 2                # mean square of each line
    kappa = np.fft.rfftfreq(N, dx)
    out = []
    for w in wavelengths:
        kc = 1.0 / w
        sel = (kappa >= kc * 2 ** (-1 / 6)) & (kappa < kc * 2 ** (1 / 6))
        out.append(10 * np.log10(power[sel].sum() / 1e-12))
    return np.array(out)


def test_realisation_reproduces_the_band_levels():
    src = SpectrumRoughness(name="iso3095", seed=11)
    D = src.length
    N = 2 ** 20
    dx = D / N
    r = src.evaluate(np.arange(N) * dx, spacing=1e-4)       # the path the tables use
    table = np.array(src.table())
    levels = _base2_band_levels(dx, r, table[:, 0])
    np.testing.assert_allclose(levels, table[:, 1], atol=1.0)
    # a wheel realises over its circumference: same levels, periodic
    C = 2 * np.pi * R
    s = np.arange(4096) * C / 4096
    rw = src.evaluate(s, period=C)
    np.testing.assert_allclose(rw, src.evaluate(s + 3 * C, period=C), atol=1e-15)
    bands = table[table[:, 0] <= C / 4.5]
    np.testing.assert_allclose(_base2_band_levels(C / 4096, rw, bands[:, 0]), bands[:, 1], atol=1.0)


def test_spectrum_levels_and_offset_and_errors():
    src = SpectrumRoughness(wavelengths=(0.05, 0.01), levels=(0.0, -6.0), level_offset=-3.0)
    real = src.realisation(10.0)
    for k, L_db in ((13, -3.0), (20, -9.0)):   # 0.05 m: band 13; 0.01 m: band 20
        sel = (real.wavenumber >= 10 ** (k / 10 - 0.05)) & (real.wavenumber < 10 ** (k / 10 + 0.05))
        assert 10 * np.log10(np.sum(real.amplitude[sel] ** 2 / 2) / 1e-12) == pytest.approx(L_db, abs=1e-9)
    with pytest.raises(ParameterError, match="not a one-third-octave band"):
        SpectrumRoughness(wavelengths=(0.045,), levels=(0.0,))
    with pytest.raises(ParameterError, match=r"SpectrumRoughness.name = 'en13848'"):
        SpectrumRoughness(name="en13848")
    with pytest.raises(ParameterError, match="too short for the band"):
        SpectrumRoughness(name="iso3095").realisation(0.5)


# ---------------------------------------------------------------- files
@pytest.mark.parametrize("text, line, words", [
    ("position_m,roughness_m\n0.0,1e-6\n0.001,abc\n", 3, "two comma-separated numbers"),
    ("0.0,1e-6\n0.001,2e-6,5\n", 2, "two comma-separated numbers"),
    ("# comment\n\n0.0,1e-6\n0.0,2e-6\n", 4, "increase strictly"),
    ("0.0,1e-6\n0.001,nan\n", 2, "finite"),
    ("x,r\n0.0,1e-6\ny,z\n", 3, "two comma-separated numbers"),
])
def test_malformed_csv_names_the_line(tmp_path, text, line, words):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(ConfigError, match=rf"line {line}: .*{words}"):
        FileRoughness(path=str(p))


def test_csv_needs_two_samples_and_an_existing_file(tmp_path):
    p = tmp_path / "one.csv"
    p.write_text("# only one\n0.0,1e-6\n")
    with pytest.raises(ConfigError, match="at least 2"):
        read_profile_csv(p)
    with pytest.raises(ConfigError, match="does not exist"):
        FileRoughness(path=str(tmp_path / "missing.csv"))


def test_file_and_sine_sources_agree(tmp_path, greens):
    lam, amp = 0.05, 5e-6
    X = np.arange(-4.0, 6.0, 2e-4)
    p = tmp_path / "sine.csv"
    with open(p, "w") as fh:
        fh.write("# a measured profile: the same sine\nposition_m,roughness_m\n")
        for x in X:
            fh.write(f"{x:.6f},{amp * np.sin(2 * np.pi * x / lam):.9e}\n")
    base = _round(V_LOW, run_in=1.0, run_out=1.0)
    m_file = base.replace(irregularities=Irregularities(rail_roughness=[FileRoughness(str(p))]))
    m_sine = base.replace(irregularities=Irregularities(rail_roughness=[SineRoughness(lam, amp)]))
    a = wr.simulate(m_file, greens=greens[V_LOW]).contact_force.values
    b = wr.simulate(m_sine, greens=greens[V_LOW]).contact_force.values
    dyn = np.std(b)
    assert dyn > 300.0
    assert np.sqrt(np.mean((a - b) ** 2)) < 2e-3 * dyn
    # a rail file that does not cover the run is an error naming what is needed
    short = tmp_path / "short.csv"
    short.write_text("0.0,0.0\n1.0,0.0\n")
    m = base.replace(irregularities=Irregularities(rail_roughness=[FileRoughness(str(short))]))
    with pytest.raises(ParameterError, match="covers X = 0 .. 1 m, but the run needs"):
        wr.simulate(m, greens=greens[V_LOW])


# ---------------------------------------------------------------- conventions and shapes
def test_wheel_roughness_convention():
    """The wheel point at arc length s from the reference point is over X = x_impact + s."""
    m = Model(flat=Flat(kind="none"), run=Run(impact_position=0.3))
    C = 2 * np.pi * R
    x_imp = 0.3 * L
    n = 40
    irr = Irregularities(wheel_roughness=[SineRoughness(wavelength=C / n + 1e-4, amplitude=3e-6, phase=0.4)])
    s = np.linspace(0, C, 777)
    r = combined_roughness(m.replace(irregularities=irr), x_imp + s + 2 * C)
    np.testing.assert_allclose(r, 3e-6 * np.sin(2 * np.pi * n * s / C + 0.4), atol=1e-15)
    # out-of-roundness A cos(n theta + p) is the wheel sine of wavelength C / n and phase p + pi/2
    oor = Irregularities(out_of_roundness=OutOfRoundness(harmonics=[(n, 3e-6, 0.4 - np.pi / 2)]))
    r_oor = combined_roughness(m.replace(irregularities=oor), x_imp + s - C)
    np.testing.assert_allclose(r_oor, r, atol=1e-15)


def test_out_of_roundness_file_equals_harmonics(tmp_path):
    th = np.linspace(0, 2 * np.pi, 3601)
    p = tmp_path / "oor.csv"
    np.savetxt(p, np.c_[th, 2e-5 * np.cos(3 * th + 0.2)], delimiter=",", header="angle_rad,dr_m")
    a = OutOfRoundness(path=str(p)).radius_deviation(np.linspace(-7, 7, 101))
    b = OutOfRoundness(harmonics=[(3, 2e-5, 0.2)]).radius_deviation(np.linspace(-7, 7, 101))
    np.testing.assert_allclose(a, b, atol=2e-5 * (3 * np.pi / 1800) ** 2)


def test_rail_joint_and_defect_shapes():
    d, l = 1.2e-3, 0.6
    j = RailJoint(position=2.0, depth=d, length=l)
    X = np.array([2.0 - l, 2.0 - l / 2, 2.0 - l / 4, 2.0, 2.0 + l / 4, 2.0 + l])
    np.testing.assert_allclose(j.evaluate(X), [0, 0, -d / 2, -d, -d / 2, 0], atol=1e-15)
    # a total dip angle 2 alpha: each leg has the slope alpha = 2 d / l
    ja = RailJoint(position=2.0, dip_angle=4 * d / l, length=l)
    np.testing.assert_allclose(ja.evaluate(X), j.evaluate(X), atol=1e-15)
    with pytest.raises(ParameterError, match="exactly one of depth"):
        RailJoint(position=0.0, depth=d, dip_angle=0.01)
    b = RailDefect(position=1.0, length=0.1, height=-2e-4)
    Xd = np.linspace(0.9, 1.1, 20001)
    assert b.evaluate(1.0) == pytest.approx(-2e-4)
    assert np.trapezoid(b.evaluate(Xd), Xd) == pytest.approx(-2e-4 * 0.1 / 2, rel=1e-6)
    with pytest.raises(ParameterError, match="RailDefect.shape = 'square'"):
        RailDefect(shape="square")


def test_toml_round_trip_with_irregularities(tmp_path):
    prof = tmp_path / "rail.csv"
    prof.write_text("-10,0\n10,1e-6\n")
    irr = Irregularities(
        rail_roughness=[SpectrumRoughness(name="iso3095", seed=3), FileRoughness(str(prof))],
        wheel_roughness=[SineRoughness(0.1, 2e-6)],
        rail_joints=[RailJoint(position=1.0, depth=1e-3)],
        rail_defects=[RailDefect(position=2.0, height=1e-4, shape="triangle")],
        extra_flats=[ExtraFlat(angle=np.pi, kind="new")],
        out_of_roundness=OutOfRoundness(harmonics=[(3, 1e-5, 0.0)]))
    m = Model().replace(irregularities=irr, run_in=0.9)
    p = tmp_path / "m.toml"
    m.to_toml(p)
    assert Model.from_toml(p) == m
    # a relative profile path is taken relative to the TOML file
    text = p.read_text().replace(str(prof), "rail.csv")
    q = tmp_path / "sub"
    q.mkdir()
    (q / "m.toml").write_text(text)
    (q / "rail.csv").write_text(prof.read_text())
    assert Model.from_toml(q / "m.toml").irregularities.rail_roughness[1].path == str(q / "rail.csv")
    # an existing model without irregularities writes no such section
    assert "irregularities" not in Model().to_dict()
    with pytest.raises(ConfigError, match="unknown key"):
        Irregularities.from_dict({"rail_joints": [{"position": 1.0, "deep": 1e-3}]})


# ---------------------------------------------------------------- several flats
def test_two_flat_profile_equals_rotated_contour_of_the_intersection():
    """Two overlapping new flats 0.15 rad apart: the kernel's profile against eq. (9) applied
    to the contour of the wheel with both, r = min(r_1(psi), r_2(psi - 0.15))."""
    g = flat_geometry(Flat(kind="new"), R)
    theta = 0.15
    xp = np.linspace(-0.025, 0.025, 501)
    base = np.empty_like(xp)
    round_profile(xp, g.radius, base)
    for phi in (0.02, 0.075, 0.13):
        z = np.empty_like(xp)
        wheel_profile(phi, xp, g.radius, g.code, g.depth, g.half_angle, z)
        extra_flats_below(phi, xp, g.radius, np.array([g.code]), np.array([g.depth]),
                          np.array([g.half_angle]), np.array([1.0]), np.array([theta]), base,
                          np.inf, z, np.empty_like(xp))
        ref = an.rotated_contour_profile(
            lambda psi: np.minimum(contour(g, psi), contour(g, psi - theta)), phi, g.radius, xp)
        assert np.max(np.abs(z - ref)) < 2e-9


def test_two_flats_half_a_revolution_apart(greens):
    """Flats at 0 and pi: impacts a half revolution (pi R = 1.41 m) apart.  The run-in must be
    free of impacts: the flat at pi last hit pi R before x_impact, so run_in <= pi R - 0.5 m
    (0.91 m); the run goes on over more than a revolution."""
    run = Run(speed=V_LOW, run_in=0.9, run_out=2 * np.pi * R + 0.45)
    two = Model(run=run, irregularities=Irregularities(extra_flats=[ExtraFlat(angle=np.pi)]))
    ds = wr.simulate(two, greens=greens[V_LOW])
    F, x = ds.contact_force.values, ds.x.values
    x_imp = ds.attrs["x_impact"]
    P = two.wheel.preload
    peaks = []
    for k in range(3):                           # impacts at x_imp + k pi R
        c = x_imp + k * np.pi * R
        w = (x > c - 0.2) & (x < c + 0.3)
        i = int(np.argmax(np.where(w, F, -np.inf)))
        peaks.append((x[i], F[i]))
        assert F[i] > 1.5 * P
    assert peaks[1][0] - peaks[0][0] == pytest.approx(np.pi * R, abs=0.01)
    assert peaks[2][0] - peaks[0][0] == pytest.approx(2 * np.pi * R, abs=0.01)
    # between the impacts the force settles back to sleeper passing around P
    mid = (x > x_imp + 0.5 * np.pi * R) & (x < x_imp + 0.8 * np.pi * R)
    assert np.all(np.abs(F[mid] - P) < 0.15 * P)
    # the second impact is that of a wheel with the flat at pi only
    one = Model(flat=Flat(kind="none"), run=run,
                irregularities=Irregularities(extra_flats=[ExtraFlat(angle=np.pi)]))
    F1 = wr.simulate(one, greens=greens[V_LOW]).contact_force.values
    w = (x > x_imp + np.pi * R - 0.1) & (x < x_imp + np.pi * R + 0.3)
    assert np.max(np.abs(F[w] - F1[w])) < 0.02 * F[w].max()


def test_run_in_limit_with_several_flats():
    ef = Irregularities(extra_flats=[ExtraFlat(angle=np.pi)])
    with pytest.raises(ParameterError, match=r"Run.run_in = 1.0 .*valid range \(0, 0.9137\]"):
        Model(run=Run(run_in=1.0), irregularities=ef)
    Model(run=Run(run_in=0.9), irregularities=ef)
    # only the flat at pi on a wheel without Model.flat: the same limit
    with pytest.raises(ParameterError, match="Run.run_in = 1.0"):
        Model(flat=Flat(kind="none"), run=Run(run_in=1.0), irregularities=ef)
    assert wr.model.parameters.run_in_limit(Model(run=Run(run_in=0.5), irregularities=ef)) == \
        pytest.approx(np.pi * R - 0.5)
    # a round wheel has no limit (roughness runs of any length)
    Model(flat=Flat(kind="none"), run=Run(run_in=50.0))
    with pytest.raises(ParameterError, match=r"extra_flats\[0\].length = 0.03 m: a rounded flat"):
        Model(irregularities=Irregularities(extra_flats=[ExtraFlat(length=0.03)]), run=Run(run_in=0.5))
    with pytest.raises(ParameterError, match="ExtraFlat.kind = 'none'"):
        ExtraFlat(kind="none")


# ---------------------------------------------------------------- fast against direct
def test_fast_agrees_with_direct_on_roughness():
    """ISO 3095 limit roughness (seed 1) plus a dipped joint at 100 km/h, round wheel."""
    irr = Irregularities(rail_roughness=[SpectrumRoughness(name="iso3095", seed=1)],
                         rail_joints=[RailJoint(position=0.5, depth=0.5e-3, length=0.4)])
    m = _round(100 / 3.6, run_in=2.0, run_out=1.5).replace(irregularities=irr)
    fast = wr.simulate(m)
    direct = wr.simulate_direct(m)
    Ff, Fd = fast.contact_force.values, direct.contact_force.values
    P = m.wheel.preload
    assert Ff[0] == pytest.approx(P, rel=1e-9) and Fd[0] == pytest.approx(P, rel=1e-9)
    w = fast.x.values >= 0.0
    dyn = np.sqrt(np.mean((Ff[w] - P) ** 2))
    assert dyn > 5e3                                       # a real dynamic force
    assert np.sqrt(np.mean((Ff[w] - Fd[w]) ** 2)) < 0.03 * dyn
    assert abs(Ff.max() - Fd.max()) < 0.01 * Ff.max()


# ---------------------------------------------------------------- force spectrum
def test_force_spectrum_of_a_known_sinusoid():
    dt, n, A, P = 2e-5, 50000, 800.0, 117.7e3
    f0 = 40 / (n * dt) * 31          # on a frequency line: 1240 Hz
    t = np.arange(n) * dt
    ds = xr.Dataset(dict(contact_force=("time", P + A * np.sin(2 * np.pi * f0 * t))),
                    coords=dict(time=t, x=("time", 10.0 * t)), attrs=dict(x_impact=0.0, run_speed=10.0))
    sp = force_spectrum(ds)
    assert sp.frequency.attrs["units"] == "Hz" and sp.psd.attrs["units"] == "N2/Hz"
    assert sp.band_level.attrs["units"] == "dB re 1 N"
    df = float(sp.frequency[1] - sp.frequency[0])
    assert float(sp.psd.sum()) * df == pytest.approx(A ** 2 / 2, rel=1e-3)     # Parseval
    assert float(sp.amplitude.max()) == pytest.approx(A, rel=1e-3)
    assert float(sp.frequency[int(np.argmax(sp.amplitude.values))]) == pytest.approx(f0)
    b = int(np.argmax((sp.band_lower.values <= f0) & (sp.band_upper.values > f0)))
    assert float(sp.band_nominal[b]) == 1250.0
    assert float(sp.band_level[b]) == pytest.approx(20 * np.log10(A / np.sqrt(2)), abs=0.05)


def test_force_spectrum_of_a_roughness_run_and_its_figure(greens, tmp_path):
    from wheelrail.results.plotting import plot_force_spectrum

    lam = L / 9.5                            # f = 9.5 v / L_S = 203 Hz at 50 km/h
    ds = _sine_run(greens, V_LOW, lam, 2e-6)
    sp = force_spectrum(ds, x_range=(0.0, N_BAYS * L))
    f = V_LOW / lam
    b = int(np.argmax((sp.band_lower.values <= f) & (sp.band_upper.values > f)))
    amp = _lock_in(ds, f, 0.0)
    # the band holds the roughness response (plus a little sleeper-passing content)
    assert float(sp.band_level[b]) == pytest.approx(20 * np.log10(amp / np.sqrt(2)), abs=1.0)
    fig = plot_force_spectrum(sp, tmp_path / "s.png")
    assert (tmp_path / "s.png").stat().st_size > 10_000
    import matplotlib.pyplot as plt

    plt.close(fig)


# ---------------------------------------------------------------- command line
def test_cli_roughness_run(capsys, tmp_path):
    nc, png = tmp_path / "r.nc", tmp_path / "s.png"
    assert main(["run", "--flat", "none", "--rail-roughness", "sine:0.05,2e-6",
                 "--wheel-roughness", "spectrum:iso3095", "--seed", "4", "--distance", "3",
                 "--rail-joint", "x=0.6,length=0.4,depth=2e-4", "--json",
                 "--out", str(nc), "--spectrum", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["max_force_kN"] > 117.7
    ds = xr.open_dataset(nc)
    assert ds.attrs["run_run_out"] == pytest.approx(3.0 - 2.0)
    rail = json.loads(ds.attrs["irregularities_rail_roughness"])
    wheel = json.loads(ds.attrs["irregularities_wheel_roughness"])
    assert rail == [{"type": "sine", "wavelength": 0.05, "amplitude": 2e-6, "phase": 0.0}]
    assert wheel[0]["name"] == "iso3095" and wheel[0]["seed"] == 4
    ds.close()
    assert png.stat().st_size > 10_000


def test_cli_extra_flat_and_errors(capsys, tmp_path):
    # the default run-in is shortened for an extra flat whose earlier impact falls into it;
    # a run-in the user gives is kept, and refused with its range
    assert main(["run", "--extra-flat", "angle=3.14159", "--json"]) == 0
    assert "run-in shortened to 0.9 m" in capsys.readouterr().err
    assert main(["run", "--extra-flat", "angle=3.14159", "--run-in", "2", "--json"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--run-in 2" in err and "valid range" in err and len(err.splitlines()) == 1
    bad = tmp_path / "bad.csv"
    bad.write_text("0.0,1e-6\n0.1;2e-6\n")
    assert main(["run", "--flat", "none", "--rail-roughness", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert "line 2" in err and len(err.splitlines()) == 1
    assert main(["run", "--flat", "none", "--rail-roughness", "sine:0.05"]) == 2
    assert "sine:WAVELENGTH_M,AMPLITUDE_M" in capsys.readouterr().err
    assert main(["run", "--flat", "none", "--distance", "1.0"]) == 2
    assert "--distance" in capsys.readouterr().err


def test_cli_help_documents_the_options(capsys):
    with pytest.raises(SystemExit):
        main(["verify", "--help"])
    text = capsys.readouterr().out
    for opt in ("--rail-roughness", "--wheel-roughness", "spectrum:NAME", "sine:WAVELENGTH_M",
                "--seed", "--distance", "--rail-joint", "--rail-defect", "--extra-flat",
                "--out-of-roundness"):
        assert opt in text
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    assert "--spectrum" in capsys.readouterr().out


def test_new_dataclasses_are_frozen_documented_and_validated():
    import dataclasses

    classes = (SineRoughness, SpectrumRoughness, FileRoughness, RailJoint, RailDefect, ExtraFlat,
               OutOfRoundness, Irregularities)
    for cls in classes:
        assert cls.__dataclass_params__.frozen
        for f in dataclasses.fields(cls):
            if f.init:
                assert f.name in cls.__doc__, f"{cls.__name__}.{f.name} undocumented"
    with pytest.raises(dataclasses.FrozenInstanceError):
        SineRoughness().amplitude = 1.0
    with pytest.raises(ParameterError, match=r"SineRoughness.wavelength = 0.0001 is outside the valid range"):
        SineRoughness(wavelength=1e-4)
    with pytest.raises(ParameterError, match=r"Irregularities.rail_roughness holds"):
        Irregularities(rail_roughness=[RailJoint(depth=1e-3)])
    with pytest.raises(TypeError):
        SineRoughness(wave_length=0.05)
