"""Options that set single model fields, as SI overrides that remember their option.

:func:`overrides_from_args` reads ``--set`` (:func:`parse_set`) and the options of
:data:`FIELD_OPTIONS` into ``{"section.field": SI value}``.  Each override remembers its option
and the value as typed (:class:`Origin`), so that an error about a field an option set quotes
the option in its units (:func:`restate`: ``--speed 541: outside the valid range (0, 540]
km/h``), and a warning too (:func:`restate_warning`); errors about fields from the file or the
defaults keep the library's words.
"""

from __future__ import annotations

import re
from typing import NamedTuple

from ..errors import ParameterError
from ..model.units import KMH, KN, MM, MN_PER_M, TONNE_FORCE
from .values import option_range, typed_text

__all__ = ["Origin", "FIELD_OPTIONS", "parse_set", "overrides_from_args", "restate",
           "restate_warning"]


class Origin(NamedTuple):
    """Where an override came from: the option and the value as the user typed them.

    Attributes
    ----------
    option : str
        The option, e.g. ``"--speed"`` or ``"--set"``.
    typed : str
        Its value as typed, e.g. ``"541"`` or ``"run.speed=200"``.
    factor : float, units of the field per unit of the option
        SI units per unit of the option (``KMH`` for km/h); 1 for ``--set``.
    unit : str or None
        The option's unit as the messages write it (``"km/h"``, ``""`` for a pure number);
        None: the field's own SI unit (``--set``).
    offset : float, units of the option
        Added after the conversion: the option's value = SI value / factor + offset
        (``--distance``, which is the run-out plus the run-in).
    """
    option: str
    typed: str
    factor: float = 1.0
    unit: str | None = None
    offset: float = 0.0

    def text(self) -> str:
        """The option as typed, e.g. ``--speed 541``."""
        return f"{self.option} {self.typed}"


#: the options that set one model field: (argparse dest, option, dotted key, SI per unit
#: of the option, the option's unit); ``--flat``, ``--distance`` and ``--set`` are read apart
FIELD_OPTIONS = [
    ("speed", "--speed", "run.speed", KMH, "km/h"),
    ("depth", "--depth", "flat.depth", MM, "mm"),
    ("length", "--length", "flat.length", MM, "mm"),
    ("impact_position", "--impact-position", "run.impact_position", 1.0, ""),
    ("dt", "--dt", "run.time_step", 1.0, "s"),
    ("half_window", "--half-window", "contact.half_window", MM, "mm"),
    ("run_in", "--run-in", "run.run_in", 1.0, "m"),
    ("radius", "--radius", "wheel.radius", MM, "mm"),
    ("axle_load", "--axle-load", "wheel.preload", TONNE_FORCE / 2, "t"),
    ("preload", "--preload", "wheel.preload", KN, "kN"),
    ("pad_stiffness", "--pad-stiffness", "track.pad_stiffness", MN_PER_M, "MN/m"),
]


#: the one value of ``--set``: a decimal number (``70e6``, ``-5``, ``1_000``), a number with a
#: unit (``120 MN/m``, ``50 km/h``), a boolean or a plain word (an enum: ``new``,
#: ``time-preserving``); optionally in quotes
_SET_NUMBER = re.compile(r"[+-]?(?:\d[\d_]*\.?[\d_]*|\.\d[\d_]*)(?:[eE][+-]?\d+)?|[+-]?(?:inf|nan)")
_SET_TEXT = re.compile(r"[A-Za-z0-9 ._/*^+\-]+")


def parse_set(text: str):
    """``SECTION.FIELD=VALUE`` of ``--set`` as (key, value): one field, one value.

    VALUE is a decimal number (SI), a number with a unit (``120 MN/m``: the field's metadata
    converts it, :func:`wheelrail.model.units.to_si`), ``true``/``false``, or a plain word for a
    field of choices (``flat.kind=new``), each optionally in quotes.  Anything else, which
    TOML would take (a second line with another key, hex or octal integers, escapes, arrays,
    tables), is refused.

    Parameters
    ----------
    text : str

    Raises
    ------
    ParameterError
        No ``=``, no key, or a value that is not one of those forms.
    """
    key, eq, raw = str(text).partition("=")
    key, raw = key.strip(), raw.strip()
    if not eq or not key:
        raise ParameterError(f"--set {text!r}: give SECTION.FIELD=VALUE in SI units, e.g. "
                             f"--set track.pad_stiffness=60e6")
    form = ("one value: a number (SI), a number with a unit ('120 MN/m'), true/false or a "
            "word for a choice (flat.kind=new)")
    if not re.fullmatch(r"[A-Za-z0-9_.\[\]]+", key):
        raise ParameterError(f"--set {text!r}: {key!r} is not a key SECTION.FIELD; one --set sets "
                             f"one field to {form}")
    quoted = len(raw) >= 2 and raw[0] == raw[-1] and raw[0] in "'\""
    if quoted:                        # a text, as in TOML: a word or a value with its unit
        raw = raw[1:-1].strip()
        if raw and _SET_TEXT.fullmatch(raw) and not re.match(r"[+-]?0[xob]", raw, re.I):
            return key, raw
        raise ParameterError(f"--set {text!r}: one --set sets one field to {form}")
    if raw in ("true", "false"):
        return key, raw == "true"
    if _SET_NUMBER.fullmatch(raw):
        if re.fullmatch(r"[+-]?\d[\d_]*", raw):
            return key, int(raw)
        return key, float(raw)
    if not raw or not _SET_TEXT.fullmatch(raw) or re.match(r"[+-]?0[xob]", raw, re.IGNORECASE):
        raise ParameterError(f"--set {text!r}: one --set sets one field to {form}")
    return key, raw


