"""Parameter studies: many simulations over a grid, in parallel, resumable.

:func:`sweep` runs :func:`wheelrail.simulate` for every combination of flat type, flat depth,
train speed and impact position and returns, per run, the maximum and minimum contact force,
whether contact was lost and where the maximum occurred, as an xarray Dataset with the
dimensions (flat, depth, speed, position).  :func:`envelopes` reduces a study over the impact
positions (the paper's Figures 6 and 9).

Data flow::

    grid (StudyGrid) -> one Green's-function integration for all speeds (moving_greens)
      -> batches of runs at one speed -> serial / process pool / Dask cluster
      -> each finished batch appended to the sidecar file -> Dataset -> NetCDF

Execution
---------
* serial (``workers=1``), in this process;
* a local process pool (default, one process per core): the numba kernels hold the GIL, so
  threads would not help.  The Green's functions of each speed are written once to a
  temporary file that a worker reads at most once (tasks carry only the file name);
* a Dask distributed cluster (``client=`` or ``scheduler="tcp://HOST:PORT"``): the Green's
  functions of each speed are scattered once to the workers; tasks refer to them.

All three give bit-identical numbers: each run is the same deterministic computation on the
same arrays.

Resuming
--------
With ``out``, every finished batch is appended (and flushed) to a sidecar file next to
``out``, named after a hash of the full grid and the model (:func:`sidecar_path`).  An
interrupted study (Ctrl-C, a killed process, a lost worker) run again with the same arguments
computes only the runs missing from the sidecar; a study with different arguments has a
different hash and never reads another's results.  When the study is complete it is written
to ``out`` (with the hash in its attributes) and the sidecar is removed; running it again
then only reads ``out``.

Sidecar format: JSON lines.  The first line is the header
``{"wheelrail_sweep": STUDY_SCHEMA, "key": KEY, "shape": [...]}``; every further line is one
run, ``{"i": [flat, depth, speed, position], "r": [max_force, min_force, loss_of_contact,
x_max_force]}`` (indices into the grid; N, N, 0/1, m).  A line without its newline (a write
cut short) is ignored.
"""

from __future__ import annotations

import enum
import hashlib
import json
import math
import os
import shutil
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from .errors import ParameterError, WheelrailError
from .greens import SCHEMA as GREENS_SCHEMA
from .greens import MovingGreens, moving_greens, read_npz, write_npz
from .parameters import FlatKind, Model, new_flat_length
from .assembly import check_model
from .solver import simulate

__all__ = [
    "Backend",
    "StudyGrid",
    "ProgressBar",
    "sweep",
    "envelopes",
    "envelope_table",
    "make_grid",
    "sidecar_path",
    "read_sidecar",
    "STUDY_SCHEMA",
    "RESULT_VARIABLES",
]

#: bump when the meaning of a study's numbers changes, so that old sidecars are not used
STUDY_SCHEMA = 1

#: the per-run results, in the order of a sidecar line's ``r`` field
RESULT_VARIABLES = ("max_force", "min_force", "loss_of_contact", "x_max_force")

#: model fields that the grid sets for every run (left out of the study's key and attrs)
_SWEPT = {("run", "speed"), ("run", "impact_position"), ("flat", "kind"), ("flat", "depth"),
          ("flat", "length")}

_MAX_BATCH = 8          # runs per task at most
_FSYNC_INTERVAL = 2.0   # s between fsyncs of the sidecar (it is flushed after every batch)


class Backend(str, enum.Enum):
    """How the runs of a study are executed."""

    SERIAL = "serial"        #: one after the other in this process
    PROCESSES = "processes"  #: a local pool of worker processes
    DASK = "dask"            #: a Dask distributed cluster


# ---------------------------------------------------------------------------------- grid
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
        from . import __version__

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


# ---------------------------------------------------------------------------------- sidecar
def sidecar_path(out, key: str) -> Path:
    """Sidecar file [path] of the study with hash ``key`` whose result goes to ``out``."""
    out = Path(out)
    return out.with_name(f"{out.name}.sweep-{key[:16]}.jsonl")


