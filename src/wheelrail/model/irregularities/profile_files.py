"""Measured profiles from CSV files (rail and wheel roughness, out-of-roundness).

:func:`read_profile_csv` reads the two-column files that
:class:`~wheelrail.model.irregularities.FileRoughness` and
:class:`~wheelrail.model.irregularities.OutOfRoundness` take, and checks them, naming the file
and the line of any fault.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...errors import ConfigError

__all__ = ["read_profile_csv", "MAX_PROFILE_VALUE", "MAX_PROFILE_FILE_BYTES"]

#: largest profile file [bytes] read (64 MiB, about 2 million samples of two numbers): a file
#: is read whole and parsed line by line (about 30 times its size in memory), so a larger one
#: is refused before it is read, and a device or pipe without an end (``/dev/zero``) is read
#: only up to this bound
MAX_PROFILE_FILE_BYTES = 64 * 2 ** 20

#: largest magnitude [m] of a value in a profile file: a roughness, or a radius deviation, of
#: 5 cm is far beyond any real rail or wheel (the bounds of the other sources: a sine's
#: amplitude up to 1 cm, a rail defect's height and a joint's dip up to 5 cm)
MAX_PROFILE_VALUE = 0.05


def read_profile_csv(path, columns=("position [m]", "roughness [m]"), scale=1.0, unit="m"):
    """Read a measured profile: two comma-separated columns of numbers.

    Format: UTF-8 text, one sample per line, ``position,value`` in SI units (for rail and
    wheel roughness: position [m], roughness [m]; for
    :class:`~wheelrail.model.irregularities.OutOfRoundness`: angle [rad], radius deviation [m]).
    Blank lines and lines starting with ``#`` are ignored; the first other line may be a
    header of non-numeric names (``position_m,roughness_m``), which is skipped.  Positions
    must be finite and strictly increasing; values finite and at most MAX_PROFILE_VALUE
    (5 cm) in magnitude; at least two samples.

    Parameters
    ----------
    path : str or Path
    columns : pair of str
        Names of the two columns for the error messages.
    scale : float, -
        The values are in ``unit`` and multiplied by ``scale`` (m per ``unit``) as read (a
        roughness file in mm: 1e-3).
    unit : str
        The unit of the values, for the messages.

    Returns
    -------
    positions, values : ndarray, shape (n,)

    Raises
    ------
    ConfigError
        The file cannot be read or is malformed; the message names the file and the line.
    """
    path = Path(path)
    too_big = (f"profile file {str(path)!r} is larger than {MAX_PROFILE_FILE_BYTES // 2 ** 20} "
               f"MiB (MAX_PROFILE_FILE_BYTES); resample it to fewer points (the roughness "
               f"table is at most 32 points per shortest wavelength)")
    try:
        if path.stat().st_size > MAX_PROFILE_FILE_BYTES:
            raise ConfigError(too_big)
        with open(path, "rb") as fh:
            data = fh.read(MAX_PROFILE_FILE_BYTES + 1)      # bounded: /dev/zero ends here
        if len(data) > MAX_PROFILE_FILE_BYTES:
            raise ConfigError(too_big)
        text = data.decode("utf-8")
    except FileNotFoundError:
        raise ConfigError(f"profile file {str(path)!r} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"profile file {str(path)!r} cannot be read: {exc}") from None
    pos, val = [], []
    seen_data_or_header = False
    expect = f"two comma-separated numbers ({columns[0]}, {columns[1]})"
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        parts = [p.strip() for p in line.split(",")]
        where = f"profile file {str(path)!r}, line {lineno}"
        numbers = []
        for p in parts:
            try:
                numbers.append(float(p))
            except ValueError:
                numbers.append(None)
        if not seen_data_or_header and all(n is None for n in numbers):
            seen_data_or_header = True      # a header line of names
            continue
        seen_data_or_header = True
        if len(parts) != 2 or any(n is None for n in numbers):
            raise ConfigError(f"{where}: expected {expect}, got {raw.strip()!r}")
        x, y = numbers
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ConfigError(f"{where}: values must be finite, got {raw.strip()!r}")
        if abs(y * scale) > MAX_PROFILE_VALUE:
            raise ConfigError(
                f"{where}: {columns[1]} = {y!r} is outside the valid range "
                f"[-{MAX_PROFILE_VALUE / scale:g}, {MAX_PROFILE_VALUE / scale:g}] {unit} (values "
                f"are in {'metres' if unit == 'm' else unit})")
        y = y * scale
        if pos and not x > pos[-1]:
            raise ConfigError(
                f"{where}: {columns[0]} must increase strictly, got {x!r} after {pos[-1]!r}")
        pos.append(x)
        val.append(y)
    if len(pos) < 2:
        raise ConfigError(f"profile file {str(path)!r} holds {len(pos)} sample(s); at least 2 "
                          f"lines of {expect} are needed")
    return np.array(pos), np.array(val)
