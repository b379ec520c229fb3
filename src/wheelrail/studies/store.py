"""The store of a parameter study: its result arrays, its Dataset, its NetCDF file, its lock.

:class:`Store` is the contract the study uses: with an output file ``out`` it takes the
lock of ``out`` (one study at a time writes to it), reads a finished study there (verified:
its key, checksums, layout and numbers) or the finished runs of an interrupted one from its
sidecar (:mod:`wheelrail.studies.sidecar`), records every finished batch and writes the
finished study; without ``out`` it keeps the results in memory only.

* :class:`Recorder`: collects finished runs into the result arrays of shape (flat, depth,
  speed, position, *vary), the sidecar and the progress reporter;
* :func:`study_dataset`: the study's xarray Dataset from the result arrays, with a checksum
  of its variables and coordinates and one of its other attributes
  (:mod:`wheelrail.studies.records`);
* :class:`study_lock`, :func:`lock_path`: one study at a time writes to an output file (a
  lock file beside it).

Nothing stored is trusted: a sidecar record or a finished study that fails its checksum or
the checks of :func:`~wheelrail.studies.records.check_results`, or that was stored for
another grid, is not used (the study warns and computes those runs again).
"""

from __future__ import annotations

import math
import os
import re
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from ..model.units import KMH_PER_M_S
from .._version import __version__
from ..errors import ParameterError, WheelrailWarning, user_stacklevel
from ..model.flats import FlatKind
from ..model.parameters import Model
from ..results.dataset import netcdf_encoding, wheel_coords
from .grid import STUDY_SCHEMA, SWEPT_FIELDS, StudyGrid, study_wheel_coords, vary_metadata
from .records import (RESULT_VARIABLES, STATIC_LOAD_VARIABLES, TRACK_LOAD_RESULTS,
                      WHEEL_RESULTS, attrs_checksum, check_results, check_study, result_names, study_checksum)
from .sidecar import open_sidecar, remove_other_sidecars, sidecar_path

__all__ = ["Store", "Recorder", "study_dataset", "study_lock", "lock_path"]


# ---------------------------------------------------------------------------------- arrays
class Recorder:
    """Collects finished runs into the result arrays, the sidecar and the progress reporter.

    Parameters
    ----------
    shape : tuple of int
        The grid's shape (flat, depth, speed, position, *vary).
    sidecar : Sidecar, optional
        Where every finished batch is appended (None: kept in memory only).
    bar : Progress
        Told of every finished batch.
    names : tuple of str
        The numbers of a run (:func:`wheelrail.studies.records.result_names`).
    n_wheels : int
        The wheels of a run: the arrays of :data:`~wheelrail.studies.records.WHEEL_RESULTS`
        have the shape ``(*shape, n_wheels)``.
    """

    def __init__(self, shape, sidecar, bar, names=RESULT_VARIABLES, n_wheels=1):
        self.names = tuple(names)
        self.arrays = {}
        for n in self.names:
            full = (*shape, n_wheels) if n in WHEEL_RESULTS else tuple(shape)
            self.arrays[n] = (np.zeros(full, dtype=bool) if n.startswith("loss_of_contact")
                              else np.full(full, np.nan))
        self.have = np.zeros(shape, dtype=bool)
        self.sidecar = sidecar
        self.bar = bar
        self.computed = 0

    def put(self, idx, values) -> None:
        """Set the numbers of one run (a resumed one: not counted, not written).

        Parameters
        ----------
        idx : tuple of int
            The run's indices into the grid.
        values : sequence
            Its numbers (N, N, bool, m[, N, N, N, N m]).
        """
        if len(values) != len(self.names):
            raise ValueError(f"a run of this study gives {len(self.names)} numbers, got "
                             f"{len(values)}")
        for name, v in zip(self.names, values):
            self.arrays[name][idx] = v
        self.have[idx] = True

    def record(self, records) -> None:
        """Record a finished batch: the arrays, the sidecar, the progress (a run already
        recorded is left out).

        Parameters
        ----------
        records : list of (index tuple, number, ...)
            The runs and their numbers (N, N, bool, m[, N, N, N, N m]).
        """
        records = [r for r in records if not self.have[r[0]]]
        if not records:
            return
        for idx, *values in records:
            self.put(idx, values)
        if self.sidecar is not None:
            self.sidecar.write(records)
        self.computed += len(records)
        self.bar.update(len(records))

    def broadcast_round(self, grid: StudyGrid) -> None:
        """Give a round wheel's runs at every depth the numbers of its run at the first
        (:meth:`StudyGrid.source`).

        Parameters
        ----------
        grid : StudyGrid
        """
        for a, kind in enumerate(grid.flats):
            if kind is FlatKind.NONE and len(grid.depths) > 1:
                for arr in (*self.arrays.values(), self.have):
                    arr[a, 1:] = arr[a, :1]


