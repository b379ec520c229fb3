"""Model parameters: frozen dataclasses with units, defaults from the paper, validation.

Every physical quantity is in SI units.  Each field carries its unit, its symbol in the
paper and its valid range in the field metadata; ``__post_init__`` checks every field and
raises :class:`~wheelrail.errors.ParameterError` naming the field, the value and the range.

A whole :class:`Model` reads from and writes to TOML (:meth:`Model.from_toml`,
:meth:`Model.to_toml`); unknown keys are errors.  Roughness and discrete irregularities of
rail and wheel form the optional section ``[irregularities]``
(:class:`~wheelrail.irregularities.Irregularities`, empty by default).

The defaults are the paper's (Pieringer, Kropp, Nielsen, section 3.1) together with the open
choices recorded in ``shared/paper/NOTES.md``: steel E = 210 GPa, nu = 0.3, rotary inertia of
the UIC60 rail from I = EI/E and rho = 7850 kg/m3, contact window a' = 25 mm.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import ConfigError, ParameterError
from .flats import Flat, FlatKind, new_flat_length
from .irregularities import Irregularities
from .validation import param, validate

__all__ = [
    "FlatKind",
    "Wheel",
    "Track",
    "Contact",
    "Flat",
    "Run",
    "Model",
    "Irregularities",
    "new_flat_length",
    "run_in_limit",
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
        Wheel mass M_W.
    contact_mass : float, kg
        Contact mass m_W below the wheel stiffness.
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
        Static wheel load P (axle load 24 t: 117.7 kN).
    """

    mass: float = param(592.5, "kg", 0.0, 1e5, "wheel mass", symbol="M_W")
    contact_mass: float = param(3.0, "kg", 0.0, 1e4, "contact mass", symbol="m_W")
    suspension_stiffness: float = param(1.12e6, "N/m", 0.0, 1e10, "primary suspension stiffness", symbol="k_S")
    suspension_damping: float = param(13.2e3, "N s/m", 0.0, 1e8, "primary suspension damping", symbol="c_S", lo_open=False)
    stiffness: float = param(2.4e9, "N/m", 0.0, 1e12, "wheel stiffness", symbol="k_W")
    damping: float = param(155e3, "N s/m", 0.0, 1e9, "wheel damping", symbol="c_W", lo_open=False)
    radius: float = param(0.45, "m", 0.05, 2.0, "wheel radius", symbol="R")
    preload: float = param(117.7e3, "N", 0.0, 1e7, "static wheel load", symbol="P")

    def __post_init__(self):
        validate(self)


