"""The validation framework of the parameter dataclasses (a leaf: it imports only errors and
units).

Every physical field of a parameter dataclass is declared with :func:`param`, which stores
its unit, symbol, valid range, plausibility band and description in the field's metadata;
``__post_init__`` calls :func:`validate`, which converts a value given with a unit (the text
``"120 MN/m"``, :func:`wheelrail.model.units.to_si`) to the field's SI unit, checks each field
against its range and raises :class:`~wheelrail.errors.ParameterError` naming the field, the
value and the range.  The plausibility band is far narrower than the valid range: a value
outside it is valid but most likely a unit slip (:func:`implausible`, :func:`slip_message`:
"did you mean 120 MN/m?"); a run warns of it (:func:`wheelrail.plan.checks.check_plausible`).
Discrete choices are Enums, coerced by :func:`coerce_enum`.  :func:`fields_dict` and
:func:`from_table` convert such dataclasses to and from the plain tables of TOML.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import numbers
from dataclasses import field
from typing import Any

from ..errors import ConfigError, ParameterError
from .units import SLIP_UNITS, factor, to_si

__all__ = ["param", "validate", "range_text", "valid_range", "coerce_enum", "plain", "fields_dict",
           "from_table", "implausible", "slip_message", "band_text"]

_INF = math.inf


def param(default, unit, lo, hi, doc, *, symbol="", lo_open=True, hi_open=False, integer=False,
          band=None):
    """A dataclass field with its unit [SI], symbol, valid range, plausibility band and
    description.

    Parameters
    ----------
    default : float or int
        Default value, in ``unit``.
    unit : str
        SI unit ("-" for dimensionless).
    lo, hi : float
        Ends of the valid range, in ``unit``.
    doc : str
        One-line description.
    symbol : str
        Symbol in the paper.
    lo_open, hi_open : bool
        Whether each end is excluded.
    integer : bool
        The field takes whole numbers.
    band : tuple (lo, hi, unit), optional
        The plausibility band: ``lo`` and ``hi`` in SI ``unit`` of the field, ``unit`` the
        unit a person states such values in (``(10e6, 2000e6, "MN/m")``).  A value outside
        it (zero excepted where zero is valid: no damping, a flat tread) is valid but most
        likely a unit slip, and a run warns (:func:`implausible`).
    """
    return field(default=default, metadata=dict(
        unit=unit, symbol=symbol, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open,
        integer=integer, doc=doc, band=band))


def range_text(md) -> str:
    """The valid range of a field's metadata as text, e.g. ``(0, 150] m/s``.

    Parameters
    ----------
    md : mapping
        The metadata of a :func:`param` field (``dataclasses.Field.metadata``).
    """
    lo = "(" if md["lo_open"] else "["
    hi = ")" if md["hi_open"] or md["hi"] == _INF else "]"
    unit = f" {md['unit']}" if md["unit"] not in ("", "-") else ""
    return f"{lo}{md['lo']:g}, {md['hi']:g}{hi}{unit}"


def valid_range(md) -> tuple:
    """The valid range of a field's metadata as ``(lo, hi, lo_open, hi_open, unit)`` (SI).

    The form of :attr:`wheelrail.errors.WheelrailError.valid`, which lets a caller restate
    the range in other units.

    Parameters
    ----------
    md : mapping
        The metadata of a :func:`param` field (``dataclasses.Field.metadata``).
    """
    return (md["lo"], md["hi"], md["lo_open"], md["hi_open"] or md["hi"] == _INF, md["unit"])


def validate(obj) -> None:
    """Check every :func:`param` field of the dataclass ``obj`` against its range.

    Integer fields take Python or numpy integers, the others any real number (numpy scalars
    included; stored as float).  A text is a value with a unit (``"50 km/h"``), converted to
    the field's SI unit (:func:`wheelrail.model.units.to_si`; a bare number in a text is SI).
    Raises ParameterError naming the field, the value and the valid range (or the expected
    unit).
    """
    cls = type(obj).__name__
    for f in dataclasses.fields(obj):
        md = f.metadata
        if "lo" not in md:
            continue
        value = getattr(obj, f.name)
        where = f"{cls}.{f.name}"
        if isinstance(value, str):
            typed = value
            try:
                value = to_si(value, md["unit"], where)
            except ParameterError as exc:
                raise ParameterError(f"{exc}; valid range {range_text(md)}", field=where,
                                     reason=exc.reason, valid=valid_range(md)) from None
            if md["integer"] and float(value).is_integer():
                value = int(value)
            elif md["integer"]:
                raise ParameterError(
                    f"{where} = {typed!r} must be an integer in the valid range {range_text(md)}",
                    field=where, reason="must be an integer", valid=valid_range(md))
        if md["integer"]:
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                raise ParameterError(
                    f"{where} = {value!r} must be an integer in the valid range {range_text(md)}",
                    field=where, reason="must be an integer", valid=valid_range(md))
        elif isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise ParameterError(
                f"{where} = {value!r} must be a number in the valid range {range_text(md)}",
                field=where, reason="must be a number", valid=valid_range(md))
        v = float(value)
        ok = math.isfinite(v) or (v == _INF and md["hi"] == _INF and not md["hi_open"])
        if ok:
            ok = (v > md["lo"] if md["lo_open"] else v >= md["lo"])
            ok = ok and (v < md["hi"] if md["hi_open"] else v <= md["hi"])
        if not ok:
            raise ParameterError(f"{where} = {value!r} is outside the valid range {range_text(md)}",
                                 field=where, valid=valid_range(md))
        object.__setattr__(obj, f.name, int(value) if md["integer"] else v)


def band_text(md) -> str:
    """The plausibility band of a field's metadata in its stated unit, e.g. ``10-2000 MN/m``.

    Parameters
    ----------
    md : mapping
        The metadata of a :func:`param` field with a ``band``.
    """
    lo, hi, unit = md["band"]
    f = factor(unit)
    return f"{lo / f:g}-{hi / f:g} {unit}" if lo > 0 else f"up to {hi / f:g} {unit}"


def implausible(obj, prefix=None) -> list:
    """The fields of the dataclass ``obj`` whose values lie outside their plausibility band.

    A value of zero where zero is valid (no damping, no rotary inertia, a flat tread) is a
    choice, not a slip, and passes.

    Parameters
    ----------
    obj : dataclass instance
    prefix : str, optional
        How the messages name ``obj`` (default its class name, ``Track``).

    Returns
    -------
    list of (where, value, metadata)
        ``where`` is ``Class.field``, ``value`` the SI value.
    """
    out = []
    name = prefix or type(obj).__name__
    for f in dataclasses.fields(obj):
        band = f.metadata.get("band")
        if band is None:
            continue
        value = getattr(obj, f.name)
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            continue
        v = float(value)
        if v == 0.0 or not math.isfinite(v):
            continue
        if not band[0] <= abs(v) <= band[1]:
            out.append((f"{name}.{f.name}", v, f.metadata))
    return out


def slip_message(where: str, value: float, md, typed=None):
    """The warning about a value outside its field's plausibility band, with the likely slip.

    The slip is the unit among those such values are commonly mistyped in
    (:data:`wheelrail.model.units.SLIP_UNITS`) that brings the number as typed into the band, the
    nearest to the unit it was read in: ``Track.pad_stiffness = 120 N/m is far below the
    usual 10-2000 MN/m: did you mean 120 MN/m?``.

    Parameters
    ----------
    where : str
        The field, ``Class.field``.
    value : number
        The value in the field's SI unit.
    md : mapping
        The field's metadata (with a ``band``).
    typed : tuple (number, unit, factor), optional
        The number as typed, the unit it was read in and SI units per that unit (a command
        line option's, e.g. ``(0.001, "mm", 1e-3)``); default the SI value itself.

    Returns
    -------
    message : str
    suggestion : float or None
        The value [SI] the slip suggests, None when no unit brings it into the band.
    """
    lo, hi, unit = md["band"]
    number, typed_unit, typed_factor = typed or (value, md["unit"], 1.0)
    f_band = factor(unit)
    side = "below" if abs(value) < lo else "above"
    shown = f"{number:g}" + ("" if typed_unit in ("", "-") else f" {typed_unit}")
    message = f"{where} = {shown} is far {side} the usual {band_text(md)}"
    best = None
    for candidate in md.get("slips") or SLIP_UNITS.get(md["unit"], ()):
        si = number * factor(candidate)
        if not lo <= abs(si) <= hi:
            continue
        distance = abs(math.log(factor(candidate) / typed_factor))
        if distance > 1e-9 and (best is None or distance < best[0]):
            best = (distance, si)
    if best is None:
        return message + f" ({md['doc']}): check its unit", None
    return message + f": did you mean {best[1] / f_band:g} {unit}?", best[1]


def coerce_enum(obj, name: str, cls) -> None:
    """Replace the field ``name`` of the frozen dataclass ``obj`` by the member of the Enum
    ``cls`` it names; ParameterError listing the valid values if it names none."""
    value = getattr(obj, name)
    try:
        object.__setattr__(obj, name, cls(value))
    except ValueError:
        raise ParameterError(
            f"{type(obj).__name__}.{name} = {value!r} is not one of {[k.value for k in cls]}",
            field=f"{type(obj).__name__}.{name}",
            reason=f"not one of {[k.value for k in cls]}") from None


def plain(value):
    """Enums as their values, tuples as lists (for TOML and JSON)."""
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, tuple):
        return [plain(v) for v in value]
    return value


def fields_dict(obj) -> dict[str, Any]:
    """The init fields of the dataclass ``obj`` as a plain dict (for TOML and JSON).

    Parameters
    ----------
    obj : dataclass instance

    Returns
    -------
    dict
        ``{field name: value}`` of the fields that ``__init__`` takes, values made plain by
        :func:`plain` (Enums as their values, tuples as lists).
    """
    return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj) if f.init}


def from_table(cls, data, where: str, skip=("type",)):
    """Build the dataclass ``cls`` from a plain table (a TOML table), checking its keys.

    Parameters
    ----------
    cls : dataclass type
        The class to build; its init fields are the valid keys.
    data : dict
        The table.
    where : str
        Where the table stands, for the error messages (e.g. ``[irregularities.x] #1``).
    skip : iterable of str
        Keys accepted but not passed to ``cls`` (by default the ``type`` key of a source).

    Returns
    -------
    cls instance

    Raises
    ------
    ConfigError
        ``data`` is not a table or holds an unknown key.
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{where} must be a table, got {data!r}")
    valid = {f.name for f in dataclasses.fields(cls) if f.init}
    bad = set(data) - valid - set(skip)
    if bad:
        raise ConfigError(f"unknown key(s) {sorted(bad)} in {where}; valid keys: {sorted(valid)}")
    return cls(**{k: v for k, v in data.items() if k not in skip})