# ---------------------------------------------------------------------------------- dataset
#: the wheel whose per-run maxima a study stores: its number (counted from 1) and offset [m],
#: the scalar coordinates ``wheel`` and ``wheel_offset`` of the study (the squeezed form of a
#: ``wheel`` dimension, as in a result: :mod:`wheelrail.results.dataset`)
_STUDY_WHEEL = (1, 0.0)


def _vary_coord(key: str, values) -> tuple:
    """The coordinate of a varied field: its values with the field's unit and description."""
    md = vary_metadata(key)
    unit = "1" if md["unit"] in ("", "-") else md["unit"]
    dtype = np.int64 if md["integer"] else float
    return (key, np.array(values, dtype=dtype), dict(units=unit, long_name=md["doc"]))


def study_dataset(grid: StudyGrid, model: Model, arrays, key: str, extra: dict,
                  static=None) -> xr.Dataset:
    """The study's Dataset (see :func:`wheelrail.studies.sweep`), with its checksums.

    Parameters
    ----------
    grid : StudyGrid
    model : Model
        The base model (its parameters, but those the grid sets or varies, in ``attrs``).
    arrays : dict
        {name of :func:`~wheelrail.studies.records.result_names`: array of the grid's shape}
        (N, bool, m, N m).
    key : str
        The study's hash.
    extra : dict
        Further attributes (timings [s], runs resumed and computed, the backend).
    static : dict, optional
        With track loads, {name of :data:`~wheelrail.studies.records.STATIC_LOAD_VARIABLES`:
        array over the varied dimensions} [N, N m].
    """
    dims = grid.dims
    if grid.radius_lengths is None:
        length = (("flat", "depth"), np.array(grid.lengths, dtype=float))
    else:
        length = (("flat", "depth", "wheel.radius"),
                  np.moveaxis(np.array(grid.radius_lengths, dtype=float), 0, -1))
    ds = xr.Dataset(
        data_vars=dict(
            max_force=(dims, arrays["max_force"], dict(
                units="N", long_name="maximum contact force of the run")),
            min_force=(dims, arrays["min_force"], dict(
                units="N", long_name="minimum contact force of the run")),
            loss_of_contact=(dims, arrays["loss_of_contact"].astype(bool), dict(
                long_name="contact force zero at some time step")),
            x_max_force=(dims, arrays["x_max_force"], dict(
                units="m", long_name="wheel centre position at the maximum force (x = 0 at a sleeper)")),
        ),
        coords=dict(
            flat=("flat", np.array([f.value for f in grid.flats], dtype=object),
                  dict(long_name="wheel flat type")),
            depth=("depth", np.array(grid.depths), dict(units="m", long_name="flat depth")),
            speed=("speed", np.array(grid.speeds), dict(
                units="m/s", long_name="train speed",
                speed_kmh=np.round(np.array(grid.speeds, dtype=float) * KMH_PER_M_S, 9))),
            position=("position", np.array(grid.positions), dict(
                units="1", long_name="impact position, fraction of a sleeper bay from a sleeper")),
            length=(*length, dict(
                units="m", long_name="true flat length (new flat: l0 of its depth)")),
            **{k: _vary_coord(k, values) for k, values in grid.vary},
            **(wheel_coords(*_STUDY_WHEEL) if grid.n_wheels == 1    # the wheel the maxima are of
               else study_wheel_coords(grid, model)),
        ),
    )
    for name, (unit, long) in WHEEL_RESULTS.items():
        if name in arrays:
            values = arrays[name].astype(bool) if unit is None else arrays[name]
            ds[name] = ((*dims, "wheel"), values,
                        dict(long_name=long) if unit is None else dict(units=unit, long_name=long))
    for name, (unit, long) in TRACK_LOAD_RESULTS.items():
        if name in arrays:
            ds[name] = (dims, arrays[name], dict(units=unit, long_name=long))
    for name, values in (static or {}).items():
        _, unit, long = STATIC_LOAD_VARIABLES[name]
        ds[name] = (grid.vary_keys, np.asarray(values, dtype=float),
                    dict(units=unit, long_name=long))
    fixed = SWEPT_FIELDS | {tuple(k.split(".", 1)) for k in grid.vary_keys}
    attrs = {k: v for k, v in model.attrs().items()
             if tuple(k.split("_", 1)) not in fixed}
    attrs.update(title="wheelrail parameter study", wheelrail_version=__version__,
                 study_key=key, study_schema=STUDY_SCHEMA, n_runs=grid.n_runs)
    if "wheel.preload" not in grid.vary_keys:      # else the coordinate holds it
        attrs["static_force"] = float(model.wheel.preload)
    if grid.length_ratio is not None:
        attrs["length_ratio"] = float(grid.length_ratio)
    if grid.track_loads is not None:
        attrs.update(_points_attrs(grid.track_loads, model))
    attrs.update(extra)
    ds.attrs = {k: (int(v) if isinstance(v, bool) else v) for k, v in attrs.items()}
    ds.attrs["study_checksum"] = study_checksum(ds)
    ds.attrs["attrs_checksum"] = attrs_checksum(ds)
    return ds


