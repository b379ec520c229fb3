"""The parameter study itself: :func:`sweep`.

:func:`sweep` validates the grid (every varied key and value, every model of it, before any
heavy work), reads a finished study or the sidecar of an interrupted one (``out``), groups
the variants of ``vary`` by what the track's Green's functions depend on
(``_check_grid``: the Track section, the time step, duration and positions of the
tables), integrates the Green's functions of all missing speeds [m/s] of each group once
(:func:`wheelrail.greens.moving_greens`), splits the missing runs into batches that share
one table (``_make_batches``, the slowest speeds first), runs them serially, on a local
process pool or on a Dask cluster
(:mod:`wheelrail.studies.backends`), records every finished batch (result arrays, sidecar,
progress) and returns, and with ``out`` writes, the Dataset (:mod:`wheelrail.studies.store`):
forces in N, positions in m, speeds in m/s, impact positions as fractions of a bay.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import xarray as xr

from ..assembly import check_model
from ..errors import ParameterError, StudyError
from ..greens import greens_key, moving_greens
from ..parameters import Model
from .backends import Backend, _cpu_count, _PoolStarter, _run_dask, _run_processes, _run_serial
from .grid import StudyGrid, apply_overrides, make_grid
from .progress import ProgressBar, _CallbackProgress, _greens_progress, _Quiet
from .store import (_dataset, _load_finished, _Recorder, _Sidecar, _write_netcdf, read_sidecar,
                    sidecar_path)

__all__ = ["sweep"]

_MAX_BATCH = 8          # runs per task at most


def _greens_signature(m: Model) -> str:
    """What the moving Green's functions of ``m`` depend on, but the speed (one integration
    gives every speed): the key of :func:`wheelrail.greens.greens_key` at speed 0."""
    r = m.run
    return json.dumps(greens_key(m.track, 0.0, r.time_step, r.greens_duration, r.n_positions),
                      sort_keys=True)


def _fails_alike(model: Model, over: dict, exc: Exception) -> bool:
    """Whether the run ``over`` without its varied values fails as it does with them (then
    the error is not the variant's and its message is not prefixed with it)."""
    try:
        check_model(apply_overrides(model, {k: v for k, v in over.items() if "." not in k}))
    except ParameterError as base:
        return str(base) == str(exc)
    return False


def _check_grid(grid: StudyGrid, model: Model):
    """Check the model of every (flat, depth, speed, variant) of the grid, before any work.

    Returns ``(group_of, group_model)``: the Green's-function group of every variant index
    (variants whose track, time step, table length and positions agree share a group) and a
    model of each group (its track and run settings are the group's).
    """
    group_of: dict[tuple, int] = {}
    group_model: dict[int, Model] = {}
    signatures: dict[str, int] = {}
    for vidx in grid.variant_indices():
        where = ", ".join(f"{k} = {v!r}" for k, v in grid.variant(vidx).items())
        first = None
        for a in range(len(grid.flats)):
            for b in range(len(grid.depths)):
                for c in range(len(grid.speeds)):
                    over = grid.overrides((a, b, c, 0, *vidx))
                    try:
                        m = apply_overrides(model, over)
                        check_model(m)
                    except ParameterError as exc:
                        if not where or _fails_alike(model, over, exc):
                            raise
                        raise ParameterError(f"vary {where}: {exc}") from None
                    first = m if first is None else first
        sig = _greens_signature(first)
        gid = signatures.setdefault(sig, len(signatures))
        group_of[vidx] = gid
        group_model.setdefault(gid, first)
    return group_of, group_model


def _make_batches(grid: StudyGrid, todo, n_workers: int, group_of):
    """Batches of runs that share a table (one speed of one Green's-function group), keyed
    (group, speed index); the slowest speeds (most time steps) first."""
    by_table: dict[tuple, list] = {}
    for idx in todo:
        by_table.setdefault((group_of[idx[4:]], idx[2]), []).append(idx)
    size = max(1, min(_MAX_BATCH, math.ceil(len(todo) / (16 * max(n_workers, 1)))))
    batches = []
    for gk in sorted(by_table, key=lambda g: (grid.speeds[g[1]], g[0])):
        runs = [(idx, grid.overrides(idx)) for idx in by_table[gk]]
        for k in range(0, len(runs), size):
            batches.append((gk, runs[k:k + size]))
    return batches


def sweep(model: Model | None = None, *, speeds, positions, flats=("rounded",), depths=None,
          length=None, length_ratio=None, vary=None, workers=None, client=None, scheduler=None,
          out=None, progress=True, cache=True) -> xr.Dataset:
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
        Flat types (``"new"``, ``"rounded"``, ``"none"``).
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
        Local worker processes; default one per core; 1 runs serially in this process.
        Ignored with a Dask cluster.  The workers are started with ``forkserver`` (or
        ``spawn``), so a script that calls :func:`sweep` must guard its top level with
        ``if __name__ == "__main__":``.
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    scheduler : str, optional
        Address of a Dask scheduler (``"tcp://HOST:PORT"``) to connect to.
    out : str or Path, optional
        NetCDF file for the result.  Enables resuming: finished runs go to a sidecar file
        next to it (see :mod:`wheelrail.studies`); a complete study already in ``out`` is read,
        not recomputed.
    progress : bool or callable
        True: a progress bar on stderr; a callable is called as ``progress(done, total)``
        after every finished batch.
    cache : bool or path
        Green's function cache (see :func:`wheelrail.greens.moving_greens`).

    Returns
    -------
    xarray.Dataset
        Dimensions (flat, depth, speed, position), each of length 1 where a value is fixed,
        followed by one per key of ``vary``; variables ``max_force`` [N], ``min_force`` [N],
        ``loss_of_contact`` (bool) and ``x_max_force`` [m]; coordinates ``flat``, ``depth``
        [m], ``speed`` [m/s], ``position`` [-], ``length`` (flat, depth) [m] (and
        ``wheel.radius`` when it is varied), one per varied key (SI, with the field's
        ``units`` and ``long_name``); the model's parameters (but those the grid sets or
        varies) and the study's hash (``study_key``) in ``attrs``.

    Raises
    ------
    ParameterError
        An argument, a varied key or value or a model of the grid is invalid (before any
        heavy work).
    NumericalInstabilityError
        A run diverged (the finished runs are kept in the sidecar).
    StudyError
        A worker process died, a task was cancelled or runs are missing (the finished runs
        are kept in the sidecar).
    """
    model = Model() if model is None else model
    if not isinstance(model, Model):
        raise ParameterError(f"model must be a wheelrail.Model, got {type(model).__name__}")
    if client is not None and scheduler is not None:
        raise ParameterError("give either client or scheduler, not both")
    if workers is not None and (isinstance(workers, bool) or int(workers) != workers or workers < 1):
        raise ParameterError(f"workers = {workers!r} must be an integer >= 1")
    grid = make_grid(model, speeds=speeds, positions=positions, flats=flats, depths=depths,
                     length=length, length_ratio=length_ratio, vary=vary)
    group_of, group_model = _check_grid(grid, model)   # every model is valid, before work
    key = grid.key(model)

    if progress is True:
        stream = sys.stderr
        make_bar = lambda done: ProgressBar(grid.n_runs, done, stream=stream)  # noqa: E731
        greens_progress = lambda: _greens_progress(stream)  # noqa: E731  (one per integration)
    elif callable(progress):
        make_bar = lambda done: _CallbackProgress(progress, grid.n_runs, done)  # noqa: E731
        greens_progress = lambda: None  # noqa: E731
    else:
        make_bar = lambda done: _Quiet()  # noqa: E731
        greens_progress = lambda: None  # noqa: E731

    sidecar = None
    done = {}
    if out is not None:
        out = Path(out)
        finished = _load_finished(out, key)
        if finished is not None:
            if progress is True:
                sys.stderr.write(f"sweep: {out} holds this study already ({grid.n_runs} runs)\n")
            return finished
        side = sidecar_path(out, key)
        found = read_sidecar(side, key, grid.shape)
        done = found or {}
        sidecar = _Sidecar(side, key, grid.shape, valid=found is not None, dims=grid.dims)

    bar = make_bar(len(done))
    rec = _Recorder(grid.shape, sidecar, bar)
    for idx, values in done.items():
        rec.put(idx, values)
    todo = [idx for idx in grid.indices() if not rec.have[idx]]
    extra = dict(runs_resumed=len(done), greens_time_s=0.0, runs_time_s=0.0)
    own_client = None
    pool = None
    try:
        if todo:
            if progress is True and done:
                bar.message(f"sweep: resuming, {len(done)} of {grid.n_runs} runs already done")
            if client is None and scheduler is not None:
                from distributed import Client

                client = own_client = Client(scheduler, set_as_default=False)
            if client is not None:
                backend = Backend.DASK
                batches = _make_batches(grid, todo, max(1, sum(client.nthreads().values())),
                                        group_of)
            else:
                n = _cpu_count() if workers is None else int(workers)
                batches = _make_batches(grid, todo, n, group_of)
                n = min(n, len(batches))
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
                                    progress=greens_progress())
                greens.update({(gid, si): mg for si, mg in zip(speed_ids, mgs)})
            extra["greens_time_s"] = time.perf_counter() - t0
            t1 = time.perf_counter()
            bar.restart()
            if backend is Backend.DASK:
                _run_dask(greens, model, batches, client, rec)
            elif backend is Backend.PROCESSES:
                _run_processes(greens, model, batches, pool.get(), rec)
            else:
                _run_serial(greens, model, batches, rec)
            extra["backend"] = backend.value
            extra["runs_time_s"] = time.perf_counter() - t1
    finally:
        if pool is not None:
            pool.shutdown()
        bar.close()
        if sidecar is not None:
            sidecar.close()
        if own_client is not None:
            own_client.close()
    extra["runs_computed"] = rec.computed
    if not rec.have.all():
        raise StudyError(f"{int((~rec.have).sum())} runs of the study are missing")
    ds = _dataset(grid, model, rec.arrays, key, extra)
    if out is not None:
        _write_netcdf(ds, out)
        try:
            sidecar_path(out, key).unlink()
        except FileNotFoundError:
            pass
    return ds
