"""A parameter study: its grid of runs, its identity, its checks and its cost.

:class:`Study` is the contract the sweep uses: :meth:`Study.create` checks the model and
the limits and makes the grid (:func:`wheelrail.studies.grid.make_grid`); the study's key
(:meth:`wheelrail.studies.grid.StudyGrid.key`, the hash that names its sidecar and is
stored with it) and the force limit of its runs follow from it.  :meth:`Study.check`
validates every model of the grid against the :class:`~wheelrail.plan.resources.Limits` of a
run, groups the variants of ``vary`` by what the track's Green's functions depend on (the
Track section, the time step, duration and positions of the tables) and estimates the
whole study (:class:`StudyCost`: memory of its bookkeeping, of the Green's-function tables
of all its speeds and track variants and of its worker processes; its time with its
workers), refusing one beyond the limits, all before any heavy work.
:meth:`Study.batches` splits the runs to do into batches that share one table (the slowest
speeds first), and :meth:`Study.dataset` gives the finished study's Dataset.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..assembly.group import group_offsets
from ..errors import ParameterError, StudyError
from ..model.parameters import Model
from ..plan.checks import check_model, sized_window
from ..plan.resources import Limits, estimate
from ..plan.track_loads import check_track_loads
from ..track.greens import greens_key, table_memory
from ..track.loads import points_memory, static_loads
from ..track.point_tables import TABLES_KEPT
from .backends import WORKER_GREENS_MAX
from .grid import StudyGrid, apply_overrides, make_grid
from .records import STATIC_LOAD_VARIABLES, force_limits
from .store import Recorder, study_dataset

__all__ = ["Study", "StudyCost", "table_offsets"]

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


def table_offsets(m: Model):
    """The offsets [m] of the moving Green's functions of ``m``: None for one wheel (the
    load point alone), else those of :func:`wheelrail.assembly.group.group_offsets` (the
    cross terms between its wheels)."""
    return None if m.vehicle.is_single else group_offsets(m)


def _greens_signature(m: Model) -> str:
    """What the moving Green's functions of ``m`` depend on, but the speed (one integration
    gives every speed): the key of :func:`wheelrail.track.greens.greens_key` at speed 0,
    with the offsets of the vehicle's wheels (:func:`table_offsets`)."""
    r = m.run
    return json.dumps(greens_key(m.track, 0.0, r.time_step, r.greens_duration, r.n_positions,
                                 offsets=table_offsets(m)), sort_keys=True)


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
class StudyCost:
    """The estimate of a whole study (:meth:`Study.check`), before any work.

    Attributes
    ----------
    n_runs, n_computed : int
        Grid points and runs simulated (a round wheel's once for all depths).
    n_groups, n_tables : int
        Green's-function integrations (track variants) and tables (speeds x variants).
    run_memory : float, bytes
        Largest memory of one run (:func:`wheelrail.plan.resources.estimate`).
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
        in this process; ``remote``: on a Dask cluster, whose workers are not counted).

        Parameters
        ----------
        n_workers : int
            Local processes running at once [-].
        remote : bool
            The runs go to a Dask cluster.
        """
        parts = dict(
            runs=_PROCESS_MEMORY + self.n_runs * _BYTES_PER_RUN,
            tables=self.tables_memory + self.integration_memory + self.points_memory,
            workers=0.0)
        per_worker = (_PROCESS_MEMORY + self.run_memory + self.points_memory
                      + min(WORKER_GREENS_MAX, self.n_tables) * self.table_max)
        if remote:
            pass
        elif n_workers <= 1:
            parts["runs"] += self.run_memory
        else:
            parts["workers"] = n_workers * per_worker
        parts["per_worker"] = per_worker
        return parts

    def seconds(self, n_workers: int) -> float:
        """Wall-clock time [s] with ``n_workers`` running at once.

        Parameters
        ----------
        n_workers : int
            Workers running at once [-].
        """
        return self.greens_seconds + self.run_seconds / max(1, n_workers)