def _points_attrs(spec, model: Model) -> dict:
    """Where a study's track loads are taken [m] (x = 0 at the sleeper that starts the impact
    bay; the default points of the base model's track): ``track_load_sleepers``,
    ``track_load_rail_points``."""
    s, r = spec.resolve(model.replace(impact_position=0.0))
    return dict(track_load_sleepers=[float(x) for x in s],
                track_load_rail_points=[float(x) for x in r])


def _remove_stale_tmp(out: Path, alive) -> None:
    """Remove the temporary files ``.NAME.PID.tmp`` of ``out`` and of its sidecars that
    processes which no longer run left behind (``alive(pid)`` says whether one runs)."""
    pattern = re.compile(r"\." + re.escape(out.name) + r"(\.sweep-[0-9a-f]{16}\.jsonl)?"
                         r"\.(\d+)\.tmp")
    try:
        entries = list(out.parent.iterdir())
    except OSError:
        return
    for p in entries:
        m = pattern.fullmatch(p.name)
        if m is None:
            continue
        pid = int(m.group(2))
        if pid != os.getpid() and not alive(pid):
            try:
                p.unlink()
            except OSError:
                pass


def lock_path(out) -> Path:
    """The lock file [path] of a study writing to ``out``: ``.NAME.lock`` beside it.

    Parameters
    ----------
    out : str or Path
        The study's output file.
    """
    out = Path(out)
    return out.with_name(f".{out.name}.lock")


class study_lock:
    """The lock of the output file ``out``: one study at a time writes to it.

    Taken when made (the lock file ``.NAME.lock`` beside ``out``, created with ``O_CREAT |
    O_EXCL``, holds the process id); :meth:`release` removes it.  A lock whose process no
    longer runs (``alive(pid)`` false: a killed study) is taken over; one of a running
    process is refused in one line.  No lock is taken where the folder of ``out`` does not
    exist yet (the study creates it when it writes).

    Parameters
    ----------
    out : Path
    alive : callable
        ``alive(pid)``: whether the process ``pid`` runs.

    Raises
    ------
    ParameterError
        Another running process holds the lock.
    """

    def __init__(self, out: Path, alive):
        self.path = lock_path(out)
        self.held = False
        if not self.path.parent.is_dir():
            return
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                pid = self._holder()
                if pid is None or (pid > 0 and alive(pid)):
                    who = "another process" if pid is None else f"process {pid}"
                    raise ParameterError(
                        f"out = {str(out)!r}: another study ({who}) is writing to this file "
                        f"now; wait until it ends or give another file (if no study runs, "
                        f"remove the lock file {str(self.path)!r})") from None
                try:                       # the lock of a study that was killed
                    self.path.unlink()
                except FileNotFoundError:
                    pass
                continue
            except OSError:                # a folder without write access: reported later
                return
            with os.fdopen(fd, "w") as fh:
                fh.write(f"{os.getpid()}\n")
            self.held = True
            return
        raise ParameterError(f"out = {str(out)!r}: the lock file {str(self.path)!r} could not "
                             f"be taken (other studies start on this file at the same time)")

    def _holder(self):
        """The process id in the lock file; None while it is being written (a fresh lock)."""
        try:
            text = self.path.read_text().strip()
            age = time.time() - self.path.stat().st_mtime
        except FileNotFoundError:
            return 0                       # removed meanwhile: not held
        except OSError:
            return None
        if not text.isdigit():
            return None if age < 10.0 else 0
        return int(text)

    def release(self) -> None:
        """Remove the lock file (once; only this process's own)."""
        if not self.held:
            return
        self.held = False
        try:
            if self.path.read_text().strip() == str(os.getpid()):
                self.path.unlink()
        except OSError:
            pass


