"""The parameter study itself: :func:`sweep`.

:func:`sweep` validates the arguments and the grid (every varied key and value, every model
of it, against the :class:`~wheelrail.plan.checks.Limits` of a run), estimates the whole study
(``_StudyCost``: memory of its bookkeeping, of the Green's-function tables of all its speeds
and track variants and of its worker processes; its time with its workers) and refuses one
beyond the limits, all before any heavy work; reads a finished study or the sidecar of an
interrupted one (``out``, verified: :mod:`wheelrail.studies.store`), groups the variants of
``vary`` by what the track's Green's functions depend on (``_check_grid``: the Track
section, the time step, duration and positions of the tables), integrates the Green's
functions of all missing speeds [m/s] of each group once
(:func:`wheelrail.track.greens.moving_greens`), splits the missing runs into batches that share
one table (``_make_batches``, the slowest speeds first), runs them serially, on a local
process pool or on a Dask cluster (:mod:`wheelrail.studies.backends`), records every
finished batch (result arrays, sidecar, progress) and returns, and with ``out`` writes, the
Dataset (:mod:`wheelrail.studies.store`): forces in N, positions in m, speeds in m/s, impact
positions as fractions of a bay.

With ``track_loads`` every run also gives the extrema of its loads on the track (pad and
ballast forces [N], rail bending moment [N m]; :func:`wheelrail.track.loads.
fast_track_loads`, the post-process of :func:`wheelrail.simulate`): before the runs, the raw
point tables of each track variant are put into the cache folder (one integration per
variant where they are not cached yet; with ``cache=False`` a temporary folder of the
study's), from which every batch takes the tables of its time step
(:func:`wheelrail.studies.backends.point_tables`).
"""

from __future__ import annotations

import json
import math
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from ..assembly.assemble import compile_note
from ..plan.checks import Limits, check_model, estimate, sized_window
from ..core.jit import in_disk_cache
from ..core.stepping import run_fast
from ..plan.runplan import plan_run
from ..errors import ParameterError, StudyError, WheelrailWarning
from ..track.greens import cache_dir, greens_key, moving_greens, table_memory
from ..model.parameters import Model
from ..plan.track_loads import check_track_loads
from ..track.loads import points_memory, static_loads
from .backends import (_WORKER_GREENS_MAX, Backend, _cpu_count, _greens_folder, _PoolStarter,
                       _process_alive, _remove_folder, _remove_stale_folders, _run_dask,
                       _run_processes, _run_serial, check_scheduler_address, connect,
                       point_tables, unguarded_script)
from .grid import StudyGrid, apply_overrides, make_grid
from .progress import ProgressBar, _CallbackProgress, _greens_progress, _Quiet
from .store import (RESULT_VARIABLES, STATIC_LOAD_VARIABLES, TRACK_LOAD_RESULTS, _aside_path,
                    _count_lines, _dataset, _load_finished, _other_sidecars, _Recorder,
                    _remove_stale_tmp, _scan_sidecar, _Sidecar, _write_netcdf, force_limits,
                    sidecar_path, study_lock)

__all__ = ["sweep", "StudyInterrupted"]

_MAX_BATCH = 8          # runs per task at most
#: runs per task at most with track loads, whose tasks are larger: a process takes the point
#: tables and the steady state's influence lines of each table once (0.2-1 s), so the runs of
#: a table go to as few processes as the balance of the work allows
_MAX_LOADS_BATCH = 256

#: this process's bookkeeping of one run [bytes]: its indices, its values in a batch, the
#: result arrays and the Dataset (measured: 360 bytes for indices and batches)
_BYTES_PER_RUN = 600.0
#: one process with wheelrail loaded [bytes] (measured: 32 pool workers took 3.8 GB)
_PROCESS_MEMORY = 120.0 * 2 ** 20
#: the time of one run beyond its kernel [s]: building the model, the assembly, the result
#: (measured: a run of the coarse test model takes 1 ms in all, its kernel estimate 3.8 ms)
_SECONDS_PER_RUN = 1e-3
#: the track loads' post-process of a run over its kernel's estimated time [-] (measured
#: with the default model: a study with track loads takes 2.5 to 3.5 times as long as one
#: without, the point tables of each speed included; the kernel estimate is about 4 times
#: the kernel's time)
_TRACK_LOADS_COST = 2.0
#: point tables a process keeps (:data:`wheelrail.track.loads._MEMO_SIZE`)
_POINT_TABLES_KEPT = 4


