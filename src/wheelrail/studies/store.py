"""The result store of a parameter study: the sidecar file, the result arrays, NetCDF.

Every run gives four numbers (:data:`RESULT_VARIABLES`): the maximum and minimum contact
force [N], whether contact was lost (bool; 0/1 in a sidecar) and the wheel-centre position
of the maximum [m] (x = 0 at a sleeper); a study with track loads four more
(:data:`TRACK_LOAD_RESULTS`): the highest and lowest rail-seat (pad) force [N], the highest
ballast force [N] over its sleepers and the highest rail bending moment [N m] over its rail
points, each over the whole run.  Such a study also holds the static values of those loads
(:data:`STATIC_LOAD_VARIABLES`, over the varied dimensions only).

* the sidecar (:func:`sidecar_path`, :func:`read_sidecar`, ``_scan_sidecar``,
  ``_Sidecar``): JSON lines next to the study's output file, one finished run a line, each
  with a checksum of its content and of the study's key (format in :mod:`wheelrail.studies`);
* :func:`check_results`: what a stored run's numbers must satisfy (types, finite, 0 <= min
  <= max <= the model's force limit, loss of contact exactly where the minimum is 0);
* ``_Recorder``: collects finished runs into the result arrays of shape (flat, depth, speed,
  position, *vary), the sidecar and the progress bar;
* ``_dataset``: the study's xarray Dataset from the result arrays, with a checksum of its
  variables and coordinates (``study_checksum``, :func:`study_checksum`) and one of its
  other attributes (``attrs_checksum``, :func:`attrs_checksum`), both verified by
  :func:`check_study`; ``_write_netcdf`` and ``_load_finished`` write a finished study to
  NetCDF and read it back, verified;
* :func:`study_lock`: one study at a time writes to an output file (a lock file beside it).

Nothing stored is trusted: a sidecar record or a finished study that fails its checksum or
the checks of :func:`check_results`, or that was stored for another grid, is not used (the
study warns and computes those runs again).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from .._version import __version__
from ..assembly.assemble import FORCE_LIMIT_FACTOR
from ..errors import ParameterError
from ..model.flats import FlatKind
from ..model.parameters import Model
from ..results.dataset import netcdf_encoding
from .grid import _SWEPT, STUDY_SCHEMA, StudyGrid, vary_metadata

__all__ = ["sidecar_path", "read_sidecar", "check_results", "study_checksum",
           "attrs_checksum", "check_study", "study_lock", "lock_path", "RESULT_VARIABLES", "TRACK_LOAD_RESULTS", "STATIC_LOAD_VARIABLES"]

#: the per-run results, in the order of a sidecar line's ``r`` field
RESULT_VARIABLES = ("max_force", "min_force", "loss_of_contact", "x_max_force")

#: the per-run track-load results of a study with track loads, after
#: :data:`RESULT_VARIABLES` in a sidecar line's ``r`` field: name -> (units, long name)
TRACK_LOAD_RESULTS = {
    "max_pad_force": ("N", "maximum rail-seat (pad) force of the run over its sleepers, "
                           "compression positive"),
    "min_pad_force": ("N", "minimum rail-seat (pad) force of the run over its sleepers "
                           "(negative: the pad in tension)"),
    "max_ballast_force": ("N", "maximum ballast force of the run over its sleepers, "
                               "compression positive"),
    "max_bending_moment": ("N m", "maximum rail bending moment of the run over its rail "
                                  "points, sagging positive"),
}

#: the static loads of a study with track loads (over its varied dimensions): name ->
#: (quantity of :func:`wheelrail.track.loads.static_loads`, units, long name); each the
#: highest over the study's points of the static value under the preload above the point
STATIC_LOAD_VARIABLES = {
    "static_pad_force": ("pad_force", "N", "static rail-seat (pad) force under the preload "
                                           "above the sleeper (highest over the sleepers)"),
    "static_ballast_force": ("ballast_force", "N", "static ballast force under the preload "
                                                   "above the sleeper (highest over the "
                                                   "sleepers)"),
    "static_bending_moment": ("bending_moment", "N m", "static rail bending moment under the "
                                                       "preload above the point (highest "
                                                       "over the rail points)"),
}

_FSYNC_INTERVAL = 2.0   # s between fsyncs of the sidecar (it is flushed after every batch)
_CHECKSUM_CHARS = 16    # hex digits of a sidecar checksum (64 bits: for damage, not forgery)


# ---------------------------------------------------------------------------------- checks
def force_limits(grid: StudyGrid, model: Model):
    """The force limit [N] of every run: FORCE_LIMIT_FACTOR times its preload (a float, or
    an array that broadcasts to ``grid.shape`` when the preload is varied).

    A run whose force leaves [0, limit] stops as numerically unstable, so no stored maximum
    exceeds it.
    """
    if "wheel.preload" not in grid.vary_keys:
        return FORCE_LIMIT_FACTOR * float(model.wheel.preload)
    k = grid.vary_keys.index("wheel.preload")
    shape = [1] * len(grid.shape)
    shape[4 + k] = -1
    values = np.array(grid.vary[k][1], dtype=float)
    return FORCE_LIMIT_FACTOR * values.reshape(shape)


def check_results(max_force, min_force, loss_of_contact, x_max_force,
                  force_limit=math.inf, *, track_loads=None) -> str | None:
    """What is wrong with stored run results, or None when they are plausible.

    The contact force is a sum of spring forces k dx max(0, ...) >= 0 and the kernels stop a
    run whose force leaves [0, force_limit], so a run's results satisfy: all finite,
    0 <= min_force <= max_force <= force_limit, and loss of contact (the force reached 0)
    exactly where min_force == 0.  The track loads of a run are finite and its lowest pad
    force is not above its highest (the pad can be in tension: no sign is implied).

    Parameters
    ----------
    max_force, min_force : float or ndarray, N
    loss_of_contact : bool or ndarray of bool
    x_max_force : float or ndarray, m
    force_limit : float or ndarray, N
        The model's force limit (:data:`wheelrail.assembly.assemble.FORCE_LIMIT_FACTOR` times the
        preload), broadcast against the others.
    track_loads : sequence of 4 floats or ndarrays, optional
        ``max_pad_force`` [N], ``min_pad_force`` [N], ``max_ballast_force`` [N] and
        ``max_bending_moment`` [N m] (:data:`TRACK_LOAD_RESULTS`) of a study with track
        loads.

    Returns
    -------
    str or None
        The first problem found, e.g. ``"min_force -5 N < 0"``; None if there is none.
    """
    why = _check_forces(max_force, min_force, loss_of_contact, x_max_force, force_limit)
    if why is None and track_loads is not None:
        why = _check_loads(*track_loads)
    return why


def _check_loads(max_pad, min_pad, max_ballast, max_moment) -> str | None:
    """The track-load rules of :func:`check_results`: finite, min_pad <= max_pad."""
    values = dict(zip(TRACK_LOAD_RESULTS, (max_pad, min_pad, max_ballast, max_moment)))
    if not any(isinstance(v, np.ndarray) for v in values.values()):
        for name, v in values.items():            # one run's numbers: no numpy (fast)
            if not math.isfinite(v):
                return f"{name} {float(v)!r} is not finite"
        if min_pad > max_pad:
            return f"min_pad_force {min_pad:g} N > max_pad_force {max_pad:g} N"
        return None
    for name, v in values.items():
        bad = ~np.isfinite(np.asarray(v, dtype=float))
        if bad.any():
            at = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
            where = f" at {tuple(int(j) for j in at)}" if bad.ndim else ""
            return f"{name} {float(np.asarray(v, dtype=float)[at])!r} is not finite{where}"
    hi, lo = np.asarray(max_pad, dtype=float), np.asarray(min_pad, dtype=float)
    bad = lo > hi
    if bad.any():
        at = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
        where = f" at {tuple(int(j) for j in at)}" if bad.ndim else ""
        return (f"min_pad_force {float(lo[at]):g} N > max_pad_force {float(hi[at]):g} "
                f"N{where}")
    return None


def _check_forces(max_force, min_force, loss_of_contact, x_max_force,
                  force_limit=math.inf) -> str | None:
    """The contact-force rules of :func:`check_results`."""
    args = (max_force, min_force, loss_of_contact, x_max_force, force_limit)
    if not any(isinstance(a, np.ndarray) for a in args):
        return _check_run(*args)
    mx, mn, xm = (np.asarray(a, dtype=float) for a in (max_force, min_force, x_max_force))
    loss = np.asarray(loss_of_contact)
    if loss.dtype != bool:
        return f"loss_of_contact has dtype {loss.dtype}, not bool"
    lim = np.broadcast_to(np.asarray(force_limit, dtype=float), mx.shape)

    def first(bad, text):
        i = np.unravel_index(int(np.argmax(bad)), bad.shape) if bad.ndim else ()
        at = f" at {tuple(int(j) for j in i)}" if bad.ndim else ""
        return text(i) + at

    for name, a in (("max_force", mx), ("min_force", mn), ("x_max_force", xm)):
        bad = ~np.isfinite(a)
        if bad.any():
            return first(bad, lambda i, a=a, name=name: f"{name} {float(a[i])!r} is not finite")
    checks = (
        (mn < 0, lambda i: f"min_force {float(mn[i]):g} N < 0"),
        (mn > mx, lambda i: f"min_force {float(mn[i]):g} N > max_force {float(mx[i]):g} N"),
        (mx > lim, lambda i: f"max_force {float(mx[i]):g} N above the force limit "
                             f"{float(lim[i]):g} N of the model"),
        (loss != (mn == 0), lambda i: f"loss_of_contact {bool(loss[i])} with min_force "
                                      f"{float(mn[i]):g} N"),
    )
    for bad, text in checks:
        bad = np.asarray(bad)
        if bad.any():
            return first(bad, text)
    return None


def _check_run(mx, mn, loss, xm, limit) -> str | None:
    """:func:`check_results` of one run's plain numbers (the same rules, without numpy: a
    sidecar of 10^7 runs is checked run by run)."""
    if not isinstance(loss, (bool, np.bool_)):
        return f"loss_of_contact has type {type(loss).__name__}, not bool"
    for name, v in (("max_force", mx), ("min_force", mn), ("x_max_force", xm)):
        if not math.isfinite(v):
            return f"{name} {float(v)!r} is not finite"
    if mn < 0:
        return f"min_force {mn:g} N < 0"
    if mn > mx:
        return f"min_force {mn:g} N > max_force {mx:g} N"
    if mx > limit:
        return f"max_force {mx:g} N above the force limit {float(limit):g} N of the model"
    if bool(loss) != (mn == 0):
        return f"loss_of_contact {bool(loss)} with min_force {mn:g} N"
    return None


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:_CHECKSUM_CHARS]


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _record_checksum(key: str, idx, r) -> str:
    """Checksum of a sidecar record: the study's key, the indices and the results as written."""
    return _digest(key + _canonical([list(idx), list(r)]))


