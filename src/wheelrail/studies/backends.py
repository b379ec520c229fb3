"""Execution of a parameter study's batches: serial, a local process pool, Dask.

:class:`Backend` is the contract the study uses: made from ``workers``, ``client`` and
``scheduler`` (checked before any work), it says how many local processes the study's
estimate counts (:attr:`Backend.n_local`), makes the batches of the runs to do and starts
its workers (:meth:`Backend.start`), runs them (:meth:`Backend.run`) and stops its workers
(:meth:`Backend.close`).

A batch is a list of runs that share one table of moving Green's functions (one speed of
one track variant), ``[(index, overrides), ...]`` (index (flat, depth, speed, position,
*vary) into the grid, overrides the run's values for
:func:`wheelrail.studies.grid.apply_overrides`: the grid's fields and the varied ones).
``_run_batch`` simulates it with that table and returns per run ``(index, max_force [N],
min_force [N], loss_of_contact (bool), x_max_force [m])`` of the wheel with the main flat
(:func:`wheelrail.studies.records.run_results`), with track loads followed by ``max_pad_force,
min_pad_force, max_ballast_force [N], max_bending_moment [N m]``
(:func:`wheelrail.results.dataset.track_load_peaks`), with several wheels then by the four
per-wheel tuples of :data:`wheelrail.studies.records.WHEEL_RESULTS`.

Track loads: the backends take ``loads = (TrackLoads, folder)`` (None: none).  A batch gets
the point tables of its table's time step from
:func:`wheelrail.track.point_tables.prepare_tables` with the batch's Green's functions and the
cache folder ``folder``, where the study has put the raw point tables of every track variant
before any run (the user's cache, the study's ``cache`` path or a temporary folder of the
study's); ``prepare_tables`` keeps the last few in memory, so a worker computes the spectra
of each time step once and integrates nothing.

The backends take the tables as a dict ``{table key: MovingGreens}`` and the batches as
``[(table key, batch), ...]``; a table key is any hashable (the study uses (track variant,
speed index)).

* serial: in this process;
* processes: a local process pool (:class:`wheelrail.studies.processes.PoolStarter`); each
  table is written once to a temporary file that a worker reads at most once
  (``_run_batch_file``, a per-worker cache of a few files keyed by the file's path).  The
  files lie in a temporary folder (:func:`wheelrail.studies.processes.study_folder`),
  removed when the study ends (also by an exception, Ctrl-C or ``sys.exit``: try/finally and
  atexit);
* Dask: a Dask distributed cluster; each table is scattered once to the workers, lost ones
  are sent again.  :func:`check_scheduler_address` checks a scheduler's address before any
  work and :func:`connect` gives up after :data:`SCHEDULER_TIMEOUT` seconds.

Each backend hands every finished batch to a recorder (``record(records)``, see
:class:`wheelrail.studies.store.Recorder`).
"""

from __future__ import annotations

import enum
import re
import threading
import time
import warnings
from pathlib import Path

import numpy as np

from ..memo import BoundedCache
from ..errors import ParameterError, StudyError, WheelrailError, WheelrailWarning, user_stacklevel
from ..plan.runplan import plan_run
from ..track.greens import MovingGreens, read_npz, write_npz
from ..model.parameters import Model
from ..results.dataset import track_load_peaks
from ..solvers.fast import contact_forces
from ..solvers.steady import read_steady, remember, write_steady
from ..solvers.steady_group import steady_for
from ..track.point_tables import prepare_tables, table_kinds
from .grid import apply_overrides
from .records import run_results
from .processes import PoolStarter, cpu_count, remove_folder, study_folder, unguarded_script

__all__ = ["Backend", "Execution", "run_one", "point_tables", "check_scheduler_address",
           "connect", "SCHEDULER_TIMEOUT", "WORKER_GREENS_MAX"]

#: seconds [s] to wait for a Dask scheduler (``sweep(scheduler=...)``) before giving up
SCHEDULER_TIMEOUT = 5.0


class Execution(str, enum.Enum):
    """How the runs of a study are executed."""

    SERIAL = "serial"        #: one after the other in this process
    PROCESSES = "processes"  #: a local pool of worker processes
    DASK = "dask"            #: a Dask distributed cluster