def _write_netcdf(ds: xr.Dataset, out: Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=netcdf_encoding(ds))
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()


@dataclass
class _Finished:
    """What ``out`` holds: ``status`` ``"missing"``, ``"ok"`` (``ds``: this study, verified),
    ``"damaged"`` (this study's key, but its numbers fail their check: ``why``) or
    ``"foreign"`` (another study, another file or unreadable: ``why``)."""

    status: str
    ds: xr.Dataset | None = None
    why: str = ""


def _same_grid(ds: xr.Dataset, grid: StudyGrid) -> str | None:
    """What of ``ds``'s layout differs from the grid's, or None."""
    if tuple(ds["max_force"].dims) != grid.dims or ds["max_force"].shape != grid.shape:
        return (f"its dimensions {ds['max_force'].dims} {ds['max_force'].shape} are not the "
                f"study's {grid.dims} {grid.shape}")
    want = dict(flat=[f.value for f in grid.flats], depth=list(grid.depths),
                speed=list(grid.speeds), position=list(grid.positions),
                **{k: list(v) for k, v in grid.vary},
                # a file without the wheel (the layout before it) is computed again
                wheel=_STUDY_WHEEL[0], wheel_offset=_STUDY_WHEEL[1])
    if grid.n_wheels > 1:
        want.update(wheel=list(range(1, grid.n_wheels + 1)))
        want.pop("wheel_offset")              # checked with the model (study_wheel_coords)
    for name, values in want.items():
        got = ds[name].values.tolist() if name in ds.coords else None
        if got != values:
            return f"its coordinate {name} {got!r} is not the study's {values!r}"
    return None


def _load_finished(out: Path, key: str, grid: StudyGrid | None = None,
                   force_limit=math.inf) -> _Finished:
    """Read the finished study in ``out`` and verify it: its key, its checksum, its layout
    against ``grid`` and its numbers (:func:`check_results`)."""
    if not os.path.lexists(out):
        return _Finished("missing")
    if out.is_dir():
        return _Finished("foreign", why="it is a folder")
    def first_line(exc):
        return (str(exc).splitlines() or [type(exc).__name__])[0]

    try:
        lazy = xr.open_dataset(out)           # the attributes first, then the data
    except Exception as exc:                # not NetCDF, or damaged beyond reading
        return _Finished("foreign", why=f"it cannot be read as NetCDF ({first_line(exc)})")
    with lazy:
        got = lazy.attrs.get("study_key")
        if got is None or "max_force" not in lazy:
            return _Finished("foreign", why="it is not a wheelrail study")
        if got != key:
            return _Finished("foreign",
                             why=f"it holds another study (study_key {str(got)[:16]}...)")
        try:
            ds = lazy.load()
        except Exception as exc:            # a damaged chunk of this study's data
            return _Finished("damaged", why=f"its data cannot be read ({first_line(exc)})")
    why = check_study(ds)
    if why is not None:
        return _Finished("damaged", why=why)
    if grid is not None:
        why = _same_grid(ds, grid)
        if why is not None:
            return _Finished("damaged", why=why)
    loads = None
    if grid is not None and grid.track_loads is not None:
        missing = [n for n in (*TRACK_LOAD_RESULTS, *STATIC_LOAD_VARIABLES) if n not in ds]
        if missing:
            return _Finished("damaged", why=f"it lacks the track loads {', '.join(missing)}")
        loads = [ds[v].values for v in TRACK_LOAD_RESULTS]
    wheels = None
    if grid is not None and grid.n_wheels > 1:
        missing = [n for n in WHEEL_RESULTS if n not in ds]
        if missing:
            return _Finished("damaged", why=f"it lacks the per-wheel results {', '.join(missing)}")
        wheels = [ds[v].values for v in WHEEL_RESULTS]
    why = check_results(*(ds[v].values for v in RESULT_VARIABLES), force_limit,
                        track_loads=loads, wheels=wheels)
    if why is not None:
        return _Finished("damaged", why=why)
    return _Finished("ok", ds)


def _check_out(out: Path, finished: _Finished, overwrite: bool) -> None:
    """Raise ParameterError if ``out`` holds something the study must not overwrite."""
    if finished.status == "foreign" and (not overwrite or out.is_dir()):
        fix = ("give another file" if out.is_dir() else
               "give another file or overwrite=True (--overwrite) to replace it")
        raise ParameterError(f"out = {str(out)!r}: {finished.why}; {fix}")