def _header(key: str, shape, dims, names=None) -> dict:
    head = dict(wheelrail_sweep=STUDY_SCHEMA, key=key, shape=list(shape))
    if dims is not None:
        head["dims"] = list(dims)
    if names is not None and tuple(names) != RESULT_VARIABLES:
        head["r"] = list(names)                # what a record's numbers are
    head["c"] = _digest(_canonical(head))
    return head


def _header_ok(head) -> bool:
    """Whether a parsed header line is intact (its checksum matches its content)."""
    if not isinstance(head, dict) or not isinstance(head.get("c"), str):
        return False
    body = {k: v for k, v in head.items() if k != "c"}
    try:
        return head["c"] == _digest(_canonical(body))
    except (TypeError, ValueError):
        return False


def _record_line(key: str, idx, values) -> bytes:
    mx, mn, loss, xm, *loads = values
    r = [float(mx), float(mn), int(bool(loss)), float(xm), *(float(v) for v in loads)]
    idx = [int(i) for i in idx]
    return json.dumps({"i": idx, "r": r, "c": _record_checksum(key, idx, r)}).encode() + b"\n"


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _parse_record(line: bytes, key: str, shape, force_limit, width: int = 4):
    """``(index, (max, min, loss, x[, 4 track loads]))`` of a sidecar line (``width`` 4 or
    8 numbers), or a text saying why it fails."""
    try:
        rec = json.loads(line)
    except ValueError:
        return "not JSON"
    if not isinstance(rec, dict) or set(rec) != {"i", "r", "c"}:
        return "not a record {i, r, c}"
    idx, r, c = rec["i"], rec["r"], rec["c"]
    if not (isinstance(idx, list) and all(isinstance(i, int) and not isinstance(i, bool)
                                          for i in idx)):
        return f"index {idx!r} is not a list of integers"
    if len(idx) != len(shape) or any(not 0 <= i < n for i, n in zip(idx, shape)):
        return f"index {idx} is outside the grid {list(shape)}"
    if not (isinstance(r, list) and len(r) == width):
        return f"results are not {width} numbers"
    mx, mn, loss, xm, *loads = r
    if not all(_is_number(v) for v in (mx, mn, xm, *loads)):
        return f"results {r!r} are not numbers"
    if not (isinstance(loss, bool) or (isinstance(loss, int) and loss in (0, 1))):
        return f"loss of contact {loss!r} is not 0, 1, true or false"
    try:
        ok = c == _record_checksum(key, idx, r)
    except (TypeError, ValueError):       # NaN or infinity in the numbers
        ok = False
    if not ok:
        return "checksum does not match (damaged, or written for another study)"
    idx = tuple(idx)
    limit = force_limit if np.ndim(force_limit) == 0 else \
        float(np.broadcast_to(force_limit, shape)[idx])
    why = check_results(mx, mn, bool(loss), xm, limit, track_loads=loads or None)
    if why is not None:
        return why
    return idx, (float(mx), float(mn), bool(loss), float(xm), *(float(v) for v in loads))


