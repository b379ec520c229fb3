"""The grid of a parameter study and its key.

A study's runs are indexed (flat, depth, speed, position): flat types, flat depths d [m],
train speeds v [m/s] and impact positions [-] (fractions of a sleeper bay from a sleeper, in
[0, 1)).  :func:`make_grid` resolves the arguments of :func:`wheelrail.studies.sweep` into a
:class:`StudyGrid`, including the true flat length l [m] of every (flat, depth).
:meth:`StudyGrid.key` hashes the grid, the model parameters the grid does not set and the
wheelrail version and schemas: the name of a study's sidecar and the ``study_key`` of its
result.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass

import numpy as np

from .._version import __version__
from ..errors import ParameterError
from ..greens import SCHEMA as GREENS_SCHEMA
from ..parameters import FlatKind, Model, new_flat_length

__all__ = ["StudyGrid", "make_grid", "STUDY_SCHEMA"]

#: bump when the meaning of a study's numbers changes, so that old sidecars are not used
STUDY_SCHEMA = 1

#: model fields that the grid sets for every run (left out of the study's key and attrs)
_SWEPT = {("run", "speed"), ("run", "impact_position"), ("flat", "kind"), ("flat", "depth"),
          ("flat", "length")}


@dataclass(frozen=True)
class StudyGrid:
    """The grid of a parameter study; runs are indexed (flat, depth, speed, position).

    Attributes
    ----------
    flats : tuple of FlatKind
        Flat types.
    depths : tuple of float, m
        Flat depths d.
    lengths : tuple of tuple of float, m, shape (n_flats, n_depths)
        True flat length of each (flat, depth): the rounded flat's length l, the new flat's
        l0 (which follows from its depth), NaN for a round wheel.
    speeds : tuple of float, m/s
        Train speeds v.
    positions : tuple of float, -
        Impact positions, fractions of a sleeper bay from a sleeper, in [0, 1).
    length_ratio : float or None, -
        l / l0 of the rounded flats when the lengths were set by a ratio.
    """

    flats: tuple
    depths: tuple
    lengths: tuple
    speeds: tuple
    positions: tuple
    length_ratio: float | None = None

    def __post_init__(self):
        for name in ("flats", "depths", "speeds", "positions"):
            values = getattr(self, name)
            if len(values) == 0:
                raise ParameterError(f"StudyGrid.{name} is empty; give at least one value")
            if len(set(values)) != len(values):
                raise ParameterError(f"StudyGrid.{name} = {values!r} has repeated values")
        for v in self.speeds:
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(f"StudyGrid.speeds: {v!r} m/s is outside the valid range (0, inf) m/s")
        for p in self.positions:
            if not (math.isfinite(p) and 0.0 <= p < 1.0):
                raise ParameterError(
                    f"StudyGrid.positions: {p!r} is outside the valid range [0, 1) (fraction of a bay)")
        for d in self.depths:
            if not (math.isfinite(d) and d > 0):
                raise ParameterError(f"StudyGrid.depths: {d!r} m is outside the valid range (0, inf) m")
        if len(self.lengths) != len(self.flats) or any(len(r) != len(self.depths) for r in self.lengths):
            raise ParameterError("StudyGrid.lengths must have the shape (n_flats, n_depths)")

    @property
    def shape(self) -> tuple[int, int, int, int]:
        """(n_flats, n_depths, n_speeds, n_positions)."""
        return (len(self.flats), len(self.depths), len(self.speeds), len(self.positions))

    @property
    def n_runs(self) -> int:
        """Number of runs [-]."""
        return int(np.prod(self.shape))

    def indices(self):
        """All run indices (flat, depth, speed, position) in C order."""
        return [tuple(int(i) for i in idx) for idx in np.ndindex(*self.shape)]

    def overrides(self, idx) -> dict:
        """Keyword arguments of :meth:`Model.replace` for the run ``idx``."""
        a, b, c, d = idx
        kind = self.flats[a]
        over = dict(kind=kind.value, depth=self.depths[b], speed=self.speeds[c],
                    impact_position=self.positions[d])
        if kind is FlatKind.ROUNDED:
            over["length"] = self.lengths[a][b]
        return over

    def key(self, model: Model) -> str:
        """Hash [hex] of the grid, of every model parameter that the grid does not set and of
        the wheelrail version and schemas (a sidecar of another version is not used)."""
        base = {s: {k: v for k, v in sec.items() if (s, k) not in _SWEPT}
                for s, sec in model.to_dict().items()}
        payload = dict(
            study_schema=STUDY_SCHEMA, greens_schema=GREENS_SCHEMA, version=__version__,
            model=base,
            irregularities=model.irregularities.digest(),
            flats=[f.value for f in self.flats], depths=list(self.depths),
            lengths=[[None if math.isnan(x) else x for x in row] for row in self.lengths],
            speeds=list(self.speeds), positions=list(self.positions))
        text = json.dumps(payload, sort_keys=True, allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()


def _floats(values, name) -> tuple:
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.ndim != 1:
        raise ParameterError(f"{name} must be a number or a 1-D sequence of numbers")
    return tuple(float(v) for v in arr)


def make_grid(model: Model, *, speeds, positions, flats=("rounded",), depths=None, length=None,
              length_ratio=None) -> StudyGrid:
    """Resolve the arguments of :func:`sweep` into a :class:`StudyGrid`.

    Parameters
    ----------
    model : Model
        Base model; its flat depth and length are the defaults.
    speeds : float or sequence of float, m/s
    positions : int or sequence of float, -
        Impact positions as fractions of a bay, or their number n (i / n, i = 0 .. n - 1).
    flats : str, FlatKind or sequence of them
    depths : float or sequence of float, m, optional
        Default: the model's flat depth.
    length : float, m, optional
        True length of the rounded flats.
    length_ratio : float, -, optional
        Rounded length as a multiple of the new flat's length of the same depth,
        l = R l0(d) with :func:`wheelrail.new_flat_length` (paper Fig. 9: 1.76).
        Default (neither ``length`` nor ``length_ratio``): the model's flat length.
    """
    if length is not None and length_ratio is not None:
        raise ParameterError("give either length or length_ratio, not both")
    if isinstance(positions, (int, np.integer)) and not isinstance(positions, bool):
        if positions < 1:
            raise ParameterError(f"positions = {positions!r}: the number of impact positions must be >= 1")
        pos = tuple(i / int(positions) for i in range(int(positions)))
    else:
        pos = _floats(positions, "positions")
    if isinstance(flats, (str, FlatKind)):
        flats = (flats,)
    kinds = []
    for f in flats:
        try:
            kinds.append(FlatKind(f))
        except ValueError:
            raise ParameterError(f"flat type {f!r} is not one of {[k.value for k in FlatKind]}") from None
    dep = (model.flat.depth,) if depths is None else _floats(depths, "depths")
    R = model.wheel.radius
    if length_ratio is not None:
        length_ratio = float(length_ratio)
        if not (math.isfinite(length_ratio) and length_ratio > 1.0):
            raise ParameterError(
                f"length_ratio = {length_ratio!r} is outside the valid range (1, inf): a rounded "
                f"flat is longer than the new flat of the same depth")
    if length is not None:
        length = float(length)
    lengths = []
    for kind in kinds:
        row = []
        for d in dep:
            if kind is FlatKind.NONE:
                row.append(math.nan)
                continue
            if not (0 < d < R):
                raise ParameterError(f"depth {d!r} m is outside the valid range (0, {R:g}) m")
            l0 = new_flat_length(d, R)
            if kind is FlatKind.NEW:
                row.append(l0)
            elif length_ratio is not None:
                row.append(length_ratio * l0)
            elif length is not None:
                row.append(length)
            else:
                row.append(model.flat.length)
        lengths.append(tuple(row))
    return StudyGrid(tuple(kinds), dep, tuple(lengths), _floats(speeds, "speeds"), pos,
                     length_ratio)
