"""Spectra of the contact force: narrow band and one-third-octave band levels.

:func:`force_spectrum` takes a result Dataset of :func:`wheelrail.simulate` (or
:func:`wheelrail.simulate_direct`) and returns an xarray Dataset with

* ``psd`` over ``frequency`` [Hz]: the one-sided power spectral density of the dynamic
  contact force F - mean(F) [N^2/Hz] (Welch's method, Hann window, scipy.signal.welch);
* ``amplitude`` over ``frequency``: sqrt(2 x power spectrum) [N], the amplitude of a
  sinusoid whose frequency falls on a line (the narrow-band amplitude spectrum);
* ``band_level`` over ``band`` [Hz] (base-ten one-third-octave centres 10^(n/10), IEC
  61260; edges 10^(+-1/20) x centre in ``band_lower`` / ``band_upper``):
  L = 10 lg(sum of psd x df over the lines in the band / (1 N)^2)  [dB re 1 N], the level
  of the band's rms force; and ``band_nominal``, the nominal centre frequency.

By default the window of the analysis leaves out the run-in: it starts 0.05 m before
``x_impact`` (the end of the run-in, where the flat's centre first reaches the bottom; the
impact window of :mod:`wheelrail.solvers.verification`) and runs to the end.  Only bands that lie below
the Nyquist frequency and hold at least two frequency lines are reported.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..errors import ParameterError

__all__ = ["force_spectrum", "third_octave_bands", "band_levels", "nominal_frequency",
           "WINDOW_BEFORE_IMPACT"]

#: the default analysis window starts this far [m] before x_impact (the end of the run-in)
WINDOW_BEFORE_IMPACT = 0.05

_R10 = (1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0)


def nominal_frequency(n: int) -> float:
    """Nominal centre frequency [Hz] of the base-ten one-third-octave band n (10^(n/10) Hz)."""
    mant = n % 10
    return _R10[mant] * 10.0 ** ((n - mant) // 10)


def third_octave_bands(f_lo: float, f_hi: float, min_width: float = 0.0):
    """Base-ten one-third-octave bands that lie within [f_lo, f_hi] [Hz].

    Parameters
    ----------
    f_lo, f_hi : float, Hz
        The bands' lower edges must be >= f_lo and their upper edges <= f_hi.
    min_width : float, Hz
        Leave out bands narrower than this.

    Returns
    -------
    index : ndarray (n_b,), int
        Band numbers n (centre 10^(n/10) Hz).
    centre, lower, upper : ndarray (n_b,), Hz
    """
    if not (f_hi > f_lo > 0):
        return (np.zeros(0, dtype=int),) + (np.zeros(0),) * 3
    n0 = int(math.floor(10 * math.log10(f_lo))) - 1
    n1 = int(math.ceil(10 * math.log10(f_hi))) + 1
    n = np.arange(n0, n1 + 1)
    centre = 10.0 ** (n / 10.0)
    lower = centre * 10.0 ** -0.05
    upper = centre * 10.0 ** 0.05
    keep = (lower >= f_lo * (1 - 1e-12)) & (upper <= f_hi * (1 + 1e-12)) & (upper - lower >= min_width)
    return n[keep], centre[keep], lower[keep], upper[keep]


def band_levels(frequency, psd, lower, upper, reference: float = 1.0) -> np.ndarray:
    """Band levels 10 lg(sum_{lower <= f < upper} psd df / reference^2) [dB].

    Parameters
    ----------
    frequency : ndarray (n,), Hz
        Equally spaced lines.
    psd : ndarray (n,), units^2/Hz
    lower, upper : ndarray (n_b,), Hz
        Band edges.
    reference : float, units
        Reference value of the level (1 N: dB re 1 N).
    """
    frequency = np.asarray(frequency, dtype=float)
    psd = np.asarray(psd, dtype=float)
    df = float(frequency[1] - frequency[0]) if len(frequency) > 1 else 1.0
    out = np.empty(len(lower))
    for i, (lo, hi) in enumerate(zip(lower, upper)):
        ms = float(np.sum(psd[(frequency >= lo) & (frequency < hi)]) * df)
        out[i] = 10.0 * math.log10(ms / reference ** 2) if ms > 0 else -np.inf
    return out


def force_spectrum(ds: xr.Dataset, *, x_range=None, segment_length: float | None = None,
                   reference: float = 1.0) -> xr.Dataset:
    """Narrow-band and one-third-octave band spectrum of the contact force of a result.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.simulate` (``contact_force`` [N] over ``time`` [s],
        with ``x`` [m] and ``attrs["x_impact"]``).
    x_range : (float, float), m, optional
        Wheel-centre positions analysed; default from ``x_impact - 0.05 m`` (leaving out the
        run-in) to the end of the run.
    segment_length : float, s, optional
        Length of the Welch segments (Hann window, half overlap); default the whole window
        (one segment: the finest resolution).
    reference : float, N
        Reference force of the band levels (1 N).

    Returns
    -------
    xarray.Dataset
        ``psd`` [N^2/Hz] and ``amplitude`` [N] over ``frequency`` [Hz]; ``band_level``
        [dB re 1 N] over ``band`` [Hz] (with ``band_lower``, ``band_upper``,
        ``band_nominal``); attrs: the window (``x_start``, ``x_end`` [m], ``duration`` [s]),
        ``resolution`` [Hz], ``rms_force`` [N] of F - mean, ``mean_force`` [N],
        ``reference_force`` [N], the model's speed and its flat (``flat_kind``,
        ``flat_depth``, ``flat_length``, ``wheel_radius``, for the figure's title).

    Raises
    ------
    ValueError
        The window holds fewer than 16 samples.
    """
    import scipy.signal

    F = np.asarray(ds["contact_force"].values, dtype=float)
    t = np.asarray(ds["time"].values, dtype=float)
    x = np.asarray(ds["x"].values, dtype=float)
    if x_range is None:
        x_imp = float(ds.attrs.get("x_impact", x[0] + WINDOW_BEFORE_IMPACT))
        x_range = (max(x[0], x_imp - WINDOW_BEFORE_IMPACT), x[-1])
    lo, hi = float(x_range[0]), float(x_range[1])
    sel = (x >= lo) & (x <= hi)
    if int(sel.sum()) < 16:
        raise ParameterError(f"the analysis window x = {lo:.4g} .. {hi:.4g} m holds {int(sel.sum())} "
                         f"samples; at least 16 are needed")
    Fw = F[sel]
    dt = float(t[1] - t[0])
    fs = 1.0 / dt
    n = len(Fw)
    nper = n if segment_length is None else max(16, min(n, int(round(segment_length / dt))))
    f, psd = scipy.signal.welch(Fw, fs=fs, window="hann", nperseg=nper, detrend="constant",
                                scaling="density")
    _, power = scipy.signal.welch(Fw, fs=fs, window="hann", nperseg=nper, detrend="constant",
                                  scaling="spectrum")
    df = float(f[1] - f[0])
    idx, centre, lower, upper = third_octave_bands(df / 2, fs / 2, min_width=2 * df)
    levels = band_levels(f, psd, lower, upper, reference)
    out = xr.Dataset(
        data_vars=dict(
            psd=("frequency", psd, dict(
                units="N2/Hz", long_name="power spectral density of the dynamic contact force")),
            amplitude=("frequency", np.sqrt(2.0 * power), dict(
                units="N", long_name="narrow-band amplitude of the contact force")),
            band_level=("band", levels, dict(
                units=f"dB re {reference:g} N",
                long_name="one-third-octave band level of the contact force")),
        ),
        coords=dict(
            frequency=("frequency", f, dict(units="Hz", long_name="frequency")),
            band=("band", centre, dict(
                units="Hz", long_name="one-third-octave band centre frequency (base ten)")),
            band_lower=("band", lower, dict(units="Hz", long_name="lower band edge")),
            band_upper=("band", upper, dict(units="Hz", long_name="upper band edge")),
            band_nominal=("band", np.array([nominal_frequency(int(k)) for k in idx]), dict(
                units="Hz", long_name="nominal band centre frequency")),
        ),
        attrs=dict(
            title="wheelrail contact force spectrum",
            x_start=float(x[sel][0]), x_end=float(x[sel][-1]), duration=float(n * dt),
            resolution=df, segment_samples=int(nper), window="hann",
            rms_force=float(np.std(Fw)), mean_force=float(np.mean(Fw)),
            reference_force=float(reference),
            speed=float(ds.attrs.get("run_speed", math.nan)),
            solver=str(ds.attrs.get("solver", "")),
            **{k: ds.attrs[k] for k in ("flat_kind", "flat_depth", "flat_length", "wheel_radius")
               if k in ds.attrs},
        ),
    )
    return out
