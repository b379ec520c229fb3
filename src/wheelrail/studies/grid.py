"""The grid of a parameter study and its key.

A study's runs are indexed (flat, depth, speed, position, *vary): flat types, flat depths d
[m], train speeds v [m/s], impact positions [-] (fractions of a sleeper bay from a sleeper,
in [0, 1)) and, for every varied model field (``vary={"track.pad_stiffness": [...]}``), its
values [SI].  :func:`make_grid` resolves the arguments of :func:`wheelrail.studies.sweep`
into a :class:`StudyGrid`, including the true flat length l [m] of every (flat, depth) (and
of every varied wheel radius), and checks every varied key and value; a grid of more than
:data:`MAX_RUNS` runs is refused before any of its values is converted.  A round wheel's
runs do not depend on the flat depth: :meth:`StudyGrid.computed_indices` lists only the runs
that are simulated (a round wheel at the first depth), :meth:`StudyGrid.source` the run whose
numbers every grid point takes.
:meth:`StudyGrid.key` hashes the grid, the model parameters the grid does not set and the
wheelrail version and schemas: the name of a study's sidecar and the ``study_key`` of its
result.  :func:`apply_overrides` builds the model of one run from the base model and
:meth:`StudyGrid.overrides`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .._version import __version__
from ..errors import ParameterError
from ..track.greens import SCHEMA as GREENS_SCHEMA
from ..model.parameters import Contact, Flat, FlatKind, Model, Run, Track, Wheel, new_flat_length
from ..model.vehicle import Vehicle
from ..plan.track_loads import track_load_spec
from ..results.dataset import group_coords
from ..track.loads import TrackLoads

__all__ = ["StudyGrid", "make_grid", "vary_keys", "vary_metadata", "apply_overrides",
           "STUDY_SCHEMA", "GRID_DIMS", "MAX_RUNS", "SWEPT_FIELDS", "study_wheel_coords"]

#: bump when the meaning of a study's numbers or of its sidecar records changes, so that old
#: sidecars are not used (2: records index (flat, depth, speed, position, *vary); 3: header
#: and records carry checksums, a round wheel is run at the first depth only; 4: a study
#: with track loads records their maxima too, 8 numbers a record)
STUDY_SCHEMA = 4

#: most runs [-] of one study: its bookkeeping alone takes about 0.6 kB a run in this process
#: (indices, the runs' values, the result arrays), and even the coarsest run takes
#: milliseconds; split a larger study into several
MAX_RUNS = 10_000_000

#: model fields that the grid sets for every run (left out of the study's key and attrs)
SWEPT_FIELDS = {("run", "speed"), ("run", "impact_position"), ("flat", "kind"),
                ("flat", "depth"), ("flat", "length")}

#: the argument of :func:`sweep` (and option of ``wheelrail sweep``) that sets each swept field
_SWEPT_ARGUMENT = {
    ("run", "speed"): "speeds= (--speeds)",
    ("run", "impact_position"): "positions= (--positions)",
    ("flat", "kind"): "flats= (--flat)",
    ("flat", "depth"): "depths= (--depths)",
    ("flat", "length"): "length= or length_ratio= (--length, --length-ratio)",
}

#: the model sections whose fields a study can vary, in the order of :meth:`Model.to_dict`
_VARY_SECTIONS = {"wheel": Wheel, "track": Track, "contact": Contact, "flat": Flat, "run": Run,
                  "vehicle": Vehicle}

#: the grid dimensions, in front of the varied ones
GRID_DIMS = ("flat", "depth", "speed", "position")


def _vary_fields() -> dict:
    """{"section.field": dataclasses.Field} of every field a study can vary."""
    out = {}
    for s, cls in _VARY_SECTIONS.items():
        for f in dataclasses.fields(cls):
            if "unit" in f.metadata and (s, f.name) not in SWEPT_FIELDS:
                out[f"{s}.{f.name}"] = f
    return out


def vary_keys() -> list[str]:
    """The keys ``SECTION.FIELD`` that ``vary`` of :func:`sweep` accepts (in model order).

    Every numerical field of the sections wheel, track, contact, flat, run and vehicle,
    except those the grid sets itself (run.speed, run.impact_position, flat.kind,
    flat.depth, flat.length).  A varied vehicle field keeps the number of wheels (varying
    ``vehicle.axles`` from 2 to 4 is refused: a study per vehicle), e.g.
    ``vehicle.wheelbase`` of ``Vehicle(axles=2)``.
    """
    return list(_vary_fields())


def vary_metadata(key: str) -> dict:
    """The field metadata of a varied key: ``unit``, ``doc`` (description), range, ...

    Parameters
    ----------
    key : str
        ``SECTION.FIELD``, one of :func:`vary_keys`.
    """
    return dict(_vary_fields()[key].metadata)


@dataclass(frozen=True)
class StudyGrid:
    """The grid of a parameter study; runs are indexed (flat, depth, speed, position, *vary).

    Attributes
    ----------
    flats : tuple of FlatKind
        Flat types.
    depths : tuple of float, m
        Flat depths d.
    lengths : tuple of tuple of float, m, shape (n_flats, n_depths)
        True flat length of each (flat, depth) on the base model's wheel: the rounded flat's
        length l, the new flat's l0 (which follows from its depth), NaN for a round wheel.
    speeds : tuple of float, m/s
        Train speeds v.
    positions : tuple of float, -
        Impact positions, fractions of a sleeper bay from a sleeper, in [0, 1).
    length_ratio : float or None, -
        l / l0 of the rounded flats when the lengths were set by a ratio.
    vary : tuple of (str, tuple), SI
        Varied model fields: ``(("track.pad_stiffness", (60e6, 120e6)), ...)``, one grid
        dimension each, named by the key, in this order after the position.
    radius_lengths : tuple or None, m, shape (n_radii, n_flats, n_depths)
        With ``wheel.radius`` varied: the lengths of each (flat, depth) on each radius (a new
        flat's l0 and a length set by ``length_ratio`` depend on it); None otherwise.
    track_loads : TrackLoads or None
        The fixed points of the track whose loads every run reports
        (:mod:`wheelrail.track.loads`; positions in m, x = 0 at a sleeper), None for none.
        The default points depend on the impact position's bay only, which is the first
        for every position of a study: the same points for every run.
    n_wheels : int, -
        The wheels of every run's vehicle (:attr:`wheelrail.model.vehicle.Vehicle.n_wheels`);
        with more than one, every run also gives the numbers of each wheel
        (:data:`wheelrail.studies.records.WHEEL_RESULTS`).
    """

    flats: tuple
    depths: tuple
    lengths: tuple
    speeds: tuple
    positions: tuple
    length_ratio: float | None = None
    vary: tuple = ()
    radius_lengths: tuple | None = None
    track_loads: TrackLoads | None = None
    n_wheels: int = 1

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
        keys = [k for k, _ in self.vary]
        if len(set(keys)) != len(keys):
            raise ParameterError(f"StudyGrid.vary = {keys!r} has repeated keys")
        for k, values in self.vary:
            if len(values) == 0:
                raise ParameterError(f"vary {k!r} is empty; give at least one value")
            if len(set(values)) != len(values):
                raise ParameterError(f"vary {k!r} = {list(values)!r} has repeated values")
        if (self.radius_lengths is None) == ("wheel.radius" in keys):
            raise ParameterError("StudyGrid.radius_lengths must be given exactly when "
                                 "wheel.radius is varied")
        if self.track_loads is not None and not isinstance(self.track_loads, TrackLoads):
            raise ParameterError(f"StudyGrid.track_loads = {self.track_loads!r}: None or a "
                                 f"wheelrail.track.loads.TrackLoads")

    @property
    def vary_keys(self) -> tuple:
        """The varied keys ``SECTION.FIELD``, the names of the dimensions after ``position``."""
        return tuple(k for k, _ in self.vary)

    @property
    def dims(self) -> tuple:
        """Dimension names: (flat, depth, speed, position, *vary_keys)."""
        return GRID_DIMS + self.vary_keys

    @property
    def shape(self) -> tuple:
        """(n_flats, n_depths, n_speeds, n_positions, *n_values of each varied key)."""
        return ((len(self.flats), len(self.depths), len(self.speeds), len(self.positions))
                + tuple(len(v) for _, v in self.vary))

    @property
    def n_runs(self) -> int:
        """Number of runs [-] (grid points, the round wheel's at every depth)."""
        return int(np.prod(self.shape))

    @property
    def n_computed(self) -> int:
        """Number of runs simulated [-]: :attr:`n_runs` less the round wheel's at the
        depths after the first (the depth does not enter a round wheel's run)."""
        n_round = sum(1 for f in self.flats if f is FlatKind.NONE)
        per_depth = self.n_runs // (len(self.flats) * len(self.depths))
        return self.n_runs - n_round * (len(self.depths) - 1) * per_depth

    def indices(self):
        """All run indices (flat, depth, speed, position, *vary) in C order."""
        return [tuple(int(i) for i in idx) for idx in np.ndindex(*self.shape)]

    def computed_indices(self):
        """The indices of the runs that are simulated, in C order: all but a round wheel's
        at the depths after the first (:meth:`source`)."""
        return [idx for idx in self.indices()
                if idx[1] == 0 or self.flats[idx[0]] is not FlatKind.NONE]

    def source(self, idx) -> tuple:
        """The simulated run whose numbers the grid point ``idx`` takes: ``idx`` itself, or
        for a round wheel the same point at the first depth (its depth does not enter)."""
        if idx[1] and self.flats[idx[0]] is FlatKind.NONE:
            return (idx[0], 0, *idx[2:])
        return tuple(idx)

    def variant_indices(self):
        """All indices of the varied values, (i_key1, i_key2, ...) in C order; [()] if none."""
        return [tuple(int(i) for i in idx) for idx in np.ndindex(*self.shape[4:])]

    def variant(self, vidx) -> dict:
        """{key: value} of the varied fields at the variant index ``vidx`` (SI)."""
        return {k: values[i] for (k, values), i in zip(self.vary, vidx)}

    def length_at(self, a: int, b: int, vidx=()) -> float:
        """True flat length [m] of (flat a, depth b) in the variant ``vidx``."""
        if self.radius_lengths is None:
            return self.lengths[a][b]
        r = self.vary_keys.index("wheel.radius")
        return self.radius_lengths[vidx[r]][a][b]

    def overrides(self, idx) -> dict:
        """The run ``idx``'s values for :func:`apply_overrides`: the keyword arguments of
        :meth:`Model.replace` for the grid's fields, ``"SECTION.FIELD": value`` for the varied
        ones."""
        a, b, c, d = idx[:4]
        vidx = tuple(idx[4:])
        kind = self.flats[a]
        over = dict(kind=kind.value, depth=self.depths[b], speed=self.speeds[c],
                    impact_position=self.positions[d])
        if kind is FlatKind.ROUNDED:
            over["length"] = self.length_at(a, b, vidx)
        over.update(self.variant(vidx))
        return over

    def key(self, model: Model) -> str:
        """Hash [hex] of the grid, of every model parameter that the grid does not set and of
        the wheelrail version and schemas (a sidecar of another version is not used)."""
        fixed = SWEPT_FIELDS | {tuple(k.split(".", 1)) for k in self.vary_keys}
        base = {s: {k: v for k, v in sec.items() if (s, k) not in fixed}
                for s, sec in model.to_dict().items()}
        payload = dict(
            study_schema=STUDY_SCHEMA, greens_schema=GREENS_SCHEMA, version=__version__,
            model=base,
            irregularities=model.irregularities.digest(),
            flats=[f.value for f in self.flats], depths=list(self.depths),
            lengths=[[None if math.isnan(x) else x for x in row] for row in self.lengths],
            speeds=list(self.speeds), positions=list(self.positions),
            vary=[[k, list(v)] for k, v in self.vary],
            radius_lengths=None if self.radius_lengths is None else [
                [[None if math.isnan(x) else x for x in row] for row in t]
                for t in self.radius_lengths],
            track_loads=None if self.track_loads is None else {
                name: None if v is None else list(v)
                for name, v in (("sleepers", self.track_loads.sleepers),
                                ("rail_points", self.track_loads.rail_points))})
        if self.n_wheels > 1:          # per-wheel numbers: a one-wheel study's key unchanged
            payload["wheel_results"] = int(self.n_wheels)
        text = json.dumps(payload, sort_keys=True, allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()


#: the section of each field the grid sets (the bare names of :meth:`StudyGrid.overrides`)
_BARE_SECTION = {f: s for s, f in SWEPT_FIELDS}


def apply_overrides(model: Model, over: dict) -> Model:
    """The model of one run: ``model`` with the values of :meth:`StudyGrid.overrides`.

    Every section is replaced at once (one :class:`Model`, whose cross-field checks see the
    run's final values).

    Parameters
    ----------
    model : Model
        Base model.
    over : dict
        Bare names of the grid's fields (``kind``, ``depth``, ``length``, ``speed``,
        ``impact_position``) and ``"SECTION.FIELD"`` keys, SI values.
    """
    by_section: dict[str, dict] = {}
    for k, v in over.items():
        s, _, f = k.rpartition(".")
        by_section.setdefault(s or _BARE_SECTION[f], {})[f] = v
    if not by_section:
        return model
    return model.replace(**{s: dataclasses.replace(getattr(model, s), **fs)
                            for s, fs in by_section.items()})


def _count(values) -> int:
    """Number of values [-] of an argument of :func:`make_grid`, without converting them (a
    string counts as one; an int ``positions`` is handled by the caller)."""
    if isinstance(values, (str, bytes, FlatKind)):
        return 1
    if isinstance(values, np.ndarray):
        return int(values.size)
    try:
        return len(values)
    except TypeError:
        return 1


def _check_size(counts: dict) -> None:
    """Raise ParameterError if the grid of these dimension lengths has more than
    :data:`MAX_RUNS` runs (before any value is converted)."""
    n = math.prod(counts.values())
    if n > MAX_RUNS:
        sizes = " x ".join(f"{c:,} {k}" for k, c in counts.items())
        raise ParameterError(
            f"the study has {n:,} runs ({sizes}), more than the limit of {MAX_RUNS:,} runs of "
            f"one study; use fewer speeds, impact positions, depths, flat types or varied "
            f"values, or split it into several studies")


def _floats(values, name) -> tuple:
    arr = np.atleast_1d(np.asarray(values, dtype=float))
    if arr.ndim != 1:
        raise ParameterError(f"{name} must be a number or a 1-D sequence of numbers")
    return tuple(float(v) for v in arr)


def _resolve_vary(model: Model, vary) -> tuple:
    """``vary`` as ((key, values), ...), every key known and every value valid for its field.

    A value is checked by building the field's section with it (the section's own range
    checks); the cross-field checks of each whole run's model follow in :func:`sweep`.
    """
    if vary is None:
        return ()
    if not isinstance(vary, Mapping):
        raise ParameterError(f"vary must be a mapping {{'SECTION.FIELD': values}}, got "
                             f"{type(vary).__name__}")
    fields = _vary_fields()
    out = []
    seen = set()
    for raw, values in vary.items():
        key = str(raw).strip().lower()
        section, _, name = key.rpartition(".")
        if (section, name) in SWEPT_FIELDS:
            raise ParameterError(
                f"vary {raw!r}: {key} is a dimension of every study; give its values with "
                f"{_SWEPT_ARGUMENT[(section, name)]}, not vary")
        if key not in fields:
            hint = [k for k in fields if k.rpartition(".")[2] == name]
            did = f" (did you mean {' or '.join(hint)}?)" if hint else ""
            raise ParameterError(
                f"vary {raw!r}: unknown key{did}; valid keys (SECTION.FIELD, SI units): "
                f"{', '.join(fields)}")
        if key in seen:
            raise ParameterError(f"vary {raw!r}: {key} is given twice")
        seen.add(key)
        md = fields[key].metadata
        unit = f" {md['unit']}" if md["unit"] not in ("", "-") else ""
        try:
            arr = np.atleast_1d(np.asarray(values, dtype=float))
        except (TypeError, ValueError):
            arr = None
        if arr is None or arr.ndim != 1 or arr.size == 0:
            raise ParameterError(f"vary {key}: {values!r} is not a number or a non-empty 1-D "
                                 f"sequence of numbers [{md['unit']}]")
        vals = []
        for v in arr.tolist():
            if md["integer"] and float(v).is_integer():
                v = int(v)
            try:
                dataclasses.replace(getattr(model, section), **{name: v})
            except ParameterError as exc:
                raise ParameterError(f"vary {key} = {v!r}{unit}: {exc}") from None
            vals.append(v)
        if len(set(vals)) != len(vals):
            raise ParameterError(f"vary {key} = {vals!r} has repeated values")
        out.append((key, tuple(vals)))
    return tuple(out)


def _lengths(model: Model, kinds, depths, radius, length, length_ratio) -> tuple:
    """True flat lengths [m] of each (flat, depth) on a wheel of ``radius`` [m]."""
    lengths = []
    for kind in kinds:
        row = []
        for d in depths:
            if kind is FlatKind.NONE:
                row.append(math.nan)
                continue
            if not (0 < d < radius):
                raise ParameterError(f"depth {d!r} m is outside the valid range (0, {radius:g}) m")
            l0 = new_flat_length(d, radius)
            if kind is FlatKind.NEW:
                row.append(l0)
            elif length_ratio is not None:
                row.append(length_ratio * l0)
            elif length is not None:
                row.append(length)
            else:
                row.append(model.flat.length)
        lengths.append(tuple(row))
    return tuple(lengths)


def make_grid(model: Model, *, speeds, positions, flats=("rounded",), depths=None, length=None,
              length_ratio=None, vary=None, track_loads=False) -> StudyGrid:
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
    vary : mapping of str to float or sequence of float, SI, optional
        Further model fields to vary, ``{"SECTION.FIELD": values}`` (:func:`vary_keys`);
        each value is checked against its field's range here.
    track_loads : bool or TrackLoads
        Whether every run also reports the loads on the track: True for the default points
        (:class:`~wheelrail.track.loads.TrackLoads`), or the points [m] themselves; checked
        here against the base model (sleepers at whole multiples of L_S).
    """
    if length is not None and length_ratio is not None:
        raise ParameterError("give either length or length_ratio, not both")
    counts = dict(speeds=_count(speeds), positions=_count(positions), depths=_count(depths),
                  flats=_count(flats))
    if isinstance(positions, (int, np.integer)) and not isinstance(positions, bool):
        counts["positions"] = max(int(positions), 1)
    if isinstance(vary, Mapping):
        counts.update({f"{k} values": _count(v) for k, v in vary.items()})
    _check_size(counts)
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
    if length_ratio is not None:
        length_ratio = float(length_ratio)
        if not (math.isfinite(length_ratio) and length_ratio > 1.0):
            raise ParameterError(
                f"length_ratio = {length_ratio!r} is outside the valid range (1, inf): a rounded "
                f"flat is longer than the new flat of the same depth")
    if length is not None:
        length = float(length)
    varied = _resolve_vary(model, vary)
    lengths = _lengths(model, kinds, dep, model.wheel.radius, length, length_ratio)
    radius_lengths = None
    for k, values in varied:
        if k == "wheel.radius":
            radius_lengths = tuple(_lengths(model, kinds, dep, R, length, length_ratio)
                                   for R in values)
    return StudyGrid(tuple(kinds), dep, lengths, _floats(speeds, "speeds"), pos,
                     length_ratio, varied, radius_lengths, _track_loads(model, track_loads),
                     _n_wheels(model, varied))


def study_wheel_coords(grid: StudyGrid, model: Model) -> dict:
    """The coordinates ``wheel`` (1 .. N) and ``wheel_offset`` [m] of a study of several
    wheels: the offsets over ``wheel`` alone, or over the varied vehicle fields that move
    the wheels and ``wheel`` (``vehicle.wheelbase``, ...).

    Parameters
    ----------
    grid : StudyGrid
    model : Model
        The base model (its vehicle).
    """
    coords = group_coords(model.vehicle.offsets)
    keys = [k for k in grid.vary_keys if k.startswith("vehicle.")]
    values = [dict(grid.vary)[k] for k in keys]
    offsets = np.empty((*(len(v) for v in values), grid.n_wheels))
    for vidx in np.ndindex(*offsets.shape[:-1]):
        fields = {k.partition(".")[2]: v[i] for k, v, i in zip(keys, values, vidx)}
        offsets[vidx] = dataclasses.replace(model.vehicle, **fields).offsets
    moved = [k for j, k in enumerate(keys)
             if not np.all(offsets == offsets.take([0], axis=j))]
    if moved:
        keep = tuple(slice(None) if k in moved else 0 for k in keys)
        coords["wheel_offset"] = ((*moved, "wheel"), offsets[keep],
                                  coords["wheel_offset"][2])
    return coords


def _n_wheels(model: Model, varied) -> int:
    """The wheels of every run [-]; ParameterError where a varied vehicle field changes
    their number (a study's per-wheel results share one ``wheel`` dimension)."""
    n = model.vehicle.n_wheels
    for key, values in varied:
        section, _, name = key.partition(".")
        if section != "vehicle":
            continue
        for v in values:
            other = dataclasses.replace(model.vehicle, **{name: v}).n_wheels
            if other != n:
                raise ParameterError(
                    f"vary {key} = {v!r} gives a vehicle of {other} wheels, the base model's "
                    f"has {n}: the runs of a study share one wheel dimension; run a study per "
                    f"number of wheels", field=key, reason="changes the number of wheels")
    return n


def _track_loads(model: Model, track_loads) -> TrackLoads | None:
    """``track_loads`` of :func:`make_grid` as a TrackLoads with its positions [m] as tuples
    of floats (a canonical form for the study's key), checked against ``model``."""
    spec = track_load_spec(track_loads)
    if spec is None:
        return None
    spec.resolve(model)                        # ParameterError naming the field
    def floats(v):
        return None if v is None else tuple(
            float(x) for x in np.atleast_1d(np.asarray(v, dtype=float)))
    return TrackLoads(sleepers=floats(spec.sleepers), rail_points=floats(spec.rail_points))
