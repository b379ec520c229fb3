"""Discrete irregularities of the wheel: further flats and out-of-roundness.

* :class:`ExtraFlat`: a flat besides ``Model.flat``, its centre at an angle from the
  reference point (the centre of ``Model.flat``);
* :class:`OutOfRoundness`: a radius deviation over the circumference (harmonics or a CSV
  file of one revolution), which enters as wheel roughness.

See :mod:`wheelrail.model.irregularities` for the conventions (reference point, several flats,
out-of-roundness as wheel roughness).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import ParameterError
from ..flats import MIN_FLAT_DEPTH, Flat, FlatKind
from ..validation import coerce_enum, fields_dict, param, validate
from .profile_files import read_profile_csv
from .sources import periodic_interp

__all__ = ["ExtraFlat", "OutOfRoundness"]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ExtraFlat:
    """A further flat on the wheel, its centre at ``angle`` from the reference point.

    ``Model.flat`` is the flat at angle 0; this one is at the bottom when the wheel angle
    phi = ``angle``, i.e. at x = x_impact + R angle (mod 2 pi R).  Geometry as
    :class:`~wheelrail.model.parameters.Flat` (built on the reduced wheel, see
    :mod:`wheelrail.model.flats`).

    Attributes
    ----------
    angle : float, rad
        Angle theta of the flat's centre from the reference point, in the direction of
        rolling ([-2 pi, 2 pi], taken modulo 2 pi).
    kind : FlatKind
        ``new`` or ``rounded`` (a :class:`~wheelrail.model.flats.FlatKind`; strings are accepted
        and converted).
    depth : float, m
        Flat depth d, at least :data:`~wheelrail.model.flats.MIN_FLAT_DEPTH` (1 um).
    length : float, m
        True length l of a rounded flat (ignored for a new flat).
    """

    angle: float = param(math.pi, "rad", -_TWO_PI, _TWO_PI, "flat angle", lo_open=False)
    kind: FlatKind = FlatKind.ROUNDED
    depth: float = param(0.9e-3, "m", MIN_FLAT_DEPTH, 0.01, "flat depth", lo_open=False,
                         band=(0.05e-3, 5e-3, "mm"))
    length: float = param(0.1, "m", 0.0, 1.0, "rounded flat length", band=(0.01, 0.5, "mm"))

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
        """The flat as a :class:`~wheelrail.model.parameters.Flat`."""
        return Flat(kind=self.kind, depth=self.depth, length=self.length)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (TOML)."""
        return fields_dict(self)


@dataclass(frozen=True)
class OutOfRoundness:
    """Wheel out-of-roundness: radius deviation dr(theta) over the circumference.

    dr(theta) = sum_i A_i cos(n_i theta + phi_i) + (file), theta [rad] from the reference
    point in the direction of rolling.  It enters as the wheel roughness r_W(s) = dr(s / R)
    (see :mod:`wheelrail.model.irregularities` for why this is exact enough at small amplitude).

    Attributes
    ----------
    harmonics : tuple of (int, float, float)
        (order n_i [-] >= 1, amplitude A_i [m], phase phi_i [rad]) of each harmonic.
    path : str
        Optional CSV file of one revolution
        (:func:`~wheelrail.model.irregularities.read_profile_csv`): angle theta [rad] in
        [0, 2 pi], radius deviation [m]; "" for none.  A relative path is taken relative
        to the current directory (from a TOML model: to the TOML file) and kept absolute.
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
        # absolute: a result, a written config and another working folder name the same file
        object.__setattr__(self, "path", os.path.abspath(self.path) if self.path else "")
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
            out += periodic_interp(theta, self.angles, self.deviations, _TWO_PI,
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