@dataclass(frozen=True)
class Track:
    """Discretely supported Rayleigh-Timoshenko rail on pads, sleepers and ballast.

    The rail is undamped; each sleeper (half sleeper, one rail) is a mass on the ballast
    spring-damper, connected to the rail by the pad spring-damper.  Sleepers stand at
    x = j * sleeper_spacing, j = 0 .. n_bays; the rail ends are free.

    Attributes
    ----------
    bending_stiffness : float, N m2
        Rail bending stiffness EI (UIC60: 6.4 MN m2).
    shear_stiffness : float, N
        Rail shear stiffness kGA (250 MN).
    mass_per_length : float, kg/m
        Rail mass per unit length m' (60 kg/m).
    rotary_inertia : float, kg m
        Rail rotary inertia per unit length rho*I (UIC60: 7850 kg/m3 * EI/E = 0.239 kg m).
    pad_stiffness : float, N/m
        Rail pad stiffness k_P.
    pad_damping : float, N s/m
        Rail pad damping c_P.
    sleeper_mass : float, kg
        Half-sleeper mass m_SL.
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

    bending_stiffness: float = param(6.4e6, "N m2", 0.0, 1e10, "rail bending stiffness", symbol="EI")
    shear_stiffness: float = param(250e6, "N", 0.0, 1e13, "rail shear stiffness", symbol="kGA")
    mass_per_length: float = param(60.0, "kg/m", 0.0, 1e4, "rail mass per length", symbol="m'")
    rotary_inertia: float = param(7850.0 * 6.4e6 / 210e9, "kg m", 0.0, 1e3, "rail rotary inertia per length", symbol="rho I", lo_open=False)
    pad_stiffness: float = param(120e6, "N/m", 0.0, 1e12, "rail pad stiffness", symbol="k_P")
    pad_damping: float = param(16e3, "N s/m", 0.0, 1e9, "rail pad damping", symbol="c_P", lo_open=False)
    sleeper_mass: float = param(125.0, "kg", 0.0, 1e5, "half-sleeper mass", symbol="m_SL")
    ballast_stiffness: float = param(140e6, "N/m", 0.0, 1e12, "ballast stiffness", symbol="k_B")
    ballast_damping: float = param(165e3, "N s/m", 0.0, 1e9, "ballast damping", symbol="c_B", lo_open=False)
    sleeper_spacing: float = param(0.65, "m", 0.05, 5.0, "sleeper spacing", symbol="L_S")
    n_bays: int = param(70, "-", 10, 1000, "sleeper bays in the model", lo_open=False, integer=True)
    elements_per_bay: int = param(8, "-", 1, 128, "beam elements per bay", lo_open=False, integer=True)

    def __post_init__(self):
        validate(self)


@dataclass(frozen=True)
class Contact:
    """Winkler bedding between wheel and rail (paper section 3.2, eq. 19).

    Independent springs of stiffness E / (2 (1 - nu^2)) per unit length, spaced
    ``spring_spacing`` apart over the window [-half_window, half_window] around the nominal
    contact point, acting on the wheel profile of the reduced radius R* = R/2.

    Attributes
    ----------
    youngs_modulus : float, Pa
        Young's modulus E of wheel and rail.
    poisson_ratio : float, -
        Poisson's ratio nu of wheel and rail.
    half_window : float, m
        Half-length a' of the contact window; must hold the whole flat while it passes.
    spring_spacing : float, m
        Distance between neighbouring contact springs.
    """

    youngs_modulus: float = param(210e9, "Pa", 1e6, 1e13, "Young's modulus", symbol="E")
    poisson_ratio: float = param(0.3, "-", 0.0, 0.5, "Poisson's ratio", symbol="nu", lo_open=False, hi_open=True)
    half_window: float = param(0.025, "m", 1e-3, 0.2, "contact window half-length", symbol="a'")
    spring_spacing: float = param(1e-4, "m", 1e-6, 5e-3, "contact spring spacing", symbol="dx'")

    def __post_init__(self):
        validate(self)
        n = self.half_window / self.spring_spacing
        if n < 5:
            raise ParameterError(
                f"Contact.spring_spacing = {self.spring_spacing!r} m gives fewer than 5 springs "
                f"per half window (half_window = {self.half_window!r} m); valid range "
                f"(0, {self.half_window / 5:g}] m")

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
    """

    speed: float = param(50.0 / 3.6, "m/s", 0.0, 150.0, "train speed", symbol="v")
    time_step: float = param(2e-5, "s", 0.0, 1e-3, "time step", symbol="dt")
    impact_position: float = param(0.2, "-", 0.0, 1.0, "impact position in a bay", lo_open=False, hi_open=True)
    run_in: float = param(2.0, "m", 0.0, 100.0, "run-in distance")
    run_out: float = param(0.3, "m", 0.0, 100.0, "run-out distance")
    greens_duration: float = param(0.04, "s", 0.01, 2.0, "Green's function length", lo_open=False)
    n_positions: int = param(32, "-", 2, 1024, "excitation positions per bay", lo_open=False, integer=True)

    def __post_init__(self):
        validate(self)