def read_sidecar(path, key: str, shape) -> dict | None:
    """Finished runs in a sidecar: {index tuple: (max, min, loss, x)}.

    Returns None when the file does not exist or belongs to another study (its header does
    not carry ``key`` and ``shape``); complete lines only, first record of a run wins.

    Parameters
    ----------
    path : str or Path
        The sidecar file.
    key : str
        Hash of the study's grid and model.
    shape : tuple of int
        Shape of the study grid (flat, depth, speed, position).
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except FileNotFoundError:
        return None
    lines = data.split(b"\n")
    # the piece after the last newline is incomplete (or empty)
    lines = lines[:-1]
    if not lines:
        return None
    try:
        head = json.loads(lines[0])
    except ValueError:
        return None
    if not (isinstance(head, dict) and head.get("wheelrail_sweep") == STUDY_SCHEMA
            and head.get("key") == key and head.get("shape") == list(shape)):
        return None
    done = {}
    for line in lines[1:]:
        try:
            rec = json.loads(line)
            idx = tuple(int(i) for i in rec["i"])
            mx, mn, loss, xm = rec["r"]
            values = (float(mx), float(mn), bool(loss), float(xm))
        except (ValueError, KeyError, TypeError):
            continue
        if len(idx) != 4 or any(not 0 <= i < n for i, n in zip(idx, shape)):
            continue
        if not all(math.isfinite(v) for v in (values[0], values[1], values[3])):
            continue
        done.setdefault(idx, values)
    return done


class _Sidecar:
    """Append-only record of finished runs (flushed per batch, fsynced every few seconds)."""

    def __init__(self, path: Path, key: str, shape, valid: bool):
        self.path = path
        self.key = key
        self.shape = shape
        self._fh = None
        self._valid = valid
        self._last_sync = 0.0

    def _open(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self._valid and self.path.exists():
            fh = open(self.path, "ab")
            if fh.tell() > 0:
                with open(self.path, "rb") as rd:
                    rd.seek(-1, os.SEEK_END)
                    if rd.read(1) != b"\n":
                        fh.write(b"\n")   # end a line cut short; it is skipped when read
        else:
            fh = open(self.path, "wb")
            head = dict(wheelrail_sweep=STUDY_SCHEMA, key=self.key, shape=list(self.shape))
            fh.write(json.dumps(head).encode() + b"\n")
        self._fh = fh

    def write(self, records) -> None:
        if self._fh is None:
            self._open()
        buf = b"".join(
            json.dumps({"i": list(idx), "r": [mx, mn, int(loss), xm]}).encode() + b"\n"
            for idx, mx, mn, loss, xm in records)
        self._fh.write(buf)
        self._fh.flush()
        now = time.monotonic()
        if now - self._last_sync > _FSYNC_INTERVAL:
            os.fsync(self._fh.fileno())
            self._last_sync = now

    def close(self) -> None:
        if self._fh is not None:
            try:
                self._fh.flush()
                os.fsync(self._fh.fileno())
            finally:
                self._fh.close()
                self._fh = None


# ---------------------------------------------------------------------------------- progress
def _hms(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--"
    s = int(round(seconds))
    h, r = divmod(s, 3600)
    m, s = divmod(r, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


class ProgressBar:
    """A progress bar on a text stream: runs done, rate and time left.

    On a terminal the bar is redrawn in place; otherwise a line is written every 10 % (and at
    most every ``interval`` seconds).

    Parameters
    ----------
    total : int
        Number of runs of the study.
    done : int
        Runs already finished (resumed); the rate counts only runs done since.
    label : str
    stream : file, optional
        Default ``sys.stderr``.
    interval : float, s
        Shortest time between two redraws.
    """

    def __init__(self, total: int, done: int = 0, label: str = "sweep", stream=None,
                 interval: float = 0.2):
        self.total = int(total)
        self.done = int(done)
        self.start_done = int(done)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.interval = interval
        self.t0 = time.monotonic()
        self._last = -math.inf
        self._last_decile = -1
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def text(self) -> str:
        """The current line: bar, runs done, rate [runs/s], time left."""
        el = time.monotonic() - self.t0
        new = self.done - self.start_done
        rate = new / el if el > 0 and new > 0 else math.nan
        left = (self.total - self.done) / rate if rate == rate and rate > 0 else math.inf
        frac = self.done / self.total if self.total else 1.0
        n = 24
        full = int(frac * n)
        bar = "#" * full + "-" * (n - full)
        rate_s = f"{rate:6.1f} runs/s" if rate == rate else "   --- runs/s"
        resumed = f" ({self.start_done} resumed)" if self.start_done else ""
        return (f"{self.label} [{bar}] {self.done}/{self.total} runs{resumed}  {rate_s}  "
                f"elapsed {_hms(el)}  left {_hms(left) if self.done < self.total else '00:00'}")

    def restart(self) -> None:
        """Start the clock of the rate and the time left now (when the runs begin)."""
        self.t0 = time.monotonic()
        self.start_done = self.done

    def update(self, n: int = 1) -> None:
        """Count ``n`` more finished runs and redraw if due."""
        self.done += n
        now = time.monotonic()
        finished = self.done >= self.total
        if self._tty:
            if finished or now - self._last >= self.interval:
                self.stream.write("\r" + self.text() + "\x1b[K")
                self.stream.flush()
                self._last = now
        else:
            decile = int(10 * self.done / max(self.total, 1))
            if finished or (decile > self._last_decile and now - self._last >= self.interval):
                self.stream.write(self.text() + "\n")
                self.stream.flush()
                self._last = now
                self._last_decile = decile

    def message(self, text: str) -> None:
        """Write a line of text (ending the bar's line on a terminal)."""
        if self._tty and self._last > -math.inf:
            self.stream.write("\n")
            self._last = -math.inf
        self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self._tty and self._last > -math.inf:
            self.stream.write("\n")
            self.stream.flush()
            self._last = -math.inf


class _Quiet:
    def restart(self):
        pass

    def update(self, n=1):
        pass

    def message(self, text):
        pass

    def close(self):
        pass


class _CallbackProgress(_Quiet):
    def __init__(self, fn, total, done):
        self.fn, self.total, self.done = fn, total, done

    def update(self, n=1):
        self.done += n
        self.fn(self.done, self.total)


def _greens_progress(stream):
    state = {"last": -1}
    tty = bool(getattr(stream, "isatty", lambda: False)())

    def progress(done, total):
        pct = int(100 * done / total)
        if tty:
            stream.write(f"\rGreen's functions: {pct:3d} %")
            if done >= total:
                stream.write("\n")
            stream.flush()
        elif pct // 25 > state["last"]:
            state["last"] = pct // 25
            stream.write(f"Green's functions: {pct:3d} %\n")
            stream.flush()
    return progress


# ---------------------------------------------------------------------------------- workers
def _run_batch(greens: MovingGreens, model: Model, batch) -> list:
    """Run a batch of runs at one speed.

    Parameters
    ----------
    greens : MovingGreens
        The track's moving Green's functions for the batch's speed.
    model : Model
        Base model.
    batch : list of (index tuple, dict)
        Run index and the keyword arguments of :meth:`Model.replace`.

    Returns
    -------
    list of (index, max_force [N], min_force [N], loss_of_contact, x_max_force [m])
    """
    out = []
    for idx, over in batch:
        ds = simulate(model.replace(**over), greens=greens, cache=False)
        F = ds["contact_force"].values
        i = int(np.argmax(F))
        out.append((tuple(idx), float(F[i]), float(np.min(F)), bool(np.any(F <= 0.0)),
                    float(ds["x"].values[i])))
    return out


def _save_greens(mg: MovingGreens, path: Path) -> None:
    write_npz(mg, path)


def _load_greens(path: str) -> MovingGreens:
    mg = read_npz(path)
    if mg is None:
        raise OSError(f"the study's Green's functions in {path!r} cannot be read")
    return mg


_WORKER_GREENS: dict[str, MovingGreens] = {}
_WORKER_GREENS_MAX = 4


def _run_batch_file(path: str, model: Model, batch) -> list:
    """:func:`_run_batch` with the Green's functions read from ``path`` (once per worker)."""
    mg = _WORKER_GREENS.get(path)
    if mg is None:
        if len(_WORKER_GREENS) >= _WORKER_GREENS_MAX:
            _WORKER_GREENS.pop(next(iter(_WORKER_GREENS)))
        mg = _WORKER_GREENS[path] = _load_greens(path)
    return _run_batch(mg, model, batch)


def _process_alive(pid: int) -> bool:
    """Whether process ``pid`` exists and is not a zombie."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            state = fh.read().rsplit(b")", 1)[1].split()[0]
        return state not in (b"Z", b"X")
    except (OSError, IndexError):
        return True


def _worker_init(main_pid: int) -> None:
    """Pool worker set-up: leave Ctrl-C to the study's process; exit when it has died.

    Without the watch a worker of a SIGKILLed study would wait for work forever (its parent
    is the forkserver, which in turn waits for its workers).
    """
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch():
        while True:
            time.sleep(1.0)
            if not _process_alive(main_pid):
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="wheelrail-parent-watch").start()


def _mp_context():
    import multiprocessing as mp

    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(["wheelrail.studies"])
        return ctx
    return mp.get_context("spawn")


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


# ---------------------------------------------------------------------------------- backends
class _Recorder:
    """Collects finished runs into the result arrays, the sidecar and the progress bar."""

    def __init__(self, shape, sidecar, bar):
        self.arrays = dict(max_force=np.full(shape, np.nan), min_force=np.full(shape, np.nan),
                           loss_of_contact=np.zeros(shape, dtype=bool),
                           x_max_force=np.full(shape, np.nan))
        self.have = np.zeros(shape, dtype=bool)
        self.sidecar = sidecar
        self.bar = bar
        self.computed = 0

    def put(self, idx, values) -> None:
        a = self.arrays
        a["max_force"][idx], a["min_force"][idx], a["loss_of_contact"][idx], a["x_max_force"][idx] = values
        self.have[idx] = True

    def record(self, records) -> None:
        records = [r for r in records if not self.have[r[0]]]
        if not records:
            return
        for idx, *values in records:
            self.put(idx, values)
        if self.sidecar is not None:
            self.sidecar.write(records)
        self.computed += len(records)
        self.bar.update(len(records))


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


def _run_serial(greens, model, batches, rec):
    for si, batch in batches:
        for run in batch:
            rec.record(_run_batch(greens[si], model, [run]))


def _harvest(futures, rec):
    """Record the results of futures that finish anyway (already running), ignore errors."""
    for f in futures:
        if f.cancelled():
            continue
        try:
            rec.record(f.result())
        except BaseException:
            pass


def _worker_ready() -> int:
    return os.getpid()


class _PoolStarter(threading.Thread):
    """Starts a process pool in the background (while the Green's functions are computed)."""

    def __init__(self, workers: int):
        super().__init__(daemon=True, name="wheelrail-pool-start")
        self.workers = workers
        self.pool = None
        self.error = None
        self.start()

    def run(self):
        from concurrent.futures import ProcessPoolExecutor

        try:
            ex = ProcessPoolExecutor(max_workers=self.workers, mp_context=_mp_context(),
                                     initializer=_worker_init, initargs=(os.getpid(),))
            self.pool = ex
            for _ in range(self.workers):
                ex.submit(_worker_ready)
        except BaseException as exc:   # re-raised in the main thread by get()
            self.error = exc

    def get(self):
        """The pool, once started."""
        self.join()
        if self.error is not None:
            raise self.error
        return self.pool

    def shutdown(self):
        self.join()
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


def _run_processes(greens, model, batches, ex, rec):
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    tmp = Path(tempfile.mkdtemp(prefix="wheelrail-sweep-"))
    try:
        paths = {}
        for si, mg in greens.items():
            paths[si] = str(tmp / f"greens-{si}.npz")
            _save_greens(mg, Path(paths[si]))
        futures = []
        try:
            futures = [ex.submit(_run_batch_file, paths[si], model, batch) for si, batch in batches]
            pending = set(futures)
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in finished:
                    rec.record(f.result())
        except BrokenProcessPool as exc:
            raise RuntimeError(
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
        shutil.rmtree(tmp, ignore_errors=True)


def _run_dask(greens, model, batches, client, rec):
    from distributed import as_completed

    scattered = {si: client.scatter(mg, broadcast=True, hash=False) for si, mg in greens.items()}
    futures = {}

    def submit(si, batch, attempt=0):
        cost = sum(1.0 / greens[si].speed for _ in batch)
        f = client.submit(_run_batch, scattered[si], model, batch, pure=False, retries=2,
                          priority=int(1000 * cost))
        futures[f] = (si, batch, attempt)
        return f

    try:
        ac = as_completed([submit(si, b) for si, b in batches], loop=client.loop)
        for f in ac:
            si, batch, attempt = futures.pop(f)
            if f.status == "error" or f.status == "cancelled":
                exc = f.exception() if f.status == "error" else None
                if isinstance(exc, WheelrailError) or attempt >= 3:
                    raise exc if exc is not None else RuntimeError("a study task was cancelled")
                # lost data or worker: send this speed's Green's functions again and retry
                scattered[si] = client.scatter(greens[si], broadcast=True, hash=False)
                ac.add(submit(si, batch, attempt + 1))
                continue
            rec.record(f.result())
            f.release()
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        client.cancel(list(scattered.values()))


# ---------------------------------------------------------------------------------- dataset
def _dataset(grid: StudyGrid, model: Model, arrays, key: str, extra: dict) -> xr.Dataset:
    dims = ("flat", "depth", "speed", "position")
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
            speed=("speed", np.array(grid.speeds), dict(units="m/s", long_name="train speed")),
            position=("position", np.array(grid.positions), dict(
                units="1", long_name="impact position, fraction of a sleeper bay from a sleeper")),
            length=(("flat", "depth"), np.array(grid.lengths, dtype=float), dict(
                units="m", long_name="true flat length (new flat: l0 of its depth)")),
        ),
    )
    from . import __version__

    attrs = {k: v for k, v in model.attrs().items()
             if tuple(k.split("_", 1)) not in _SWEPT}
    attrs.update(title="wheelrail parameter study", wheelrail_version=__version__,
                 study_key=key, study_schema=STUDY_SCHEMA, n_runs=grid.n_runs,
                 static_force=float(model.wheel.preload))
    if grid.length_ratio is not None:
        attrs["length_ratio"] = float(grid.length_ratio)
    attrs.update(extra)
    ds.attrs = {k: (int(v) if isinstance(v, bool) else v) for k, v in attrs.items()}
    return ds


def _write_netcdf(ds: xr.Dataset, out: Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        ds.to_netcdf(tmp)
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()


def _load_finished(out: Path, key: str) -> xr.Dataset | None:
    if not out.exists():
        return None
    try:
        ds = xr.load_dataset(out)
    except Exception:
        return None
    if ds.attrs.get("study_key") != key:
        return None
    return ds


# ---------------------------------------------------------------------------------- sweep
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
        next to it (see the module docstring); a complete study already in ``out`` is read,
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
    """
    model = Model() if model is None else model
    if not isinstance(model, Model):
        raise TypeError(f"model must be a wheelrail.Model, got {type(model).__name__}")
    if client is not None and scheduler is not None:
        raise ValueError("give either client or scheduler, not both")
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
        raise RuntimeError(f"{int((~rec.have).sum())} runs of the study are missing")
    ds = _dataset(grid, model, rec.arrays, key, extra)
    if out is not None:
        _write_netcdf(ds, out)
        try:
            sidecar_path(out, key).unlink()
        except FileNotFoundError:
            pass
    return ds


# ---------------------------------------------------------------------------------- envelopes
def envelopes(ds: xr.Dataset) -> xr.Dataset:
    """Reduce a study over the impact positions.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`sweep`.

    Returns
    -------
    xarray.Dataset
        Over (flat, depth, speed): ``max_force`` [N] (highest maximum over the positions),
        ``max_force_lowest`` [N] (lowest maximum), ``min_force`` [N] (lowest minimum),
        ``loss_of_contact`` (bool, at any position) and ``n_loss_of_contact`` (number of
        positions with loss of contact); over (flat, depth): ``first_loss_speed`` [m/s], the
        lowest speed of the grid at which contact is lost (NaN if never).
    """
    loss = ds["loss_of_contact"].astype(bool)
    lost_any = loss.any("position")
    speeds = ds["speed"].values
    la = lost_any.transpose("flat", "depth", "speed").values
    first = np.full(la.shape[:2], np.nan)
    for a in range(la.shape[0]):
        for b in range(la.shape[1]):
            hit = speeds[la[a, b]]
            if hit.size:
                first[a, b] = hit.min()
    env = xr.Dataset(
        data_vars=dict(
            max_force=ds["max_force"].max("position").assign_attrs(
                units="N", long_name="highest maximum contact force over the impact positions"),
            max_force_lowest=ds["max_force"].min("position").assign_attrs(
                units="N", long_name="lowest maximum contact force over the impact positions"),
            min_force=ds["min_force"].min("position").assign_attrs(
                units="N", long_name="lowest minimum contact force over the impact positions"),
            loss_of_contact=lost_any.assign_attrs(
                long_name="loss of contact at any impact position"),
            n_loss_of_contact=loss.sum("position").astype(np.int64).assign_attrs(
                units="1", long_name="number of impact positions with loss of contact"),
            first_loss_speed=(("flat", "depth"), first, dict(
                units="m/s", long_name="lowest speed of the grid with loss of contact")),
        ),
        attrs=dict(ds.attrs, n_positions=int(ds.sizes["position"])),
    )
    return env


def envelope_table(env: xr.Dataset) -> str:
    """Text table of :func:`envelopes` (speeds in km/h, forces in kN, lengths in mm)."""
    n_pos = env.attrs.get("n_positions", "?")
    head = (f"{'flat':8s} {'depth':>6s} {'length':>7s} {'speed':>7s} {'max F':>8s} "
            f"{'lowest':>8s} {'min F':>8s} {'lost':>6s}\n"
            f"{'':8s} {'[mm]':>6s} {'[mm]':>7s} {'[km/h]':>7s} {'[kN]':>8s} "
            f"{'max [kN]':>8s} {'[kN]':>8s} {'of ' + str(n_pos):>6s}")
    lines = [head]
    firsts = []
    for flat in env["flat"].values:
        for depth in env["depth"].values:
            e = env.sel(flat=flat, depth=depth)
            length = float(e["length"]) if "length" in e.coords else math.nan
            for v in env["speed"].values:
                s = e.sel(speed=v)
                lines.append(
                    f"{str(flat):8s} {depth * 1e3:6.2f} {length * 1e3:7.1f} {v * 3.6:7.1f} "
                    f"{float(s['max_force']) / 1e3:8.1f} {float(s['max_force_lowest']) / 1e3:8.1f} "
                    f"{float(s['min_force']) / 1e3:8.1f} {int(s['n_loss_of_contact']):6d}")
            fl = float(e["first_loss_speed"])
            where = "never" if math.isnan(fl) else f"{fl * 3.6:g} km/h"
            firsts.append(f"first loss of contact, {flat} flat {depth * 1e3:g} mm: {where}")
    return "\n".join(lines + [""] + firsts)
