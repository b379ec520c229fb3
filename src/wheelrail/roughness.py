"""Roughness and discrete irregularities of rail and wheel (paper eq. 19).

The contact springs see the combined roughness r(x + x') of rail and wheel (eq. 19): the
spring at x' ahead of the wheel centre x is compressed by r more; r is positive for an
asperity on the rail, and a local increase of the wheel radius acts the same way.  The
bedding itself is the contact filter: the force responds to the roughness averaged over
the springs in contact.  This module describes the inputs as frozen dataclasses, gathers
them in the :class:`Irregularities` section of a :class:`~wheelrail.parameters.Model`, and
turns them into the one table r(X) over track position X that both solvers take.

Conventions
-----------
Track position X [m]: the coordinate of the result's ``x`` (x = 0 at a sleeper); the
contact point of the spring at x' lies at X = x + x'.

Rail: r_R(X) is fixed to the track.

Wheel: r_W(s) is fixed to the wheel, a function of the arc length s [m] along the true
circumference C = 2 pi R, measured in the direction of rolling from the *reference point*:
the wheel point that is at the bottom when the wheel angle phi = 0, i.e. when the wheel
centre stands at ``x_impact = Run.impact_position * L_S`` (where the centre of
``Model.flat`` is at the bottom).  The wheel rolls without slip with phi = (x - x_impact)/R
(eq. 15 with the true radius), so the wheel point at arc length s touches the rail at the
track position X = x_impact + s + n C; conversely the wheel point over the track position X
is at s = (X - x_impact) mod C.  r_W is therefore periodic in X with the period C, and

    r(X) = r_R(X) + r_W((X - x_impact) mod C).

Wheel sources are realised periodic over C: a sine's wavelength is rounded to C / n with n
the nearest whole number of wavelengths per revolution; a spectrum is realised with the
harmonics of the circumference; a file is one revolution.

Out-of-roundness as wheel roughness: a radius deviation dr(theta) (theta = s / R from the
reference point) moves the wheel surface at the contact down by dr, which is exactly a
roughness r_W(s) = dr(s / R) to first order.  The wheel profile in the window is that of the
round reduced wheel lowered by dr(s(x + x')); what this neglects is of order dr (a/R)^2 and
dr'' a^2 (a the contact half-length, about 7 mm, R* = 0.225 m): below 0.1 % of dr for
harmonic orders up to about 50 (wavelengths above about 5 cm).  It is therefore exact enough
for out-of-roundness of small amplitude (the usual tens of micrometres), and it keeps the
rigid-body motion of an eccentric wheel (order 1) out of the model, as the fixed suspension
top of eq. (16) does anyway.

Several flats: ``Model.flat`` is the flat at the angle 0 (its centre is the reference point);
each :class:`ExtraFlat` is a further flat whose centre lies at ``angle`` theta_k [rad] from
the reference point, so it is at the bottom when phi = theta_k, at x = x_impact + R theta_k
(mod C).  The run-in must be free of impacts (see :class:`~wheelrail.parameters.Model`).

Sources of roughness (each usable for rail or wheel)
----------------------------------------------------
* :class:`FileRoughness`: a measured profile, CSV (see :func:`read_profile_csv`), resampled
  by linear interpolation;
* :class:`SpectrumRoughness`: a random realisation of a one-third-octave band spectrum with a
  given seed (the EN ISO 3095 limit is the preset ``"iso3095"``);
* :class:`SineRoughness`: one sinusoid.

Discrete irregularities: :class:`RailJoint` (dipped joint), :class:`RailDefect` (local bump
or depression), :class:`ExtraFlat`, :class:`OutOfRoundness` (harmonics or a file).
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from .errors import ConfigError, ParameterError
from .flats import Flat, FlatKind
from .validation import coerce_enum, param, plain, validate

__all__ = [
    "SourceType",
    "DefectShape",
    "SineRoughness",
    "SpectrumRoughness",
    "FileRoughness",
    "RailJoint",
    "RailDefect",
    "ExtraFlat",
    "OutOfRoundness",
    "Irregularities",
    "Realisation",
    "SPECTRA",
    "ISO3095_RAIL_LIMIT",
    "read_profile_csv",
    "third_octave_band",
    "rail_roughness",
    "wheel_roughness",
    "combined_roughness",
    "table_spacing",
    "roughness_table",
    "source_from_text",
    "joint_from_text",
    "defect_from_text",
    "extra_flat_from_text",
    "harmonic_from_text",
]

_TWO_PI = 2.0 * math.pi
#: reference roughness of the levels, r0 = 1 um
R0 = 1e-6
#: table and realisation grids take at least this many points per shortest wavelength
POINTS_PER_WAVELENGTH = 32
#: half width of a base-ten one-third-octave band, as a power of ten (IEC 61260)
_HALF_BAND = 0.05


# ----------------------------------------------------------------------------- validation
def _fields_dict(obj) -> dict[str, Any]:
    return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}


def _from_table(cls, data, where: str, skip=("type",)):
    if not isinstance(data, dict):
        raise ConfigError(f"{where} must be a table, got {data!r}")
    valid = {f.name for f in dataclasses.fields(cls) if f.init}
    bad = set(data) - valid - set(skip)
    if bad:
        raise ConfigError(f"unknown key(s) {sorted(bad)} in {where}; valid keys: {sorted(valid)}")
    return cls(**{k: v for k, v in data.items() if k not in skip})


# ----------------------------------------------------------------------------- CSV profiles
def read_profile_csv(path, columns=("position [m]", "roughness [m]")):
    """Read a measured profile: two comma-separated columns of numbers.

    Format: UTF-8 text, one sample per line, ``position,value`` in SI units (for rail and
    wheel roughness: position [m], roughness [m]; for :class:`OutOfRoundness`: angle [rad],
    radius deviation [m]).  Blank lines and lines starting with ``#`` are ignored; the first
    other line may be a header of non-numeric names (``position_m,roughness_m``), which is
    skipped.  Positions must be finite and strictly increasing; at least two samples.

    Parameters
    ----------
    path : str or Path
    columns : pair of str
        Names of the two columns for the error messages.

    Returns
    -------
    positions, values : ndarray, shape (n,)

    Raises
    ------
    ConfigError
        The file cannot be read or is malformed; the message names the file and the line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"profile file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"profile file {str(path)!r} cannot be read: {exc}") from None
    pos, val = [], []
    seen_data_or_header = False
    expect = f"two comma-separated numbers ({columns[0]}, {columns[1]})"
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        parts = [p.strip() for p in line.split(",")]
        where = f"profile file {str(path)!r}, line {lineno}"
        numbers = []
        for p in parts:
            try:
                numbers.append(float(p))
            except ValueError:
                numbers.append(None)
        if not seen_data_or_header and all(n is None for n in numbers):
            seen_data_or_header = True      # a header line of names
            continue
        seen_data_or_header = True
        if len(parts) != 2 or any(n is None for n in numbers):
            raise ConfigError(f"{where}: expected {expect}, got {raw.strip()!r}")
        x, y = numbers
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ConfigError(f"{where}: values must be finite, got {raw.strip()!r}")
        if pos and not x > pos[-1]:
            raise ConfigError(
                f"{where}: {columns[0]} must increase strictly, got {x!r} after {pos[-1]!r}")
        pos.append(x)
        val.append(y)
    if len(pos) < 2:
        raise ConfigError(f"profile file {str(path)!r} holds {len(pos)} sample(s); at least 2 "
                          f"lines of {expect} are needed")
    return np.array(pos), np.array(val)


