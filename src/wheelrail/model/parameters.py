"""Model parameters: frozen dataclasses with units, defaults from the paper, validation.

Every physical quantity is in SI units.  Each field carries its unit, its symbol in the
paper and its valid range in the field metadata; ``__post_init__`` checks every field and
raises :class:`~wheelrail.errors.ParameterError` naming the field, the value and the range.

A whole :class:`Model` reads from and writes to TOML (:meth:`Model.from_toml`,
:meth:`Model.to_toml`); unknown keys are errors.  Roughness and discrete irregularities of
rail and wheel form the optional section ``[irregularities]``
(:class:`~wheelrail.model.irregularities.Irregularities`, empty by default).

A model built from several layers (the defaults, a config file, overrides of single fields
such as the command line's options) is merged as plain tables first and validated once, on
the result (:meth:`Model.from_layers`, :func:`read_config`, :func:`merge_layers`).  A result
carries its model in its attributes (:meth:`Model.attrs`) and gives it back
(:meth:`Model.from_dataset`).

The defaults are the paper's (Pieringer, Kropp, Nielsen, section 3.1) together with the open
choices listed in ``docs/model.md``: steel E = 210 GPa, nu = 0.3, rotary inertia of
the UIC60 rail from I = EI/E and rho = 7850 kg/m3, contact window a' = 25 mm.
"""

from __future__ import annotations

import copy
import dataclasses
import enum
import inspect
import json
import math
import tomllib
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ConfigError, ParameterError, WheelrailWarning
from .flats import Flat, FlatKind, FlatMapping, new_flat_length, rounded_flat_max_length
from .html import model_table
from .irregularities import Irregularities
from .validation import coerce_enum, param, range_text, validate

__all__ = [
    "FlatKind",
    "FlatMapping",
    "ContactModel",
    "MAX_HALFSPACE_ELEMENTS",
    "Wheel",
    "Track",
    "Contact",
    "Flat",
    "Run",
    "Start",
    "Model",
    "Irregularities",
    "new_flat_length",
    "run_in_limit",
    "read_config",
    "merge_layers",
    "PRESETS",
    "apply_preset",
    "field_key",
    "field_metadata",
]

_INF = math.inf


@dataclass(frozen=True)
class Wheel:
    """Two-degree-of-freedom wheel below a fixed primary-suspension top (paper Fig. 3).

    The top of the primary suspension is held where the static preload puts it (eq. 16).
    The wheel mass ``mass`` hangs on the suspension (``suspension_stiffness``,
    ``suspension_damping``) and carries, through ``stiffness`` and ``damping``, the small
    ``contact_mass`` on which the contact force acts.

    Attributes
    ----------
    mass : float, kg
        Wheel mass M_W (at least 1 kg).
    contact_mass : float, kg
        Contact mass m_W below the wheel stiffness (at least 1 g; a warning when it exceeds
        the wheel mass).
    suspension_stiffness : float, N/m
        Primary suspension stiffness k_S.
    suspension_damping : float, N s/m
        Primary suspension damping c_S.
    stiffness : float, N/m
        Wheel stiffness k_W between wheel mass and contact mass.
    damping : float, N s/m
        Wheel damping c_W.
    radius : float, m
        Wheel radius R (the contact model uses R* = R/2).
    preload : float, N
        Static wheel load P (axle load 24 t: 117.7 kN), at least 1 kN (far below any rail
        vehicle's; a load of 1e-300 N underflows the contact's Hertz approach).
    """

    # band= (plausibility): what rail vehicles have, so that a value outside is most likely a
    # unit slip and a run warns (wheelrail.model.validation.implausible). Wheel masses of trams to
    # heavy haul (half a wheelset 300-1500 kg), primary suspensions per wheel 0.5-5 MN/m,
    # wheel loads of 2.5 t to 40 t axles (12-200 kN), wheel radii 0.3-0.63 m (Knothe &
    # Grassie 1993; EN 13979-1; Pieringer et al. 2014); each band is wider by a factor of
    # 2-10 than that experience.
    mass: float = param(592.5, "kg", 1.0, 1e5, "wheel mass", symbol="M_W", lo_open=False,
                        band=(100.0, 3000.0, "kg"))
    contact_mass: float = param(3.0, "kg", 1e-3, 1e4, "contact mass", symbol="m_W", lo_open=False,
                                band=(0.1, 100.0, "kg"))
    suspension_stiffness: float = param(1.12e6, "N/m", 0.0, 1e10, "primary suspension stiffness", symbol="k_S",
                                        band=(0.05e6, 50e6, "MN/m"))
    suspension_damping: float = param(13.2e3, "N s/m", 0.0, 1e8, "primary suspension damping", symbol="c_S", lo_open=False,
                                      band=(0.5e3, 500e3, "kN s/m"))
    stiffness: float = param(2.4e9, "N/m", 0.0, 1e12, "wheel stiffness", symbol="k_W",
                             band=(0.1e9, 50e9, "GN/m"))
    damping: float = param(155e3, "N s/m", 0.0, 1e9, "wheel damping", symbol="c_W", lo_open=False,
                           band=(5e3, 5000e3, "kN s/m"))
    radius: float = param(0.45, "m", 0.05, 2.0, "wheel radius", symbol="R",
                          band=(0.15, 0.8, "mm"))
    preload: float = param(117.7e3, "N", 1e3, 1e7, "static wheel load", symbol="P", lo_open=False,
                           band=(10e3, 250e3, "kN"))

    def __post_init__(self):
        validate(self)
        if self.contact_mass > self.mass:
            warnings.warn(
                f"Wheel.contact_mass = {self.contact_mass:g} kg is larger than the wheel mass "
                f"Wheel.mass = {self.mass:g} kg: m_W is the small mass below the wheel "
                f"stiffness (the paper's 3 kg against 592.5 kg); check the two values",
                WheelrailWarning, stacklevel=3)


