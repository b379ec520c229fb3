"""The sidecar of a parameter study: its finished runs, one a line, next to its output file.

JSON lines (format in :mod:`wheelrail.studies`): a header naming the study (its key, grid
shape and dimensions) and one record a finished run, each with a checksum of its content
and of the study's key, so that nothing read back is trusted unchecked.

* :func:`sidecar_path`: the sidecar of a study writing to ``out``;
* :func:`read_sidecar`: its verified records; :func:`open_sidecar`: those records and the
  :class:`Sidecar` to append to, a damaged file reported, moved aside and rewritten;
* :class:`Sidecar`: the append-only file (flushed per batch, fsynced every few seconds);
* :func:`record_checksum`, :func:`header`: what a record's and the header's checksums cover;
* :func:`remove_other_sidecars`: the sidecars of other unfinished studies of ``out``, once
  this one is in it.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import WheelrailWarning, user_stacklevel
from .grid import STUDY_SCHEMA, StudyGrid
from .records import (RESULT_VARIABLES, WHEEL_RESULTS, canonical_json, check_results,
                      result_names)

__all__ = ["sidecar_path", "read_sidecar", "open_sidecar", "Sidecar", "record_checksum",
           "header", "remove_other_sidecars"]

_FSYNC_INTERVAL = 2.0   # s between fsyncs of the sidecar (it is flushed after every batch)
_CHECKSUM_CHARS = 16    # hex digits of a sidecar checksum (64 bits: for damage, not forgery)


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:_CHECKSUM_CHARS]


def record_checksum(key: str, idx, r) -> str:
    """Checksum [hex] of a sidecar record: the study's key, the indices and the results as
    written.

    Parameters
    ----------
    key : str
        The study's hash.
    idx : sequence of int
        The run's indices into the grid (flat, depth, speed, position, *vary).
    r : sequence of float
        The run's numbers as written (N, N, 0/1, m[, N, N, N, N m]).
    """
    return _digest(key + canonical_json([list(idx), list(r)]))


def header(key: str, shape, dims, names=None) -> dict:
    """The header of a sidecar, with its checksum (``"c"``) of its other fields.

    Parameters
    ----------
    key : str
        The study's hash.
    shape : tuple of int
        The grid's shape.
    dims : tuple of str, optional
        The grid's dimensions.
    names : tuple of str, optional
        A record's numbers (:func:`wheelrail.studies.records.result_names`).
    """
    head = dict(wheelrail_sweep=STUDY_SCHEMA, key=key, shape=list(shape))
    if dims is not None:
        head["dims"] = list(dims)
    if names is not None and tuple(names) != RESULT_VARIABLES:
        head["r"] = list(names)                # what a record's numbers are
    head["c"] = _digest(canonical_json(head))
    return head


def _header_ok(head) -> bool:
    """Whether a parsed header line is intact (its checksum matches its content)."""
    if not isinstance(head, dict) or not isinstance(head.get("c"), str):
        return False
    body = {k: v for k, v in head.items() if k != "c"}
    try:
        return head["c"] == _digest(canonical_json(body))
    except (TypeError, ValueError):
        return False


def _record_line(key: str, idx, values) -> bytes:
    """A record of a run's numbers: the main wheel's four, the track loads' floats, then
    with several wheels each per-wheel tuple's N values in turn (loss of contact 0/1)."""
    mx, mn, loss, xm, *rest = values
    r = [float(mx), float(mn), int(bool(loss)), float(xm)]
    per = [v for v in rest if isinstance(v, tuple)]       # per wheel (records.WHEEL_RESULTS)
    r.extend(float(v) for v in rest if not isinstance(v, tuple))
    for j, v in enumerate(per):
        r.extend(int(bool(w)) if j == 2 else float(w) for w in v)
    idx = [int(i) for i in idx]
    return json.dumps({"i": idx, "r": r, "c": record_checksum(key, idx, r)}).encode() + b"\n"


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _is_flag(v) -> bool:
    return isinstance(v, bool) or (isinstance(v, int) and v in (0, 1))


def _parse_record(line: bytes, key: str, shape, force_limit, width: int = 4,
                  n_wheels: int = 1):
    """``(index, (max, min, loss, x[, 4 track loads][, 4 tuples of n_wheels]))`` of a sidecar
    line (``width`` 4 or 8 numbers, and with several wheels 4 n_wheels more), or a text
    saying why it fails."""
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
    n_per = 4 * n_wheels if n_wheels > 1 else 0
    if not (isinstance(r, list) and len(r) == width + n_per):
        return f"results are not {width + n_per} numbers"
    mx, mn, loss, xm, *loads = r[:width]
    per = [r[width + j * n_wheels:width + (j + 1) * n_wheels] for j in range(4)] if n_per else []
    flags = per[2] if per else []
    numbers = [v for j, p in enumerate(per) if j != 2 for v in p]
    if not all(_is_number(v) for v in (mx, mn, xm, *loads, *numbers)):
        return f"results {r!r} are not numbers"
    for v in (loss, *flags):
        if not _is_flag(v):
            return f"loss of contact {v!r} is not 0, 1, true or false"
    try:
        ok = c == record_checksum(key, idx, r)
    except (TypeError, ValueError):       # NaN or infinity in the numbers
        ok = False
    if not ok:
        return "checksum does not match (damaged, or written for another study)"
    idx = tuple(idx)
    limit = force_limit if np.ndim(force_limit) == 0 else \
        float(np.broadcast_to(force_limit, shape)[idx])
    wheels = [tuple(bool(v) if j == 2 else float(v) for v in p) for j, p in enumerate(per)]
    why = check_results(mx, mn, bool(loss), xm, limit, track_loads=loads or None,
                        wheels=wheels or None)
    if why is not None:
        return why
    return idx, (float(mx), float(mn), bool(loss), float(xm), *(float(v) for v in loads),
                 *wheels)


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