# ---------------------------------------------------------------------------------- sidecar
def sidecar_path(out, key: str) -> Path:
    """Sidecar file [path] of the study with hash ``key`` whose result goes to ``out``."""
    out = Path(out)
    return out.with_name(f"{out.name}.sweep-{key[:16]}.jsonl")


@dataclass
class _Scan:
    """What a sidecar holds.

    ``runs``: the verified records {index: (max, min, loss, x)}; ``header``: ``"ok"``,
    ``"damaged"`` (no intact header line), ``"schema"`` (a header of another sidecar schema:
    another wheelrail version), ``"other"`` (an intact header of another study or grid);
    ``n_lines``: complete lines after the header; ``rejected``: (line
    number, why) of the lines not used; ``cut``: the last line was cut short (a write that a
    kill interrupted; not used, not an error).
    """

    runs: dict = field(default_factory=dict)
    header: str = "ok"
    n_lines: int = 0
    rejected: list = field(default_factory=list)
    cut: bool = False

    @property
    def clean(self) -> bool:
        """Whether the file can be appended to as it is."""
        return self.header == "ok" and not self.rejected


def _scan_sidecar(path, key: str, shape, force_limit=math.inf, width: int = 4) -> _Scan | None:
    """Read and verify a sidecar; None if it does not exist or holds no complete line.

    ``width``: the numbers of a record, 4 (:data:`RESULT_VARIABLES`) or 8 (with
    :data:`TRACK_LOAD_RESULTS`).

    Every record is verified on its own (its checksum covers the study's key), so the
    records of a sidecar with a damaged header are still recovered.
    """
    try:
        fh = open(path, "rb")
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError):
        return None
    scan = _Scan()
    with fh:                                 # line by line: a sidecar can hold 10^7 runs
        first = fh.readline()
        if not first.endswith(b"\n"):
            return None                      # not even the header is complete
        try:
            head = json.loads(first)
        except ValueError:
            head = None
        schema = head.get("wheelrail_sweep") if isinstance(head, dict) else None
        if isinstance(schema, int) and not isinstance(schema, bool) and schema != STUDY_SCHEMA:
            scan.header = "schema"
        elif not _header_ok(head):
            scan.header = "damaged"
        elif not (schema == STUDY_SCHEMA and head.get("key") == key
                  and head.get("shape") == list(shape)):
            scan.header = "other"
        for n, line in enumerate(fh, start=2):
            if not line.endswith(b"\n"):
                scan.cut = True              # the piece after the last newline is incomplete
                break
            if not line.strip():
                continue
            scan.n_lines += 1
            got = _parse_record(line, key, shape, force_limit, width)
            if isinstance(got, str):
                scan.rejected.append((n, got))
                continue
            scan.runs.setdefault(*got)
    return scan