@dataclass(frozen=True)
class Track:
    """Discretely supported Rayleigh-Timoshenko rail on pads, sleepers and ballast.

    The rail is undamped; each sleeper (half sleeper, one rail) is a mass on the ballast
    spring-damper, connected to the rail by the pad spring-damper.  Sleepers stand at
    x = j * sleeper_spacing, j = 0 .. n_bays; the rail ends are free.

    Attributes
    ----------
    bending_stiffness : float, N m2
        Rail bending stiffness EI (UIC60: 6.4 MN m2; at least 0.1 MN m2, below the lightest
        rails, where the time stepping of a softer beam is unstable).
    shear_stiffness : float, N
        Rail shear stiffness kGA (250 MN; at least 10 MN, for the same reason).
    mass_per_length : float, kg/m
        Rail mass per unit length m' (60 kg/m; at least 1 kg/m: the mass matrix of a
        massless rail is singular).
    rotary_inertia : float, kg m
        Rail rotary inertia per unit length rho*I (UIC60: 7850 kg/m3 * EI/E = 0.239 kg m).
    pad_stiffness : float, N/m
        Rail pad stiffness k_P.
    pad_damping : float, N s/m
        Rail pad damping c_P.
    sleeper_mass : float, kg
        Half-sleeper mass m_SL (at least 1 kg: a massless sleeper makes the matrices
        singular).
    ballast_stiffness : float, N/m
        Ballast stiffness k_B (per half sleeper).
    ballast_damping : float, N s/m
        Ballast damping c_B.
    sleeper_spacing : float, m
        Sleeper spacing L_S.
    n_bays : int, -
        Number of sleeper bays of the finite-element model.
    elements_per_bay : int, -
        Rail beam elements per sleeper bay (an even number puts a node at midspan).
    """

    # band=: rails from 40 kg/m (EI 1.9 MN m2) to 75 kg/m, pads 20-1000 MN/m (soft to stiff,
    # Thompson 2009), ballast 20-300 MN/m per half sleeper, timber to concrete half
    # sleepers 30-160 kg, spacings 0.5-0.8 m; each band wider than that experience.
    bending_stiffness: float = param(6.4e6, "N m2", 1e5, 1e10, "rail bending stiffness", symbol="EI", lo_open=False,
                                     band=(0.5e6, 20e6, "MN m2"))
    shear_stiffness: float = param(250e6, "N", 1e7, 1e13, "rail shear stiffness", symbol="kGA", lo_open=False,
                                   band=(30e6, 3000e6, "MN"))
    mass_per_length: float = param(60.0, "kg/m", 1.0, 1e4, "rail mass per length", symbol="m'", lo_open=False,
                                   band=(15.0, 150.0, "kg/m"))
    rotary_inertia: float = param(7850.0 * 6.4e6 / 210e9, "kg m", 0.0, 1e3, "rail rotary inertia per length", symbol="rho I", lo_open=False,
                                  band=(0.01, 2.0, "kg m"))
    pad_stiffness: float = param(120e6, "N/m", 0.0, 1e12, "rail pad stiffness", symbol="k_P",
                                 band=(10e6, 2000e6, "MN/m"))
    pad_damping: float = param(16e3, "N s/m", 0.0, 1e9, "rail pad damping", symbol="c_P", lo_open=False,
                               band=(1e3, 1000e3, "kN s/m"))
    sleeper_mass: float = param(125.0, "kg", 1.0, 1e5, "half-sleeper mass", symbol="m_SL", lo_open=False,
                                band=(10.0, 500.0, "kg"))
    ballast_stiffness: float = param(140e6, "N/m", 0.0, 1e12, "ballast stiffness", symbol="k_B",
                                     band=(5e6, 2000e6, "MN/m"))
    ballast_damping: float = param(165e3, "N s/m", 0.0, 1e9, "ballast damping", symbol="c_B", lo_open=False,
                                   band=(5e3, 2000e3, "kN s/m"))
    sleeper_spacing: float = param(0.65, "m", 0.05, 5.0, "sleeper spacing", symbol="L_S",
                                   band=(0.3, 1.2, "mm"))
    n_bays: int = param(70, "-", 13, 1000, "sleeper bays in the model", lo_open=False, integer=True)
    elements_per_bay: int = param(8, "-", 1, 128, "beam elements per bay", lo_open=False, integer=True)

    def __post_init__(self):
        validate(self)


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


