"""The contact's parameters: the contact model between wheel and rail and its settings.

Every quantity is in SI units; each field carries its unit, its symbol in the paper and its
valid range (:mod:`wheelrail.model.validation`).  What each model does is described in
:mod:`wheelrail.contact.rules`.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from ..errors import ParameterError
from .flats import FlatMapping
from .validation import coerce_enum, param, validate

__all__ = ["ContactModel", "MAX_HALFSPACE_ELEMENTS", "Contact"]


class ContactModel(str, enum.Enum):
    """The contact model between wheel and rail (:attr:`Contact.model`,
    :mod:`wheelrail.contact.rules`)."""

    #: the paper's Winkler bedding of independent springs on the reduced wheel R* = R/2
    WINKLER = "winkler"
    #: one Hertz spring excited by the wheel-centre trajectory of the rigid wheel with its
    #: flat on a rigid rail (true wheel, radius R)
    HERTZ = "hertz"
    #: one Hertz spring excited by the flat's depth at the nominal contact point
    HERTZ_PROFILE = "hertz-profile"
    #: non-Hertzian contact of two elastic half-spaces over a grid of rectangular elements
    #: (true wheel, transverse radii of wheel and rail)
    HALFSPACE = "halfspace"


#: the most elements the half-space's potential contact area may have (the default grid has
#: 51 x 31 = 1581): the factor of the contact set reserves 8 n^2 bytes of address space, of
#: which the elements in contact use about 4 n_S^2
MAX_HALFSPACE_ELEMENTS = 10000


def _halfspace_grid(half_window: float, half_width: float, element_size: float) -> tuple:
    """Elements (n_x, n_y) of the half-space grid: 2 round(a / h) + 1 along and across."""
    return (2 * int(round(half_window / element_size)) + 1,
            2 * int(round(half_width / element_size)) + 1)


@dataclass(frozen=True)
class Contact:
    """The contact between wheel and rail: its model and that model's parameters.

    ``winkler`` (the paper's, section 3.2, eq. 19): independent springs of stiffness
    E / (2 (1 - nu^2)) per unit length, spaced ``spring_spacing`` apart over the window
    [-half_window, half_window] around the nominal contact point, acting on the wheel
    profile of the reduced radius R* = R/2.  ``hertz`` and ``hertz-profile``: one Hertz
    spring F = C_H delta^1.5 with the constant of the smooth wheel,
    C_H = (4/3) E / (2 (1 - nu^2)) sqrt(R), the law the bedding reproduces.  ``halfspace``:
    the elastic half-space over (2 half_window) x (2 half_width) in square elements of
    ``element_size``, with the transverse radii of rail and wheel; the defaults (a flat
    tread and a rail head of 0.45 m, the default wheel radius) make the smooth-wheel contact
    circular with the paper's Hertz law.  :mod:`wheelrail.contact.rules` describes each.

    Attributes
    ----------
    model : ContactModel
        ``winkler`` (default), ``hertz``, ``hertz-profile`` or ``halfspace``.
    youngs_modulus : float, Pa
        Young's modulus E of wheel and rail.
    poisson_ratio : float, -
        Poisson's ratio nu of wheel and rail.
    half_window : float, m
        Half-length a' of the contact window; must hold the whole flat while it passes.
    spring_spacing : float, m
        Distance between neighbouring contact springs (``winkler``).
    rail_transverse_radius : float, m
        Transverse radius of the rail head (``halfspace``; 0.45 m, the default wheel radius,
        so that the smooth-wheel contact is circular and follows the paper's Hertz law;
        0: a flat head).
    wheel_transverse_radius : float, m
        Transverse radius of the wheel tread (``halfspace``; 0, the default: a flat tread,
        an infinite radius).
    element_size : float, m
        Side of the square elements of the half-space's potential contact area
        (``halfspace``).
    half_width : float, m
        Half-width across the rail of the half-space's potential contact area
        (``halfspace``); shorter than the transverse radii.
    """

    model: ContactModel = ContactModel.WINKLER
    # band=: steels 190-215 GPa; windows of a few to 100 mm, springs of 0.05-0.5 mm and
    # half-space elements of 0.25-2 mm as the contact literature uses them (Kalker 1990;
    # Pieringer et al. 2014); rail crowns 0.08-0.5 m.
    youngs_modulus: float = param(210e9, "Pa", 1e6, 1e13, "Young's modulus", symbol="E",
                                  band=(50e9, 400e9, "GPa"))
    poisson_ratio: float = param(0.3, "-", 0.0, 0.5, "Poisson's ratio", symbol="nu", lo_open=False, hi_open=True)
    half_window: float = param(0.025, "m", 1e-3, 0.2, "contact window half-length", symbol="a'",
                               band=(5e-3, 0.15, "mm"))
    spring_spacing: float = param(1e-4, "m", 1e-6, 5e-3, "contact spring spacing", symbol="dx'",
                                  band=(1e-5, 2e-3, "mm"))
    rail_transverse_radius: float = param(0.45, "m", 0.0, 1e6, "rail head transverse radius "
                                          "(0: flat)", symbol="R_ry", lo_open=False,
                                          band=(0.05, 10.0, "mm"))
    wheel_transverse_radius: float = param(0.0, "m", 0.0, 1e6, "wheel tread transverse radius "
                                           "(0: flat)", symbol="R_wy", lo_open=False,
                                           band=(0.05, 10.0, "mm"))
    element_size: float = param(1e-3, "m", 1e-5, 5e-3, "half-space element size", symbol="h",
                                band=(1e-4, 3e-3, "mm"))
    half_width: float = param(0.015, "m", 1e-3, 0.1, "half-space area half-width", symbol="b'",
                              band=(3e-3, 0.05, "mm"))

    def __post_init__(self):
        coerce_enum(self, "model", ContactModel)
        validate(self)
        if self.model is ContactModel.HALFSPACE:
            self._check_halfspace()
        n = self.half_window / self.spring_spacing
        if n < 5:
            raise ParameterError(
                f"Contact.spring_spacing = {self.spring_spacing!r} m gives fewer than 5 springs "
                f"per half window (half_window = {self.half_window!r} m); valid range "
                f"(0, {self.half_window / 5:g}] m", field="Contact.spring_spacing",
                reason=f"gives fewer than 5 springs per half window (half_window = "
                       f"{self.half_window!r} m)",
                valid=(0.0, self.half_window / 5, True, False, "m"))

    def _check_halfspace(self) -> None:
        h = self.element_size
        for name, half in (("half_window", self.half_window), ("half_width", self.half_width)):
            if round(half / h) < 5:
                raise ParameterError(
                    f"Contact.element_size = {h!r} m gives fewer than 5 half-space elements per "
                    f"{name} ({name} = {half!r} m); valid range (0, {half / 5:g}] m",
                    field="Contact.element_size",
                    reason=f"gives fewer than 5 half-space elements per {name} ({name} = "
                           f"{half!r} m)", valid=(0.0, half / 5, True, False, "m"))
        nx, ny = _halfspace_grid(self.half_window, self.half_width, h)
        if nx * ny > MAX_HALFSPACE_ELEMENTS:
            h_min = h
            while math.prod(_halfspace_grid(self.half_window, self.half_width, h_min)) > \
                    MAX_HALFSPACE_ELEMENTS:
                h_min *= 1.01
            raise ParameterError(
                f"Contact.element_size = {h!r} m gives {nx} x {ny} = {nx * ny} half-space "
                f"elements over the potential contact area (2 half_window x 2 half_width), "
                f"more than {MAX_HALFSPACE_ELEMENTS}; valid range [{h_min:.3g}, 0.005] m "
                f"(or a shorter window or width)", field="Contact.element_size",
                reason=f"gives {nx * ny} half-space elements, more than {MAX_HALFSPACE_ELEMENTS}",
                valid=(h_min, 5e-3, False, False, "m"))
        radii = [r for r in (self.rail_transverse_radius, self.wheel_transverse_radius) if r > 0]
        if not radii:
            raise ParameterError(
                "Contact.rail_transverse_radius = 0 and Contact.wheel_transverse_radius = 0: "
                "a flat rail head under a flat tread touch along a line across the whole "
                "area; give the rail head's transverse radius, valid range (0, 1e+06] m",
                field="Contact.rail_transverse_radius",
                reason="a flat head under a flat tread touch along a line",
                valid=(0.0, 1e6, True, False, "m"))
        r_min = min(radii)
        if not self.half_width < r_min:
            raise ParameterError(
                f"Contact.half_width = {self.half_width!r} m must be shorter than the transverse "
                f"radii of rail and wheel ({r_min:g} m); valid range [0.001, {r_min:g}) m",
                field="Contact.half_width",
                reason=f"must be shorter than the transverse radii ({r_min:g} m)",
                valid=(1e-3, r_min, False, True, "m"))

    @property
    def reduced_wheel(self) -> bool:
        """Whether the model acts on the reduced wheel R* = R/2 (the Winkler bedding)."""
        return self.model is ContactModel.WINKLER

    def check_mapping(self, mapping) -> None:
        """Raise ParameterError if the flat ``mapping`` (a :class:`FlatMapping`) does not apply
        to this contact model: the paper's mapping is for the reduced wheel only.

        Parameters
        ----------
        mapping : FlatMapping
        """
        if FlatMapping(mapping) is FlatMapping.PAPER and not self.reduced_wheel:
            raise ParameterError(
                f"Flat.mapping = 'paper' maps the flat onto the reduced wheel of the Winkler "
                f"bedding; Contact.model = {self.model.value!r} acts on the true wheel, "
                f"where every flat passes in its true time; use Flat.mapping = "
                f"'time-preserving' (the default) or Contact.model = 'winkler'",
                field="Flat.mapping",
                reason=f"applies to the Winkler bedding only (Contact.model = "
                       f"{self.model.value!r})")

    @property
    def halfspace_grid(self) -> tuple:
        """Elements (n_x, n_y) of the half-space grid along and across the rail."""
        return _halfspace_grid(self.half_window, self.half_width, self.element_size)

    @property
    def bedding_stiffness(self) -> float:
        """Spring stiffness per unit length k = E / (2 (1 - nu^2)) [N/m2]."""
        return self.youngs_modulus / (2.0 * (1.0 - self.poisson_ratio ** 2))

    @property
    def n_springs(self) -> int:
        """Number of springs in the window [-]."""
        return 2 * int(round(self.half_window / self.spring_spacing)) + 1

    @property
    def positions(self):
        """Spring positions x' [m], shape (n_springs,)."""
        import numpy as np
        h = (self.n_springs - 1) // 2
        return np.arange(-h, h + 1) * self.spring_spacing
