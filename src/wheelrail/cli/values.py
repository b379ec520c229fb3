"""Values typed on the command line: value lists, the study grid and the limits.

:func:`parse_values` reads value lists (finite, different, at most :data:`MAX_VALUES`),
:func:`parse_positions` a count of impact positions or a list of them,
:func:`split_assignment` the ``SECTION.FIELD=...`` of ``--vary`` and ``--select``;
:func:`grid_from_args` turns the grid options into SI lists, :func:`limits_from_args` the
limits into :class:`wheelrail.plan.resources.Limits`.  :func:`typed_text` and
:func:`option_range` write a value and a valid range in the user's terms.  Heavy modules are
imported inside the functions, so that ``--help`` stays fast.
"""

from __future__ import annotations

import math

from ..errors import ParameterError
from ..model.units import KMH, MM

__all__ = ["MAX_VALUES", "parse_values", "split_assignment", "parse_positions", "grid_from_args",
           "limits_from_args", "typed_text", "option_range"]

#: the most values one list option (``--speeds``, ``--depths``, ``--positions``, ``--vary``)
#: takes: a study of 1000 speeds is already hours of work; a range of more is a typo
MAX_VALUES = 1000


def typed_text(value) -> str:
    """A number as the user typed it (``.text`` of :func:`wheelrail.cli.options.number`), or
    written with ``:g``.

    Parameters
    ----------
    value : float, units of the option
    """
    return getattr(value, "text", None) or f"{value:g}"


def option_range(valid, factor, offset, unit) -> str:
    """A valid range ``(lo, hi, lo_open, hi_open, si_unit)`` in an option's units.

    Parameters
    ----------
    valid : tuple (float, float, bool, bool, str)
        The range in SI, as :class:`~wheelrail.errors.ParameterError` carries it.
    factor : float, units of the field per unit of the option
    offset : float, units of the option
        Added after the conversion (the option's value = SI value / factor + offset).
    unit : str
        The option's unit as the messages write it ("" or "-" for a pure number).
    """
    lo, hi, lo_open, hi_open, _ = valid
    return (f"{'(' if lo_open else '['}{lo / factor + offset:g}, {hi / factor + offset:g}"
            f"{')' if hi_open else ']'}{'' if unit in ('', '-') else ' ' + unit}")


def limits_from_args(args, study: bool = False):
    """The :class:`wheelrail.plan.resources.Limits` of ``--max-memory`` and ``--max-time``; None
    when neither is given (the library's defaults).

    Parameters
    ----------
    args : argparse.Namespace
    study : bool
        The limits are those of each run and of the whole study (``study_memory``,
        ``study_seconds``) alike.

    Raises
    ------
    ParameterError
        A limit that is not a positive finite number, or more memory than this machine has.
    """
    from ..plan.resources import Limits, physical_memory

    memory, seconds = getattr(args, "max_memory", None), getattr(args, "max_time", None)
    if memory is None and seconds is None:
        return None
    kwargs = {}
    if memory is not None:
        physical = physical_memory() / 2 ** 30
        if not (math.isfinite(memory) and 0 < memory <= physical):
            raise ParameterError(f"--max-memory {typed_text(memory)}: outside the valid range "
                                 f"(0, {physical:.4g}] GiB (this machine's memory)")
        kwargs["memory"] = float(memory) * 2 ** 30
    if seconds is not None:
        if not (math.isfinite(seconds) and seconds > 0):
            raise ParameterError(f"--max-time {typed_text(seconds)}: outside the valid range "
                                 f"(0, inf) s")
        kwargs["seconds"] = float(seconds)
    if study:
        kwargs.update({f"study_{k}": v for k, v in kwargs.items()})
    return Limits(**kwargs)




def split_assignment(text, option: str, form: str, example: str, given, twice: str):
    """``SECTION.FIELD`` and the text after ``=`` of one ``option`` as typed (``--vary``,
    ``--select``): the key must be there and not be among ``given`` yet.

    Parameters
    ----------
    text : str
        The option's value as typed.
    option : str
        The option, e.g. ``--vary``.
    form, example : str
        What the option takes (``SECTION.FIELD=VALUES``) and an example of it, for the error.
    given : container of str
        The keys given so far.
    twice : str
        What the error says after "given twice; ".

    Raises
    ------
    ParameterError
        No ``=`` or no key, or a key given twice.
    """
    key, eq, value = str(text).partition("=")
    key = key.strip()
    if not eq or not key:
        raise ParameterError(f"{option} {text!r}: give {form}, e.g. {option} {example}")
    if key in given:
        raise ParameterError(f"{option} {key}: given twice; {twice}")
    return key, value