def read_sidecar(path, key: str, shape, force_limit=math.inf,
                 track_loads: bool = False) -> dict | None:
    """The verified finished runs of a sidecar: {index tuple: (max, min, loss, x)}, with
    ``track_loads`` {index tuple: (max, min, loss, x, max_pad, min_pad, max_ballast,
    max_moment)}.

    Returns None when the file does not exist.  Each record is checked on its own: its
    checksum (of the study's key and the record's numbers), its types (integer indices
    inside ``shape``; forces and position numbers; loss of contact 0, 1, true or false) and
    its values (:func:`check_results`); a record that fails, a line cut short and the
    records of another study are left out.  The first record of a run wins.

    Parameters
    ----------
    path : str or Path
        The sidecar file.
    key : str
        Hash of the study's grid and model.
    shape : tuple of int
        Shape of the study grid (flat, depth, speed, position, *vary).
    force_limit : float or ndarray, N
        The runs' force limit (broadcast to ``shape``; default no limit).
    track_loads : bool
        Whether the study records track loads (:data:`TRACK_LOAD_RESULTS`, N and N m: 8
        numbers a record); a record of the other width is not used.
    """
    scan = _scan_sidecar(path, key, shape, force_limit, 8 if track_loads else 4)
    if scan is None:
        return None if not Path(path).exists() else {}
    return scan.runs


