"""Roughness sources of rail and wheel: a sinusoid, a one-third-octave spectrum, a file.

Each source gives the roughness r [m] over the track position X (on the rail) or over the
arc length s from the reference point (on the wheel, realised periodic over the
circumference; see :mod:`wheelrail.model.irregularities` for the conventions).

* :class:`SineRoughness`: one sinusoid;
* :class:`SpectrumRoughness`: a random realisation (:class:`Realisation`) of a
  one-third-octave band spectrum, given as bands or as a preset of :data:`SPECTRA` (the
  EN ISO 3095 limit :data:`ISO3095_RAIL_LIMIT` is ``"iso3095"``);
* :class:`FileRoughness`: a measured profile
  (:func:`~wheelrail.model.irregularities.profile_files.read_profile_csv`).

:class:`SourceType` names the kinds (the ``type`` key of a TOML table);
:func:`third_octave_band` finds the band of a wavelength; :data:`R0` is the reference
roughness of the levels and :data:`POINTS_PER_WAVELENGTH` the sampling of grids.
"""

from __future__ import annotations

import enum
import functools
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from ...errors import ConfigError, ParameterError
from ..validation import fields_dict, from_table, param, validate
from .profile_files import read_profile_csv

__all__ = [
    "SourceType",
    "SOURCE_TYPES",
    "source_from_dict",
    "periodic_interp",
    "SineRoughness",
    "ROUGHNESS_UNITS",
    "SpectrumRoughness",
    "FileRoughness",
    "Realisation",
    "SPECTRA",
    "ISO3095_RAIL_LIMIT",
    "third_octave_band",
    "R0",
    "POINTS_PER_WAVELENGTH",
]

_TWO_PI = 2.0 * math.pi
#: reference roughness of the levels, r0 = 1 um
R0 = 1e-6
#: table and realisation grids take at least this many points per shortest wavelength
POINTS_PER_WAVELENGTH = 32
#: half width of a base-ten one-third-octave band, as a power of ten (IEC 61260)
_HALF_BAND = 0.05
#: a realisation evaluated at more (points x components) than this is summed by FFT
_DIRECT_WORK = 2_000_000
#: the largest FFT grid of a realisation's evaluation [points] (2^25: 0.5 GB of work arrays)
_FFT_MAX_GRID = 2 ** 25