def parse_values(text, what) -> list:
    """Numbers [field units] from ``START:STOP:STEP`` (inclusive) or a comma list.

    Parameters
    ----------
    text : str
    what : str
        The option's name, for the error message.

    Raises
    ------
    ParameterError
        Not a range with STEP > 0 and STOP >= START, nor a list of numbers; a number that is
        not finite; more than :data:`MAX_VALUES` values; a value given twice.
    """
    text = str(text).strip()
    form = (f"give START:STOP:STEP (STEP > 0, STOP included) or a comma list of at most "
            f"{MAX_VALUES} different finite numbers")
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            if len(parts) != 3:
                raise ValueError
        else:
            parts = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ParameterError(f"{what} {text!r}: {form}") from None
    bad = [x for x in parts if not math.isfinite(x)]
    if bad:
        raise ParameterError(f"{what} {text!r}: {bad[0]:g} is not a finite number; {form}")
    if ":" in text:
        start, stop, step = parts
        if not (step > 0 and stop >= start):
            raise ParameterError(f"{what} {text!r}: {form}")
        n = (stop - start) / step + 1e-9
        if not n < MAX_VALUES:
            raise ParameterError(f"{what} {text!r}: {math.floor(n) + 1:.4g} values, more than "
                                 f"the {MAX_VALUES} one option takes; give a larger STEP")
        values = [round(start + i * step, 10) for i in range(int(n) + 1)]
    else:
        values = parts
    if not values:
        raise ParameterError(f"{what} {text!r}: {form}")
    if len(values) > MAX_VALUES:
        raise ParameterError(f"{what} {text!r}: {len(values)} values, more than the "
                             f"{MAX_VALUES} one option takes")
    if len(set(values)) != len(values):
        twice = next(v for v in values if values.count(v) > 1)
        raise ParameterError(f"{what} {text!r}: {twice:g} is given twice; give each value once")
    return values


def parse_positions(text):
    """An impact-position count N (int) or a list of fractions of a bay (``--positions``).

    Parameters
    ----------
    text : str
        The option's value as typed: ``N`` (1 .. :data:`MAX_VALUES`) or a value list
        (:func:`parse_values`).
    """
    text = str(text).strip()
    if text.isdigit():
        n = int(text)
        if not 1 <= n <= MAX_VALUES:
            raise ParameterError(f"--positions {text}: the number of impact positions is outside "
                                 f"the valid range [1, {MAX_VALUES}]")
        return n
    return parse_values(text, "--positions")


def grid_from_args(args) -> dict:
    """The study grid of :func:`add_study_options` in SI, only the options given.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options (speeds in km/h and depths in mm are converted to SI here).

    Returns
    -------
    dict
        ``speeds`` [m/s] (list), ``positions`` (int or list of fractions of a bay), ``depths``
        [m] (list); a key is missing where its option is None.
    """
    from ..model.flats import Flat
    from ..model.parameters import Run

    grid = {}
    if args.speeds is not None:
        speeds = parse_values(args.speeds, "--speeds")
        _check_values(speeds, "--speeds", args.speeds, lambda v: Run(speed=v * KMH), KMH, "km/h")
        grid["speeds"] = [v * KMH for v in speeds]
    if args.positions is not None:
        positions = parse_positions(args.positions)
        if not isinstance(positions, int):
            _check_values(positions, "--positions", args.positions,
                          lambda p: Run(impact_position=p), 1.0, "")
        grid["positions"] = positions
    if args.depths is not None:
        depths = parse_values(args.depths, "--depths")
        _check_values(depths, "--depths", args.depths, lambda d: Flat(kind="new", depth=d * MM),
                      MM, "mm")
        grid["depths"] = [d * MM for d in depths]
    return grid


def _check_values(values, option, typed, build, factor, unit) -> None:
    """Each value of a list option against its field's own range (``build(value)`` builds
    the field's section), an error in the option's units."""
    for v in values:
        try:
            build(v)
        except ParameterError as exc:
            if getattr(exc, "valid", None) is None:
                raise
            rng = option_range(exc.valid, factor, 0.0, unit)
            raise ParameterError(f"{option} {str(typed).strip()!r}: {v:g} is outside the valid "
                                 f"range {rng} ({exc.field})", field=exc.field,
                                 valid=exc.valid) from None