def _aside_path(path: Path) -> Path:
    """A free name next to ``path`` for a damaged file moved aside: ``NAME.damaged[-N]``."""
    cand = path.with_name(path.name + ".damaged")
    n = 1
    while cand.exists():
        n += 1
        cand = path.with_name(f"{path.name}.damaged-{n}")
    return cand


class _Sidecar:
    """Append-only record of finished runs (flushed per batch, fsynced every few seconds).

    ``valid``: the file at ``path`` is this study's and intact; it is appended to (a line
    cut short at its end is cut off first).  Otherwise the first write starts a new file.
    """

    def __init__(self, path: Path, key: str, shape, valid: bool, dims=None,
                 names=RESULT_VARIABLES):
        self.path = path
        self.key = key
        self.shape = shape
        self.dims = dims
        self.names = tuple(names)
        self._fh = None
        self._valid = valid
        self._last_sync = 0.0

    def _head(self) -> bytes:
        return json.dumps(_header(self.key, self.shape, self.dims, self.names)).encode() + b"\n"

    def _open(self):
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self._valid and self.path.exists():
            fh = open(self.path, "r+b")
            data_end = fh.seek(0, os.SEEK_END)
            if data_end > 0:
                fh.seek(max(0, data_end - 65536))
                tail = fh.read()
                if not tail.endswith(b"\n"):       # a record cut short by a kill: drop it
                    cut = tail.rfind(b"\n")
                    fh.truncate(data_end - len(tail) + cut + 1 if cut >= 0 else 0)
            fh.seek(0, os.SEEK_END)
            if fh.tell() == 0:
                fh.write(self._head())
        else:
            fh = open(self.path, "wb")
            fh.write(self._head())
        self._fh = fh

    def rewrite(self, runs: dict) -> None:
        """Replace the file (atomically) by a new header and the records ``runs``."""
        self.close()
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        try:
            with open(tmp, "wb") as fh:
                fh.write(self._head())
                fh.write(b"".join(_record_line(self.key, idx, v) for idx, v in runs.items()))
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
        finally:
            if tmp.exists():
                tmp.unlink()
        self._valid = True

    def write(self, records) -> None:
        if self._fh is None:
            self._open()
        buf = b"".join(_record_line(self.key, idx, values) for idx, *values in records)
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