class Backend:
    """Where the batches of a study run: serially, on a local process pool or on a Dask
    cluster.

    Parameters
    ----------
    workers : int, optional
        Local worker processes; default one per core; more than the cores this process may
        run on are capped at them (with a warning).  Ignored with a Dask cluster.
    client : dask.distributed.Client, optional
        Run on this Dask cluster.
    scheduler : str, optional
        Address of a Dask scheduler to connect to (checked now, connected to by
        :meth:`start`).

    Raises
    ------
    ParameterError
        Both ``client`` and ``scheduler``, ``workers`` not an integer >= 1, or a scheduler
        address of the wrong form.
    """

    def __init__(self, workers=None, client=None, scheduler=None):
        if client is not None and scheduler is not None:
            raise ParameterError("give either client or scheduler, not both")
        if workers is not None and (isinstance(workers, bool) or not isinstance(
                workers, (int, np.integer)) or workers < 1):
            raise ParameterError(f"workers = {workers!r} must be an integer >= 1")
        if scheduler is not None:
            scheduler = check_scheduler_address(scheduler)
        self.client = client
        self.scheduler = scheduler
        #: whether the runs go to a Dask cluster (whose workers this process does not hold)
        self.remote = client is not None or scheduler is not None
        #: local processes at most [-] (1 with a cluster: this process)
        self.n_local = 1 if self.remote else _n_workers(workers)
        #: how the runs are executed, once :meth:`start` has chosen
        self.kind: Execution | None = None
        self._own_client = None
        self._pool = None

    def start(self, study, todo) -> list:
        """Choose the execution for the runs ``todo``, start its workers (a pool starts in
        the background) and return the batches ``[(table key, batch), ...]``.

        A cluster's threads are checked against the study's time limit; local workers that
        would run a script's top level again (:func:`wheelrail.studies.processes.
        unguarded_script`) make the study run serially, with a warning.

        Parameters
        ----------
        study : Study
            The study (:meth:`wheelrail.studies.study.Study.batches`,
            :meth:`~wheelrail.studies.study.Study.check_time`).
        todo : list of tuple of int
            The indices of the runs to compute.
        """
        if self.client is None and self.scheduler is not None:
            self.client = self._own_client = connect(self.scheduler)
        if self.client is not None:
            self.kind = Execution.DASK
            n_threads = max(1, sum(self.client.nthreads().values()))
            study.check_time(n_threads)
            return study.batches(todo, n_threads)
        batches = study.batches(todo, self.n_local)
        n = min(self.n_local, len(batches))
        script = unguarded_script() if n > 1 else None
        if script is not None:           # workers would run the script again
            warnings.warn(f"sweep runs serially: {script} calls it outside `if "
                          f"__name__ == \"__main__\":`, and each worker process would "
                          f"run the script again; put the call under that guard to "
                          f"use {n} workers", WheelrailWarning, stacklevel=user_stacklevel())
            n = 1
        self.kind = Execution.SERIAL if n <= 1 else Execution.PROCESSES
        if self.kind is Execution.PROCESSES:
            self._pool = PoolStarter(n)
        return batches

    def run(self, greens: dict, model: Model, batches, rec, loads=None) -> None:
        """Run the batches, handing each finished one to ``rec.record``.

        Parameters
        ----------
        greens : dict
            {table key: MovingGreens} of the batches.
        model : Model
            The base model.
        batches : list of (table key, batch)
            From :meth:`start`.
        rec : Recorder
            Records every finished batch (:class:`wheelrail.studies.store.Recorder`).
        loads : (TrackLoads, str), optional
            The points of the track loads [m] and the folder of their raw point tables.
        """
        if self.kind is Execution.DASK:
            _run_dask(greens, model, batches, self.client, rec, loads)
        elif self.kind is Execution.PROCESSES:
            _run_processes(greens, model, batches, self._pool.get(), rec, loads)
        else:
            _run_serial(greens, model, batches, rec, loads)

    def close(self) -> None:
        """Stop the local pool and close a client this backend connected itself."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None
        if self._own_client is not None:
            self._own_client.close()
            self._own_client = None


def _n_workers(workers) -> int:
    """The local workers [-]: ``workers`` (default one per core), at most one per core (a
    warning says so)."""
    cores = cpu_count()
    if workers is None:
        return cores
    if workers > cores:
        warnings.warn(f"workers = {workers} is more than the {cores} CPU core(s) this process "
                      f"may run on; using {cores} worker(s)", WheelrailWarning, stacklevel=user_stacklevel())
        return cores
    return int(workers)


# ---------------------------------------------------------------------------------- runs
def _run_batch(greens: MovingGreens, model: Model, batch, loads=None) -> list:
    """Run a batch of runs that share one table of moving Green's functions.

    Parameters
    ----------
    greens : MovingGreens
        The track's moving Green's functions for the batch's speed (and track variant).
    model : Model
        Base model.
    batch : list of (index tuple, dict)
        Run index and the run's values (:func:`wheelrail.studies.grid.apply_overrides`).
    loads : (TrackLoads, str or Path), optional
        The points of the track loads and the folder of their raw point tables.

    Returns
    -------
    list of (index, max_force [N], min_force [N], loss_of_contact, x_max_force [m])
        Those of the wheel with the main flat (:func:`wheelrail.studies.records.run_results`);
        with ``loads`` each followed by ``max_pad_force``, ``min_pad_force``,
        ``max_ballast_force`` [N] and ``max_bending_moment`` [N m]; with several wheels then
        by four tuples of N values (:data:`wheelrail.studies.records.WHEEL_RESULTS`).
    """
    if loads is None:
        out = []
        for idx, over in batch:
            m = apply_overrides(model, over)
            force, x = run_one(m, greens=greens)
            out.append((tuple(idx), *run_results(m, force, x)))
        return out
    spec, folder = loads
    out = []
    tables = None
    for idx, over in batch:
        m = apply_overrides(model, over)
        if tables is None:          # one table for the batch: one track, time step, speed
            tables = point_tables(m, spec, folder, greens)
        force, x, tl = run_one(m, greens=greens, track_loads=spec, tables=tables)
        main, wheels = _split(run_results(m, force, x))
        out.append((tuple(idx), *main, *track_load_peaks(tl), *wheels))
    return out


def _split(results: tuple) -> tuple:
    """The main wheel's four numbers and the per-wheel ones (empty for one wheel) of
    :func:`~wheelrail.studies.records.run_results`: the track loads go between them."""
    return results[:4], results[4:]


def run_one(model: Model, *, greens: MovingGreens, track_loads=None, tables=None):
    """One run of a study: its contact force [N] over (step, wheel) and wheel-centre
    positions [m] (and its track loads).

    The one place where a study runs the solver (:func:`wheelrail.solvers.fast.contact_forces`);
    tests wrap it to count or interrupt runs.

    Parameters
    ----------
    model : Model
        The run's model.
    greens : MovingGreens
        Its Green's functions.
    track_loads : TrackLoads, optional
        Also return the loads at these points (a dict, see
        :func:`wheelrail.track.loads.fast_track_loads`).
    tables : PointTables, optional
        With ``track_loads``: the point tables at the run's time step (:func:`point_tables`).
    """
    return next(iter(contact_forces([model], greens, track_loads=track_loads, tables=tables)))


def point_tables(model: Model, spec, folder, greens: MovingGreens, progress=None):
    """The point tables of the track loads of a run of ``model`` at its time step.

    :func:`wheelrail.track.point_tables.prepare_tables` with ``greens`` and the cache folder
    ``folder`` (read from it, and kept in memory for the next batches of this process).

    Parameters
    ----------
    model : Model
    spec : TrackLoads
        The points [m].
    folder : str, Path or bool
        Cache of the raw point tables (``cache`` of ``prepare_tables``).
    greens : MovingGreens
        The run's Green's functions.
    progress : callable, optional
        ``progress(done, total)`` while the raw tables are integrated (where they are not in
        ``folder`` yet).
    """
    kinds = table_kinds(spec.resolve(model)[1], model.track.sleeper_spacing)
    return prepare_tables(model, kinds, plan_run(model).dt, cache=folder, greens=greens,
                          progress=progress)[1]


def _load_greens(path: str) -> MovingGreens:
    mg = read_npz(path)
    if mg is None:
        raise StudyError(f"the study's Green's functions in {path!r} cannot be read")
    return mg


#: tables of Green's functions a worker process keeps [-]
WORKER_GREENS_MAX = 4
_WORKER_GREENS = BoundedCache(WORKER_GREENS_MAX)


def _worker_table(path: str) -> MovingGreens:
    """The Green's functions in ``path`` (read once per worker, with the steady state
    written beside them, :func:`_steady_file`, if there is one)."""
    mg = _WORKER_GREENS.get(path)
    if mg is None:
        mg = _WORKER_GREENS.put(path, _load_greens(path))
        st = read_steady(path + ".steady.npz")
        if st is not None:
            remember(mg, st)
    return mg


def _run_batch_file(path: str, model: Model, batch, loads=None) -> list:
    """:func:`_run_batch` with the Green's functions read from ``path`` (once per worker)."""
    return _run_batch(_worker_table(path), model, batch, *_loads_arg(loads))