def _periodic_interp(s, positions, values, period, where):
    """Linear interpolation of one period of samples at s (any real, wrapped)."""
    if positions[0] < -1e-12 or positions[-1] > period * (1 + 1e-9):
        raise ParameterError(
            f"{where} covers {positions[0]:.6g} .. {positions[-1]:.6g}; one revolution must lie "
            f"within 0 .. {period:.6g}")
    if positions[-1] >= period * (1 - 1e-12):     # closing sample at the period: drop it
        positions, values = positions[:-1], values[:-1]
    spacing = np.diff(positions)
    gap = positions[0] + period - positions[-1]
    if len(positions) < 2 or gap > 10.0 * max(float(np.median(spacing)), 1e-300):
        raise ParameterError(
            f"{where} must cover the whole revolution 0 .. {period:.6g}: it covers "
            f"{positions[0]:.6g} .. {positions[-1]:.6g}, a gap of {gap:.3g} across the start")
    xp = np.concatenate([positions, [positions[0] + period]])
    fp = np.concatenate([values, [values[0]]])
    w = np.mod(np.asarray(s, dtype=float) - positions[0], period) + positions[0]
    return np.interp(w, xp, fp)


# ----------------------------------------------------------------------------- spectra
#: EN ISO 3095:2013 rail roughness limit: one-third-octave band level [dB re 1 um] per
#: nominal band wavelength [m], 0.4 m to 3.15 mm (22 bands).
#:
#: Source: ISO 3095:2013 (EN ISO 3095:2013), clause 6.2.5 and Figure 2, the default upper
#: limit of the rail roughness of the reference track for vehicle type tests (the standard
#: gives it as a figure with the level printed beside each point, not as an annex table).
#: NOT VERIFIED AGAINST THE STANDARD: no copy of it was available to us.  The numbers are
#: transcribed from the open-source project phonometry (github.com/jmrplens/phonometry:
#: ``tests/reference_data/rolling_stock_noise.py``, ``FIGURE_2_LIMIT_DB``, and
#: ``src/phonometry/environment/sources/rolling_stock_noise.py``,
#: ``REFERENCE_TRACK_ROUGHNESS_LIMIT_DB``), whose author states that they were read from
#: the levels printed in ISO 3095:2013 Figure 2 and that the same 22 values are printed as
#: the "2007 TSI limit" in the listing of EN 15610:2009 Annex B.9.2.  Check them against
#: your copy of the standard before relying on them for compliance work.
ISO3095_RAIL_LIMIT: tuple[tuple[float, float], ...] = (
    (0.4, 17.1), (0.315, 15.0), (0.25, 13.0), (0.2, 11.0), (0.16, 9.0), (0.125, 7.0),
    (0.1, 4.9), (0.08, 2.9), (0.063, 0.9), (0.05, -1.1), (0.04, -3.2), (0.0315, -5.0),
    (0.025, -5.6), (0.02, -6.2), (0.016, -6.8), (0.0125, -7.4), (0.01, -8.0), (0.008, -8.6),
    (0.0063, -9.2), (0.005, -9.8), (0.004, -10.4), (0.00315, -11.0),
)

#: named spectrum presets: name -> ((nominal wavelength [m], level [dB re 1 um]), ...)
SPECTRA: dict[str, tuple[tuple[float, float], ...]] = {
    "iso3095": ISO3095_RAIL_LIMIT,
}


def third_octave_band(wavelength: float) -> int:
    """Index k of the base-ten one-third-octave band of a (nominal) wavelength [m].

    Band k has the centre wavenumber 10^(k/10) [1/m] and the edges 10^(k/10 -+ 1/20)
    (IEC 61260 base-ten bands read in wavenumber); the nominal wavelengths (0.4 m, 3.15 mm,
    ...) lie within 2 % of 10^(-k/10).

    Raises
    ------
    ValueError
        ``wavelength`` is not within 3.5 % of a band centre.
    """
    q = -10.0 * math.log10(wavelength)
    k = int(round(q))
    if abs(q - k) > 0.15:
        raise ValueError(f"{wavelength!r} m is not a one-third-octave band wavelength "
                         f"(nearest band centre {10 ** (-k / 10):.5g} m)")
    return k