def _greens_signature(m: Model) -> str:
    """What the moving Green's functions of ``m`` depend on, but the speed (one integration
    gives every speed): the key of :func:`wheelrail.track.greens.greens_key` at speed 0."""
    r = m.run
    return json.dumps(greens_key(m.track, 0.0, r.time_step, r.greens_duration, r.n_positions),
                      sort_keys=True)


def _fails_alike(model: Model, over: dict, exc: Exception, limits: Limits) -> bool:
    """Whether the run ``over`` without its varied values fails as it does with them (then
    the error is not the variant's and its message is not prefixed with it)."""
    try:
        check_model(apply_overrides(model, {k: v for k, v in over.items() if "." not in k}),
                    limits)
    except ParameterError as base:
        return str(base) == str(exc)
    return False


@dataclass
class _StudyCost:
    """The estimate of a whole study (``_check_grid``), before any work.

    Attributes
    ----------
    n_runs, n_computed : int
        Grid points and runs simulated (a round wheel's once for all depths).
    n_groups, n_tables : int
        Green's-function integrations (track variants) and tables (speeds x variants).
    run_memory : float, bytes
        Largest memory of one run (:func:`wheelrail.plan.checks.estimate`).
    tables_memory : float, bytes
        All tables together (the study's process holds them all).
    table_max : float, bytes
        The largest table.
    integration_memory : float, bytes
        Largest integration (all speeds of one variant at once).
    run_seconds : float, s
        All runs' time stepping on one core.
    greens_seconds : float, s
        All integrations (when none is cached), those of the point tables of the track
        loads included.
    points_memory : float, bytes
        With track loads: the point tables one process keeps and the raw tables it builds
        them from.
    """

    n_runs: int = 0
    n_computed: int = 0
    n_groups: int = 0
    n_tables: int = 0
    run_memory: float = 0.0
    tables_memory: float = 0.0
    table_max: float = 0.0
    integration_memory: float = 0.0
    run_seconds: float = 0.0
    greens_seconds: float = 0.0
    points_memory: float = 0.0

    def memory(self, n_workers: int, remote: bool = False) -> dict:
        """Parts of the study's memory [bytes] with ``n_workers`` local processes (1: serial
        in this process; ``remote``: on a Dask cluster, whose workers are not counted)."""
        parts = dict(
            runs=_PROCESS_MEMORY + self.n_runs * _BYTES_PER_RUN,
            tables=self.tables_memory + self.integration_memory + self.points_memory,
            workers=0.0)
        per_worker = (_PROCESS_MEMORY + self.run_memory + self.points_memory
                      + min(_WORKER_GREENS_MAX, self.n_tables) * self.table_max)
        if remote:
            pass
        elif n_workers <= 1:
            parts["runs"] += self.run_memory
        else:
            parts["workers"] = n_workers * per_worker
        parts["per_worker"] = per_worker
        return parts

    def seconds(self, n_workers: int) -> float:
        """Wall-clock time [s] with ``n_workers`` running at once."""
        return self.greens_seconds + self.run_seconds / max(1, n_workers)