def overrides_from_args(args):
    """The options of ``args`` that set single fields, as SI overrides and their origins.

    ``--set`` and the options of :data:`FIELD_OPTIONS` (converted to SI), ``--flat`` and
    ``--start``;
    ``--distance`` and the irregularity options need the merged config and are read by
    :func:`wheelrail.cli.build.build_model`.

    Parameters
    ----------
    args : argparse.Namespace

    Returns
    -------
    overrides : dict
        ``{"section.field": SI value}``.
    origins : dict
        ``{"section.field": Origin}``.

    Raises
    ------
    ParameterError
        A malformed ``--set``, or two options that set the same field.
    """
    over, origins = {}, {}

    def put(key, value, origin):
        if key in over:
            raise ParameterError(f"{origins[key].text()} and {origin.text()} both set {key}; "
                                 f"give one")
        over[key], origins[key] = value, origin

    for text in getattr(args, "set", None) or []:
        key, value = parse_set(text)
        put(key, value, Origin("--set", str(text).strip()))
    if getattr(args, "flat", None) is not None:
        put("flat.kind", args.flat, Origin("--flat", args.flat))
    if getattr(args, "start", None) is not None:
        put("run.start", args.start, Origin("--start", args.start))
    if getattr(args, "contact", None) is not None:
        put("contact.model", args.contact, Origin("--contact", args.contact))
    if getattr(args, "mapping", None) is not None:
        put("flat.mapping", args.mapping, Origin("--mapping", args.mapping))
    for dest, option, key, factor, unit in FIELD_OPTIONS:
        value = getattr(args, dest, None)
        if value is not None:
            put(key, float(value) * factor, Origin(option, typed_text(value), factor, unit))
    _vehicle_overrides(args, put)
    return over, origins


def _vehicle_overrides(args, put) -> None:
    """``--vehicle`` (the preset's fields), ``--wheels`` and ``--flat-wheel`` as overrides of
    the vehicle's fields; explicit wheels replace the preset's number of axles."""
    from ..model.vehicle import vehicle_preset

    name, wheels = getattr(args, "vehicle", None), getattr(args, "wheels", None)
    if name is not None:
        for field, value in vehicle_preset(name).items():
            if not (field == "axles" and wheels is not None):
                put(f"vehicle.{field}", value, Origin("--vehicle", name))
    if wheels is not None:
        text = ",".join(getattr(w, "text", repr(w)) for w in wheels)
        put("vehicle.wheels", [float(w) for w in wheels], Origin("--wheels", text, 1.0, "m"))
    if getattr(args, "flat_wheel", None) is not None:
        put("vehicle.flat_wheel", int(args.flat_wheel),
            Origin("--flat-wheel", str(args.flat_wheel)))


def restate(exc, origins):
    """``exc`` in the user's terms when the field it is about was set by an option.

    Parameters
    ----------
    exc : WheelrailError
        An error whose ``field`` names the parameter it is about.
    origins : dict
        ``{"section.field": Origin}`` of the fields that options set.

    Returns
    -------
    WheelrailError
        ``exc`` itself when no option set its field, else one of its type that quotes the
        option as typed and gives the valid range in the option's units.
    """
    from ..model.parameters import field_key

    field = getattr(exc, "field", None)
    if not field:
        return exc
    key = field_key(field) or field
    origin = origins.get(key)
    if origin is None:
        return exc
    valid, reason = getattr(exc, "valid", None), getattr(exc, "reason", None)
    if valid is None:
        body = reason or str(exc)
    else:
        f, off, unit = ((1.0, 0.0, valid[4]) if origin.unit is None
                        else (origin.factor, origin.offset, origin.unit))
        rng = option_range(valid, f, off, unit)
        body = f"{reason}; valid range {rng}" if reason else f"outside the valid range {rng}"
    if origin.option != "--set" and "." in field and field != key:
        body += f" ({field})"
    return type(exc)(f"{origin.text()}: {body}", field=field, reason=reason, valid=valid)


def restate_warning(warning, origins) -> str:
    """The text of a library warning in the user's terms: an
    :class:`~wheelrail.errors.ImplausibleValueWarning` about a field that an option set
    quotes the option as typed and gives the likely slip in the option's units (``--depth
    0.001: Flat.depth = 0.001 mm is far below the usual 0.05-5 mm: did you mean 1 mm?
    (--depth 1)``); any other warning keeps its text.

    Parameters
    ----------
    warning : Warning
    origins : dict or None
        ``{"section.field": Origin}`` of the fields that options set (:func:`wheelrail.cli.build.build_model`).
    """
    from ..errors import ImplausibleValueWarning
    from ..model.parameters import field_key
    from ..model.units import factor
    from ..model.validation import slip_message

    field = getattr(warning, "field", None)
    origin = (origins or {}).get(field_key(field) or "") if field else None
    if not isinstance(warning, ImplausibleValueWarning) or origin is None:
        return str(warning)
    md = warning.metadata
    if origin.unit is None:                       # --set: SI, or a value with its unit
        text, suggested = slip_message(field, warning.value, md)
        if suggested is not None:
            band_unit = md["band"][2]
            text += (f" (--set \"{field_key(field)}={suggested / factor(band_unit):g} "
                     f"{band_unit}\")")
    else:
        number = warning.value / origin.factor + origin.offset
        text, suggested = slip_message(field, warning.value, md,
                                       typed=(number, origin.unit, origin.factor))
        if suggested is not None:
            text += f" ({origin.option} {suggested / origin.factor + origin.offset:g})"
    return f"{origin.text()}: {text}"
