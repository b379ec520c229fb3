"""The parameter study itself: :func:`sweep`, a composition of its four parts.

* the :class:`~wheelrail.studies.study.Study`: the grid of runs, its key, its checks and
  its cost, all before any heavy work;
* the :class:`~wheelrail.studies.store.Store`: the output file, its lock and the sidecar of
  finished runs (a finished study is read, an interrupted one resumed, both verified);
* the :class:`~wheelrail.studies.backends.Backend`: serial, a local process pool or a Dask
  cluster;
* the :class:`~wheelrail.studies.progress.Progress`: what the user sees.

Between them, the Green's functions of all missing speeds [m/s] of each track variant are
integrated once (:func:`wheelrail.track.greens.moving_greens`), and with ``track_loads``
the raw point tables of each track variant are put into the cache folder (one integration
per variant where they are not cached yet; with ``cache=False`` a temporary folder of the
study's), from which every batch takes the tables of its time step
(:func:`wheelrail.studies.backends.point_tables`).  The result is the Dataset
(:mod:`wheelrail.studies.store`): forces in N, positions in m, speeds in m/s, impact
positions as fractions of a bay.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import xarray as xr

from ..assembly.assemble import compile_note
from ..core.jit import in_disk_cache
from ..core.stepping import run_fast
from ..model.parameters import Model
from ..plan.runplan import plan_run
from ..track.greens import moving_greens
from ..track.storage import cache_dir
from .backends import Backend, Execution, point_tables
from .processes import process_alive, remove_folder, remove_stale_folders, study_folder
from .progress import study_progress
from .store import Store
from .study import Study, table_offsets

__all__ = ["sweep", "StudyInterrupted"]


def _points_folder(cache):
    """Where the study's raw point tables go: the cache folder (``cache`` True: the user's,
    :func:`wheelrail.track.storage.cache_dir`; a path), or None for a temporary folder."""
    if cache is False or cache is None:
        return None
    return str(cache_dir() if cache is True else Path(cache))


def _tables(study: Study, needed: dict, cache, bar) -> dict:
    """The moving Green's functions {(group, speed index): MovingGreens} of the tables
    ``needed`` ({group: speed indices}): one integration for all speeds of a group."""
    greens = {}
    for gid, speed_ids in needed.items():
        gm = study.group_model[gid]
        r = gm.run
        mgs = moving_greens(gm.track, [study.grid.speeds[i] for i in speed_ids], r.time_step, r.greens_duration, r.n_positions, cache=cache,
                            progress=bar.tables(),
                            sample_dts=[plan_run(study.table_model(gid, i)).dt
                                        for i in speed_ids],   # steady start: N per bay
                            offsets=table_offsets(gm))         # several wheels: cross terms
        greens.update({(gid, si): mg for si, mg in zip(speed_ids, mgs)})
    return greens


def _run(study: Study, backend: Backend, rec, bar, extra: dict, cache, verbose: bool) -> None:
    """Compute the study's missing runs into ``rec``: the batches, the tables, the track
    loads' point tables, the backend's runs (timings into ``extra``)."""
    todo = study.todo(rec.have)
    if not todo:
        return
    if verbose and rec.have.any():
        bar.message(f"sweep: resuming, {int(rec.have.sum())} of {study.n_computed} runs "
                    f"already done")
    batches = backend.start(study, todo)
    needed = study.tables_needed(batches)
    if verbose and len(needed) > 1:
        bar.message(f"sweep: Green's functions of {len(needed)} track variants")
    t0 = time.perf_counter()
    greens = _tables(study, needed, cache, bar)
    extra["greens_time_s"] = time.perf_counter() - t0
    loads = points_tmp = None
    try:
        if study.grid.track_loads is not None:
            t0 = time.perf_counter()
            folder = _points_folder(cache)
            if folder is None:
                folder = points_tmp = str(study_folder())
            for gid, speed_ids in needed.items():   # the raw tables of each variant, once
                point_tables(study.table_model(gid, speed_ids[0]), study.grid.track_loads,
                             folder, greens[(gid, speed_ids[0])], progress=bar.tables())
            loads = (study.grid.track_loads, folder)
            extra["track_load_tables_time_s"] = time.perf_counter() - t0
        if backend.kind is not Execution.DASK and in_disk_cache(run_fast) is False:
            compile_note("run_fast")      # in each worker: the first runs wait for it
        t1 = time.perf_counter()
        bar.restart()
        backend.run(greens, study.model, batches, rec, loads)
        extra["backend"] = backend.kind.value
        extra["runs_time_s"] = time.perf_counter() - t1
    finally:
        if points_tmp is not None:
            remove_folder(Path(points_tmp))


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
        than this process's cores are capped at them (with a warning); ignored with a Dask
        cluster.  They start with ``forkserver`` (or ``spawn``): a script that calls
        :func:`sweep` must guard its top level with ``if __name__ == "__main__":``.
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    scheduler : str, optional
        Address of a Dask scheduler (``"tcp://HOST:PORT"``), checked before any work; one
        that does not answer within :data:`~wheelrail.studies.backends.SCHEDULER_TIMEOUT`
        (5 s) is an error.
    out : str or Path, optional
        NetCDF file for the result; resumable (finished runs go to a sidecar beside it, see
        :mod:`wheelrail.studies`).  A complete study in ``out`` is read (verified), not
        recomputed; once the study is in ``out``, the sidecars of other unfinished studies
        of ``out`` are removed (with a warning).
    overwrite : bool
        Whether ``out`` may be replaced when it holds another study or another file (else
        that is an error, before any work).  A damaged copy of this same study is always
        recomputed and replaced (with a warning).
    limits : Limits, optional
        How much one run (:func:`wheelrail.plan.checks.check_model`) and the whole study may
        take (``study_memory``, ``study_seconds``: :meth:`wheelrail.studies.study.Study.
        check`); default :class:`~wheelrail.plan.resources.Limits`.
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
        work.  Such a study takes about 2.5 to 3.5 times as long (the point tables of every
        speed and each run's loads; one more integration per track variant not cached).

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
        ``attrs["track_load_rail_points"]``); coordinates ``flat``, ``depth`` [m], ``speed``
        [m/s], ``position`` [-], ``length`` (flat, depth) [m] (and ``wheel.radius`` when it
        is varied), one per varied key (SI, with the field's ``units`` and ``long_name``),
        the scalars ``wheel`` (1) and ``wheel_offset`` (0 m) of the wheel the maxima are of;
        the model's parameters (but those the grid sets or varies), the study's hash
        (``study_key``) and its checksum (:func:`wheelrail.studies.study_checksum`) in ``attrs``.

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
        ``workers`` above the cores (capped); a script's top-level call outside
        ``if __name__ == "__main__":`` (run serially); a damaged sidecar (its verified records
        resumed) or finished study in ``out`` (recomputed); another unfinished study's
        sidecar of ``out`` removed.
    """
    backend = Backend(workers=workers, client=client, scheduler=scheduler)
    store = Store(out, overwrite=overwrite, alive=process_alive)
    study = Study.create(model, speeds=speeds, positions=positions, flats=flats, depths=depths,
                         length=length, length_ratio=length_ratio, vary=vary, limits=limits,
                         track_loads=track_loads)
    study.check(backend.n_local, backend.remote)
    remove_stale_folders()             # the temporary folders of killed studies
    finished = store.open(study)
    if finished is not None:
        if progress is True:
            sys.stderr.write(f"sweep: {store.out} holds this study already "
                             f"({study.n_runs} runs)\n")
        return finished
    bar = study_progress(progress, study.n_computed, len(store.done))
    rec = store.recorder(study, bar)
    extra = dict(runs_resumed=len(store.done), greens_time_s=0.0, runs_time_s=0.0)
    try:
        _run(study, backend, rec, bar, extra, cache, verbose=progress is True)
    except KeyboardInterrupt:
        store.release()
        raise StudyInterrupted(store.interrupted(rec, study.n_computed)) from None
    except BaseException:
        store.release()
        raise
    finally:
        backend.close()
        bar.close()
        store.close()
    try:
        ds = study.dataset(rec, extra)
        store.save(ds)
    finally:
        store.release()
    return ds
