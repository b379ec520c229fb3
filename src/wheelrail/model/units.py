"""The field's units that the command line and the figures speak, as factors to SI.

The library is SI throughout; only the command line (and the labels of figures) use km/h,
mm, kN and tonnes.  A value typed in one of these units times its factor is SI:
``speed_m_s = speed_kmh * KMH``.

Values with units typed by a user (``--set``, ``--vary``, a config file: ``"120 MN/m"``,
``"50 km/h"``) are read by pint (:func:`to_si`), imported only when such a value comes.
"""

import functools
import re

__all__ = ["KMH", "KMH_PER_M_S", "MM", "KN", "MN_PER_M", "TONNE_FORCE", "G", "SLIP_UNITS", "factor", "to_si"]

#: m/s per km/h
KMH = 1 / 3.6
#: km/h per m/s, for speeds shown in km/h: ``speed_kmh = speed_m_s * KMH_PER_M_S`` (exactly
#: 3.6; ``speed_m_s / KMH`` differs from it in the last bit)
KMH_PER_M_S = 3.6
#: m per mm
MM = 1e-3
#: N per kN
KN = 1e3
#: N/m per MN/m
MN_PER_M = 1e6
#: standard gravity [m/s2]
G = 9.80665
#: N of weight per tonne of mass
TONNE_FORCE = 1e3 * G


#: the units a value of each SI unit (the fields' units) is commonly typed in by mistake, for
#: the plausibility check's "did you mean ...?" (:func:`wheelrail.model.validation.slip_message`)
SLIP_UNITS = {
    "m": ("m", "cm", "mm", "um"),
    "m/s": ("m/s", "km/h"),
    "N/m": ("N/m", "kN/m", "MN/m", "GN/m"),
    "N s/m": ("N s/m", "kN s/m", "MN s/m"),
    "N": ("N", "kN", "MN"),
    "kg": ("g", "kg", "t"),
    "kg/m": ("g/m", "kg/m", "t/m"),
    "kg m": ("g m", "kg m", "t m"),
    "N m2": ("N m2", "kN m2", "MN m2"),
    "Pa": ("Pa", "kPa", "MPa", "GPa"),
    "s": ("s", "ms", "us"),
    "rad": ("rad", "mrad"),
}

#: a number followed by an optional unit: "120 MN/m", "0.9mm", "-5e-3 m", "64"
_QUANTITY = re.compile(r"^\s*([+-]?(?:\d[\d_]*\.?[\d_]*|\.\d[\d_]*)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


@functools.lru_cache(maxsize=1)
def _registry():
    """pint's unit registry, made once, when a value with a unit is first read (pint is
    imported only then, so that ``wheelrail --version`` stays fast)."""
    import pint

    return pint.UnitRegistry()


def _pint_unit(text: str) -> str:
    """A unit as the fields write it ("N m2", "um") in pint's syntax ("N m**2")."""
    return re.sub(r"(?<=[A-Za-z])(\d+)", r"**\1", text.strip())


@functools.lru_cache(maxsize=256)
def factor(unit: str) -> float:
    """SI units per ``unit`` (``factor("km/h") = 1/3.6``), read by pint.

    Parameters
    ----------
    unit : str
        A unit as the fields' metadata and the messages write it (``"MN/m"``, ``"N m2"``,
        ``"-"`` or ``""`` for a pure number).
    """
    if unit in ("", "-"):
        return 1.0
    ureg = _registry()
    q = ureg.Quantity(1.0, _pint_unit(unit))
    return float(q.to_base_units().magnitude)


def to_si(text: str, unit: str, where: str) -> float:
    """The value of the text ``"120 MN/m"`` in the SI unit ``unit`` (N/m: 1.2e8).

    The text must carry a unit (a bare number is written as a number, not a text, and is
    SI); its dimension must be that of ``unit``.

    Parameters
    ----------
    text : str
        A number with or without a unit, as a user typed it.
    unit : str
        The field's SI unit (``"-"`` for a pure number).
    where : str
        The field, ``Class.field``, for the message.

    Raises
    ------
    ParameterError
        The text is not a number with a unit pint knows, or its dimension is not ``unit``'s;
        the message names the field, the value and the expected unit.
    """
    from ..errors import ParameterError

    expected = "a pure number" if unit in ("", "-") else f"a value in {unit} or another unit of " \
                                                         f"its dimension, e.g. {_example(unit)}"
    match = _QUANTITY.match(str(text))
    if not match:
        raise ParameterError(f"{where} = {text!r} is not a number with a unit; give {expected}",
                             field=where, reason=f"is not a number with a unit; give {expected}")
    number, unit_text = float(match.group(1)), match.group(2)
    if not unit_text:
        raise ParameterError(f"{where} = {text!r} is a text without a unit; give a number "
                             f"(in {unit if unit not in ('', '-') else 'no unit'}) without "
                             f"quotes or {expected}", field=where,
                             reason="is a text without a unit")
    import pint

    ureg = _registry()
    try:
        q = ureg.Quantity(number, _pint_unit(unit_text))
        target = ureg.Quantity(1.0, _pint_unit(unit)) if unit not in ("", "-") else None
    except (pint.errors.PintError, AttributeError, TypeError, ValueError, SyntaxError):
        raise ParameterError(f"{where} = {text!r}: {unit_text!r} is not a unit; give {expected}",
                             field=where, reason=f"{unit_text!r} is not a unit; give "
                                                 f"{expected}") from None
    try:
        if target is None:
            return float(q.to("dimensionless").magnitude)
        return float(q.to(target.units).magnitude)
    except pint.errors.DimensionalityError:
        raise ParameterError(f"{where} = {text!r} has the wrong dimension: expected {expected}",
                             field=where, reason=f"has the wrong dimension: expected "
                                                 f"{expected}") from None


def _example(unit: str) -> str:
    others = [u for u in SLIP_UNITS.get(unit, ()) if u != unit]
    return f"'1 {others[-1] if others else unit}'"