def _check_grid(grid: StudyGrid, model: Model, limits: Limits):
    """Check the model of every (flat, depth, speed, variant) of the grid, before any work,
    and estimate the study.

    A round wheel is checked (and run) at the first depth only.  Returns ``(group_of,
    group_model, cost)``: the Green's-function group of every variant index (variants whose
    track, time step, table length and positions agree share a group), a model of each
    group (its track and run settings are the group's) and the :class:`StudyCost`.
    """
    group_of: dict[tuple, int] = {}
    group_model: dict[int, Model] = {}
    signatures: dict[str, int] = {}
    cost = StudyCost(n_runs=grid.n_runs, n_computed=grid.n_computed)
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
    (:func:`wheelrail.track.loads.points_memory`, ``TABLES_KEPT`` kept at once)."""
    return points_memory(model, spec, kept=TABLES_KEPT)



def _static_loads(grid: StudyGrid, model: Model) -> dict:
    """The static loads of a study with track loads over its varied dimensions: for each of
    :data:`~wheelrail.studies.records.STATIC_LOAD_VARIABLES` the highest over the points of
    :func:`wheelrail.track.loads.static_loads` [N, N m] of each variant."""
    shape = grid.shape[4:]
    out = {name: np.empty(shape) for name in STATIC_LOAD_VARIABLES}
    for vidx in grid.variant_indices():
        m = apply_overrides(model, grid.overrides((0, 0, 0, 0, *vidx)))
        values = static_loads(m, grid.track_loads)
        for name, (q, _, _) in STATIC_LOAD_VARIABLES.items():
            out[name][vidx] = float(np.max(values[q]))
    return out

def _gib(x: float) -> str:
    return f"{x / 2 ** 30:.3g} GiB"


def _check_memory(cost: StudyCost, limits: Limits, n_workers: int, remote: bool) -> None:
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


def _check_time(cost: StudyCost, limits: Limits, n_workers: int) -> None:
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



# ---------------------------------------------------------------------------------- the study
class Study:
    """A parameter study: the grid of runs over a base model, its identity and its checks.

    Made by :meth:`create` (which checks the arguments); :meth:`check` validates every run
    and estimates the study before any work.

    Parameters
    ----------
    model : Model
        The base model (a default window already sized for the grid's deepest new flat).
    grid : StudyGrid
        The runs (:func:`wheelrail.studies.grid.make_grid`).
    limits : Limits
        How much one run and the whole study may take.
    """

    def __init__(self, model: Model, grid: StudyGrid, limits: Limits):
        self.model = model
        self.grid = grid
        self.limits = limits
        #: the Green's-function group of every variant index (:meth:`check`)
        self.group_of: dict = {}
        #: a model of each group: its track and run settings are the group's (:meth:`check`)
        self.group_model: dict = {}
        #: the estimate of the study (:meth:`check`)
        self.cost = StudyCost(n_runs=grid.n_runs)
        self._key = None

    @classmethod
    def create(cls, model: Model | None = None, *, speeds, positions, flats=("rounded",),
               depths=None, length=None, length_ratio=None, vary=None, limits=None,
               track_loads=False) -> Study:
        """The study of :func:`wheelrail.studies.sweep`'s arguments (see there), checked.

        Parameters
        ----------
        model : Model, optional
            Base model (default the paper's).
        speeds : float or sequence of float, m/s
        positions : int or sequence of float, -
        flats : str, FlatKind or sequence of them
        depths : float or sequence of float, m, optional
        length : float, m, optional
        length_ratio : float, -, optional
        vary : mapping of str to sequence of float, SI, optional
        limits : Limits, optional
            Default :class:`~wheelrail.plan.resources.Limits`.
        track_loads : bool or TrackLoads

        Raises
        ------
        ParameterError
            ``model`` or ``limits`` of the wrong type, or an argument of the grid invalid.
        """
        model = Model() if model is None else model
        if not isinstance(model, Model):
            raise ParameterError(f"model must be a wheelrail.Model, got {type(model).__name__}")
        limits = Limits() if limits is None else limits
        if not isinstance(limits, Limits):
            raise ParameterError(f"limits must be a wheelrail.plan.resources.Limits, got "
                                 f"{type(limits).__name__}")
        if "new" in [str(getattr(f, "value", f)) for f in np.atleast_1d(flats)]:
            # a default window is sized for the deepest new flat, as in a single run
            model = sized_window(model, [float(d) for d in np.atleast_1d(depths)]
                                 if depths is not None else ())
        grid = make_grid(model, speeds=speeds, positions=positions, flats=flats, depths=depths,
                         length=length, length_ratio=length_ratio, vary=vary,
                         track_loads=track_loads)
        return cls(model, grid, limits)

    @property
    def key(self) -> str:
        """The study's hash (:meth:`wheelrail.studies.grid.StudyGrid.key`)."""
        if self._key is None:
            self._key = self.grid.key(self.model)
        return self._key

    @property
    def force_limit(self):
        """The force limit [N] of every run (:func:`wheelrail.studies.records.force_limits`)."""
        return force_limits(self.grid, self.model)

    @property
    def n_runs(self) -> int:
        """Grid points [-]."""
        return self.grid.n_runs

    @property
    def n_computed(self) -> int:
        """Runs simulated [-] (a round wheel's once for all depths)."""
        return self.grid.n_computed

    def check(self, n_workers: int, remote: bool) -> None:
        """Check every model of the grid and that the study fits ``limits``, before any work.

        The grid's bookkeeping first (it alone can be too much, and checking every model of
        a huge grid takes long), then every run, then the memory and (locally) the time of
        the whole study.

        Parameters
        ----------
        n_workers : int
            Local processes [-] (no more than runs are started).
        remote : bool
            The runs go to a Dask cluster (its workers are not counted; its time is checked
            once its threads are known, :meth:`check_time`).

        Raises
        ------
        ParameterError
            A varied key or value or a model of the grid is invalid, or a run or the whole
            study needs more than ``limits`` allow.
        """
        _check_memory(StudyCost(n_runs=self.grid.n_runs), self.limits, 1, True)
        self.group_of, self.group_model, self.cost = _check_grid(self.grid, self.model,
                                                                 self.limits)
        n_busy = min(n_workers, self.grid.n_computed)   # no more workers than runs start
        _check_memory(self.cost, self.limits, n_busy, remote)
        if not remote:
            _check_time(self.cost, self.limits, n_busy)

    def check_time(self, n_workers: int) -> None:
        """Raise ParameterError if the study would take longer than ``limits.study_seconds``.

        Parameters
        ----------
        n_workers : int
            Workers running at once [-].
        """
        _check_time(self.cost, self.limits, n_workers)

    def todo(self, have) -> list:
        """The indices of the runs to compute: those not in ``have``.

        Parameters
        ----------
        have : ndarray of bool
            Of the grid's shape: the runs already finished.
        """
        return [idx for idx in self.grid.computed_indices() if not have[idx]]

    def batches(self, todo, n_workers: int) -> list:
        """Batches ``[((group, speed index), [(index, overrides), ...]), ...]`` of the runs
        ``todo`` that share a table; the slowest speeds first.

        Parameters
        ----------
        todo : list of tuple of int
            The indices of the runs to compute.
        n_workers : int
            Workers running at once [-].
        """
        return _make_batches(self.grid, todo, n_workers, self.group_of)

    def tables_needed(self, batches) -> dict:
        """{group: sorted speed indices} of the tables the batches need.

        Parameters
        ----------
        batches : list
            From :meth:`batches`.
        """
        needed: dict[int, set] = {}
        for gid, si in {gk for gk, _ in batches}:
            needed.setdefault(gid, set()).add(si)
        return {gid: sorted(needed[gid]) for gid in sorted(needed)}

    def table_model(self, gid: int, si: int) -> Model:
        """The model of Green's-function group ``gid`` at speed index ``si``.

        Parameters
        ----------
        gid : int
            The group (:attr:`group_model`).
        si : int
            The speed's index into the grid.
        """
        return self.group_model[gid].replace(speed=self.grid.speeds[si])

    def dataset(self, rec: Recorder, extra: dict) -> xr.Dataset:
        """The finished study's Dataset (:func:`wheelrail.studies.store.study_dataset`).

        Parameters
        ----------
        rec : Recorder
            All runs of the study.
        extra : dict
            Further attributes (timings [s], runs resumed, the backend); the runs computed
            are added.

        Raises
        ------
        StudyError
            Runs are missing.
        """
        extra["runs_computed"] = rec.computed
        rec.broadcast_round(self.grid)
        if not rec.have.all():
            raise StudyError(f"{int((~rec.have).sum())} runs of the study are missing")
        static = None if self.grid.track_loads is None else _static_loads(self.grid, self.model)
        return study_dataset(self.grid, self.model, rec.arrays, self.key, extra, static)