def _check_grid(grid: StudyGrid, model: Model, limits: Limits):
    """Check the model of every (flat, depth, speed, variant) of the grid, before any work,
    and estimate the study.

    A round wheel is checked (and run) at the first depth only.  Returns ``(group_of,
    group_model, cost)``: the Green's-function group of every variant index (variants whose
    track, time step, table length and positions agree share a group), a model of each
    group (its track and run settings are the group's) and the :class:`_StudyCost`.
    """
    group_of: dict[tuple, int] = {}
    group_model: dict[int, Model] = {}
    signatures: dict[str, int] = {}
    cost = _StudyCost(n_runs=grid.n_runs, n_computed=grid.n_computed)
    n_pos = len(grid.positions)
    for vidx in grid.variant_indices():
        where = ", ".join(f"{k} = {v!r}" for k, v in grid.variant(vidx).items())
        first = est = None
        for a in range(len(grid.flats)):
            for b in range(len(grid.depths)):
                if grid.source((a, b, 0, 0)) != (a, b, 0, 0):
                    continue                  # a round wheel: its run at the first depth
                for c in range(len(grid.speeds)):
                    over = grid.overrides((a, b, c, 0, *vidx))
                    try:
                        m = apply_overrides(model, over)
                        check_model(m, limits)
                        if grid.track_loads is not None:
                            _check_loads_at(grid, model, (a, b, c), vidx, limits)
                    except ParameterError as exc:
                        if not where or _fails_alike(model, over, exc, limits):
                            raise
                        raise ParameterError(f"vary {where}: {exc}") from None
                    est = estimate(m)
                    cost.run_memory = max(cost.run_memory, est.memory)
                    kernel = est.seconds - est.greens_seconds
                    if grid.track_loads is not None:
                        kernel *= 1.0 + _TRACK_LOADS_COST
                    cost.run_seconds += n_pos * (kernel + _SECONDS_PER_RUN)
                    first = m if first is None else first
        sig = _greens_signature(first)
        gid = signatures.setdefault(sig, len(signatures))
        group_of[vidx] = gid
        if gid not in group_model:
            group_model[gid] = first
            r, n_speeds = first.run, len(grid.speeds)
            table = table_memory(r.time_step, r.greens_duration, r.n_positions)
            cost.n_groups += 1
            cost.n_tables += n_speeds
            cost.tables_memory += n_speeds * table
            cost.table_max = max(cost.table_max, table)
            cost.integration_memory = max(cost.integration_memory,
                                          n_speeds * est.greens_memory)
            cost.greens_seconds += est.greens_seconds
            if grid.track_loads is not None:
                cost.greens_seconds += est.greens_seconds / n_speeds   # one more integration
                cost.points_memory = max(cost.points_memory,
                                         _points_memory(first, grid.track_loads))
    return group_of, group_model, cost


def _check_loads_at(grid: StudyGrid, model: Model, abc, vidx, limits: Limits) -> None:
    """:func:`wheelrail.plan.track_loads.check_track_loads` of the runs (flat a, depth b, speed c)
    of a variant at its first and last impact position (the stretch the runs cover moves
    with it)."""
    order = np.argsort(grid.positions)
    for d in sorted({int(order[0]), int(order[-1])}):
        check_track_loads(apply_overrides(model, grid.overrides((*abc, d, *vidx))),
                          grid.track_loads, limits=limits)


def _points_memory(model: Model, spec) -> float:
    """Memory [bytes] of the track loads' point tables in one worker process
    (:func:`wheelrail.track.loads.points_memory`, ``_POINT_TABLES_KEPT`` kept at once)."""
    return points_memory(model, spec, kept=_POINT_TABLES_KEPT)


def _static_loads(grid: StudyGrid, model: Model) -> dict:
    """The static loads of a study with track loads over its varied dimensions: for each of
    :data:`~wheelrail.studies.store.STATIC_LOAD_VARIABLES` the highest over the points of
    :func:`wheelrail.track.loads.static_loads` [N, N m] of each variant."""
    shape = grid.shape[4:]
    out = {name: np.empty(shape) for name in STATIC_LOAD_VARIABLES}
    for vidx in grid.variant_indices():
        m = apply_overrides(model, grid.overrides((0, 0, 0, 0, *vidx)))
        values = static_loads(m, grid.track_loads)
        for name, (q, _, _) in STATIC_LOAD_VARIABLES.items():
            out[name][vidx] = float(np.max(values[q]))
    return out


def _points_folder(cache):
    """Where the study's raw point tables go: the cache folder (``cache`` True: the user's,
    :func:`wheelrail.track.greens.cache_dir`; a path), or None for a temporary folder."""
    if cache is False or cache is None:
        return None
    return str(cache_dir() if cache is True else Path(cache))


def _gib(x: float) -> str:
    return f"{x / 2 ** 30:.3g} GiB"


def _check_memory(cost: _StudyCost, limits: Limits, n_workers: int, remote: bool) -> None:
    """Raise ParameterError if the study needs more memory than ``limits.study_memory``."""
    parts = cost.memory(n_workers, remote)
    total = parts["runs"] + parts["tables"] + parts["workers"]
    if total <= limits.study_memory:
        return
    what = [f"{cost.n_runs:,} runs ({_gib(parts['runs'])} for this process, their values "
            f"and results)"]
    if cost.n_tables:
        what.append(f"{cost.n_tables:,} tables of Green's functions ({cost.n_groups} track "
                    f"variant(s) x {cost.n_tables // cost.n_groups} speed(s), with their "
                    f"integration {_gib(parts['tables'])})")
    if parts["workers"]:
        what.append(f"{n_workers} worker processes of about {_gib(parts['per_worker'])} each")
    raise ParameterError(
        f"the study needs about {_gib(total)} of memory, more than the limit of "
        f"{_gib(limits.study_memory)}: {', '.join(what)}; use fewer speeds, impact positions, "
        f"depths or varied values, fewer workers (workers=, --workers), or raise the limit "
        f"(Limits(study_memory=...), --max-memory)")