_SECTIONS = {"wheel": Wheel, "track": Track, "contact": Contact, "flat": Flat, "run": Run}
#: optional sections: written to TOML and dicts only when not empty
_OPTIONAL = {"irregularities": Irregularities}
#: the flat's position must be this far [m] out of the run-in's start (see run_in_limit)
_RUN_IN_MARGIN = 0.5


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
    0.5 m after every such hit: run_in <= R min_k (2 pi - theta_k) - 0.5.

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
    return R * min(gaps) - _RUN_IN_MARGIN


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
        out-of-roundness (:mod:`wheelrail.irregularities`); empty by default.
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
                f"(4 per element, {4 * epb}, is recommended)")
        R = self.wheel.radius
        fl = self.flat
        # Flat.depth is in (0, 10 mm] and R >= 50 mm, so every flat fits on the reduced wheel
        if fl.kind is FlatKind.ROUNDED:
            l0 = new_flat_length(fl.depth, R)
            if not fl.length > l0:
                raise ParameterError(
                    f"Flat.length = {fl.length!r} m: a rounded flat must be longer than the new "
                    f"flat of the same depth, l0 = {l0:.6g} m; valid range ({l0:.6g}, {2 * R:g}) m")
            if fl.length >= 2 * R:
                raise ParameterError(
                    f"Flat.length = {fl.length!r} m must be shorter than the wheel diameter "
                    f"{2 * R:g} m; valid range ({l0:.6g}, {2 * R:g}) m")
        for i, ef in enumerate(self.irregularities.extra_flats):
            where = f"Irregularities.extra_flats[{i}]"
            if ef.kind is FlatKind.ROUNDED:
                l0 = new_flat_length(ef.depth, R)
                if not l0 < ef.length < 2 * R:
                    raise ParameterError(
                        f"{where}.length = {ef.length!r} m: a rounded flat must be longer than "
                        f"the new flat of the same depth and shorter than the wheel diameter; "
                        f"valid range ({l0:.6g}, {2 * R:g}) m")
        limit = run_in_limit(fl, R, self.irregularities)
        if fl.kind is not FlatKind.NONE and not self.irregularities.extra_flats:
            circumference = 2 * math.pi * R
            if self.run.run_in > limit:
                raise ParameterError(
                    f"Run.run_in = {self.run.run_in!r} m: the run-in must end before the wheel "
                    f"turns once (circumference {circumference:.4g} m) so that no earlier impact "
                    f"falls into it; valid range (0, {limit:.4g}] m")
        elif self.irregularities.extra_flats:
            if self.run.run_in > limit:
                raise ParameterError(
                    f"Run.run_in = {self.run.run_in!r} m: no flat impact may fall into the run-in; "
                    f"with flats at {[round(a, 4) for a in _flat_angles(fl, self.irregularities)]} "
                    f"rad the last impact before x_impact lies {limit + _RUN_IN_MARGIN:.4g} m "
                    f"before it; valid range (0, {limit:.4g}] m (wheel_radius * min(2 pi - "
                    f"angle) - {_RUN_IN_MARGIN:g} m)")
        if self.contact.half_window >= R / 2:
            raise ParameterError(
                f"Contact.half_window = {self.contact.half_window!r} m must be shorter than the "
                f"reduced radius R* = {R / 2:g} m; valid range [0.001, {R / 2:g}) m")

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
        reads and hashes as before).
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

        ``base_dir``: folder that relative file paths in ``irregularities`` are taken
        relative to (default: the current directory).
        """
        if not isinstance(data, dict):
            raise ConfigError(f"model description must be a table, got {type(data).__name__}")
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
    def from_toml(cls, path) -> "Model":
        """Read a model from a TOML file (sections wheel, track, contact, flat, run and the
        optional irregularities; SI units).  Relative file paths in ``[irregularities]`` are
        taken relative to the TOML file's folder."""
        path = Path(path)
        try:
            with open(path, "rb") as fh:
                data = tomllib.load(fh)
        except FileNotFoundError:
            raise ConfigError(f"config file {str(path)!r} does not exist") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"config file {str(path)!r} is not valid TOML: {exc}") from None
        return cls.from_dict(data, base_dir=path.parent)

    def to_toml(self, path) -> None:
        """Write the model to a TOML file that :meth:`from_toml` reads back unchanged."""
        import tomli_w

        with open(path, "wb") as fh:
            tomli_w.dump(self.to_dict(), fh)

    def attrs(self) -> dict[str, Any]:
        """Flat {section_field: value} dict for NetCDF attributes (numbers and strings only).

        Irregularities, when there are any, appear as ``irregularities_<field>`` JSON texts.
        """
        d = self.to_dict()
        d.pop("irregularities", None)
        out = {f"{s}_{k}": v for s, sec in d.items() for k, v in sec.items()}
        out.update(self.irregularities.attrs())
        return out