@dataclass(frozen=True, eq=False)
class Realisation:
    """A random-phase roughness realisation r(X) = sum_n a_n cos(2 pi kappa_n X + theta_n).

    Attributes
    ----------
    period : float, m
        Length D over which the realisation repeats; kappa_n = n / D.
    harmonic : ndarray (n_c,), int
        Harmonic numbers n of the components.
    wavenumber : ndarray (n_c,), 1/m
        kappa_n = n / D.
    amplitude : ndarray (n_c,), m
    phase : ndarray (n_c,), rad
    """

    period: float
    harmonic: np.ndarray
    wavenumber: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray

    def evaluate(self, X, chunk: int = 4096) -> np.ndarray:
        """r [m] at positions ``X`` [m] by direct summation (exact; for few points)."""
        X = np.atleast_1d(np.asarray(X, dtype=float))
        out = np.empty(X.shape)
        flat = X.ravel()
        res = out.ravel()
        for i in range(0, len(flat), chunk):
            arg = _TWO_PI * np.outer(flat[i:i + chunk], self.wavenumber) + self.phase
            res[i:i + chunk] = np.cos(arg) @ self.amplitude
        return res.reshape(X.shape)

    def sample(self, spacing: float):
        """r on the grid X_m = m D / N, m = 0 .. N - 1, with D / N <= ``spacing`` [m] (FFT).

        Returns
        -------
        dx : float, m
            Grid spacing D / N.
        values : ndarray (N,), m
        """
        import scipy.fft

        n_max = int(self.harmonic.max()) if self.harmonic.size else 0
        N = scipy.fft.next_fast_len(max(int(math.ceil(self.period / spacing)), 2 * n_max + 2))
        C = np.zeros(N // 2 + 1, dtype=complex)
        C[self.harmonic] = self.amplitude * np.exp(1j * self.phase) * (N / 2.0)
        return self.period / N, scipy.fft.irfft(C, n=N)


@functools.lru_cache(maxsize=16)
def _sampled(source, period, spacing):
    real = source.realisation(period)
    dx, values = real.sample(spacing)
    values.setflags(write=False)
    return dx, values


class SourceType(str, enum.Enum):
    """Kind of roughness source (the ``type`` key in TOML)."""

    FILE = "file"          #: a measured profile, :class:`FileRoughness`
    SPECTRUM = "spectrum"  #: a one-third-octave spectrum, :class:`SpectrumRoughness`
    SINE = "sine"          #: one sinusoid, :class:`SineRoughness`


@dataclass(frozen=True)
class SineRoughness:
    """A sinusoidal roughness r = amplitude sin(2 pi X / wavelength + phase).

    On the rail X is the track position; on the wheel it is the arc length s, and the
    wavelength is rounded to C / n (C = 2 pi R, n >= 1 the nearest whole number of
    wavelengths per revolution) so that the wheel stays periodic.

    Attributes
    ----------
    wavelength : float, m
        Wavelength lambda (1 mm to 100 m).
    amplitude : float, m
        Amplitude (half the peak-to-peak height).
    phase : float, rad
        Phase at X = 0 (rail) or s = 0 (wheel).
    """

    wavelength: float = param(0.05, "m", 1e-3, 100.0, "wavelength", lo_open=False)
    amplitude: float = param(1e-6, "m", 0.0, 0.01, "amplitude", lo_open=False)
    phase: float = param(0.0, "rad", -100.0, 100.0, "phase", lo_open=False)

    type: ClassVar[SourceType] = SourceType.SINE

    def __post_init__(self):
        validate(self)

    def effective_wavelength(self, period: float | None = None) -> float:
        """Wavelength [m] used: as given, or rounded to period / n on a wheel of ``period`` [m]."""
        if period is None:
            return self.wavelength
        return period / max(1, int(round(period / self.wavelength)))

    def shortest_wavelength(self) -> float:
        """Shortest wavelength [m] in the source (for the table spacing)."""
        return self.wavelength

    def evaluate(self, X, period: float | None = None, spacing: float | None = None) -> np.ndarray:
        """r [m] at ``X`` [m]; ``period`` [m] for a wheel source (circumference)."""
        lam = self.effective_wavelength(period)
        return self.amplitude * np.sin(_TWO_PI * np.asarray(X, dtype=float) / lam + self.phase)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict with ``type = "sine"`` (TOML)."""
        return {"type": self.type.value, **_fields_dict(self)}


@dataclass(frozen=True)
class SpectrumRoughness:
    """A random realisation of a one-third-octave band roughness spectrum.

    Give either a preset ``name`` (see :data:`SPECTRA`; ``"iso3095"``: the EN ISO 3095:2013
    rail roughness limit) or the bands as ``wavelengths`` and ``levels``.

    The realisation repeats over the length D (``length`` on the rail, the circumference on
    a wheel) and is the sum of cosines at the wavenumbers kappa_n = n / D (n = 1, 2, ...).
    The lines n / D inside band b (lower edge included, upper excluded) share its mean
    square equally: with N_b lines and the band rms r_b = 1 um * 10^((L_b + offset) / 20),
    each has the amplitude a_n = r_b sqrt(2 / N_b), so over one period the band holds
    exactly L_b.  The phases are theta = 2 pi U with U = ``np.random.default_rng(seed)
    .random(n_lines)``, drawn in the order of increasing wavenumber over all bands: the same
    seed gives the same realisation on every machine.

    Attributes
    ----------
    name : str
        Preset name, or "" when ``wavelengths`` and ``levels`` are given.
    wavelengths : tuple of float, m
        Band wavelengths (nominal or exact base-ten one-third-octave centres).
    levels : tuple of float, dB re 1 um
        Band levels L_b = 10 lg(r_b^2 / (1 um)^2) (the band rms roughness).
    seed : int, -
        Seed of the phases (>= 0).
    length : float, m
        Period D of a rail realisation (1 m to 10 km); a longer run sees it repeat.  Unused
        on a wheel (D = 2 pi R).
    level_offset : float, dB
        Added to every level (e.g. -5 for 5 dB below a limit).
    """

    name: str = ""
    wavelengths: tuple = ()
    levels: tuple = ()
    seed: int = param(0, "-", 0, 2 ** 63 - 1, "seed", lo_open=False, integer=True)
    length: float = param(100.0, "m", 1.0, 1e4, "realisation period", lo_open=False)
    level_offset: float = param(0.0, "dB", -100.0, 100.0, "level offset", lo_open=False)

    type: ClassVar[SourceType] = SourceType.SPECTRUM

    def __post_init__(self):
        validate(self)
        cls = type(self).__name__
        wl = tuple(float(w) for w in self.wavelengths)
        lv = tuple(float(v) for v in self.levels)
        object.__setattr__(self, "wavelengths", wl)
        object.__setattr__(self, "levels", lv)
        if not isinstance(self.name, str):
            raise ParameterError(f"{cls}.name = {self.name!r} must be a string")
        if self.name:
            if self.name not in SPECTRA:
                raise ParameterError(
                    f"{cls}.name = {self.name!r} is not a known spectrum; valid names: "
                    f"{sorted(SPECTRA)}")
            if wl or lv:
                raise ParameterError(
                    f"{cls}: give either name = {self.name!r} or wavelengths and levels, not both")
            return
        if not wl or len(wl) != len(lv):
            raise ParameterError(
                f"{cls}.wavelengths ({len(wl)} values) and {cls}.levels ({len(lv)} values) must "
                f"be non-empty and of the same length (or give a preset name, one of "
                f"{sorted(SPECTRA)})")
        bands = []
        for w in wl:
            if not (math.isfinite(w) and 1e-4 <= w <= 100.0):
                raise ParameterError(f"{cls}.wavelengths holds {w!r}; valid range [0.0001, 100] m")
            try:
                bands.append(third_octave_band(w))
            except ValueError as exc:
                raise ParameterError(f"{cls}.wavelengths: {exc}") from None
        if len(set(bands)) != len(bands):
            raise ParameterError(f"{cls}.wavelengths = {wl!r} names a band twice")
        for v in lv:
            if not (math.isfinite(v) and -100.0 <= v <= 100.0):
                raise ParameterError(f"{cls}.levels holds {v!r}; valid range [-100, 100] dB re 1 um")

    def table(self) -> tuple[tuple[float, float], ...]:
        """((nominal wavelength [m], level [dB re 1 um]), ...) of the spectrum, offset applied."""
        rows = SPECTRA[self.name] if self.name else tuple(zip(self.wavelengths, self.levels))
        return tuple((w, v + self.level_offset) for w, v in rows)

    def bands(self):
        """Band indices k (ascending wavenumber) and levels [dB re 1 um], offset applied."""
        rows = sorted(((third_octave_band(w), v) for w, v in self.table()))
        return np.array([k for k, _ in rows]), np.array([v for _, v in rows])

    def shortest_wavelength(self) -> float:
        """Shortest wavelength [m]: the short edge of the shortest band."""
        k, _ = self.bands()
        return 10.0 ** (-(k.max() / 10.0 + _HALF_BAND))

    def realisation(self, period: float | None = None) -> Realisation:
        """The realisation over the period ``period`` [m] (default ``length``).

        Raises
        ------
        ParameterError
            A band holds no line n / D (the period is too short for its wavelength).
        """
        D = float(self.length if period is None else period)
        ks, levels = self.bands()
        harmonic, amp = [], []
        for k, L in zip(ks, levels):
            lo = 10.0 ** (k / 10.0 - _HALF_BAND) * D
            hi = 10.0 ** (k / 10.0 + _HALF_BAND) * D
            n = np.arange(int(math.ceil(lo)), int(math.ceil(hi)))
            if n.size == 0:
                raise ParameterError(
                    f"the roughness realisation period {D:.4g} m is too short for the band of "
                    f"wavelength {10 ** (-k / 10):.4g} m: no wavenumber line n / D falls into it; "
                    f"a period of at least {4.5 * 10 ** (-k / 10):.3g} m is needed (a wheel "
                    f"realises over its circumference)")
            harmonic.append(n)
            amp.append(np.full(n.size, R0 * 10.0 ** (L / 20.0) * math.sqrt(2.0 / n.size)))
        harmonic = np.concatenate(harmonic)
        amp = np.concatenate(amp)
        rng = np.random.default_rng(self.seed)
        phase = _TWO_PI * rng.random(harmonic.size)
        return Realisation(D, harmonic, harmonic / D, amp, phase)

    def evaluate(self, X, period: float | None = None, spacing: float | None = None) -> np.ndarray:
        """r [m] at ``X`` [m] (periodic with ``period`` or ``length``).

        ``spacing`` [m]: sample the realisation by FFT on a grid no coarser than this and
        interpolate linearly (for long tables); None: exact direct summation.
        """
        D = float(self.length if period is None else period)
        if spacing is None:
            return self.realisation(D).evaluate(X)
        dx, values = _sampled(self, D, float(spacing))
        N = len(values)
        pos = np.mod(np.asarray(X, dtype=float), D) / dx
        i = np.floor(pos).astype(np.int64)
        a = pos - i
        i %= N
        return (1.0 - a) * values[i] + a * values[(i + 1) % N]

    def to_dict(self) -> dict[str, Any]:
        """Plain dict with ``type = "spectrum"`` (TOML); empty fields left out."""
        d = _fields_dict(self)
        if self.name:
            d.pop("wavelengths")
            d.pop("levels")
        else:
            d.pop("name")
        return {"type": self.type.value, **d}


@dataclass(frozen=True)
class FileRoughness:
    """A measured roughness profile read from a CSV file (:func:`read_profile_csv`).

    On the rail the first column is the track position X [m] (x = 0 at a sleeper, the
    coordinate of the result's ``x``) and the file must cover the whole run with the
    contact window; on the wheel it is the arc length s [m] from the reference point and
    the file must cover one revolution 0 .. 2 pi R (a last sample at 2 pi R is dropped).
    The second column is the roughness [m], positive for an asperity on the rail or a
    larger wheel radius.  Linear interpolation in between.

    The file is read (and checked) when the source is created.  A relative path is taken
    relative to the current directory (from a TOML model: relative to the TOML file).

    Attributes
    ----------
    path : str
        The CSV file.
    """

    path: str = ""
    positions: np.ndarray = field(init=False, compare=False, repr=False)
    values: np.ndarray = field(init=False, compare=False, repr=False)

    type: ClassVar[SourceType] = SourceType.FILE

    def __post_init__(self):
        if not isinstance(self.path, (str, Path)) or not str(self.path):
            raise ParameterError(f"FileRoughness.path = {self.path!r} must name a CSV file")
        object.__setattr__(self, "path", str(self.path))
        x, r = read_profile_csv(self.path)
        x.setflags(write=False)
        r.setflags(write=False)
        object.__setattr__(self, "positions", x)
        object.__setattr__(self, "values", r)

    def shortest_wavelength(self) -> float:
        """Twice the file's smallest sample spacing [m] (its Nyquist wavelength)."""
        return 2.0 * float(np.min(np.diff(self.positions)))

    def evaluate(self, X, period: float | None = None, spacing: float | None = None) -> np.ndarray:
        """r [m] at ``X`` [m]; ``period`` [m]: the file is one revolution of a wheel."""
        if period is not None:
            return _periodic_interp(X, self.positions, self.values, period,
                                    f"wheel roughness file {self.path!r}")
        X = np.asarray(X, dtype=float)
        lo, hi = float(np.min(X)), float(np.max(X))
        tol = 1e-9 * max(1.0, abs(lo), abs(hi))
        if lo < self.positions[0] - tol or hi > self.positions[-1] + tol:
            raise ParameterError(
                f"rail roughness file {self.path!r} covers X = {self.positions[0]:.6g} .. "
                f"{self.positions[-1]:.6g} m, but the run needs {lo:.6g} .. {hi:.6g} m "
                f"(wheel-centre positions and the contact window; x = 0 at a sleeper)")
        return np.interp(X, self.positions, self.values)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict with ``type = "file"`` (TOML)."""
        return {"type": self.type.value, "path": self.path}


_SOURCE_TYPES = {c.type.value: c for c in (SineRoughness, SpectrumRoughness, FileRoughness)}
_SOURCES = tuple(_SOURCE_TYPES.values())


def _source_from_dict(data, where: str, base_dir=None):
    if not isinstance(data, dict) or "type" not in data:
        raise ConfigError(f"{where} must be a table with a key 'type', one of {sorted(_SOURCE_TYPES)}")
    kind = data["type"]
    if kind not in _SOURCE_TYPES:
        raise ConfigError(f"{where}: type = {kind!r} is not one of {sorted(_SOURCE_TYPES)}")
    data = dict(data)
    if kind == "file" and base_dir is not None and "path" in data:
        p = Path(str(data["path"]))
        data["path"] = str(p if p.is_absolute() else Path(base_dir) / p)
    return _from_table(_SOURCE_TYPES[kind], data, where)


# ----------------------------------------------------------------------------- discrete
class DefectShape(str, enum.Enum):
    """Shape of a local rail irregularity (:class:`RailDefect`)."""

    COSINE = "cosine"      #: h (1 + cos(2 pi (X - X0) / l)) / 2 over |X - X0| < l / 2
    TRIANGLE = "triangle"  #: h (1 - 2 |X - X0| / l) over |X - X0| < l / 2


def _shape(X, position, length, height, shape):
    u = (np.asarray(X, dtype=float) - position) / length
    inside = np.abs(u) < 0.5
    out = np.zeros(np.shape(u))
    if shape is DefectShape.COSINE:
        out[inside] = 0.5 * height * (1.0 + np.cos(_TWO_PI * u[inside]))
    else:
        out[inside] = height * (1.0 - 2.0 * np.abs(u[inside]))
    return out


@dataclass(frozen=True)
class RailJoint:
    """A dipped rail joint: a V-shaped dip of the rail, centred on the joint.

    r(X) = -d (1 - 2 |X - X0| / l) for |X - X0| < l / 2: each rail end dips with the slope
    2 d / l towards the joint.  Give the depth d, or the total dip angle 2 alpha (the change
    of slope across the joint, the sum of the two legs' inclinations; Jenkins et al. 1974),
    from which d = 2 alpha l / 4.

    Attributes
    ----------
    position : float, m
        Track position X0 of the joint (x = 0 at a sleeper).
    length : float, m
        Length l of the dip (both legs together).
    depth : float, m
        Depth d of the dip at the joint (0 when ``dip_angle`` is given).
    dip_angle : float, rad
        Total dip angle 2 alpha = 4 d / l (0 when ``depth`` is given).
    """

    position: float = param(0.0, "m", -1e4, 1e4, "joint position", lo_open=False)
    length: float = param(0.5, "m", 0.0, 20.0, "dip length")
    depth: float = param(0.0, "m", 0.0, 0.05, "dip depth", lo_open=False)
    dip_angle: float = param(0.0, "rad", 0.0, 0.5, "total dip angle", lo_open=False)

    def __post_init__(self):
        validate(self)
        if (self.depth > 0) == (self.dip_angle > 0):
            raise ParameterError(
                f"RailJoint: give exactly one of depth (= {self.depth!r} m, valid range "
                f"(0, 0.05] m) and dip_angle (= {self.dip_angle!r} rad, valid range (0, 0.5] rad)")

    @property
    def dip_depth(self) -> float:
        """Depth d [m] of the dip."""
        return self.depth if self.depth > 0 else self.dip_angle * self.length / 4.0

    def evaluate(self, X) -> np.ndarray:
        """r [m] at the track positions ``X`` [m]."""
        return _shape(X, self.position, self.length, -self.dip_depth, DefectShape.TRIANGLE)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (TOML)."""
        return _fields_dict(self)


@dataclass(frozen=True)
class RailDefect:
    """A local bump (height > 0) or depression (height < 0) of the rail.

    Attributes
    ----------
    position : float, m
        Track position X0 of its centre.
    length : float, m
        Length l over which it extends (|X - X0| < l / 2).
    height : float, m
        Height h at the centre (negative: a depression).
    shape : DefectShape
        ``cosine`` (h (1 + cos(2 pi (X - X0) / l)) / 2) or ``triangle``.
    """

    position: float = param(0.0, "m", -1e4, 1e4, "defect position", lo_open=False)
    length: float = param(0.05, "m", 0.0, 20.0, "defect length")
    height: float = param(-1e-4, "m", -0.05, 0.05, "defect height", lo_open=False)
    shape: DefectShape = DefectShape.COSINE

    def __post_init__(self):
        validate(self)
        coerce_enum(self, "shape", DefectShape)

    def evaluate(self, X) -> np.ndarray:
        """r [m] at the track positions ``X`` [m]."""
        return _shape(X, self.position, self.length, self.height, self.shape)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (TOML)."""
        return _fields_dict(self)


@dataclass(frozen=True)
class ExtraFlat:
    """A further flat on the wheel, its centre at ``angle`` from the reference point.

    ``Model.flat`` is the flat at angle 0; this one is at the bottom when the wheel angle
    phi = ``angle``, i.e. at x = x_impact + R angle (mod 2 pi R).  Geometry as
    :class:`~wheelrail.parameters.Flat` (built on the reduced wheel, see
    :mod:`wheelrail.flats`).

    Attributes
    ----------
    angle : float, rad
        Angle theta of the flat's centre from the reference point, in the direction of
        rolling ([-2 pi, 2 pi], taken modulo 2 pi).
    kind : str
        ``new`` or ``rounded`` (a :class:`~wheelrail.parameters.FlatKind` value).
    depth : float, m
        Flat depth d.
    length : float, m
        True length l of a rounded flat (ignored for a new flat).
    """

    angle: float = param(math.pi, "rad", -_TWO_PI, _TWO_PI, "flat angle", lo_open=False)
    kind: Any = "rounded"
    depth: float = param(0.9e-3, "m", 0.0, 0.01, "flat depth")
    length: float = param(0.1, "m", 0.0, 1.0, "rounded flat length")

    def __post_init__(self):
        validate(self)
        coerce_enum(self, "kind", FlatKind)
        if self.kind is FlatKind.NONE:
            raise ParameterError("ExtraFlat.kind = 'none': an extra flat must be 'new' or 'rounded'")

    @property
    def wrapped_angle(self) -> float:
        """``angle`` [rad] wrapped to [0, 2 pi)."""
        return self.angle % _TWO_PI

    @property
    def flat(self):
        """The flat as a :class:`~wheelrail.parameters.Flat`."""
        return Flat(kind=self.kind, depth=self.depth, length=self.length)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (TOML)."""
        return _fields_dict(self)


@dataclass(frozen=True)
class OutOfRoundness:
    """Wheel out-of-roundness: radius deviation dr(theta) over the circumference.

    dr(theta) = sum_i A_i cos(n_i theta + phi_i) + (file), theta [rad] from the reference
    point in the direction of rolling.  It enters as the wheel roughness r_W(s) = dr(s / R)
    (see the module docstring for why this is exact enough at small amplitude).

    Attributes
    ----------
    harmonics : tuple of (int, float, float)
        (order n_i [-] >= 1, amplitude A_i [m], phase phi_i [rad]) of each harmonic.
    path : str
        Optional CSV file of one revolution (:func:`read_profile_csv`): angle theta [rad]
        in [0, 2 pi], radius deviation [m]; "" for none.
    """

    harmonics: tuple = ()
    path: str = ""
    angles: np.ndarray = field(init=False, compare=False, repr=False, default=None)
    deviations: np.ndarray = field(init=False, compare=False, repr=False, default=None)

    def __post_init__(self):
        rows = []
        for h in self.harmonics:
            try:
                n, a, p = h
                n_f, a, p = float(n), float(a), float(p)
            except (TypeError, ValueError):
                raise ParameterError(
                    f"OutOfRoundness.harmonics holds {h!r}; each harmonic must be (order, "
                    f"amplitude [m], phase [rad])") from None
            if not (n_f == int(n_f) and 1 <= n_f <= 10000):
                raise ParameterError(
                    f"OutOfRoundness.harmonics: order = {n!r} must be a whole number in the "
                    f"valid range [1, 10000]")
            if not (math.isfinite(a) and 0.0 <= a <= 0.01):
                raise ParameterError(
                    f"OutOfRoundness.harmonics: amplitude = {a!r} is outside the valid range "
                    f"[0, 0.01] m")
            if not (math.isfinite(p) and abs(p) <= 100.0):
                raise ParameterError(
                    f"OutOfRoundness.harmonics: phase = {p!r} is outside the valid range "
                    f"[-100, 100] rad")
            rows.append((int(n_f), a, p))
        object.__setattr__(self, "harmonics", tuple(rows))
        if not isinstance(self.path, (str, Path)):
            raise ParameterError(f"OutOfRoundness.path = {self.path!r} must be a string")
        object.__setattr__(self, "path", str(self.path))
        if self.path:
            th, dr = read_profile_csv(self.path, columns=("angle [rad]", "radius deviation [m]"))
            th.setflags(write=False)
            dr.setflags(write=False)
            object.__setattr__(self, "angles", th)
            object.__setattr__(self, "deviations", dr)
        if not rows and not self.path:
            raise ParameterError("OutOfRoundness: give harmonics or a path (or leave it out)")

    def shortest_wavelength(self, radius: float) -> float:
        """Shortest wavelength [m] along the circumference of a wheel of ``radius`` [m]."""
        out = math.inf
        if self.harmonics:
            out = _TWO_PI * radius / max(n for n, _, _ in self.harmonics)
        if self.path:
            out = min(out, 2.0 * radius * float(np.min(np.diff(self.angles))))
        return out

    def radius_deviation(self, theta) -> np.ndarray:
        """dr [m] at the wheel angles ``theta`` [rad] from the reference point."""
        theta = np.asarray(theta, dtype=float)
        out = np.zeros(theta.shape)
        for n, a, p in self.harmonics:
            out += a * np.cos(n * theta + p)
        if self.path:
            out += _periodic_interp(theta, self.angles, self.deviations, _TWO_PI,
                                    f"out-of-roundness file {self.path!r}")
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (TOML); empty fields left out."""
        d = {}
        if self.harmonics:
            d["harmonics"] = [list(h) for h in self.harmonics]
        if self.path:
            d["path"] = self.path
        return d


# ----------------------------------------------------------------------------- section
_ITEM_FIELDS = {
    "rail_joints": RailJoint,
    "rail_defects": RailDefect,
    "extra_flats": ExtraFlat,
}


@dataclass(frozen=True)
class Irregularities:
    """Roughness and discrete irregularities of rail and wheel: the ``[irregularities]``
    section of a :class:`~wheelrail.parameters.Model` (empty by default: smooth rail).

    Attributes
    ----------
    rail_roughness : tuple of SineRoughness, SpectrumRoughness or FileRoughness
        Rail roughness sources, summed; over the track position X [m].
    wheel_roughness : tuple of SineRoughness, SpectrumRoughness or FileRoughness
        Wheel roughness sources, summed; over the arc length s [m] from the reference point.
    rail_joints : tuple of RailJoint
        Dipped joints (added to the rail roughness).
    rail_defects : tuple of RailDefect
        Local bumps and depressions (added to the rail roughness).
    extra_flats : tuple of ExtraFlat
        Flats besides ``Model.flat``, at angles from the reference point.
    out_of_roundness : OutOfRoundness or None
        Wheel radius deviation (added to the wheel roughness).
    """

    rail_roughness: tuple = ()
    wheel_roughness: tuple = ()
    rail_joints: tuple = ()
    rail_defects: tuple = ()
    extra_flats: tuple = ()
    out_of_roundness: OutOfRoundness | None = None

    def __post_init__(self):
        for name in ("rail_roughness", "wheel_roughness"):
            items = getattr(self, name)
            items = (items,) if isinstance(items, _SOURCES) else tuple(items)
            for it in items:
                if not isinstance(it, _SOURCES):
                    raise ParameterError(
                        f"Irregularities.{name} holds {it!r}; valid items: "
                        f"{', '.join(c.__name__ for c in _SOURCES)}")
            object.__setattr__(self, name, items)
        for name, cls in _ITEM_FIELDS.items():
            items = getattr(self, name)
            items = (items,) if isinstance(items, cls) else tuple(items)
            for it in items:
                if not isinstance(it, cls):
                    raise ParameterError(
                        f"Irregularities.{name} holds {it!r}; valid items: {cls.__name__}")
            object.__setattr__(self, name, items)
        if self.out_of_roundness is not None and not isinstance(self.out_of_roundness, OutOfRoundness):
            raise ParameterError(
                f"Irregularities.out_of_roundness = {self.out_of_roundness!r} must be an "
                f"OutOfRoundness or None")

    @property
    def is_empty(self) -> bool:
        """True when nothing is given (a smooth rail and a wheel with at most ``Model.flat``)."""
        return not (self.has_roughness or self.extra_flats)

    @property
    def has_roughness(self) -> bool:
        """True when anything contributes to the combined roughness r."""
        return bool(self.rail_roughness or self.wheel_roughness or self.rail_joints
                    or self.rail_defects or self.out_of_roundness is not None)

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict of the non-empty fields (TOML tables and arrays of tables)."""
        d: dict[str, Any] = {}
        for name in ("rail_roughness", "wheel_roughness", *_ITEM_FIELDS):
            items = getattr(self, name)
            if items:
                d[name] = [it.to_dict() for it in items]
        if self.out_of_roundness is not None:
            d["out_of_roundness"] = self.out_of_roundness.to_dict()
        return d

    @classmethod
    def from_dict(cls, data: dict, base_dir=None) -> "Irregularities":
        """Build from a nested dict (TOML); relative file paths are taken relative to
        ``base_dir`` when given.  Unknown keys raise ConfigError."""
        if not isinstance(data, dict):
            raise ConfigError("[irregularities] must be a table")
        valid = [f.name for f in dataclasses.fields(cls)]
        bad = set(data) - set(valid)
        if bad:
            raise ConfigError(f"unknown key(s) {sorted(bad)} in [irregularities]; valid keys: {valid}")
        kw: dict[str, Any] = {}
        for name in ("rail_roughness", "wheel_roughness"):
            items = data.get(name, [])
            if not isinstance(items, list):
                raise ConfigError(f"irregularities.{name} must be an array of tables "
                                  f"([[irregularities.{name}]])")
            kw[name] = tuple(_source_from_dict(it, f"[[irregularities.{name}]] #{i + 1}", base_dir)
                             for i, it in enumerate(items))
        for name, item_cls in _ITEM_FIELDS.items():
            items = data.get(name, [])
            if not isinstance(items, list):
                raise ConfigError(f"irregularities.{name} must be an array of tables "
                                  f"([[irregularities.{name}]])")
            kw[name] = tuple(_from_table(item_cls, it, f"[[irregularities.{name}]] #{i + 1}", skip=())
                             for i, it in enumerate(items))
        if "out_of_roundness" in data:
            oor = data["out_of_roundness"]
            oor = dict(oor) if isinstance(oor, dict) else oor
            if isinstance(oor, dict) and oor.get("path") and base_dir is not None:
                p = Path(str(oor["path"]))
                oor["path"] = str(p if p.is_absolute() else Path(base_dir) / p)
            kw["out_of_roundness"] = _from_table(OutOfRoundness, oor,
                                                 "[irregularities.out_of_roundness]", skip=())
        return cls(**kw)

    def digest(self) -> str:
        """Hash [hex] of the description and of the data read from files.

        Files are identified by their contents, not their names, so that a study whose
        roughness file changed is not resumed from results of the old file.
        """
        import hashlib
        import json

        h = hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode())
        items = list(self.rail_roughness) + list(self.wheel_roughness)
        for it in items:
            if isinstance(it, FileRoughness):
                h.update(np.ascontiguousarray(it.positions).tobytes())
                h.update(np.ascontiguousarray(it.values).tobytes())
        oor = self.out_of_roundness
        if oor is not None and oor.path:
            h.update(np.ascontiguousarray(oor.angles).tobytes())
            h.update(np.ascontiguousarray(oor.deviations).tobytes())
        return h.hexdigest()

    def attrs(self) -> dict[str, str]:
        """``{irregularities_<field>: JSON text}`` of the non-empty fields (NetCDF attributes)."""
        import json

        return {f"irregularities_{k}": json.dumps(v, sort_keys=True) for k, v in self.to_dict().items()}


# ----------------------------------------------------------------------------- evaluation
def rail_roughness(irr: Irregularities, X, spacing: float | None = None) -> np.ndarray:
    """Rail roughness r_R [m] (sources, joints and defects) at track positions ``X`` [m].

    Parameters
    ----------
    irr : Irregularities
    X : array_like, m
        Track positions (x = 0 at a sleeper).
    spacing : float, m, optional
        Grid spacing for spectrum realisations (None: exact summation).
    """
    X = np.asarray(X, dtype=float)
    out = np.zeros(X.shape)
    for src in irr.rail_roughness:
        out += src.evaluate(X, spacing=spacing)
    for item in (*irr.rail_joints, *irr.rail_defects):
        out += item.evaluate(X)
    return out


def wheel_roughness(irr: Irregularities, s, radius: float, spacing: float | None = None) -> np.ndarray:
    """Wheel roughness r_W [m] (sources and out-of-roundness) at arc lengths ``s`` [m].

    Parameters
    ----------
    irr : Irregularities
    s : array_like, m
        Arc length from the reference point along the true circumference (any real value;
        periodic with 2 pi ``radius``).
    radius : float, m
        True wheel radius R.
    spacing : float, m, optional
        Grid spacing for spectrum realisations (None: exact summation).
    """
    s = np.asarray(s, dtype=float)
    C = _TWO_PI * radius
    out = np.zeros(s.shape)
    for src in irr.wheel_roughness:
        out += src.evaluate(s, period=C, spacing=spacing)
    if irr.out_of_roundness is not None:
        out += irr.out_of_roundness.radius_deviation(s / radius)
    return out


def combined_roughness(model, X, spacing: float | None = None) -> np.ndarray:
    """Combined roughness r(X) = r_R(X) + r_W((X - x_impact) mod 2 pi R) [m] of ``model``.

    Parameters
    ----------
    model : Model
    X : array_like, m
        Track positions (x = 0 at a sleeper); x_impact = impact_position * L_S.
    spacing : float, m, optional
        Grid spacing for spectrum realisations (None: exact summation).
    """
    irr = model.irregularities
    X = np.asarray(X, dtype=float)
    x_ref = model.run.impact_position * model.track.sleeper_spacing
    return rail_roughness(irr, X, spacing) + wheel_roughness(irr, X - x_ref, model.wheel.radius, spacing)


def table_spacing(model) -> float:
    """Spacing [m] of the roughness table of ``model`` (a Model): the contact spring
    spacing, or finer where a source holds shorter wavelengths (at least 32 points per
    shortest wavelength and per joint or defect length)."""
    irr = model.irregularities
    dx = model.contact.spring_spacing
    short = [src.shortest_wavelength() for src in irr.rail_roughness
             if not isinstance(src, FileRoughness)]
    C = _TWO_PI * model.wheel.radius
    short += [src.effective_wavelength(C) if isinstance(src, SineRoughness)
              else src.shortest_wavelength()
              for src in irr.wheel_roughness if not isinstance(src, FileRoughness)]
    short += [it.length for it in (*irr.rail_joints, *irr.rail_defects)]
    if irr.out_of_roundness is not None:
        short.append(irr.out_of_roundness.shortest_wavelength(model.wheel.radius))
    if short:
        dx = min(dx, min(short) / POINTS_PER_WAVELENGTH)
    return dx


def roughness_table(model, x_from: float, x_to: float, spacing: float | None = None):
    """The combined roughness table over the track positions ``x_from`` .. ``x_to`` [m].

    Parameters
    ----------
    model : Model
    x_from, x_to : float, m
        Range to cover (wheel-centre positions plus the contact window).
    spacing : float, m, optional
        Table spacing; default :func:`table_spacing`.

    Returns
    -------
    (x0, dx, values) or None
        r [m] at x0 + i dx (the form :func:`wheelrail.solver.simulate` takes), or None when
        the model has no roughness.  Files are resampled by linear interpolation; content
        shorter than two table spacings is not resolved (nor is it by the springs).
    """
    if not model.irregularities.has_roughness:
        return None
    dx = table_spacing(model) if spacing is None else float(spacing)
    n = int(math.ceil((x_to - x_from) / dx)) + 1
    X = x_from + dx * np.arange(max(n, 2))
    return float(x_from), float(dx), combined_roughness(model, X, spacing=dx)


# ----------------------------------------------------------------------------- text forms
def _numbers(text: str, n: int, what: str, form: str):
    parts = [p.strip() for p in text.split(",")]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        vals = []
    if len(vals) != n:
        raise ParameterError(f"{what} {text!r}: expected {form}")
    return vals


def source_from_text(text: str, seed: int = 0):
    """A roughness source from its command-line form.

    Parameters
    ----------
    text : str
        ``FILE.csv`` (a measured profile), ``spectrum:NAME`` (a preset of :data:`SPECTRA`)
        or ``sine:WAVELENGTH_M,AMPLITUDE_M`` (SI units).
    seed : int, -
        Seed of a spectrum realisation.
    """
    if text.startswith("spectrum:"):
        return SpectrumRoughness(name=text[len("spectrum:"):].strip(), seed=int(seed))
    if text.startswith("sine:"):
        lam, amp = _numbers(text[len("sine:"):], 2, "roughness", "sine:WAVELENGTH_M,AMPLITUDE_M")
        return SineRoughness(wavelength=lam, amplitude=amp)
    return FileRoughness(path=text)


def _keyvals(text: str, valid: dict, what: str) -> dict:
    out = {}
    for item in text.split(","):
        if not item.strip():
            continue
        if "=" not in item:
            raise ParameterError(f"{what} {text!r}: expected KEY=VALUE items, one of {sorted(valid)}")
        k, v = (s.strip() for s in item.split("=", 1))
        if k not in valid:
            raise ParameterError(f"{what} {text!r}: unknown key {k!r}; valid keys: {sorted(valid)}")
        try:
            out[valid[k]] = v if k in ("kind", "shape") else float(v)
        except ValueError:
            raise ParameterError(f"{what} {text!r}: {k} = {v!r} is not a number") from None
    return out


def joint_from_text(text: str) -> RailJoint:
    """RailJoint from ``text``: ``x=POS,length=L,depth=D`` or ``x=POS,length=L,angle=A`` (m, rad)."""
    kw = _keyvals(text, {"x": "position", "length": "length", "depth": "depth", "angle": "dip_angle"},
                  "rail joint")
    return RailJoint(**kw)


def defect_from_text(text: str) -> RailDefect:
    """RailDefect from ``text``: ``x=POS,length=L,height=H[,shape=cosine|triangle]`` (m)."""
    kw = _keyvals(text, {"x": "position", "length": "length", "height": "height", "shape": "shape"},
                  "rail defect")
    return RailDefect(**kw)


def extra_flat_from_text(text: str, default=None) -> ExtraFlat:
    """ExtraFlat from ``text``: ``angle=RAD[,kind=new|rounded][,depth=M][,length=M]``.

    Parameters
    ----------
    text : str
    default : Flat, optional
        Missing keys are taken from it (e.g. the model's flat, unless round), else from the
        ExtraFlat defaults.
    """
    kw = _keyvals(text, {"angle": "angle", "kind": "kind", "depth": "depth", "length": "length"},
                  "extra flat")
    if default is not None and getattr(getattr(default, "kind", None), "value", "none") != "none":
        kw.setdefault("kind", default.kind.value)
        kw.setdefault("depth", default.depth)
        kw.setdefault("length", default.length)
    return ExtraFlat(**kw)


def harmonic_from_text(text: str) -> tuple[int, float, float]:
    """(order, amplitude [m], phase [rad]) from ``text``: ``ORDER,AMPLITUDE_M[,PHASE_RAD]``."""
    parts = [p for p in text.split(",") if p.strip()]
    vals = _numbers(",".join(parts), len(parts) if len(parts) in (2, 3) else -1,
                    "out-of-roundness harmonic", "ORDER,AMPLITUDE_M[,PHASE_RAD]")
    n, a = vals[0], vals[1]
    p = vals[2] if len(vals) == 3 else 0.0
    return (n, a, p)