def _hms(seconds: float) -> str:
    h, r = divmod(int(round(seconds)), 3600)
    return f"{h} h {r // 60:02d} min" if h else f"{r // 60} min {r % 60:02d} s"


def _check_time(cost: _StudyCost, limits: Limits, n_workers: int) -> None:
    """Raise ParameterError if the study would take longer than ``limits.study_seconds``."""
    total = cost.seconds(n_workers)
    if total <= limits.study_seconds:
        return
    per_run = cost.run_seconds / max(cost.n_computed, 1)
    raise ParameterError(
        f"the study would take about {_hms(total)} ({total:.3g} s) with {n_workers} "
        f"worker(s), more than the limit of {limits.study_seconds:g} s: {cost.n_computed:,} "
        f"runs of about {per_run:.2g} s each on one core and {cost.n_groups} Green's-function "
        f"integration(s) of {cost.greens_seconds:.3g} s in all; use fewer speeds, impact "
        f"positions, depths or varied values, a shorter run (Run.run_in, Run.run_out) or "
        f"shorter Green's functions (Run.greens_duration), more workers, or raise the limit "
        f"(Limits(study_seconds=...), --max-time)")


def _make_batches(grid: StudyGrid, todo, n_workers: int, group_of):
    """Batches of runs that share a table (one speed of one Green's-function group), keyed
    (group, speed index); the slowest speeds (most time steps) first.

    At most :data:`_MAX_BATCH` runs a batch, 16 batches per worker; with track loads about
    4 batches per worker, from :data:`_MAX_BATCH` to :data:`_MAX_LOADS_BATCH` runs each (a
    table's runs in one batch where the study has 4 tables per worker or more).
    """
    by_table: dict[tuple, list] = {}
    for idx in todo:
        by_table.setdefault((group_of[idx[4:]], idx[2]), []).append(idx)
    size = max(1, min(_MAX_BATCH, math.ceil(len(todo) / (16 * max(n_workers, 1)))))
    if grid.track_loads is not None:
        size = max(size, min(_MAX_LOADS_BATCH, math.ceil(len(todo) / (4 * max(n_workers, 1)))))
    batches = []
    for gk in sorted(by_table, key=lambda g: (grid.speeds[g[1]], g[0])):
        runs = [(idx, grid.overrides(idx)) for idx in by_table[gk]]
        for k in range(0, len(runs), size):
            batches.append((gk, runs[k:k + size]))
    return batches


def _n_workers(workers) -> int:
    """The local workers [-]: ``workers`` (default one per core), at most one per core (a
    warning says so)."""
    cores = _cpu_count()
    if workers is None:
        return cores
    if workers > cores:
        warnings.warn(f"workers = {workers} is more than the {cores} CPU core(s) this process "
                      f"may run on; using {cores} worker(s)", WheelrailWarning, stacklevel=3)
        return cores
    return int(workers)


def _check_out(out: Path, finished, overwrite: bool) -> None:
    """Raise ParameterError if ``out`` holds something the study must not overwrite."""
    if finished.status == "foreign" and (not overwrite or out.is_dir()):
        fix = ("give another file" if out.is_dir() else
               "give another file or overwrite=True (--overwrite) to replace it")
        raise ParameterError(f"out = {str(out)!r}: {finished.why}; {fix}")