def _scan_sidecar(path, key: str, shape, force_limit=math.inf, width: int = 4,
                  n_wheels: int = 1) -> _Scan | None:
    """Read and verify a sidecar; None if it does not exist or holds no complete line.

    ``width``: the numbers of a record, 4 (:data:`RESULT_VARIABLES`) or 8 (with
    :data:`TRACK_LOAD_RESULTS`); ``n_wheels``: with more than one, 4 ``n_wheels`` numbers
    more (:data:`~wheelrail.studies.records.WHEEL_RESULTS`).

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
            got = _parse_record(line, key, shape, force_limit, width, n_wheels)
            if isinstance(got, str):
                scan.rejected.append((n, got))
                continue
            scan.runs.setdefault(*got)
    return scan


def read_sidecar(path, key: str, shape, force_limit=math.inf,
                 track_loads: bool = False, n_wheels: int = 1) -> dict | None:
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
    n_wheels : int
        The wheels of the study's runs: with more than one, a record ends in their numbers
        (:data:`~wheelrail.studies.records.WHEEL_RESULTS`, four tuples of ``n_wheels``).
    """
    scan = _scan_sidecar(path, key, shape, force_limit, 8 if track_loads else 4, n_wheels)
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


class Sidecar:
    """Append-only record of finished runs (flushed per batch, fsynced every few seconds).

    Parameters
    ----------
    path : Path
        The file (:func:`sidecar_path`).
    key : str
        The study's hash.
    shape : tuple of int
        The grid's shape.
    valid : bool
        The file at ``path`` is this study's and intact: it is appended to (a line cut short
        at its end is cut off first).  Otherwise the first write starts a new file.
    dims : tuple of str, optional
        The grid's dimensions (in the header).
    names : tuple of str
        A record's numbers (:func:`wheelrail.studies.records.result_names`).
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
        return json.dumps(header(self.key, self.shape, self.dims, self.names)).encode() + b"\n"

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
        """Replace the file (atomically) by a new header and the records ``runs``.

        Parameters
        ----------
        runs : dict
            {index tuple: the run's numbers}.
        """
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
        """Append finished runs (flushed; fsynced every few seconds).

        Parameters
        ----------
        records : list of (index tuple, number, ...)
            The runs and their numbers (N, N, bool, m[, N, N, N, N m]).
        """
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
        """Flush, fsync and close the file (it is opened again by the next write)."""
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


def remove_other_sidecars(out: Path, key: str) -> None:
    """Remove the sidecars of other (unfinished) studies of ``out`` once this one is in it:
    they could only be resumed by overwriting it.  A warning names each and its runs.

    Parameters
    ----------
    out : Path
        The study's output file.
    key : str
        This study's hash (its own sidecar is kept).
    """
    for p in _other_sidecars(out, key):
        n = _count_lines(p)
        try:
            p.unlink()
        except OSError:
            continue
        warnings.warn(f"removed {p.name}, the sidecar of an unfinished study with other "
                      f"arguments ({n} finished run(s)) that also wrote to {out}: it now holds "
                      f"this study", WheelrailWarning, stacklevel=user_stacklevel())


def open_sidecar(side: Path, key: str, grid: StudyGrid, limit):
    """The verified finished runs of the study's sidecar and the sidecar to append to.

    A sidecar that is not intact (its header damaged or of another study, or records that
    fail their check) gives a warning; the records verified as this study's are kept, the
    file is rewritten with them and, when some of its lines were not used, first moved
    aside (``NAME.damaged``), so that no finished run is lost silently.

    Parameters
    ----------
    side : Path
        The sidecar (:func:`sidecar_path`).
    key : str
        The study's hash.
    grid : StudyGrid
    limit : float or ndarray, N
        The runs' force limit (:func:`wheelrail.studies.records.force_limits`).

    Returns
    -------
    (dict, Sidecar)
        {index tuple: the run's numbers} of the verified runs, and the sidecar.
    """
    names = result_names(grid)
    width = len([n for n in names if n not in WHEEL_RESULTS])
    scan = _scan_sidecar(side, key, grid.shape, limit, width, grid.n_wheels)
    if scan is None:
        return {}, Sidecar(side, key, grid.shape, valid=False, dims=grid.dims, names=names)
    done = {i: v for i, v in scan.runs.items() if grid.source(i) == i}
    sidecar = Sidecar(side, key, grid.shape, valid=scan.clean, dims=grid.dims, names=names)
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
                  WheelrailWarning, stacklevel=user_stacklevel())
    return done, sidecar
