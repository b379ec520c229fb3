"""Wheel flats (paper section 2): the parameters, the geometry and its mapping onto the
reduced wheel.

The bedding reproduces Hertz contact only on the reduced radius R* = R/2 (docs/model.md), so the
flat is built on the reduced wheel with its true depth d: a new flat then has the shorter
length l0* = 2 R* sin(Phi0*/2), cos(Phi0*/2) = 1 - d/R*; a rounded flat keeps the ratio of
its length to the new flat of the same depth, l* = (l / l0) l0*.

The wheel angle follows the travelled distance, phi = x / R (one impact per true revolution,
the true circumference), and each flat is read on the reduced wheel by one of two mappings
(:class:`FlatMapping`, :func:`angle_scale`):

* ``time-preserving`` (the default): the reduced flat spans the centre angle Phi* = s Phi,
  s = Phi* / Phi (about sqrt(2)), where the true flat spans Phi; it is turned about its own
  centre s times as fast as the wheel (phi* = s phi, phi measured from the flat's centre and
  wrapped to half a turn), so it passes the contact in its true time, l / v, with its true
  depth.  Extra flats, out-of-roundness and the run-in keep their true places on the
  circumference.
* ``paper``: phi* = phi (the paper's choice): the reduced flat turns with the wheel and
  takes s times as long to pass the contact as the real one; at speed that is a longer,
  gentler dip (22-28 % below the elastic half-space above 130 km/h for the 0.9 mm rounded
  flat, docs/validation.md).

The contact models that act on the true wheel (Hertz, half-space: :mod:`wheelrail.contact.rules`)
build the flat on it (``flat_geometry(..., reduced=False)``): its depth and passage time are
true by construction, which is the time-preserving case with s = 1.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .validation import coerce_enum, param, validate

__all__ = ["FlatKind", "FlatMapping", "angle_scale", "Flat", "MIN_FLAT_DEPTH", "PAPER_LENGTH_RATIO", "new_flat_length", "rounded_flat_max_length", "FlatGeometry", "flat_geometry", "contour",
           "profile"]


class FlatKind(str, enum.Enum):
    """Type of wheel flat (paper section 2)."""

    NONE = "none"        #: a round wheel
    NEW = "new"          #: newly formed flat: a chord with sharp edges, eqs (1)-(4)
    ROUNDED = "rounded"  #: rounded flat: cosine-shaped dip, eqs (5)-(8)


class FlatMapping(str, enum.Enum):
    """How a flat on the reduced wheel R* = R/2 follows the wheel angle (module docstring)."""

    TIME_PRESERVING = "time-preserving"  #: phi* = (Phi*/Phi) phi about each flat: true depth and passage time
    PAPER = "paper"                      #: phi* = phi: true depth, about sqrt(2) x the passage time


def angle_scale(flat, wheel_radius: float, reduced: bool = True,
                mapping: "FlatMapping | str | None" = None) -> float:
    """The factor s by which ``flat`` turns about its centre faster than the wheel on the
    contact's wheel: Phi* / Phi (the flat's centre angle on the reduced wheel over that on
    the true wheel) for the time-preserving mapping on the reduced wheel, else 1.

    Parameters
    ----------
    flat : Flat
        The flat (main or extra; its kind, depth and length).
    wheel_radius : float, m
        True wheel radius R.
    reduced : bool
        The profile is built on the reduced wheel (the Winkler bedding); on the true wheel
        the flat passes in its true time and s = 1.
    mapping : FlatMapping or str, optional
        The wheel's mapping (the main flat's ``Flat.mapping``, which applies to every flat
        on the wheel); default ``flat.mapping``.
    """
    mapping = FlatMapping(flat.mapping if mapping is None else mapping)
    if not reduced or mapping is FlatMapping.PAPER or flat.kind is FlatKind.NONE:
        return 1.0
    true = flat_geometry(flat, wheel_radius, reduced=False).half_angle
    return flat_geometry(flat, wheel_radius, reduced=True).half_angle / true


def new_flat_length(depth: float, radius: float) -> float:
    """Length l0 [m] of a new (chord) flat of depth ``depth`` [m] on a wheel of ``radius`` [m].

    Paper eq. (1): Phi0/2 = arcsin(l0 / 2R) = arccos(1 - d/R).
    """
    half_angle = math.acos(1.0 - depth / radius)
    return 2.0 * radius * math.sin(half_angle)


def rounded_flat_max_length(depth: float, wheel_radius: float) -> float:
    """Longest true length [m] of a rounded flat of ``depth`` [m] on a wheel of radius R [m].

    The flat is built on the reduced wheel R* = R/2 with the length l* = (l / l0) l0*
    (module docstring), which must stay below the reduced wheel's diameter 2 R*; so
    l < 2 R* l0 / l0*, and l < 2 R on the true wheel.  With R = 0.45 m and d = 0.9 mm this
    is 0.636 m.

    Parameters
    ----------
    depth : float, m
    wheel_radius : float, m
    """
    l0 = new_flat_length(depth, wheel_radius)
    l0_red = new_flat_length(depth, wheel_radius / 2)
    return min(2 * wheel_radius, wheel_radius * l0 / l0_red)


#: the ratio of a rounded flat's length to the new flat of the same depth in the paper
#: (section 4.3, Figure 9: l = 1.76 l0; its 0.9 mm x 100 mm flat has 100 / 56.9 = 1.758)
PAPER_LENGTH_RATIO = 1.76

#: the shallowest flat depth [m] accepted: 1 um, below the roughness of a new wheel (a flat
#: shallower than that has no effect, and at 1e-300 m its length underflows to zero)
MIN_FLAT_DEPTH = 1e-6


@dataclass(frozen=True)
class Flat:
    """A wheel flat (paper section 2).

    Attributes
    ----------
    kind : FlatKind
        ``none``, ``new`` or ``rounded``.
    depth : float, m
        Flat depth d (kept true on the reduced wheel), at least MIN_FLAT_DEPTH = 1 um (a
        shallower flat is below the roughness of a new wheel and its geometry underflows).
    length : float, m
        True length l of a rounded flat on the real wheel; it must exceed the length l0 of
        the new flat of the same depth.  Ignored for new flats (their length follows from
        the depth) and for a round wheel.
    mapping : FlatMapping
        ``time-preserving`` (the default: each flat passes the contact in its true time) or
        ``paper`` (the paper's: the flat on the reduced wheel turns with the wheel and takes
        about sqrt(2) times as long): how a flat on the reduced wheel of the Winkler bedding
        follows the wheel angle (:func:`angle_scale`); it applies to the whole wheel, extra
        flats included.  The models on the true wheel need no mapping and take
        ``time-preserving`` only.
    """

    kind: FlatKind = FlatKind.ROUNDED
    # band=: flats of 0.05-5 mm (wheels are re-turned at 1-2 mm, EN 15313; 5 mm is extreme)
    depth: float = param(0.9e-3, "m", MIN_FLAT_DEPTH, 0.01, "flat depth", symbol="d", lo_open=False,
                         band=(0.05e-3, 5e-3, "mm"))
    length: float = param(0.1, "m", 0.0, 1.0, "rounded flat length", symbol="l",
                          band=(0.01, 0.5, "mm"))
    mapping: FlatMapping = FlatMapping.TIME_PRESERVING

    def __post_init__(self):
        coerce_enum(self, "kind", FlatKind)
        coerce_enum(self, "mapping", FlatMapping)
        validate(self)


def _kind_code(kind: FlatKind) -> int:
    """The kernels' code of a flat kind (core.profile; the kernels are imported on first use,
    so that the command line's parser, which lists the models' choices, loads no numba)."""
    from ..core.profile import KIND_NEW, KIND_NONE, KIND_ROUNDED

    return {FlatKind.NONE: KIND_NONE, FlatKind.NEW: KIND_NEW, FlatKind.ROUNDED: KIND_ROUNDED}[kind]


@dataclass(frozen=True)
class FlatGeometry:
    """A flat on a wheel of radius ``radius``, as the kernels need it.

    Attributes
    ----------
    kind : FlatKind
    code : int
        Kernel code (0 none, 1 new, 2 rounded).
    radius : float, m
        Radius of the wheel the flat is built on.
    depth : float, m
    half_angle : float, rad
        Half centre angle Phi0/2 (new, eq. 1) or Phi/2 (rounded, eq. 5).
    length : float, m
        Chord length 2 R sin(half_angle) on this wheel.
    """

    kind: FlatKind
    code: int
    radius: float
    depth: float
    half_angle: float
    length: float


def flat_geometry(flat: Flat, wheel_radius: float, reduced: bool = True) -> FlatGeometry:
    """Geometry of ``flat`` on the reduced wheel R/2 (default) or on the true wheel.

    Parameters
    ----------
    flat : Flat
    wheel_radius : float, m
        True wheel radius R.
    reduced : bool
        Build on R* = R/2 with the true depth (the contact model's wheel).
    """
    R = wheel_radius / 2 if reduced else wheel_radius
    if flat.kind is FlatKind.NONE:
        return FlatGeometry(flat.kind, _kind_code(flat.kind), R, 0.0, 0.0, 0.0)
    d = flat.depth
    half0 = math.acos(1.0 - d / R)
    if flat.kind is FlatKind.NEW:
        half = half0
    else:
        ratio = flat.length / new_flat_length(d, wheel_radius)
        l_here = ratio * 2 * R * math.sin(half0)
        if l_here >= 2 * R:
            raise ParameterError(
                f"Flat.length = {flat.length!r} m: the rounded flat does not fit on the reduced "
                f"wheel of radius {R:g} m (its length there, {l_here:.4g} m, exceeds the "
                f"diameter)")
        half = math.asin(l_here / (2 * R))
    return FlatGeometry(flat.kind, _kind_code(flat.kind), R, d, half, 2 * R * math.sin(half))


def contour(geom: FlatGeometry, psi) -> np.ndarray:
    """Wheel contour r(psi) [m] (eqs 2 and 6).

    Parameters
    ----------
    geom : FlatGeometry
    psi : array_like, rad
        Angle from the flat's centre.
    """
    psi = (np.asarray(psi, dtype=float) + np.pi) % (2 * np.pi) - np.pi
    R = geom.radius
    r = np.full(psi.shape, R)
    inside = np.abs(psi) < geom.half_angle
    if geom.kind is FlatKind.NEW:
        r[inside] = R * math.cos(geom.half_angle) / np.cos(psi[inside])
    elif geom.kind is FlatKind.ROUNDED:
        r[inside] = R - geom.depth / 2 * (1 + np.cos(np.pi * psi[inside] / geom.half_angle))
    return r


def profile(geom: FlatGeometry, phi: float, x_prime) -> np.ndarray:
    """Wheel profile z_W(phi, x') [m] (eqs 9-15): height above the round wheel's lowest point.

    Parameters
    ----------
    geom : FlatGeometry
    phi : float, rad
        Wheel angle (0: the flat's centre at the bottom).
    x_prime : array_like, m
        Positions in the contact window.
    """
    from ..core.profile import wheel_profile

    xp = np.ascontiguousarray(x_prime, dtype=float)
    out = np.empty_like(xp)
    wheel_profile(float(phi), xp, geom.radius, geom.code, geom.depth, geom.half_angle, out)
    return out