def _other_sidecars(out: Path, key: str) -> list:
    """The sidecars next to ``out`` of studies with another key."""
    own = sidecar_path(out, key).name
    pattern = re.compile(re.escape(out.name) + r"\.sweep-[0-9a-f]{16}\.jsonl")
    try:
        return sorted(p for p in out.parent.iterdir()
                      if pattern.fullmatch(p.name) and p.name != own and p.is_file())
    except OSError:
        return []


def _count_lines(path: Path) -> int:
    """Complete record lines of a sidecar [-] (its finished runs, unverified)."""
    try:
        return max(0, path.read_bytes().count(b"\n") - 1)
    except OSError:
        return 0


# ---------------------------------------------------------------------------------- arrays
class _Recorder:
    """Collects finished runs into the result arrays, the sidecar and the progress bar
    (``names``: the numbers of a run, :data:`RESULT_VARIABLES` and with track loads
    :data:`TRACK_LOAD_RESULTS`)."""

    def __init__(self, shape, sidecar, bar, names=RESULT_VARIABLES):
        self.names = tuple(names)
        self.arrays = {n: np.zeros(shape, dtype=bool) if n == "loss_of_contact"
                       else np.full(shape, np.nan) for n in self.names}
        self.have = np.zeros(shape, dtype=bool)
        self.sidecar = sidecar
        self.bar = bar
        self.computed = 0

    def put(self, idx, values) -> None:
        if len(values) != len(self.names):
            raise ValueError(f"a run of this study gives {len(self.names)} numbers, got "
                             f"{len(values)}")
        for name, v in zip(self.names, values):
            self.arrays[name][idx] = v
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

    def broadcast_round(self, grid: StudyGrid) -> None:
        """Give a round wheel's runs at every depth the numbers of its run at the first
        (:meth:`StudyGrid.source`)."""
        for a, kind in enumerate(grid.flats):
            if kind is FlatKind.NONE and len(grid.depths) > 1:
                for arr in (*self.arrays.values(), self.have):
                    arr[a, 1:] = arr[a, :1]


# ---------------------------------------------------------------------------------- dataset
def _vary_coord(key: str, values) -> tuple:
    """The coordinate of a varied field: its values with the field's unit and description."""
    md = vary_metadata(key)
    unit = "1" if md["unit"] in ("", "-") else md["unit"]
    dtype = np.int64 if md["integer"] else float
    return (key, np.array(values, dtype=dtype), dict(units=unit, long_name=md["doc"]))


def _canonical_bytes(values: np.ndarray) -> bytes:
    """The bytes of an array as :func:`study_checksum` hashes them (NetCDF round trips
    keep them): little-endian float64 (NaN canonical), int64, uint8 for bool, JSON text."""
    a = np.asarray(values)
    if a.dtype == bool:
        return a.astype(np.uint8).tobytes()
    if a.dtype.kind in "iu":
        return a.astype("<i8").tobytes()
    if a.dtype.kind == "f":
        a = a.astype("<f8")
        return np.where(np.isnan(a), np.nan, a).astype("<f8").tobytes()
    return _canonical([str(x) for x in a.ravel().tolist()]).encode()


def study_checksum(ds: xr.Dataset) -> str:
    """Checksum [hex] of a study's numbers: its result variables (with track loads, those of
    :data:`TRACK_LOAD_RESULTS` and :data:`STATIC_LOAD_VARIABLES` too) and its coordinates
    (names, dimensions, values) and its ``study_key`` (the ``study_checksum`` attribute of
    a study).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.studies.sweep`.
    """
    h = hashlib.sha256(str(ds.attrs.get("study_key", "")).encode())
    loads = [n for n in (*TRACK_LOAD_RESULTS, *STATIC_LOAD_VARIABLES) if n in ds.variables]
    for name in [*RESULT_VARIABLES, *loads, *sorted(str(c) for c in ds.coords)]:
        if name not in ds.variables:
            h.update(f"|{name}:missing".encode())
            continue
        var = ds.variables[name]
        h.update(f"|{name}:{','.join(map(str, var.dims))}:{var.shape}:".encode())
        h.update(_canonical_bytes(var.values))
    return h.hexdigest()