class Start(str, enum.Enum):
    """How a run starts (:attr:`Run.start`)."""

    #: from the periodic steady state of the round wheel (:mod:`wheelrail.solvers.steady`): the
    #: time stepping begins shortly before the first flat enters the contact window and
    #: ends when the response has decayed back to the steady state; the rest of the
    #: stretch is the periodic solution.  A model whose combined roughness is not empty
    #: (roughness, joints, defects, out-of-roundness: nothing periodic over a bay) has no
    #: such state and starts as ``STATIC`` (noted in the result's attributes).
    STEADY = "steady"
    #: from static equilibrium under the preload at the start of the run-in
    STATIC = "static"


@dataclass(frozen=True)
class Run:
    """Settings of one simulation run.

    The wheel centre travels from ``impact_position * L_S - run_in`` to
    ``impact_position * L_S + run_out``, x = 0 at a sleeper.  The wheel angle is
    phi = (x - impact_position * L_S) / R (eq. 15 with the true radius), so the flat's centre
    is at the bottom when the wheel centre stands at ``impact_position`` of a bay.

    Attributes
    ----------
    speed : float, m/s
        Train speed v.
    time_step : float, s
        Time step dt of the time stepping and of the Green's functions.
    impact_position : float, -
        Fraction of a sleeper bay, from a sleeper, where the wheel centre stands when
        phi = 0 (the flat's centre at the bottom).
    run_in : float, m
        Distance travelled from the start (static equilibrium) to the impact position.
    run_out : float, m
        Distance travelled after the impact position.
    greens_duration : float, s
        Length of the track's moving Green's functions; at least 0.01 s (shorter ones cut
        off the track's response: 0.005 s already errs by 1.7 % RMS, docs/accuracy.md).
    n_positions : int, -
        Number of excitation positions x0 per sleeper bay at which the moving Green's
        functions are tabulated (linear interpolation in between).  They vary within a beam
        element, so refine it with the mesh: at least 2 per element are required, 4 (the
        default with 8 elements per bay) keep the peak force within 0.1 % of a converged
        table.
    start : Start
        ``"steady"`` (default): the run starts from the periodic steady state of the round
        wheel, with a time step of at most ``time_step`` that makes a sleeper bay a whole
        number of steps (:func:`wheelrail.plan.timeline.run_time_step`); ``"static"``: from static
        equilibrium under the preload, ``run_in`` before the impact position, at
        ``time_step``.
    """

    # band=: train speeds 5-400 km/h (a shunting move to a high-speed line), run lengths of
    # 1 cm to 50 m, Green's functions of 10-500 ms (the time step has none: the check of
    # its contact resonance and the estimate of the run's time bound it).
    speed: float = param(50.0 / 3.6, "m/s", 0.0, 150.0, "train speed", symbol="v",
                         band=(5 / 3.6, 400 / 3.6, "km/h"))
    time_step: float = param(2e-5, "s", 0.0, 1e-3, "time step", symbol="dt")
    impact_position: float = param(0.2, "-", 0.0, 1.0, "impact position in a bay", lo_open=False, hi_open=True)
    run_in: float = param(2.0, "m", 0.0, 100.0, "run-in distance",
                          band=(0.1, 50.0, "m"))
    run_out: float = param(0.3, "m", 0.0, 100.0, "run-out distance",
                           band=(0.01, 50.0, "m"))
    greens_duration: float = param(0.04, "s", 0.01, 2.0, "Green's function length", lo_open=False,
                                   band=(0.01, 0.5, "s"))
    n_positions: int = param(32, "-", 2, 1024, "excitation positions per bay", lo_open=False, integer=True)
    start: Start = Start.STEADY

    def __post_init__(self):
        validate(self)
        coerce_enum(self, "start", Start)


_SECTIONS = {"wheel": Wheel, "track": Track, "contact": Contact, "flat": Flat, "run": Run}
#: optional sections: written to TOML and dicts only when not empty
_OPTIONAL = {"irregularities": Irregularities}
#: the flat's position must be this far [m] out of the run-in's start (see run_in_limit)
_RUN_IN_MARGIN = 0.5


#: comments of the TOML text (Model.to_toml_text) on the checks that join several fields
_TOML_NOTES = {
    "contact": ("half_window must be shorter than R/2 and hold a new flat's corners "
                "(wheelrail.contact.rules.window_needed)",),
    "flat": ("length: the true length of a rounded flat, longer than the new flat of the "
             "same depth; a new flat's length follows from its depth",),
    "run": ("run_in: with flats, no impact may fall into it (one flat: at most 2 pi R - 0.5 m)",
            "n_positions: at least 2 per beam element (2 * track.elements_per_bay)"),
}


def _toml_value(value) -> str:
    """``value`` (a field of a section: number, string or Enum) as a TOML value."""
    if isinstance(value, enum.Enum):
        value = value.value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    raise TypeError(f"cannot write {value!r} as a TOML value")


