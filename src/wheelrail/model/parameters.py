"""The whole model (:class:`Model`): its sections joined, checked together, read and written.

The sections are frozen dataclasses, one module each: :class:`Wheel`
(:mod:`wheelrail.model.wheel`), :class:`Track` (:mod:`wheelrail.model.track`),
:class:`Contact` (:mod:`wheelrail.model.contact`), :class:`Flat`
(:mod:`wheelrail.model.flats`), :class:`Run` (:mod:`wheelrail.model.run`) and the optional
:class:`Irregularities`; the plain tables of a description (config files, presets, layers)
are :mod:`wheelrail.model.config`.  This module gives them all under one name.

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

import dataclasses
import enum
import inspect
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ConfigError, ParameterError
from .config import (OPTIONAL_SECTIONS, PRESETS, SECTIONS, apply_preset, field_key,
                     field_metadata, merge_layers, read_config)
from .contact import MAX_HALFSPACE_ELEMENTS, Contact, ContactModel
from .flats import Flat, FlatKind, FlatMapping, new_flat_length, rounded_flat_max_length
from .html import model_table
from .irregularities import Irregularities
from .run import Run, Start
from .track import Track
from .validation import range_text
from .vehicle import Frame, Vehicle
from .wheel import Wheel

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
    "Vehicle",
    "Frame",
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
    vehicle : Vehicle
        The wheels on the rail and what is above them (:mod:`wheelrail.model.vehicle`); by
        default the paper's one wheel under a held suspension top.
    """

    wheel: Wheel = field(default_factory=Wheel)
    track: Track = field(default_factory=Track)
    contact: Contact = field(default_factory=Contact)
    flat: Flat = field(default_factory=Flat)
    run: Run = field(default_factory=Run)
    irregularities: Irregularities = field(default_factory=Irregularities)
    vehicle: Vehicle = field(default_factory=Vehicle)

    def __post_init__(self):
        for name, cls in {**SECTIONS, **OPTIONAL_SECTIONS}.items():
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
        self.contact.check_mapping(fl.mapping)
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
        every = {**SECTIONS, **OPTIONAL_SECTIONS}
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
        for name in SECTIONS:
            sec = getattr(self, name)
            d[name] = {f.name: (v.value if isinstance(v, enum.Enum) else v)
                       for f in dataclasses.fields(sec) for v in [getattr(sec, f.name)]}
        if not self.irregularities.is_empty:
            d["irregularities"] = self.irregularities.to_dict()
        if not self.vehicle.is_default:
            d["vehicle"] = self.vehicle.to_dict()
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
        unknown = set(data) - set(SECTIONS) - set(OPTIONAL_SECTIONS)
        if unknown:
            raise ConfigError(f"unknown section(s) {sorted(unknown)}; valid sections: "
                              f"{list(SECTIONS) + list(OPTIONAL_SECTIONS)}")
        kwargs = {}
        if "irregularities" in data:
            kwargs["irregularities"] = Irregularities.from_dict(data["irregularities"], base_dir)
        if "vehicle" in data:
            kwargs["vehicle"] = Vehicle.from_dict(data["vehicle"])
        for name, sec_cls in SECTIONS.items():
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
        for name, sec_cls in SECTIONS.items():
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
        vehicle = {f.name: _plain_attr(attrs[f"vehicle_{f.name}"])
                   for f in dataclasses.fields(Vehicle) if f"vehicle_{f.name}" in attrs}
        if vehicle:
            vehicle["wheels"] = json.loads(str(vehicle.get("wheels", "[]")))
            data["vehicle"] = vehicle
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
        for name, sec_cls in SECTIONS.items():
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
        if not self.vehicle.is_default:
            import tomli_w

            lines.append("# the wheels on the rail and what is above them (wheelrail.model.vehicle)")
            lines.append(tomli_w.dumps({"vehicle": self.vehicle.to_dict()}))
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
        vehicle = d.pop("vehicle", None)
        out = {f"{s}_{k}": v for s, sec in d.items() for k, v in sec.items()}
        if vehicle is not None:      # the offsets as a JSON text (NetCDF has no empty lists)
            out.update({f"vehicle_{k}": (json.dumps(v) if k == "wheels" else v)
                        for k, v in vehicle.items()})
        out.update(self.irregularities.attrs())
        return out