def _open_sidecar(side: Path, key: str, grid: StudyGrid, limit):
    """The verified finished runs of the study's sidecar and the sidecar to append to.

    A sidecar that is not intact (its header damaged or of another study, or records that
    fail their check) gives a warning; the records verified as this study's are kept, the
    file is rewritten with them and, when some of its lines were not used, first moved
    aside (``NAME.damaged``), so that no finished run is lost silently.
    """
    names = _result_names(grid)
    scan = _scan_sidecar(side, key, grid.shape, limit, len(names))
    if scan is None:
        return {}, _Sidecar(side, key, grid.shape, valid=False, dims=grid.dims, names=names)
    done = {i: v for i, v in scan.runs.items() if grid.source(i) == i}
    sidecar = _Sidecar(side, key, grid.shape, valid=scan.clean, dims=grid.dims, names=names)
    if scan.clean:
        return done, sidecar
    what = []
    if scan.header == "damaged":
        what.append("its header is damaged")
    elif scan.header == "schema":
        what.append("it was written by another version of wheelrail (another sidecar schema)")
    elif scan.header == "other":
        what.append("its header names another study")
    if scan.rejected:
        n, why = scan.rejected[0]
        what.append(f"{len(scan.rejected)} of its {scan.n_lines} records failed their check "
                    f"(line {n}: {why})")
    aside = None
    if scan.rejected:
        aside = _aside_path(side)
        side.replace(aside)
    sidecar.rewrite(done)
    kept = f"; the file as it was is kept as {aside}" if aside is not None else ""
    warnings.warn(f"the sidecar {side}: {' and '.join(what)}; resuming the {len(done)} "
                  f"records verified as this study's, the other runs are computed again{kept}",
                  WheelrailWarning, stacklevel=3)
    return done, sidecar


def _result_names(grid: StudyGrid) -> tuple:
    """The numbers of one run of the study: :data:`~wheelrail.studies.store.RESULT_VARIABLES`
    and, with track loads, :data:`~wheelrail.studies.store.TRACK_LOAD_RESULTS`."""
    if grid.track_loads is None:
        return RESULT_VARIABLES
    return RESULT_VARIABLES + tuple(TRACK_LOAD_RESULTS)


def _remove_other_sidecars(out: Path, key: str) -> None:
    """Remove the sidecars of other (unfinished) studies of ``out`` once this one is in it:
    they could only be resumed by overwriting it.  A warning names each and its runs."""
    for p in _other_sidecars(out, key):
        n = _count_lines(p)
        try:
            p.unlink()
        except OSError:
            continue
        warnings.warn(f"removed {p.name}, the sidecar of an unfinished study with other "
                      f"arguments ({n} finished run(s)) that also wrote to {out}: it now holds "
                      f"this study", WheelrailWarning, stacklevel=3)


class StudyInterrupted(KeyboardInterrupt):
    """A study stopped by Ctrl-C: its message says how many runs are saved and how to resume."""