def _loads_arg(loads) -> tuple:
    """The trailing argument of :func:`_run_batch` for ``loads``: none without track loads
    (a study without them calls it as it always has)."""
    return () if loads is None else (loads,)


def _steady_file(path: str, model: Model) -> list:
    """Compute the steady state of ``model`` with the table in ``path`` and write it beside
    it, so that each table's steady state is computed once for all workers (the ones that
    read the table later); no runs (an empty list of records)."""
    write_steady(steady_for(model, _worker_table(path), cache=False), path + ".steady.npz")
    return []


# ---------------------------------------------------------------------------------- Dask
_HOST = re.compile(r"[A-Za-z0-9_.:-]+")


def check_scheduler_address(address) -> str:
    """Raise ParameterError unless ``address`` is the address of a Dask scheduler.

    ``SCHEME://HOST:PORT`` with a scheme of ``distributed`` (tcp, tls, ws, wss, ucx;
    ``HOST:PORT`` means tcp) and a port in 1 .. 65535, or ``inproc://...``.  Nothing is
    connected to.

    Parameters
    ----------
    address : str

    Returns
    -------
    str
        The address.
    """
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port
    from distributed.comm.registry import backends

    hint = ("give the scheduler's address as tcp://HOST:PORT, e.g. tcp://127.0.0.1:8786 "
            "(or tls://, ws://, wss://, ucx://)")
    if not isinstance(address, str):
        raise ParameterError(f"scheduler = {address!r} is not an address; {hint}")
    why = None
    try:
        scheme, loc = parse_address(address.strip(), strict=False)
        if scheme not in backends:
            why = f"the scheme {scheme!r} is not one of {', '.join(sorted(backends))}"
        elif scheme != "inproc":
            host, port = parse_host_port(loc)
            if not (host and _HOST.fullmatch(host)):
                why = f"the host {host!r} is not a host name or IP address"
            elif not 1 <= int(port) <= 65535:
                why = f"the port {port} is outside 1 .. 65535"
        elif not loc:
            why = "it names no process"
    except (ValueError, TypeError) as exc:
        why = str(exc)
    if why is not None or any(c.isspace() for c in address.strip()):
        why = why or "it holds spaces"
        raise ParameterError(f"scheduler = {address!r} is not a Dask scheduler address "
                             f"({why}); {hint}")
    return address.strip()


