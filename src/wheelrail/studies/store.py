"""The result store of a parameter study: the sidecar file, the result arrays, NetCDF.

Every run gives four numbers (:data:`RESULT_VARIABLES`): the maximum and minimum contact
force [N], whether contact was lost (bool; 0/1 in a sidecar) and the wheel-centre position
of the maximum [m] (x = 0 at a sleeper).

* the sidecar (:func:`sidecar_path`, :func:`read_sidecar`, ``_Sidecar``): JSON lines next
  to the study's output file, one finished run a line (format in :mod:`wheelrail.studies`);
* ``_Recorder``: collects finished runs into the result arrays of shape (flat, depth, speed,
  position, *vary), the sidecar and the progress bar;
* ``_dataset``: the study's xarray Dataset from the result arrays; ``_write_netcdf`` and
  ``_load_finished`` write a finished study to NetCDF and read it back.
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import numpy as np
import xarray as xr

from .._version import __version__
from ..parameters import Model
from ..results import netcdf_encoding
from .grid import _SWEPT, STUDY_SCHEMA, StudyGrid, vary_metadata

__all__ = ["sidecar_path", "read_sidecar", "RESULT_VARIABLES"]

#: the per-run results, in the order of a sidecar line's ``r`` field
RESULT_VARIABLES = ("max_force", "min_force", "loss_of_contact", "x_max_force")

_FSYNC_INTERVAL = 2.0   # s between fsyncs of the sidecar (it is flushed after every batch)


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
        Shape of the study grid (flat, depth, speed, position, *vary).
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
        if len(idx) != len(shape) or any(not 0 <= i < n for i, n in zip(idx, shape)):
            continue
        if not all(math.isfinite(v) for v in (values[0], values[1], values[3])):
            continue
        done.setdefault(idx, values)
    return done


class _Sidecar:
    """Append-only record of finished runs (flushed per batch, fsynced every few seconds)."""

    def __init__(self, path: Path, key: str, shape, valid: bool, dims=None):
        self.path = path
        self.key = key
        self.shape = shape
        self.dims = dims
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
            if self.dims is not None:
                head["dims"] = list(self.dims)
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


# ---------------------------------------------------------------------------------- arrays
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


# ---------------------------------------------------------------------------------- dataset
def _vary_coord(key: str, values) -> tuple:
    """The coordinate of a varied field: its values with the field's unit and description."""
    md = vary_metadata(key)
    unit = "1" if md["unit"] in ("", "-") else md["unit"]
    dtype = np.int64 if md["integer"] else float
    return (key, np.array(values, dtype=dtype), dict(units=unit, long_name=md["doc"]))


def _dataset(grid: StudyGrid, model: Model, arrays, key: str, extra: dict) -> xr.Dataset:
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
            speed=("speed", np.array(grid.speeds), dict(units="m/s", long_name="train speed")),
            position=("position", np.array(grid.positions), dict(
                units="1", long_name="impact position, fraction of a sleeper bay from a sleeper")),
            length=(*length, dict(
                units="m", long_name="true flat length (new flat: l0 of its depth)")),
            **{k: _vary_coord(k, values) for k, values in grid.vary},
        ),
    )
    fixed = _SWEPT | {tuple(k.split(".", 1)) for k in grid.vary_keys}
    attrs = {k: v for k, v in model.attrs().items()
             if tuple(k.split("_", 1)) not in fixed}
    attrs.update(title="wheelrail parameter study", wheelrail_version=__version__,
                 study_key=key, study_schema=STUDY_SCHEMA, n_runs=grid.n_runs)
    if "wheel.preload" not in grid.vary_keys:      # else the coordinate holds it
        attrs["static_force"] = float(model.wheel.preload)
    if grid.length_ratio is not None:
        attrs["length_ratio"] = float(grid.length_ratio)
    attrs.update(extra)
    ds.attrs = {k: (int(v) if isinstance(v, bool) else v) for k, v in attrs.items()}
    return ds


def _write_netcdf(ds: xr.Dataset, out: Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=netcdf_encoding(ds))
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