def sweep(model: Model | None = None, *, speeds, positions, flats=("rounded",), depths=None,
          length=None, length_ratio=None, vary=None, workers=None, client=None, scheduler=None,
          out=None, overwrite=False, limits=None, progress=True, cache=True,
          track_loads=False) -> xr.Dataset:
    """Run a parameter study over flat type, depth, speed, impact position and any model field.

    Parameters
    ----------
    model : Model, optional
        Base model (default the paper's); every other parameter is taken from it.
    speeds : float or sequence of float, m/s
        Train speeds v.
    positions : int or sequence of float, -
        Impact positions, fractions of a sleeper bay from a sleeper in [0, 1), or their
        number n (evenly spread: i / n).
    flats : str, FlatKind or sequence of them
        Flat types (``"new"``, ``"rounded"``, ``"none"``).  The depth does not enter a round
        wheel's (``"none"``) run: it is run at the first depth and its numbers are those of
        every depth.
    depths : float or sequence of float, m, optional
        Flat depths d; default the model's.
    length : float, m, optional
        True length of the rounded flats; default the model's.
    length_ratio : float, -, optional
        Instead of ``length``: rounded length l = length_ratio * l0(d), l0 the length of the
        new flat of the same depth (:func:`wheelrail.new_flat_length`).
    vary : mapping of str to sequence of float, SI, optional
        Further model fields to vary, ``{"SECTION.FIELD": values}``, e.g.
        ``{"track.pad_stiffness": [60e6, 120e6, 240e6], "wheel.preload": [80e3, 117.7e3]}``:
        any numerical field of the sections wheel, track, contact and run
        (:func:`wheelrail.studies.vary_keys`) except those the grid sets (run.speed,
        run.impact_position, flat.kind, flat.depth, flat.length: use their own arguments).
        Every key is a further dimension of the result, named by the key, after
        ``position``.  The track's Green's functions are integrated once per distinct track
        variant (Track fields, run.time_step, run.greens_duration, run.n_positions), for all
        speeds at once, and shared by the variants of the other sections.
    workers : int, optional
        Local worker processes; default one per core; 1 runs serially in this process; more
        than the cores this process may run on are capped at them (with a warning).
        Ignored with a Dask cluster.  The workers are started with ``forkserver`` (or
        ``spawn``), so a script that calls :func:`sweep` must guard its top level with
        ``if __name__ == "__main__":``.
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    scheduler : str, optional
        Address of a Dask scheduler (``"tcp://HOST:PORT"``) to connect to; checked before
        any work (:func:`wheelrail.studies.backends.check_scheduler_address`), and a
        scheduler that does not answer within
        :data:`~wheelrail.studies.backends.SCHEDULER_TIMEOUT` (5 s) is an error.
    out : str or Path, optional
        NetCDF file for the result.  Enables resuming: finished runs go to a sidecar file
        next to it (see :mod:`wheelrail.studies`); a complete study already in ``out`` is
        read (after its checksum and numbers are verified), not recomputed.  Once the study
        is in ``out``, the sidecars of other unfinished studies of ``out`` are removed (with
        a warning).
    overwrite : bool
        Whether ``out`` may be replaced when it holds another study or another file (else
        that is an error, before any work).  A damaged copy of this same study is always
        recomputed and replaced (with a warning).
    limits : Limits, optional
        How much one run (:func:`wheelrail.plan.checks.check_model`) and the whole study may
        take (``study_memory``: this process, the tables of all speeds and track variants,
        the local workers; ``study_seconds``: the estimated wall-clock time); default
        :class:`~wheelrail.plan.checks.Limits`.
    progress : bool or callable
        True: a progress bar on stderr; a callable is called as ``progress(done, total)``
        after every finished batch.
    cache : bool or path
        Green's function cache (see :func:`wheelrail.track.greens.moving_greens`); with
        ``track_loads`` also of the raw point tables (``points-*.npz``; with False a
        temporary folder of the study's, removed when it ends).
    track_loads : bool or TrackLoads
        Also reduce the loads on the track of every run (the post-process of
        :func:`wheelrail.simulate` with ``track_loads``, whose numbers they are): True for
        the default points (the sleepers at x = -L_S, 0, L_S, 2 L_S around the impact bay
        and the rail above them and at their midspans), or a
        :class:`~wheelrail.track.loads.TrackLoads` naming them [m]; every model of the grid
        is checked for them (:func:`wheelrail.plan.track_loads.check_track_loads`) before any
        work.  A study with track loads takes about 2.5 to 3.5 times as long as one without
        (the point tables of every speed and each run's loads), and a further
        Green's-function integration per track variant where the point tables are not
        cached.

    Returns
    -------
    xarray.Dataset
        Dimensions (flat, depth, speed, position), each of length 1 where a value is fixed,
        followed by one per key of ``vary``; variables ``max_force`` [N], ``min_force`` [N],
        ``loss_of_contact`` (bool) and ``x_max_force`` [m], with ``track_loads`` also
        ``max_pad_force``, ``min_pad_force``, ``max_ballast_force`` [N] and
        ``max_bending_moment`` [N m] (over the points and the run), and over the varied
        dimensions only ``static_pad_force``, ``static_ballast_force`` [N] and
        ``static_bending_moment`` [N m] (the highest static value of the points under the
        preload above them; the points [m] in ``attrs["track_load_sleepers"]`` and
        ``attrs["track_load_rail_points"]``); coordinates ``flat``, ``depth``
        [m], ``speed`` [m/s], ``position`` [-], ``length`` (flat, depth) [m] (and
        ``wheel.radius`` when it is varied), one per varied key (SI, with the field's
        ``units`` and ``long_name``); the model's parameters (but those the grid sets or
        varies), the study's hash (``study_key``) and the checksum of its numbers
        (``study_checksum``, :func:`wheelrail.studies.study_checksum`) in ``attrs``.

    Raises
    ------
    ParameterError
        An argument, a varied key or value or a model of the grid is invalid, a run or the
        whole study needs more than ``limits`` allow, ``out`` holds another study or
        file, or another running study writes to ``out`` (its lock file ``.NAME.lock``; all
        before any heavy work).
    NumericalInstabilityError
        A run diverged (the finished runs are kept in the sidecar).
    StudyError
        The scheduler does not answer, a worker process died, a task was cancelled or runs
        are missing (the finished runs are kept in the sidecar).

    Warns
    -----
    WheelrailWarning
        ``workers`` above the cores (capped); a call from a script's top level outside
        ``if __name__ == "__main__":`` (run serially); a damaged sidecar (its verified records are
        resumed) or a damaged finished study in ``out`` (recomputed); the sidecar of another
        unfinished study of ``out`` removed.
    """
    model = Model() if model is None else model
    if not isinstance(model, Model):
        raise ParameterError(f"model must be a wheelrail.Model, got {type(model).__name__}")
    if client is not None and scheduler is not None:
        raise ParameterError("give either client or scheduler, not both")
    if workers is not None and (isinstance(workers, bool) or not isinstance(
            workers, (int, np.integer)) or workers < 1):
        raise ParameterError(f"workers = {workers!r} must be an integer >= 1")
    limits = Limits() if limits is None else limits
    if not isinstance(limits, Limits):
        raise ParameterError(f"limits must be a wheelrail.plan.checks.Limits, got "
                             f"{type(limits).__name__}")
    if not isinstance(overwrite, bool):
        raise ParameterError(f"overwrite = {overwrite!r} must be True or False")
    if scheduler is not None:
        scheduler = check_scheduler_address(scheduler)
    remote = client is not None or scheduler is not None
    n_local = 1 if remote else _n_workers(workers)
    if "new" in [str(getattr(f, "value", f)) for f in np.atleast_1d(flats)]:
        # a default window is sized for the deepest new flat, as in a single run
        model = sized_window(model, [float(d) for d in np.atleast_1d(depths)]
                             if depths is not None else ())
    grid = make_grid(model, speeds=speeds, positions=positions, flats=flats, depths=depths,
                     length=length, length_ratio=length_ratio, vary=vary,
                     track_loads=track_loads)
    # every model is valid and the study fits, before any work (the grid's bookkeeping
    # first: it alone can be too much, and checking every model of a huge grid takes long)
    _check_memory(_StudyCost(n_runs=grid.n_runs), limits, 1, True)
    group_of, group_model, cost = _check_grid(grid, model, limits)
    n_busy = min(n_local, grid.n_computed)         # no more workers than runs are started
    _check_memory(cost, limits, n_busy, remote)
    if not remote:
        _check_time(cost, limits, n_busy)
    key = grid.key(model)
    limit = force_limits(grid, model)
    _remove_stale_folders()             # the temporary folders of killed studies

    total = grid.n_computed
    if progress is True:
        stream = sys.stderr
        make_bar = lambda done: ProgressBar(total, done, stream=stream)  # noqa: E731
        greens_progress = lambda: _greens_progress(stream)  # noqa: E731  (one per integration)
    elif callable(progress):
        make_bar = lambda done: _CallbackProgress(progress, total, done)  # noqa: E731
        greens_progress = lambda: None  # noqa: E731
    else:
        make_bar = lambda done: _Quiet()  # noqa: E731
        greens_progress = lambda: None  # noqa: E731

    sidecar = lock = None
    done = {}
    if out is not None:
        out = Path(out)
        lock = study_lock(out, _process_alive)     # a second study on out: refused
        try:
            finished = _load_finished(out, key, grid, limit)
            _check_out(out, finished, overwrite)
            if finished.status == "ok":
                lock.release()
                if progress is True:
                    sys.stderr.write(f"sweep: {out} holds this study already "
                                     f"({grid.n_runs} runs)\n")
                return finished.ds
            if finished.status == "damaged":
                warnings.warn(f"{out} holds this study, but {finished.why}: it is computed "
                              f"again and replaced", WheelrailWarning, stacklevel=2)
            _remove_stale_tmp(out, _process_alive)
            done, sidecar = _open_sidecar(sidecar_path(out, key), key, grid, limit)
        except BaseException:
            lock.release()
            raise

    bar = make_bar(len(done))
    rec = _Recorder(grid.shape, sidecar, bar, _result_names(grid))
    for idx, values in done.items():
        rec.put(idx, values)
    todo = [idx for idx in grid.computed_indices() if not rec.have[idx]]
    extra = dict(runs_resumed=len(done), greens_time_s=0.0, runs_time_s=0.0)
    own_client = None
    pool = None
    loads = points_tmp = None
    try:
        if todo:
            if progress is True and done:
                bar.message(f"sweep: resuming, {len(done)} of {total} runs already done")
            if client is None and scheduler is not None:
                client = own_client = connect(scheduler)
            if client is not None:
                backend = Backend.DASK
                n_threads = max(1, sum(client.nthreads().values()))
                _check_time(cost, limits, n_threads)
                batches = _make_batches(grid, todo, n_threads, group_of)
            else:
                batches = _make_batches(grid, todo, n_local, group_of)
                n = min(n_local, len(batches))
                script = unguarded_script() if n > 1 else None
                if script is not None:           # workers would run the script again
                    warnings.warn(f"sweep runs serially: {script} calls it outside `if "
                                  f"__name__ == \"__main__\":`, and each worker process would "
                                  f"run the script again; put the call under that guard to "
                                  f"use {n} workers", WheelrailWarning, stacklevel=2)
                    n = 1
                backend = Backend.SERIAL if n <= 1 else Backend.PROCESSES
                if backend is Backend.PROCESSES:
                    pool = _PoolStarter(n)
            needed: dict[int, set] = {}          # speed indices of each group's missing runs
            for gid, si in {gk for gk, _ in batches}:
                needed.setdefault(gid, set()).add(si)
            if progress is True and len(needed) > 1:
                bar.message(f"sweep: Green's functions of {len(needed)} track variants")
            t0 = time.perf_counter()
            greens = {}
            for gid in sorted(needed):
                gm, speed_ids = group_model[gid], sorted(needed[gid])
                r = gm.run
                mgs = moving_greens(gm.track, [grid.speeds[i] for i in speed_ids], r.time_step,
                                    r.greens_duration, r.n_positions, cache=cache,
                                    progress=greens_progress(),
                                    sample_dts=[plan_run(gm.replace(speed=grid.speeds[i])).dt
                                                for i in speed_ids])   # steady start: N per bay
                greens.update({(gid, si): mg for si, mg in zip(speed_ids, mgs)})
            extra["greens_time_s"] = time.perf_counter() - t0
            if grid.track_loads is not None:
                t0 = time.perf_counter()
                folder = _points_folder(cache)
                if folder is None:
                    folder = points_tmp = str(_greens_folder())
                for gid in sorted(needed):     # the raw tables of each track variant, once
                    si = min(needed[gid])
                    point_tables(group_model[gid].replace(speed=grid.speeds[si]),
                                 grid.track_loads, folder, greens[(gid, si)],
                                 progress=greens_progress())
                loads = (grid.track_loads, folder)
                extra["track_load_tables_time_s"] = time.perf_counter() - t0
            if backend is not Backend.DASK and in_disk_cache(run_fast) is False:
                compile_note("run_fast")      # in each worker: the first runs wait for it
            t1 = time.perf_counter()
            bar.restart()
            if backend is Backend.DASK:
                _run_dask(greens, model, batches, client, rec, loads)
            elif backend is Backend.PROCESSES:
                _run_processes(greens, model, batches, pool.get(), rec, loads)
            else:
                _run_serial(greens, model, batches, rec, loads)
            extra["backend"] = backend.value
            extra["runs_time_s"] = time.perf_counter() - t1
    except KeyboardInterrupt:
        if lock is not None:
            lock.release()
        saved = len(done) + rec.computed
        if sidecar is not None:
            said = (f"{saved} of {total} runs are saved in {sidecar.path.name} beside {out}; "
                    f"run the same study again (the same command or arguments) to resume "
                    f"from them")
        else:
            said = (f"{rec.computed} of {total} runs were done and are not saved (no out, "
                    f"--out); give one to make a study resumable")
        raise StudyInterrupted(said) from None
    except BaseException:
        if lock is not None:
            lock.release()
        raise
    finally:
        if pool is not None:
            pool.shutdown()
        if points_tmp is not None:
            _remove_folder(Path(points_tmp))
        bar.close()
        if sidecar is not None:
            sidecar.close()
        if own_client is not None:
            own_client.close()
    try:
        extra["runs_computed"] = rec.computed
        rec.broadcast_round(grid)
        if not rec.have.all():
            raise StudyError(f"{int((~rec.have).sum())} runs of the study are missing")
        static = None if grid.track_loads is None else _static_loads(grid, model)
        ds = _dataset(grid, model, rec.arrays, key, extra, static)
        if out is not None:
            _write_netcdf(ds, out)
            try:
                sidecar_path(out, key).unlink()
            except FileNotFoundError:
                pass
            _remove_other_sidecars(out, key)
    finally:
        if lock is not None:
            lock.release()
    return ds