#: the attributes that :func:`attrs_checksum` leaves out (the checksums themselves)
_CHECKSUM_ATTRS = ("study_checksum", "attrs_checksum")


def _attr_bytes(value) -> bytes:
    """The bytes of an attribute as :func:`attrs_checksum` hashes them (NetCDF round trips
    keep them: a list comes back as an array, one of length 1 as a scalar)."""
    if isinstance(value, str):
        return b"s" + value.encode()
    a = np.atleast_1d(np.asarray(value)).ravel()
    if a.dtype.kind in "US":
        return b"s" + _canonical([str(x) for x in a.tolist()]).encode()
    return b"n" + _canonical_bytes(a.astype(float) if a.dtype.kind in "iub" else a)


def attrs_checksum(ds: xr.Dataset) -> str:
    """Checksum [hex] of a study's attributes but its two checksums: the model's parameters,
    the static force, the track-load points, the timings (``attrs_checksum`` attribute).

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.studies.sweep`.
    """
    h = hashlib.sha256()
    for name in sorted(str(k) for k in ds.attrs):
        if name not in _CHECKSUM_ATTRS:
            h.update(f"|{name}:".encode())
            h.update(_attr_bytes(ds.attrs[name]))
    return h.hexdigest()


def check_study(ds: xr.Dataset) -> str | None:
    """What is wrong with a stored study's checksums, or None when its numbers, coordinates
    and attributes are those it was written with (:func:`study_checksum`,
    :func:`attrs_checksum`).

    A study without ``attrs_checksum`` (written by wheelrail 0.1.0 before its attributes
    were covered) is refused: its attributes (the static force drawn as the static line,
    the model) cannot be trusted.

    Parameters
    ----------
    ds : xarray.Dataset
        A study read from a file.
    """
    stored = ds.attrs.get("study_checksum")
    if stored is None:
        return "it carries no checksum (study_checksum)"
    if stored != study_checksum(ds):
        return "its numbers do not match their checksum"
    stored = ds.attrs.get("attrs_checksum")
    if stored is None:
        return ("it carries no checksum of its attributes (attrs_checksum: written by an "
                "older wheelrail); run the study again")
    if stored != attrs_checksum(ds):
        return "its attributes (model, static force) do not match their checksum"
    return None


def _dataset(grid: StudyGrid, model: Model, arrays, key: str, extra: dict,
             static=None) -> xr.Dataset:
    """The study's Dataset; ``static``: with track loads, {name of
    :data:`STATIC_LOAD_VARIABLES`: array over the varied dimensions}."""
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
                speed_kmh=np.round(np.array(grid.speeds, dtype=float) * 3.6, 9))),
            position=("position", np.array(grid.positions), dict(
                units="1", long_name="impact position, fraction of a sleeper bay from a sleeper")),
            length=(*length, dict(
                units="m", long_name="true flat length (new flat: l0 of its depth)")),
            **{k: _vary_coord(k, values) for k, values in grid.vary},
        ),
    )
    for name, (unit, long) in TRACK_LOAD_RESULTS.items():
        if name in arrays:
            ds[name] = (dims, arrays[name], dict(units=unit, long_name=long))
    for name, values in (static or {}).items():
        _, unit, long = STATIC_LOAD_VARIABLES[name]
        ds[name] = (grid.vary_keys, np.asarray(values, dtype=float),
                    dict(units=unit, long_name=long))
    fixed = _SWEPT | {tuple(k.split(".", 1)) for k in grid.vary_keys}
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
                **{k: list(v) for k, v in grid.vary})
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
    why = check_results(*(ds[v].values for v in RESULT_VARIABLES), force_limit,
                        track_loads=loads)
    if why is not None:
        return _Finished("damaged", why=why)
    return _Finished("ok", ds)