def _probe(address: str, timeout: float) -> None:
    """StudyError unless a Dask scheduler at ``address`` completes the comm handshake within
    ``timeout`` [s].

    ``distributed.Client`` bounds the connection but not the handshake after it: a server
    that accepts and then stays silent (a web server) would hold it for ever.  The probe
    runs distributed's own ``comm.connect`` under ``asyncio.wait_for``, in a thread with
    its own event loop (a notebook's running loop is not touched), and is cancelled at the
    time-out.
    """
    import asyncio

    from distributed.comm import connect as comm_connect

    async def handshake():
        # distributed's own time-out (refused, unreachable) first; ours for the handshake
        comm = await asyncio.wait_for(comm_connect(address, timeout=0.8 * timeout), timeout)
        await comm.close()

    failure = []

    def run():
        try:
            asyncio.run(handshake())
        except BaseException as exc:       # reported in the calling thread
            failure.append(exc)

    t = threading.Thread(target=run, daemon=True, name="wheelrail-scheduler-probe")
    t.start()
    t.join(timeout + 2.0)
    if t.is_alive() or failure:
        exc = failure[0] if failure else None
        if exc is None or isinstance(exc, asyncio.TimeoutError):
            text = ("something at that address accepts connections but did not answer as "
                    "a Dask scheduler (a web server?)")
        else:
            text = (str(exc).splitlines() or [type(exc).__name__])[0]
        raise StudyError(f"cannot connect to the Dask scheduler at {address} ({text}; "
                         f"waited at most {timeout:g} s): start it (dask scheduler) or check "
                         f"the address")