def _plain_attr(value):
    """A NetCDF attribute (numpy scalar or one-element array) as a plain Python value."""
    if hasattr(value, "tolist"):
        value = value.tolist()
        if isinstance(value, list) and len(value) == 1:
            value = value[0]
    return value


def read_config(path) -> dict:
    """The model description of a TOML file as a nested dict ``{section: {field: value}}``.

    Relative file paths in ``[irregularities]`` are made relative to the file's folder
    (:meth:`Irregularities.resolve_paths`), so the table can be merged with others
    (:func:`merge_layers`) and built anywhere.  Nothing is validated here.

    Parameters
    ----------
    path : str or Path

    Raises
    ------
    ConfigError
        The file does not exist or is not valid TOML.
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"config file {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise ConfigError(f"config file {str(path)!r} is a folder") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config file {str(path)!r} is not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"config file {str(path)!r} is not a text file (not UTF-8 at byte "
                          f"{exc.start}); give a TOML file") from None
    if "irregularities" in data:
        data["irregularities"] = Irregularities.resolve_paths(data["irregularities"], path.parent)
    return data


#: named starting points of a model: ``{name: {section: {field: value}}}`` under a config's
#: own tables (``preset = "paper"`` at the top of a config, ``--preset`` on the command line,
#: :meth:`Model.paper`).  ``default``: the defaults, right by default (the time-preserving
#: mapping of the flat, :mod:`wheelrail.model.flats`); ``paper``: the paper's settings exactly
#: (its mapping of the flat onto the reduced wheel; every other default is the paper's).
PRESETS = {
    "default": {},
    "paper": {"flat": {"mapping": "paper"}},
}


def apply_preset(data: dict) -> dict:
    """A config table with its ``preset`` key (if any) replaced by the preset's values,
    beneath the table's own (a new dict; nothing validated).

    Parameters
    ----------
    data : dict
        ``{"preset": name, section: {field: value}}``; without ``preset`` it is returned
        as it is.

    Raises
    ------
    ConfigError
        The preset is not one of :data:`PRESETS`.
    """
    if not isinstance(data, dict) or "preset" not in data:
        return data
    name = data["preset"]
    if not isinstance(name, str) or name not in PRESETS:
        raise ConfigError(f"preset = {name!r}: not one of {list(PRESETS)}", field="preset")
    out = copy.deepcopy(PRESETS[name])
    for key, value in data.items():
        if key == "preset":
            continue
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = {**out[key], **value}
        else:
            out[key] = value
    return out


def merge_layers(config=None, overrides=None) -> dict:
    """A config table with overrides of single fields applied (a new dict; nothing validated).

    What is in neither stays out: :meth:`Model.from_dict` fills in the defaults.

    Parameters
    ----------
    config : dict, optional
        ``{section: {field: value}}`` (e.g. :func:`read_config`).
    overrides : dict, optional
        ``{"section.field": value}``; a longer dotted key reaches into a table of the
        optional section (``"irregularities.out_of_roundness.harmonics"``).

    Raises
    ------
    ConfigError
        A key is not dotted, or names no section or no field of its section (the message
        lists the valid ones; the error's ``field`` is the key).
    """
    data = copy.deepcopy(config) if config else {}
    if not isinstance(data, dict):
        raise ConfigError(f"model description must be a table, got {type(data).__name__}")
    data = apply_preset(data)
    every = {**_SECTIONS, **_OPTIONAL}
    for key, value in (overrides or {}).items():
        parts = str(key).split(".")
        if len(parts) < 2 or not all(p.strip() for p in parts):
            raise ConfigError(f"{key!r} is not a key SECTION.FIELD; valid sections: {list(every)}",
                              field=key)
        section, name = parts[0], parts[1]
        if section not in every:
            raise ConfigError(f"unknown section {section!r} in {key!r}; valid sections: "
                              f"{list(every)}", field=key)
        valid = sorted(f.name for f in dataclasses.fields(every[section]) if f.init)
        if name not in valid:
            raise ConfigError(f"unknown key {name!r} in [{section}]; valid keys: {valid}",
                              field=key)
        node = data.setdefault(section, {})
        for part in parts[1:-1]:
            if not isinstance(node, dict):
                break
            node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise ConfigError(f"[{'.'.join(parts[:-1])}] must be a table to set {key!r}", field=key)
        node[parts[-1]] = value
    return data


def field_metadata(key: str):
    """The metadata (unit, valid range, plausibility band) of the field ``section.field``
    of one of the five sections, and its name ``Class.field``; None for another key.

    Parameters
    ----------
    key : str
        A dotted key, e.g. ``"track.pad_stiffness"``.

    Returns
    -------
    (str, mapping) or None
    """
    section, _, name = str(key).partition(".")
    cls = _SECTIONS.get(section)
    if cls is None:
        return None
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f"{cls.__name__}.{name}", f.metadata
    return None


def field_key(field: str) -> str | None:
    """The dotted key ``section.field`` of a parameter named ``Class.field`` (as in
    :attr:`ParameterError.field`), e.g. ``"Run.speed"`` -> ``"run.speed"``; None when the
    class is not a section of :class:`Model`.

    Parameters
    ----------
    field : str
    """
    cls, _, name = str(field).partition(".")
    for section, sec_cls in _SECTIONS.items():
        if sec_cls.__name__ == cls and name:
            return f"{section}.{name}"
    return None


def _flat_angles(flat: Flat, irregularities: Irregularities) -> list[float]:
    """Angles [rad] in [0, 2 pi) of the centres of all flats on the wheel."""
    angles = [] if flat.kind is FlatKind.NONE else [0.0]
    return angles + [ef.wrapped_angle for ef in irregularities.extra_flats]


def run_in_limit(model_or_flat, wheel_radius: float | None = None,
                 irregularities: Irregularities | None = None) -> float:
    """Longest run-in [m] that no flat impact falls into (inf for a wheel without flats).

    A flat whose centre lies at the angle theta in [0, 2 pi) from the reference point hits
    at x_impact + R (theta - 2 pi m); the last hit before x_impact is R (2 pi - theta)
    earlier (2 pi R for theta = 0, the flat of ``Model.flat``).  The run-in starts at least
    0.5 m after every such hit: run_in <= R min_k (2 pi - theta_k) - 0.5, with either
    mapping of the flats (:mod:`wheelrail.model.flats`: the wheel keeps its true circumference).

    Parameters
    ----------
    model_or_flat : Model or Flat
    wheel_radius : float, m
        True wheel radius (with a Flat).
    irregularities : Irregularities, optional
        Extra flats (with a Flat).
    """
    if isinstance(model_or_flat, Model):
        flat, R, irr = model_or_flat.flat, model_or_flat.wheel.radius, model_or_flat.irregularities
    else:
        flat, R = model_or_flat, float(wheel_radius)
        irr = Irregularities() if irregularities is None else irregularities
    angles = _flat_angles(flat, irr)
    if not angles:
        return _INF
    gaps = [2 * math.pi - a if a > 0.0 else 2 * math.pi for a in angles]
    return min(gaps) * R - _RUN_IN_MARGIN


@dataclass(frozen=True)
class Model:
    """The whole model: wheel, track, contact, flat, run settings and irregularities.

    Cross-field checks: a rounded flat must be longer than the new flat of its depth, the
    flat must fit on the reduced wheel, and the run-in must end before the wheel has turned
    once (a second impact would otherwise fall into the run-in).  With further flats
    (``irregularities.extra_flats``) the run-in must be free of the impacts of all of them
    (:func:`run_in_limit`); a wheel without flats has no such limit.

    Attributes
    ----------
    wheel : Wheel
    track : Track
    contact : Contact
    flat : Flat
    run : Run
    irregularities : Irregularities
        Roughness of rail and wheel, rail joints and defects, further flats and
        out-of-roundness (:mod:`wheelrail.model.irregularities`); empty by default.
    """

    wheel: Wheel = field(default_factory=Wheel)
    track: Track = field(default_factory=Track)
    contact: Contact = field(default_factory=Contact)
    flat: Flat = field(default_factory=Flat)
    run: Run = field(default_factory=Run)
    irregularities: Irregularities = field(default_factory=Irregularities)

    def __post_init__(self):
        for name, cls in {**_SECTIONS, **_OPTIONAL}.items():
            if not isinstance(getattr(self, name), cls):
                raise ParameterError(f"Model.{name} must be a {cls.__name__}, got {getattr(self, name)!r}")
        npos, epb = self.run.n_positions, self.track.elements_per_bay
        if npos < 2 * epb:
            raise ParameterError(
                f"Run.n_positions = {npos!r} gives fewer than 2 excitation positions per beam "
                f"element (Track.elements_per_bay = {epb!r}): the moving Green's functions vary "
                f"within an element and the table would miss it; valid range [{2 * epb}, 1024] "
                f"(4 per element, {4 * epb}, is recommended)", field="Run.n_positions",
                reason=f"gives fewer than 2 excitation positions per beam element "
                       f"(Track.elements_per_bay = {epb!r}; {4 * epb} are recommended)",
                valid=(2 * epb, 1024, False, False, "-"))
        R = self.wheel.radius
        fl = self.flat
        # Flat.depth is in (0, 10 mm] and R >= 50 mm, so every flat fits on the reduced wheel
        if fl.kind is FlatKind.ROUNDED:
            l0 = new_flat_length(fl.depth, R)
            l_max = rounded_flat_max_length(fl.depth, R)
            if not fl.length > l0:
                raise ParameterError(
                    f"Flat.length = {fl.length!r} m: a rounded flat must be longer than the new "
                    f"flat of the same depth, l0 = {l0:.6g} m; valid range ({l0:.6g}, {l_max:.6g}) m",
                    field="Flat.length", reason="a rounded flat must be longer than the new flat "
                                                "of the same depth", valid=(l0, l_max, True, True, "m"))
            if fl.length >= l_max:
                raise ParameterError(
                    f"Flat.length = {fl.length!r} m is too long to fit on the reduced wheel "
                    f"R* = R/2 that the contact model uses; valid range ({l0:.6g}, {l_max:.6g}) m",
                    field="Flat.length", reason="a rounded flat must fit on the reduced wheel",
                    valid=(l0, l_max, True, True, "m"))
        for i, ef in enumerate(self.irregularities.extra_flats):
            where = f"Irregularities.extra_flats[{i}]"
            if ef.kind is FlatKind.ROUNDED:
                l0 = new_flat_length(ef.depth, R)
                l_max = rounded_flat_max_length(ef.depth, R)
                if not l0 < ef.length < l_max:
                    raise ParameterError(
                        f"{where}.length = {ef.length!r} m: a rounded flat must be longer than "
                        f"the new flat of the same depth and fit on the reduced wheel; "
                        f"valid range ({l0:.6g}, {l_max:.6g}) m")
        if fl.mapping is FlatMapping.PAPER and not self.contact.reduced_wheel:
            raise ParameterError(
                f"Flat.mapping = 'paper' maps the flat onto the reduced wheel of the Winkler "
                f"bedding; Contact.model = {self.contact.model.value!r} acts on the true wheel, "
                f"where every flat passes in its true time; use Flat.mapping = "
                f"'time-preserving' (the default) or Contact.model = 'winkler'",
                field="Flat.mapping",
                reason=f"applies to the Winkler bedding only (Contact.model = "
                       f"{self.contact.model.value!r})")
        limit = run_in_limit(fl, R, self.irregularities)
        if limit <= 0:
            # no run-in fits: every one would hold an impact of the flat(s)
            gap = limit + _RUN_IN_MARGIN       # from the last impact before x_impact to it
            rate = 1.0 / R                     # the wheel angle per distance (either mapping)
            for i, ef in enumerate(self.irregularities.extra_flats):
                th = ef.wrapped_angle
                if 0.0 < th and (2 * math.pi - th) / rate <= gap * (1 + 1e-12):
                    # this flat hits just before the main impact: its angle is the cause
                    th_max = 2 * math.pi - (self.run.run_in + _RUN_IN_MARGIN) * rate
                    where = f"Irregularities.extra_flats[{i}].angle"
                    reason = (f"the flat's centre is {2 * math.pi - th:.4g} rad before the main "
                              f"flat's, so it hits {gap:.4g} m before the impact at x_impact, "
                              f"where the run-in must start {_RUN_IN_MARGIN:g} m after the "
                              f"previous impact and then run Run.run_in = "
                              f"{self.run.run_in:g} m")
                    rng = (f"(0, {th_max:.4g}] rad or [{-2 * math.pi:.4g}, "
                           f"{th_max - 2 * math.pi:.4g}] rad counted backwards (a shorter "
                           f"Run.run_in allows more)" if th_max > 0 else
                           "none with this run-in: shorten Run.run_in")
                    raise ParameterError(f"{where} = {ef.angle!r} rad: {reason}; valid range "
                                         f"{rng}", field=where, reason=reason)
            r_min = R * _RUN_IN_MARGIN / gap
            one = not self.irregularities.extra_flats
            why = ("one turn of the wheel, 2 pi R" if one else "the last impact of the flats "
                   "before x_impact")
            reason = (f"the wheel is too small for {'a flat' if one else 'these flats'}: {why} "
                      f"= {gap:.4g} m, is shorter than the {_RUN_IN_MARGIN:g} m that the "
                      f"run-in must start after the previous impact, so no run-in fits")
            r_run_in = R * (self.run.run_in + _RUN_IN_MARGIN) / gap
            raise ParameterError(f"Wheel.radius = {R!r} m: {reason}; valid range "
                                 f"({r_min:.4g}, 2] m (with the run-in Run.run_in = "
                                 f"{self.run.run_in:g} m: at least {r_run_in:.4g} m)",
                                 field="Wheel.radius", reason=reason,
                                 valid=(r_min, 2.0, True, False, "m"))
        if fl.kind is not FlatKind.NONE and not self.irregularities.extra_flats:
            circumference = f"circumference {2 * math.pi * R:.4g} m"
            if self.run.run_in > limit:
                raise ParameterError(
                    f"Run.run_in = {self.run.run_in!r} m: the run-in must end before the wheel "
                    f"turns once ({circumference}) so that no earlier impact "
                    f"falls into it; valid range (0, {limit:.4g}] m", field="Run.run_in",
                    reason=f"the run-in must end before the wheel turns once ({circumference}) "
                           f"so that no earlier impact falls into it",
                    valid=(0.0, limit, True, False, "m"))
        elif self.irregularities.extra_flats:
            if self.run.run_in > limit:
                angles = [round(a, 4) for a in _flat_angles(fl, self.irregularities)]
                raise ParameterError(
                    f"Run.run_in = {self.run.run_in!r} m: no flat impact may fall into the run-in; "
                    f"with flats at {angles} "
                    f"rad the last impact before x_impact lies {limit + _RUN_IN_MARGIN:.4g} m "
                    f"before it; valid range (0, {limit:.4g}] m (wheel_radius * min(2 pi - "
                    f"angle) - {_RUN_IN_MARGIN:g} m)", field="Run.run_in",
                    reason=f"no flat impact may fall into the run-in (flats at {angles} rad: the "
                           f"last impact before x_impact lies {limit + _RUN_IN_MARGIN:.4g} m "
                           f"before it)", valid=(0.0, limit, True, False, "m"))
        if self.contact.half_window >= R / 2:
            raise ParameterError(
                f"Contact.half_window = {self.contact.half_window!r} m must be shorter than the "
                f"reduced radius R* = {R / 2:g} m; valid range [0.001, {R / 2:g}) m",
                field="Contact.half_window",
                reason=f"must be shorter than the reduced radius R* = R/2 = {R / 2:g} m",
                valid=(0.001, R / 2, False, True, "m"))

    # ------------------------------------------------------------------ conversion
    def replace(self, **sections) -> "Model":
        """A copy with whole sections or single fields replaced.

        ``model.replace(run=Run(...))`` or ``model.replace(speed=30.0)``: a bare field name
        is looked up in the sections (it must be unique).
        """
        every = {**_SECTIONS, **_OPTIONAL}
        out = {name: getattr(self, name) for name in every}
        for key, value in sections.items():
            if key in every:
                out[key] = value
                continue
            owners = [n for n, c in every.items() if key in {f.name for f in dataclasses.fields(c)}]
            if len(owners) != 1:
                raise TypeError(f"replace() got an unknown keyword argument {key!r}")
            out[owners[0]] = dataclasses.replace(out[owners[0]], **{key: value})
        return Model(**out)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Nested plain dict {section: {field: value}} (enums as strings).

        ``irregularities`` appears only when it is not empty (so that a model without it
        reads and hashes as one without the section).
        """
        d = {}
        for name in _SECTIONS:
            sec = getattr(self, name)
            d[name] = {f.name: (v.value if isinstance(v, enum.Enum) else v)
                       for f in dataclasses.fields(sec) for v in [getattr(sec, f.name)]}
        if not self.irregularities.is_empty:
            d["irregularities"] = self.irregularities.to_dict()
        return d

    @classmethod
    def from_dict(cls, data: dict, base_dir=None) -> "Model":
        """Build a model from a nested dict; unknown sections or keys raise ConfigError.

        A top-level ``preset`` (a key of :data:`PRESETS`) puts that preset's values beneath
        the dict's own.

        ``base_dir``: folder that relative file paths in ``irregularities`` are taken
        relative to (default: the current directory).
        """
        if not isinstance(data, dict):
            raise ConfigError(f"model description must be a table, got {type(data).__name__}")
        data = apply_preset(data)
        unknown = set(data) - set(_SECTIONS) - set(_OPTIONAL)
        if unknown:
            raise ConfigError(f"unknown section(s) {sorted(unknown)}; valid sections: "
                              f"{list(_SECTIONS) + list(_OPTIONAL)}")
        kwargs = {}
        if "irregularities" in data:
            kwargs["irregularities"] = Irregularities.from_dict(data["irregularities"], base_dir)
        for name, sec_cls in _SECTIONS.items():
            values = data.get(name, {})
            if not isinstance(values, dict):
                raise ConfigError(f"[{name}] must be a table")
            valid = {f.name for f in dataclasses.fields(sec_cls)}
            bad = set(values) - valid
            if bad:
                raise ConfigError(f"unknown key(s) {sorted(bad)} in [{name}]; valid keys: {sorted(valid)}")
            kwargs[name] = sec_cls(**values)
        return cls(**kwargs)

    @classmethod
    def paper(cls, **fields) -> "Model":
        """The paper's model exactly (preset ``paper``: its mapping of the flat onto the
        reduced wheel, :data:`PRESETS`), with single fields replaced as in :meth:`replace`.

        ``Model.paper()`` reproduces the paper's Figure 7: 204.9 kN at 50 km/h and 191.6 kN
        at 150 km/h (``Model.paper(speed=150 / 3.6)``); the default :class:`Model` maps the
        flat so that it passes the contact in its true time (:mod:`wheelrail.model.flats`).
        """
        model = cls.from_dict({"preset": "paper"})
        return model.replace(**fields) if fields else model

    @classmethod
    def from_toml(cls, path) -> "Model":
        """Read a model from a TOML file (sections wheel, track, contact, flat, run and the
        optional irregularities; SI units).  Relative file paths in ``[irregularities]`` are
        taken relative to the TOML file's folder."""
        return cls.from_dict(read_config(path))

    @classmethod
    def from_layers(cls, config=None, overrides=None) -> "Model":
        """The model of three layers, validated once: the defaults, then a config, then
        overrides of single fields.

        The layers are merged as plain tables (:func:`merge_layers`) and only the result is
        built and checked (:meth:`from_dict`), so a config that is valid only together with
        the overrides (a smaller wheel in the file, the shorter run-in it needs as an
        override) is accepted, and every check runs once.

        Parameters
        ----------
        config : str, Path or dict, optional
            A TOML file (read by :func:`read_config`: its relative file paths are taken
            relative to its folder) or a nested dict ``{section: {field: value}}``; None: the
            defaults only.
        overrides : dict, optional
            ``{"section.field": value}`` in SI units, e.g. ``{"run.speed": 30.0,
            "contact.half_window": 0.034}``; applied in order, over the config.

        Raises
        ------
        ConfigError
            The file cannot be read, or a key names no section or field (the error's
            ``field`` is the dotted key).
        ParameterError
            A value or a combination is invalid (the error's ``field`` names the parameter).
        """
        if config is None:
            data = {}
        elif isinstance(config, dict):
            data = config
        else:
            data = read_config(config)
        return cls.from_dict(merge_layers(data, overrides))

    @classmethod
    def from_dataset(cls, ds) -> "Model":
        """The model of a result, rebuilt from its attributes (:meth:`attrs`).

        Reads the ``<section>_<field>`` attributes of the five sections (all must be there)
        and the ``irregularities_<field>`` JSON texts, and ignores every other attribute
        (timings, ``x_impact``).  Works on the result of :func:`wheelrail.simulate` and
        :func:`wheelrail.simulate_direct`, also after a round trip through NetCDF; a study of
        :func:`wheelrail.sweep` leaves out the fields its grid varies (speed, flat, impact
        position), so it holds no whole model.

        Parameters
        ----------
        ds : xarray.Dataset or mapping
            A result, or its ``attrs``.

        Raises
        ------
        ConfigError
            An attribute of the model is missing (not a wheelrail result), or an
            ``irregularities_<field>`` attribute is not JSON.
        """
        import json

        attrs = getattr(ds, "attrs", ds)
        data, missing = {}, []
        for name, sec_cls in _SECTIONS.items():
            data[name] = {}
            for f in dataclasses.fields(sec_cls):
                key = f"{name}_{f.name}"
                if key in attrs:
                    data[name][f.name] = _plain_attr(attrs[key])
                else:
                    missing.append(key)
        if missing:
            raise ConfigError(f"the attributes hold no whole model (not a wheelrail result?): "
                              f"missing {missing}")
        irr = {}
        for f in dataclasses.fields(Irregularities):
            key = f"irregularities_{f.name}"
            if key in attrs:
                try:
                    irr[f.name] = json.loads(str(attrs[key]))
                except ValueError as exc:    # json.JSONDecodeError: an edited attribute
                    raise ConfigError(f"the attribute {key} is not the JSON text a result "
                                      f"stores ({exc}); the result's irregularities cannot be "
                                      f"rebuilt", field=key) from None
        if irr:
            data["irregularities"] = irr
        return cls.from_dict(data)

    def to_toml_text(self) -> str:
        """The model as TOML text, each field with its unit and valid range as a comment.

        :meth:`from_toml` reads it back to an equal model (floats are written with ``repr``,
        which round-trips exactly).  The five sections come first, one line per field; the
        ``[irregularities]`` section follows when there is one.
        """
        lines = ["# wheelrail model: every value in SI units; each comment gives the unit, what",
                 "# the value is (with the paper's symbol) and its valid range. Read it with",
                 "# `wheelrail run --config FILE` or wheelrail.Model.from_toml(FILE); a section or",
                 "# field left out takes the default.", ""]
        for name, sec_cls in _SECTIONS.items():
            sec = getattr(self, name)
            lines.append(f"[{name}]")
            lines.append(f"# {(inspect.getdoc(sec_cls) or '').splitlines()[0]}")
            lines += [f"# {note}" for note in _TOML_NOTES.get(name, ())]
            for f in dataclasses.fields(sec):
                value = getattr(sec, f.name)
                md = f.metadata
                if "unit" in md:
                    what = f"{md['doc']} {md['symbol']}".strip()
                    comment = f"[{md['unit']}] {what}; valid range {range_text(md)}"
                elif isinstance(value, enum.Enum):
                    comment = "one of " + ", ".join(repr(k.value) for k in type(value))
                else:
                    comment = ""
                text = f"{f.name} = {_toml_value(value)}"
                lines.append(f"{text:<36s} # {comment}" if comment else text)
            lines.append("")
        if not self.irregularities.is_empty:
            import tomli_w

            lines.append("# roughness and discrete irregularities (wheelrail.model.irregularities)")
            lines.append(tomli_w.dumps({"irregularities": self.irregularities.to_dict()}))
        return "\n".join(lines).rstrip("\n") + "\n"

    def to_toml(self, path) -> None:
        """Write the model to the TOML file ``path`` that :meth:`from_toml` reads back
        unchanged (the text of :meth:`to_toml_text`, with units and valid ranges as
        comments)."""
        Path(path).write_text(self.to_toml_text(), encoding="utf-8")

    def _repr_html_(self) -> str:
        """The parameters as an HTML table for Jupyter: each field with its symbol, value,
        unit and valid range (:func:`wheelrail.model.html.model_table`)."""
        return model_table(self)

    def attrs(self) -> dict[str, Any]:
        """Flat {section_field: value} dict for NetCDF attributes (numbers and strings only).

        Irregularities, when there are any, appear as ``irregularities_<field>`` JSON texts.
        """
        d = self.to_dict()
        d.pop("irregularities", None)
        out = {f"{s}_{k}": v for s, sec in d.items() for k, v in sec.items()}
        out.update(self.irregularities.attrs())
        return out