def periodic_interp(s, positions, values, period, where):
    """Linear interpolation of one period of samples at s (any real, wrapped).

    Parameters
    ----------
    s : ndarray, m
        Arc lengths on the wheel (any real; wrapped into one period).
    positions : ndarray (n,), m
        Sample positions within [0, period], increasing.
    values : ndarray (n,), m
        Samples at ``positions``.
    period : float, m
        The period (the wheel's circumference).
    where : str
        The irregularity, for the error message.

    Returns
    -------
    ndarray, m
        The interpolated values at ``s``.
    """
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
    ParameterError
        ``wavelength`` is not within 3.5 % of a band centre.
    """
    q = -10.0 * math.log10(wavelength)
    k = int(round(q))
    if abs(q - k) > 0.15:
        raise ParameterError(f"{wavelength!r} m is not a one-third-octave band wavelength "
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

    def evaluate(self, X, chunk: int = 256) -> np.ndarray:
        """r [m] at positions ``X`` [m], exact to rounding (about 1e-15 of the sum of the
        amplitudes).

        Few points (fewer than :data:`_DIRECT_WORK` products of points and components):
        direct summation of the cosines.  Many: :meth:`_evaluate_fft`, the same sum by FFT
        on a grid and a Taylor series from the nearest grid point, O(N log N) instead of
        O(points x components) (500 000 points of the ISO 3095 spectrum over 100 m, 35 000
        components: about a second instead of twenty minutes).  ``chunk``: points per block
        of the direct summation (bounds its memory).
        """
        X = np.atleast_1d(np.asarray(X, dtype=float))
        if X.size * self.harmonic.size > _DIRECT_WORK:
            fast = self._evaluate_fft(X.ravel())
            if fast is not None:
                return fast.reshape(X.shape)
        out = np.empty(X.shape)
        flat = X.ravel()
        res = out.ravel()
        for i in range(0, len(flat), chunk):
            arg = _TWO_PI * np.outer(flat[i:i + chunk], self.wavenumber) + self.phase
            res[i:i + chunk] = np.cos(arg) @ self.amplitude
        return res.reshape(X.shape)

    def _evaluate_fft(self, X):
        """r at ``X`` (1-D) by FFT: r(X_g + u h) = sum_p (u^p / p!) g_p(X_g), where X_g = m h
        is the nearest of N grid points over the period (h = D / N, |u| <= 1/2) and
        g_p(X_g) = Re sum_n a_n e^(i theta_n) (i 2 pi n h / D)^p e^(i 2 pi n m / N), an inverse
        real FFT per p.  With N >= 4 n_max, |2 pi n h u / D| <= pi / 4 and the series is cut
        where its next term is below 1e-17 (at most 19 terms).  None when the grid would
        exceed :data:`_FFT_MAX_GRID` points (the caller sums directly)."""
        import scipy.fft

        if not self.harmonic.size:
            return np.zeros(X.shape)
        n_max = int(self.harmonic.max())
        N = scipy.fft.next_fast_len(max(4 * n_max, 16), real=True)
        if N > _FFT_MAX_GRID:
            return None
        h = self.period / N
        pos = np.mod(X, self.period) / h
        m = np.rint(pos)
        u = pos - m
        m = m.astype(np.int64) % N
        w = _TWO_PI * self.harmonic / N                     # 2 pi n h / D <= pi / 2
        bound = float(w.max()) / 2.0                        # |w u| <= pi / 4
        coef = self.amplitude * np.exp(1j * self.phase) * (N / 2.0)
        C = np.zeros(N // 2 + 1, dtype=complex)
        out = np.zeros(X.shape)
        term, p = 1.0, 0                                    # term: bound^p / p!
        up = np.ones(X.shape)                               # u^p / p!
        while True:
            C[self.harmonic] = coef
            out += up * scipy.fft.irfft(C, n=N)[m]
            p += 1
            term *= bound / p
            if term < 1e-17:
                return out
            coef = coef * (1j * w)
            up *= u / p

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

    wavelength: float = param(0.05, "m", 1e-3, 100.0, "wavelength", lo_open=False,
                              band=(1e-3, 5.0, "mm"))
    # band=: rail and wheel roughness of a few um to the 0.1 mm of corrugation; an amplitude
    # over 0.5 mm is most likely a slip of mm for m
    amplitude: float = param(1e-6, "m", 0.0, 0.01, "amplitude", lo_open=False,
                             band=(0.0, 0.5e-3, "mm"))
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
        """r [m] at ``X`` [m]; ``period`` [m] for a wheel source (circumference); ``spacing``
        [m] is ignored (the sine is exact at any point)."""
        lam = self.effective_wavelength(period)
        return self.amplitude * np.sin(_TWO_PI * np.asarray(X, dtype=float) / lam + self.phase)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict with ``type = "sine"`` (TOML)."""
        return {"type": self.type.value, **fields_dict(self)}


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
            except ParameterError as exc:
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
        interpolate linearly (for long tables); None: exact (:meth:`Realisation.evaluate`:
        the cosines summed, by FFT for many points).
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
        d = fields_dict(self)
        if self.name:
            d.pop("wavelengths")
            d.pop("levels")
        else:
            d.pop("name")
        return {"type": self.type.value, **d}


#: the units a measured roughness file may be in (:attr:`FileRoughness.units`), as m per unit
ROUGHNESS_UNITS = {"m": 1.0, "mm": 1e-3, "um": 1e-6}