# ---------------------------------------------------------------------------------- the store
class Store:
    """Where a study's results are kept: in memory only, or in the NetCDF file ``out`` with
    the sidecar of its finished runs beside it while it runs (resumable).

    The study calls :meth:`open` (the lock; a finished study in ``out``, or the finished
    runs of an interrupted one), :meth:`recorder` (the result arrays, with the resumed runs),
    :meth:`close` when its runs end, :meth:`save` with the finished Dataset and
    :meth:`release` in every case (the lock).

    Parameters
    ----------
    out : str or Path, optional
        The study's NetCDF file (None: nothing is stored).
    overwrite : bool
        Whether ``out`` may be replaced when it holds another study or another file.
    alive : callable
        ``alive(pid)``: whether the process ``pid`` runs (a lock or temporary file of a
        process that does not is stale).

    Raises
    ------
    ParameterError
        ``overwrite`` is not True or False.
    """

    def __init__(self, out=None, *, overwrite: bool = False, alive=None):
        if not isinstance(overwrite, bool):
            raise ParameterError(f"overwrite = {overwrite!r} must be True or False")
        self.out = None if out is None else Path(out)
        self.overwrite = overwrite
        self.alive = alive
        self.lock = None
        self.sidecar = None
        self.done: dict = {}

    def open(self, study) -> xr.Dataset | None:
        """Take the lock of ``out`` and read what it holds for ``study``.

        Returns the finished study when ``out`` holds it (verified; the lock is released
        then), else None, with the verified finished runs of its sidecar in :attr:`done`.
        A damaged copy of the study in ``out`` gives a warning (it is computed again).

        Parameters
        ----------
        study : Study
            The study (its grid, key and force limit).

        Raises
        ------
        ParameterError
            Another running study writes to ``out``, or ``out`` holds another study or
            file and ``overwrite`` is False.
        """
        if self.out is None:
            return None
        self.lock = study_lock(self.out, self.alive)     # a second study on out: refused
        try:
            finished = _load_finished(self.out, study.key, study.grid, study.force_limit)
            _check_out(self.out, finished, self.overwrite)
            if finished.status == "ok":
                self.release()
                return finished.ds
            if finished.status == "damaged":
                warnings.warn(f"{self.out} holds this study, but {finished.why}: it is computed "
                              f"again and replaced", WheelrailWarning, stacklevel=user_stacklevel())
            _remove_stale_tmp(self.out, self.alive)
            self.done, self.sidecar = open_sidecar(sidecar_path(self.out, study.key), study.key,
                                                   study.grid, study.force_limit)
        except BaseException:
            self.release()
            raise
        return None

    def recorder(self, study, progress) -> Recorder:
        """The :class:`Recorder` of the study's runs, holding the resumed ones.

        Parameters
        ----------
        study : Study
        progress : Progress
            Told of every finished batch.
        """
        rec = Recorder(study.grid.shape, self.sidecar, progress, result_names(study.grid),
                       study.grid.n_wheels)
        for idx, values in self.done.items():
            rec.put(idx, values)
        return rec

    def interrupted(self, rec: Recorder, total: int) -> str:
        """What an interrupted study says: how many runs are saved and how to resume.

        Parameters
        ----------
        rec : Recorder
            The study's runs.
        total : int
            The runs the study computes.
        """
        if self.sidecar is not None:
            saved = len(self.done) + rec.computed
            return (f"{saved} of {total} runs are saved in {self.sidecar.path.name} beside "
                    f"{self.out}; run the same study again (the same command or arguments) to "
                    f"resume from them")
        return (f"{rec.computed} of {total} runs were done and are not saved (no out, "
                f"--out); give one to make a study resumable")

    def close(self) -> None:
        """Close the sidecar (its records are all on disk)."""
        if self.sidecar is not None:
            self.sidecar.close()

    def save(self, ds: xr.Dataset) -> None:
        """Write the finished study to ``out`` (atomically) and remove its sidecar and those
        of other unfinished studies of ``out`` (with a warning each).

        Parameters
        ----------
        ds : xarray.Dataset
            The study (:func:`study_dataset`).
        """
        if self.out is None:
            return
        _write_netcdf(ds, self.out)
        key = ds.attrs["study_key"]
        try:
            sidecar_path(self.out, key).unlink()
        except FileNotFoundError:
            pass
        remove_other_sidecars(self.out, key)

    def release(self) -> None:
        """Release the lock of ``out`` (once; nothing without ``out``)."""
        if self.lock is not None:
            self.lock.release()
