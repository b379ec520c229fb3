"""The parameter study itself: :func:`sweep`.

:func:`sweep` validates the grid (every model of it, before any heavy work), reads a
finished study or the sidecar of an interrupted one (``out``), integrates the Green's
functions of all missing speeds [m/s] once (:func:`wheelrail.greens.moving_greens`), splits
the missing runs into batches at one speed (``_make_batches``, the slowest speeds first),
runs them serially, on a local process pool or on a Dask cluster
(:mod:`wheelrail.studies.backends`), records every finished batch (result arrays, sidecar,
progress) and returns, and with ``out`` writes, the Dataset (:mod:`wheelrail.studies.store`):
forces in N, positions in m, speeds in m/s, impact positions as fractions of a bay.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import xarray as xr

from ..assembly import check_model
from ..errors import ParameterError, StudyError
from ..greens import moving_greens
from ..parameters import Model
from .backends import Backend, _cpu_count, _PoolStarter, _run_dask, _run_processes, _run_serial
from .grid import StudyGrid, make_grid
from .progress import ProgressBar, _CallbackProgress, _greens_progress, _Quiet
from .store import (_dataset, _load_finished, _Recorder, _Sidecar, _write_netcdf, read_sidecar,
                    sidecar_path)

__all__ = ["sweep"]

_MAX_BATCH = 8          # runs per task at most


def _make_batches(grid: StudyGrid, todo, n_workers: int):
    """Batches of runs at one speed, the slowest speeds (most time steps) first."""
    by_speed: dict[int, list] = {}
    for idx in todo:
        by_speed.setdefault(idx[2], []).append(idx)
    size = max(1, min(_MAX_BATCH, math.ceil(len(todo) / (16 * max(n_workers, 1)))))
    batches = []
    for si in sorted(by_speed, key=lambda s: grid.speeds[s]):
        runs = [(idx, grid.overrides(idx)) for idx in by_speed[si]]
        for k in range(0, len(runs), size):
            batches.append((si, runs[k:k + size]))
    return batches


def sweep(model: Model | None = None, *, speeds, positions, flats=("rounded",), depths=None,
          length=None, length_ratio=None, workers=None, client=None, scheduler=None, out=None,
          progress=True, cache=True) -> xr.Dataset:
    """Run a parameter study over flat type, depth, speed and impact position.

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
        Dimensions (flat, depth, speed, position), each of length 1 where a value is fixed;
        variables ``max_force`` [N], ``min_force`` [N], ``loss_of_contact`` (bool) and
        ``x_max_force`` [m]; coordinates ``flat``, ``depth`` [m], ``speed`` [m/s],
        ``position`` [-], ``length`` (flat, depth) [m]; the model's parameters and the study's
        hash (``study_key``) in ``attrs``.

    Raises
    ------
    ParameterError
        An argument or a model of the grid is invalid (before any heavy work).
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
                     length=length, length_ratio=length_ratio)
    for a in range(len(grid.flats)):        # every model of the grid is valid, before work
        for b in range(len(grid.depths)):
            for c in range(len(grid.speeds)):
                check_model(model.replace(**grid.overrides((a, b, c, 0))))
    key = grid.key(model)

    if progress is True:
        stream = sys.stderr
        make_bar = lambda done: ProgressBar(grid.n_runs, done, stream=stream)  # noqa: E731
        greens_progress = _greens_progress(stream)
    elif callable(progress):
        make_bar = lambda done: _CallbackProgress(progress, grid.n_runs, done)  # noqa: E731
        greens_progress = None
    else:
        make_bar = lambda done: _Quiet()  # noqa: E731
        greens_progress = None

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
        sidecar = _Sidecar(side, key, grid.shape, valid=found is not None)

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
                batches = _make_batches(grid, todo, max(1, sum(client.nthreads().values())))
            else:
                n = _cpu_count() if workers is None else int(workers)
                batches = _make_batches(grid, todo, n)
                n = min(n, len(batches))
                backend = Backend.SERIAL if n <= 1 else Backend.PROCESSES
                if backend is Backend.PROCESSES:
                    pool = _PoolStarter(n)
            r = model.run
            speed_ids = sorted({idx[2] for idx in todo})
            t0 = time.perf_counter()
            mgs = moving_greens(model.track, [grid.speeds[i] for i in speed_ids], r.time_step,
                                r.greens_duration, r.n_positions, cache=cache,
                                progress=greens_progress)
            greens = dict(zip(speed_ids, mgs))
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