def connect(address: str, timeout: float | None = None):
    """A ``distributed.Client`` of the scheduler at ``address``; StudyError when none
    answers within ``timeout`` [s].

    Parameters
    ----------
    address : str
        Checked by :func:`check_scheduler_address`.
    timeout : float, s, optional
        Default :data:`SCHEDULER_TIMEOUT`.
    """
    from distributed import Client

    timeout = SCHEDULER_TIMEOUT if timeout is None else timeout
    t0 = time.monotonic()
    _probe(address, timeout)
    try:
        return Client(address, set_as_default=False,
                      timeout=max(0.5, timeout - (time.monotonic() - t0)))
    except Exception as exc:     # OSError (time-out, refused), or a comm backend's own error
        text = (str(exc).splitlines() or [type(exc).__name__])[0]
        raise StudyError(f"cannot connect to the Dask scheduler at {address} ({text}; "
                         f"waited at most {timeout:g} s): start it (dask scheduler) or check "
                         f"the address") from None


# ---------------------------------------------------------------------------------- backends
def _run_serial(greens, model, batches, rec, loads=None):
    for gk, batch in batches:
        for run in batch:
            rec.record(_run_batch(greens[gk], model, [run], *_loads_arg(loads)))


def _harvest(futures, rec):
    """Record the results of futures that finish anyway (already running), ignore errors."""
    for f in futures:
        if f.cancelled():
            continue
        try:
            rec.record(f.result())
        except BaseException:
            pass


def _run_processes(greens, model, batches, ex, rec, loads=None):
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    tmp = study_folder()
    try:
        paths = {}
        for n, (gk, mg) in enumerate(greens.items()):
            paths[gk] = str(tmp / f"greens-{n}.npz")
            write_npz(mg, Path(paths[gk]))
        futures = []
        try:
            # the steady state of each table first, once (then the runs, which read it)
            first = {}
            for gk, batch in batches:
                first.setdefault(gk, batch[0][1])
            futures = [ex.submit(_steady_file, paths[gk], apply_overrides(model, over))
                       for gk, over in first.items()
                       if plan_run(apply_overrides(model, over)).steady]
            futures += [ex.submit(_run_batch_file, paths[gk], model, batch, loads)
                        for gk, batch in batches]
            pending = set(futures)
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in finished:
                    rec.record(f.result())
        except BrokenProcessPool as exc:
            raise StudyError(
                "a worker process of the study died (killed, out of memory, or started from a "
                "script that lacks the `if __name__ == \"__main__\":` guard); the finished runs "
                "are saved, run the study again to resume") from exc
        except BaseException:
            for f in futures:
                f.cancel()
            if rec.bar is not None:
                running = sum(1 for f in futures if not f.cancelled() and not f.done())
                if running:
                    rec.bar.message(f"stopping: waiting for {running} running batch(es) to finish")
            _harvest(futures, rec)
            raise
    finally:
        remove_folder(tmp)


def _run_dask(greens, model, batches, client, rec, loads=None):
    from distributed import as_completed

    scattered = {gk: client.scatter(mg, broadcast=True, hash=False) for gk, mg in greens.items()}
    futures = {}

    def submit(gk, batch, attempt=0):
        cost = sum(1.0 / greens[gk].speed for _ in batch)
        f = client.submit(_run_batch, scattered[gk], model, batch, *_loads_arg(loads),
                          pure=False, retries=2, priority=int(1000 * cost))
        futures[f] = (gk, batch, attempt)
        return f

    try:
        ac = as_completed([submit(gk, b) for gk, b in batches], loop=client.loop)
        for f in ac:
            gk, batch, attempt = futures.pop(f)
            if f.status == "error" or f.status == "cancelled":
                exc = f.exception() if f.status == "error" else None
                if isinstance(exc, WheelrailError) or attempt >= 3:
                    raise exc if exc is not None else StudyError("a study task was cancelled")
                # lost data or worker: send this table of Green's functions again and retry
                scattered[gk] = client.scatter(greens[gk], broadcast=True, hash=False)
                ac.add(submit(gk, batch, attempt + 1))
                continue
            rec.record(f.result())
            f.release()
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        client.cancel(list(scattered.values()))