@dataclass(frozen=True)
class FileRoughness:
    """A measured roughness profile read from a CSV file (:func:`~.read_profile_csv`).

    On the rail the first column is the track position X [m] (x = 0 at a sleeper, the
    coordinate of the result's ``x``) and the file must cover the whole run with the
    contact window; on the wheel it is the arc length s [m] from the reference point and
    the file must cover one revolution 0 .. 2 pi R (a last sample at 2 pi R is dropped).
    The second column is the roughness [m], positive for an asperity on the rail or a
    larger wheel radius.  Linear interpolation in between.

    The file is read (and checked) when the source is created.  A relative path is taken
    relative to the current directory (from a TOML model: relative to the TOML file) and
    kept as an absolute path (in a result's attributes and a written TOML model).

    Attributes
    ----------
    path : str
        The CSV file.
    units : str
        The unit of the file's roughness column: ``"m"`` (default, SI), ``"mm"`` or ``"um"``
        (measured files are often in um or mm); the values are converted to m as read.
    """

    path: str = ""
    units: str = "m"
    positions: np.ndarray = field(init=False, compare=False, repr=False)
    values: np.ndarray = field(init=False, compare=False, repr=False)

    type: ClassVar[SourceType] = SourceType.FILE

    def __post_init__(self):
        if not isinstance(self.path, (str, Path)) or not str(self.path):
            raise ParameterError(f"FileRoughness.path = {self.path!r} must name a CSV file")
        # absolute: a result, a written config and another working folder name the same file
        object.__setattr__(self, "path", os.path.abspath(str(self.path)))
        if self.units not in ROUGHNESS_UNITS:
            raise ParameterError(f"FileRoughness.units = {self.units!r} is not one of "
                                 f"{list(ROUGHNESS_UNITS)} (the unit of the file's roughness "
                                 f"column)", field="FileRoughness.units",
                                 reason=f"not one of {list(ROUGHNESS_UNITS)}")
        x, r = read_profile_csv(self.path, scale=ROUGHNESS_UNITS[self.units], unit=self.units)
        x.setflags(write=False)
        r.setflags(write=False)
        object.__setattr__(self, "positions", x)
        object.__setattr__(self, "values", r)

    def evaluate(self, X, period: float | None = None, spacing: float | None = None) -> np.ndarray:
        """r [m] at ``X`` [m]; ``period`` [m]: the file is one revolution of a wheel;
        ``spacing`` [m] is ignored (the file is interpolated as it is)."""
        if period is not None:
            return periodic_interp(X, self.positions, self.values, period,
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
        d = {"type": self.type.value, "path": self.path}
        if self.units != "m":
            d["units"] = self.units
        return d


#: the source classes by their ``type`` key; the tuple of them for isinstance checks
_SOURCE_TYPES = {c.type.value: c for c in (SineRoughness, SpectrumRoughness, FileRoughness)}
SOURCE_TYPES = tuple(_SOURCE_TYPES.values())


def source_from_dict(data, where: str, base_dir=None):
    """The source of the TOML table ``data``, its class picked by the key ``type``; a relative
    file path is taken relative to ``base_dir`` when given.  ConfigError names ``where``.

    Parameters
    ----------
    data : dict
        The TOML table of one source.
    where : str
        Where the table stands in the file, for the error message.
    base_dir : path, optional
        Folder relative file paths are read from.
    """
    if not isinstance(data, dict) or "type" not in data:
        raise ConfigError(f"{where} must be a table with a key 'type', one of {sorted(_SOURCE_TYPES)}")
    kind = data["type"]
    if kind not in _SOURCE_TYPES:
        raise ConfigError(f"{where}: type = {kind!r} is not one of {sorted(_SOURCE_TYPES)}")
    data = dict(data)
    if kind == "file" and base_dir is not None and "path" in data:
        p = Path(str(data["path"]))
        data["path"] = str(p if p.is_absolute() else Path(base_dir) / p)
    return from_table(_SOURCE_TYPES[kind], data, where)
