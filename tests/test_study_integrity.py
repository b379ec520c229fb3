"""Parameter studies neither crash, hang nor lie: limits, scheduler addresses, damaged or
forged stored results, overwriting, round wheels, the cache, leftovers.

Every damaged file is made by hand here (a byte flipped in a sidecar header, a number
changed in a record, ``"no"`` written for loss of contact, a bit flipped in a value of a
finished study's NetCDF, a forged Green's-function file); the runs a study computes are
counted by wrapping ``backends._run_batch``, through which every serial run goes (as
tests/test_studies.py wraps the per-run function), and the reference numbers are those of
an uninterrupted study or of :func:`wheelrail.simulate` called directly.  The grids are 2
positions x 1-2 speeds of the coarse model of tests/conftest.py.
"""

import importlib
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import textwrap
import time
import tracemalloc
import warnings

import numpy as np
import pytest
import xarray as xr

import wheelrail
from wheelrail import cli, studies
from wheelrail.track import greens, storage
from wheelrail.assembly.assemble import FORCE_LIMIT_FACTOR
from wheelrail.plan.resources import Limits
from wheelrail.errors import ParameterError, StudyError, WheelrailWarning
from wheelrail.studies import backends, processes, sidecar
from wheelrail.studies.grid import apply_overrides
from conftest import coarse_model

sweep_mod = importlib.import_module("wheelrail.studies.sweep")

pytestmark = pytest.mark.usefixtures("isolated_greens_cache")

KMH = 1 / 3.6
SPEEDS = [60 * KMH, 140 * KMH]
STUDY = dict(speeds=SPEEDS, positions=2, flats="rounded", workers=1, progress=False)
N = 4                                            # runs of STUDY
VARS = ("max_force", "min_force", "loss_of_contact", "x_max_force")


class Crash(RuntimeError):
    """A run that fails part way through a study."""


_RUN_BATCH = backends._run_batch


class Counter:
    """Wraps ``backends._run_batch``, through which every run of a serial study goes:
    records each run's model, raises Crash after ``stop_after`` runs."""

    def __init__(self, stop_after=None):
        self.models = []
        self.stop_after = stop_after
        self._run_batch = _RUN_BATCH

    def __call__(self, greens, model, batch):
        out = []
        for run in batch:
            if self.stop_after is not None and len(self.models) >= self.stop_after:
                raise Crash(f"stopped after {self.stop_after} runs")
            self.models.append(apply_overrides(model, run[1]))
            out += self._run_batch(greens, model, [run])
        return out


def boom(*a, **k):
    raise AssertionError("no Green's functions may be computed and no run simulated")


@pytest.fixture(scope="module")
def reference():
    """STUDY without output file, uninterrupted."""
    return studies.sweep(coarse_model(), **STUDY)


def assert_same_numbers(a, b):
    for v in VARS:
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)


def interrupted(out, monkeypatch, k=3):
    """Run STUDY into ``out`` until ``k`` runs are recorded; returns the sidecar path."""
    monkeypatch.setattr(backends, "_run_batch", Counter(stop_after=k))
    with pytest.raises(Crash):
        studies.sweep(coarse_model(), out=out, **STUDY)
    (side,) = out.parent.glob(out.name + ".sweep-*.jsonl")
    assert side.read_bytes().count(b"\n") == 1 + k
    return side


def resume(out, monkeypatch, **kw):
    """Run STUDY into ``out`` again; returns (dataset, number of runs computed)."""
    count = Counter()
    monkeypatch.setattr(backends, "_run_batch", count)
    ds = studies.sweep(coarse_model(), out=out, **dict(STUDY, **kw))
    return ds, len(count.models)


# ------------------------------------------------------------------------------ 1. limits
def test_huge_grid_refused_before_any_array():
    """10^8 impact positions (or speeds) are refused from their count alone: no tuple of
    10^8 floats (2.4 GB) is built and the peak memory stays under 1 MB."""
    tracemalloc.start()
    try:
        with pytest.raises(ParameterError) as info:
            studies.sweep(coarse_model(), speeds=[10.0], positions=100_000_000, progress=False)
        with pytest.raises(ParameterError) as info2:
            studies.sweep(coarse_model(), speeds=range(1, 100_000_001), positions=2,
                          progress=False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2 ** 20
    msg = str(info.value)
    assert "100,000,000 runs" in msg and "100,000,000 positions" in msg
    assert "10,000,000" in msg and "fewer speeds, impact positions" in msg
    assert "200,000,000 runs" in str(info2.value) and "\n" not in msg


def test_study_memory_refused_with_estimate_and_fix(reference, monkeypatch):
    """A study that does not fit Limits.study_memory is refused before any work; the message
    gives the estimate, the limit, the tables and the workers, and what to change."""
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    monkeypatch.setattr(backends, "_run_batch", boom)
    monkeypatch.setattr(backends, "cpu_count", lambda: 64)
    with pytest.raises(ParameterError) as info:
        studies.sweep(coarse_model(), speeds=SPEEDS, positions=32, workers=64, progress=False,
                      limits=Limits(study_memory=2 ** 30))
    msg = str(info.value)
    assert "\n" not in msg
    for words in ("the study needs about", "more than the limit of 1 GiB", "64 runs",
                  "2 tables of Green's functions", "64 worker processes", "--workers",
                  "Limits(study_memory=...)", "--max-memory"):
        assert words in msg, (words, msg)
    # 65 processes (this one and 64 workers) of at least 120 MiB each: 7.6 GiB and a little
    est = float(msg.split("needs about ")[1].split(" GiB")[0])
    assert 65 * 120 / 1024 <= est < 8.0
    # serially a study fits (STUDY: the same speeds at 2 positions)
    monkeypatch.undo()
    ds = studies.sweep(coarse_model(), **dict(STUDY, limits=Limits(study_memory=2 ** 30)))
    assert_same_numbers(reference, ds)


def test_table_memory_is_the_tables_size():
    """greens.table_memory (what the study estimate counts per speed) against the arrays of
    a table computed here: within 1 % (the rest is x0 and the interior compliance)."""
    r = coarse_model().run
    (mg,) = greens.compute_moving_greens(coarse_model().track, [20.0], r.time_step, 0.01,
                                         r.n_positions)
    real = mg.g.nbytes + mg.g_near.nbytes + mg.x0.nbytes + mg.interior.nbytes
    assert greens.table_memory(r.time_step, 0.01, r.n_positions) == pytest.approx(real, rel=0.01)


def test_study_time_and_run_limits(monkeypatch):
    """Limits.study_seconds and Limits.seconds (each run's check) both stop a study before any
    work, each with its own message."""
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    monkeypatch.setattr(backends, "_run_batch", boom)
    with pytest.raises(ParameterError) as info:
        studies.sweep(coarse_model(), **dict(STUDY, limits=Limits(study_seconds=0.01)))
    msg = str(info.value)
    for words in ("the study would take about", "with 1 worker(s)", "the limit of 0.01 s",
                  "4 runs of about", "Limits(study_seconds=...)", "--max-time"):
        assert words in msg, (words, msg)
    with pytest.raises(ParameterError, match="the run would take about .* more than the "
                                             "limit of 1e-06 s"):
        studies.sweep(coarse_model(), **dict(STUDY, limits=Limits(seconds=1e-6)))
    with pytest.raises(ParameterError, match="limits must be a wheelrail.plan.resources.Limits"):
        studies.sweep(coarse_model(), **dict(STUDY, limits={"memory": 1e9}))


def test_workers_capped_at_the_cores(reference, monkeypatch):
    """32 workers on one core: a warning naming both numbers, and the study runs serially."""
    monkeypatch.setattr(backends, "cpu_count", lambda: 1)
    with pytest.warns(WheelrailWarning, match=r"workers = 32 is more than the 1 CPU core\(s\) "
                                              r"this process may run on; using 1 worker"):
        ds = studies.sweep(coarse_model(), **dict(STUDY, workers=32))
    assert ds.attrs["backend"] == "serial"
    assert_same_numbers(reference, ds)


# ------------------------------------------------------------------------------ 3. scheduler
@pytest.mark.parametrize("address, words", [
    ("not a url", "missing port number"),
    ("tcp://localhost", "missing port number"),
    ("foo://host:8786", "the scheme 'foo' is not one of"),
    ("tcp://host:0", "the port 0 is outside 1 .. 65535"),
    ("tcp://a host:8786", "the host 'a host'"),
    (8786, "is not an address"),
])
def test_bad_scheduler_address_is_one_line_before_work(monkeypatch, address, words):
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    monkeypatch.setattr(backends, "connect", boom)
    with pytest.raises(ParameterError) as info:
        studies.sweep(coarse_model(), **dict(STUDY, scheduler=address))
    msg = str(info.value)
    assert words in msg and "tcp://HOST:PORT" in msg and "\n" not in msg, msg


def test_unreachable_scheduler_stops_after_the_timeout(monkeypatch):
    """A well-formed address where no scheduler listens: StudyError after SCHEDULER_TIMEOUT
    (set to 1 s here), one line, no Green's functions computed."""
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    monkeypatch.setattr(backends, "SCHEDULER_TIMEOUT", 1.0)
    with socket.socket() as s:             # a port that was free a moment ago
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    t0 = time.perf_counter()
    with pytest.raises(StudyError) as info:
        studies.sweep(coarse_model(), **dict(STUDY, scheduler=address))
    assert time.perf_counter() - t0 < 6.0
    msg = str(info.value)
    assert f"cannot connect to the Dask scheduler at {address}" in msg and "\n" not in msg
    assert "waited at most 1 s" in msg


def test_cli_bad_scheduler_is_one_line_before_work(monkeypatch, capsys):
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    assert cli.main(["sweep", "--speeds", "100", "--positions", "2", "--scheduler",
                     "not a url", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "not a url" in err, err


# ------------------------------------------------------------------------------ 4. sidecar header
@pytest.mark.parametrize("where", ["key", "brace"])
def test_damaged_header_keeps_the_finished_runs(reference, tmp_path, monkeypatch, where):
    """One changed byte in the header (in the key, or its opening brace): the 3 finished
    runs are still resumed (each record has its own checksum), with a warning; 1 run is
    computed and the study equals the uninterrupted one."""
    out = tmp_path / "s.nc"
    side = interrupted(out, monkeypatch)
    data = bytearray(side.read_bytes())
    pos = data.index(b'"key": "') + 8 if where == "key" else 0
    data[pos] = ord("x") if data[pos] != ord("x") else ord("y")
    side.write_bytes(bytes(data))
    with pytest.warns(WheelrailWarning, match="its header is damaged; resuming the 3 records"):
        ds, n = resume(out, monkeypatch)
    assert n == N - 3
    assert_same_numbers(reference, ds)
    assert not side.exists() and not list(tmp_path.glob("*.damaged*"))   # nothing was lost


def test_damaged_record_is_recomputed_and_the_file_kept(reference, tmp_path, monkeypatch):
    """A number changed in one record (its checksum fails): that run is recomputed, the
    others resumed; the file as it was is moved aside, byte for byte."""
    out = tmp_path / "s.nc"
    side = interrupted(out, monkeypatch)
    lines = side.read_bytes().split(b"\n")
    rec = json.loads(lines[2])
    rec["r"][0] = 999999.0                       # a plausible force, but not the run's
    lines[2] = json.dumps(rec).encode()
    damaged = b"\n".join(lines)
    side.write_bytes(damaged)
    with pytest.warns(WheelrailWarning) as record:
        ds, n = resume(out, monkeypatch)
    (w,) = [w for w in record if "sidecar" in str(w.message)]
    msg = str(w.message)
    assert "1 of its 3 records failed their check (line 3: checksum does not match" in msg
    assert "resuming the 2 records" in msg
    assert n == N - 2
    assert_same_numbers(reference, ds)
    (aside,) = tmp_path.glob("s.nc.sweep-*.jsonl.damaged")
    assert aside.read_bytes() == damaged and str(aside) in msg


# ------------------------------------------------------------------------------ 5. overwrite
def test_out_of_another_study_is_not_overwritten(tmp_path, monkeypatch):
    out = tmp_path / "s.nc"
    studies.sweep(coarse_model(), out=out, **STUDY)
    before = out.read_bytes()
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    monkeypatch.setattr(backends, "_run_batch", boom)
    other = dict(STUDY, speeds=[100 * KMH])
    with pytest.raises(ParameterError) as info:
        studies.sweep(coarse_model(), out=out, **other)
    msg = str(info.value)
    assert "holds another study" in msg and "overwrite=True (--overwrite)" in msg
    assert out.read_bytes() == before
    monkeypatch.undo()
    ds = studies.sweep(coarse_model(), out=out, overwrite=True, **other)
    assert xr.load_dataset(out).attrs["study_key"] == ds.attrs["study_key"]
    np.testing.assert_array_equal(xr.load_dataset(out)["speed"].values, [100 * KMH])


@pytest.mark.parametrize("content, words", [
    (b"notes of the last field trip\n", "cannot be read as NetCDF"),
    ("netcdf", "it is not a wheelrail study"),
])
def test_unrelated_file_is_not_overwritten(tmp_path, monkeypatch, content, words):
    out = tmp_path / "s.nc"
    if content == "netcdf":
        xr.Dataset(dict(a=("x", np.arange(3.0)))).to_netcdf(out)
    else:
        out.write_bytes(content)
    before = out.read_bytes()
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    with pytest.raises(ParameterError, match=words):
        studies.sweep(coarse_model(), out=out, **STUDY)
    assert out.read_bytes() == before
    monkeypatch.undo()
    studies.sweep(coarse_model(), out=out, overwrite=True, **STUDY)
    assert "study_key" in xr.load_dataset(out).attrs


def test_cli_overwrite(tmp_path, capsys):
    r = coarse_model().run
    cfg = tmp_path / "coarse.toml"
    cfg.write_text(f"[run]\ntime_step = {r.time_step!r}\n"
                   f"greens_duration = {r.greens_duration!r}\nn_positions = {r.n_positions}\n"
                   f"run_in = {r.run_in!r}\nrun_out = {r.run_out!r}\n")
    out = tmp_path / "notes.nc"
    out.write_text("not a study\n")
    args = ["sweep", "--config", str(cfg), "--speeds", "100", "--positions", "2", "--out",
            str(out), "--workers", "1", "--quiet"]
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--overwrite" in err, err
    assert out.read_text() == "not a study\n"
    assert cli.main(args + ["--overwrite"]) == 0
    assert xr.load_dataset(out)["max_force"].shape == (1, 1, 1, 2)


# ------------------------------------------------------------------------------ 8. stored results
def _forged_line(key, idx, r):
    """A record with a correct checksum of whatever ``r`` holds (a deliberate forgery)."""
    return json.dumps({"i": idx, "r": r, "c": sidecar.record_checksum(key, idx, r)}).encode()


@pytest.mark.parametrize("r, words", [
    ([2e5, 9e4, "no", 0.4], "loss of contact 'no' is not 0, 1, true or false"),
    ([2e5, 9e4, 1, 0.4], "loss_of_contact True with min_force 90000 N"),
    ([1e9, 9e4, 0, 0.4], "above the force limit"),
    ([2e5, -1.0, 0, 0.4], "min_force -1 N < 0"),
    ([9e4, 2e5, 0, 0.4], "min_force 200000 N > max_force 90000 N"),
    (["2e5", 9e4, 0, 0.4], "are not numbers"),
])
def test_well_formed_wrong_record_is_not_used(reference, tmp_path, monkeypatch, r, words):
    """A record whose checksum matches its content but whose content is impossible (wrong
    type, outside the physical range) is not used: the run is recomputed, with a warning."""
    out = tmp_path / "s.nc"
    side = interrupted(out, monkeypatch, k=1)
    lines = side.read_bytes().split(b"\n")
    key = json.loads(lines[0])["key"]
    idx = json.loads(lines[1])["i"]
    lines[1] = _forged_line(key, idx, r)
    side.write_bytes(b"\n".join(lines))
    with pytest.warns(WheelrailWarning, match=words):
        ds, n = resume(out, monkeypatch)
    assert n == N
    assert_same_numbers(reference, ds)


def test_record_of_another_study_is_not_used(tmp_path):
    """A record checksummed with another study's key does not verify under this one's."""
    m = coarse_model()
    grid = studies.make_grid(m, speeds=SPEEDS, positions=2)
    key = grid.key(m)
    side = studies.sidecar_path(tmp_path / "s.nc", key)
    r = [2e5, 9e4, 0, 0.4]
    head = json.dumps(sidecar.header(key, grid.shape, grid.dims)).encode()
    side.write_bytes(head + b"\n" + _forged_line("0" * 64, [0, 0, 0, 0], r) + b"\n"
                     + _forged_line(key, [0, 0, 0, 1], r) + b"\n")
    limit = FORCE_LIMIT_FACTOR * m.wheel.preload
    assert studies.read_sidecar(side, key, grid.shape, limit) == {
        (0, 0, 0, 1): (2e5, 9e4, False, 0.4)}


def test_check_results_by_hand():
    """The plausibility rules on hand-made numbers: a round-wheel-like run passes, each rule
    catches its violation (and loss of contact must be exactly where the minimum is 0)."""
    ok = dict(max_force=1.3e5, min_force=1.0e5, loss_of_contact=False, x_max_force=0.3)
    assert studies.check_results(**ok, force_limit=2.4e6) is None
    assert studies.check_results(**dict(ok, min_force=0.0, loss_of_contact=True)) is None
    assert "not finite" in studies.check_results(**dict(ok, x_max_force=float("nan")))
    assert "dtype" in studies.check_results(**dict(ok, loss_of_contact=np.array([0, 1])))
    mx = np.array([[1.3e5, 3e6]])
    assert studies.check_results(mx, np.array([[1e5, 1e5]]), np.zeros((1, 2), bool),
                                 np.zeros((1, 2)), 2.4e6) == (
        "max_force 3e+06 N above the force limit 2.4e+06 N of the model at (0, 1)")


def _flip_value(path, var, index, bit):
    """Flip one bit of one stored value of a NetCDF study, keeping its attributes (the
    checksum among them) as they are."""
    ds = xr.load_dataset(path)
    values = ds[var].values.copy()
    raw = values.view(np.uint64)
    raw[index] ^= np.uint64(1) << np.uint64(bit)
    ds[var].values[...] = values
    ds.to_netcdf(path)


def test_flipped_bit_in_finished_study_is_recomputed(reference, tmp_path, monkeypatch):
    """One flipped exponent bit doubles a stored maximum force (as 182 kN became 365 kN):
    the checksum no longer matches, so the study is computed again (with a warning) and
    ``out`` replaced by the right numbers."""
    out = tmp_path / "s.nc"
    studies.sweep(coarse_model(), out=out, **STUDY)
    _flip_value(out, "max_force", (0, 0, 1, 0), 52)
    bad = float(xr.load_dataset(out)["max_force"].values[0, 0, 1, 0])
    good = float(reference["max_force"].values[0, 0, 1, 0])
    assert bad in (2 * good, good / 2)
    with pytest.warns(WheelrailWarning, match="do not match their checksum: it is computed again"):
        ds, n = resume(out, monkeypatch)
    assert n == N
    assert_same_numbers(reference, ds)
    assert_same_numbers(reference, xr.load_dataset(out))
    # and the repaired file is read, not recomputed
    ds, n = resume(out, monkeypatch)
    assert n == 0


def test_finished_study_checksum_covers_coordinates(tmp_path, monkeypatch):
    out = tmp_path / "s.nc"
    studies.sweep(coarse_model(), out=out, **STUDY)
    ds = xr.load_dataset(out)
    assert ds.attrs["study_checksum"] == studies.study_checksum(ds)
    ds = ds.assign_coords(position=ds["position"].values + [0.0, 0.25])
    ds.to_netcdf(out)
    with pytest.warns(WheelrailWarning, match="do not match their checksum"):
        _, n = resume(out, monkeypatch)
    assert n == N


def test_finished_study_names_its_wheel_and_its_checksum_covers_it(tmp_path, monkeypatch):
    """A study stores the maxima of the first wheel: the scalar coordinates ``wheel`` (1)
    and ``wheel_offset`` (0 m), covered by its checksum; a file of the same study without
    them (the layout before the wheel, with checksums valid for it) is not read as this
    study but computed again; its sidecar records are not touched."""
    out = tmp_path / "s.nc"
    ds = studies.sweep(coarse_model(), out=out, **STUDY)
    assert ds["wheel"].dims == () and int(ds["wheel"]) == 1
    assert float(ds["wheel_offset"]) == 0.0 and ds["wheel_offset"].attrs["units"] == "m"
    back = xr.load_dataset(out)
    assert int(back["wheel"]) == 1 and studies.check_study(back) is None
    moved = back.assign_coords(wheel=np.int64(2))
    assert studies.check_study(moved) == "its numbers do not match their checksum"
    old = back.drop_vars(["wheel", "wheel_offset"])
    old.attrs["study_checksum"] = studies.study_checksum(old)
    assert studies.check_study(old) is None                  # valid for its own layout ...
    old.to_netcdf(out)
    with pytest.warns(WheelrailWarning, match="its coordinate wheel None is not the study's 1"):
        again, n = resume(out, monkeypatch)                  # ... but not this study's
    assert n == N and int(again["wheel"]) == 1
    for v in ("max_force", "min_force", "loss_of_contact", "x_max_force"):
        np.testing.assert_array_equal(again[v].values, ds[v].values)


def _forge(path, mg, *, key=None, scalars=None):
    """Write ``mg`` as a cache file with another key and/or scalars and a valid checksum."""
    arrays = dict(x0=mg.x0, offsets=mg.offsets, g=mg.g, interior=mg.interior, g_near=mg.g_near,
                  scalars=np.array([mg.speed, mg.dt, mg.sleeper_spacing, mg.element_length]
                                   if scalars is None else scalars, dtype=float))
    checksum = storage._checksum(*(arrays[n] for n in greens._ARRAYS))
    np.savez(path, key=np.array(json.dumps(mg.key if key is None else key, sort_keys=True)),
             checksum=np.array(checksum), **arrays)


def test_forged_cache_file_is_not_used(tmp_path):
    """Cache files whose key names one table but whose arrays are another's are rejected:
    another time step (scalars, then shapes), another element length; the genuine file is
    read (the test can pass) and moving_greens recomputes in place of a forged file."""
    track = coarse_model().track
    dt, T, npos, v = 2e-5, 0.01, 16, 20.0
    (mg,) = greens.compute_moving_greens(track, [v], dt, T, npos)
    (mg_dt,) = greens.compute_moving_greens(track, [v], dt / 2, T, npos)
    coarse_track = track.__class__(**dict(greens.asdict(track), elements_per_bay=4))
    (mg_el,) = greens.compute_moving_greens(coarse_track, [v], dt, T, npos)
    key = greens.greens_key(track, v, dt, T, npos)
    path = tmp_path / "g.npz"
    greens.write_npz(mg, path)
    assert greens.read_npz(path, key) is not None                       # genuine
    _forge(path, mg_dt, key=key)                                        # scalars say dt / 2
    assert greens.read_npz(path, key) is None
    _forge(path, mg_dt, key=key, scalars=[v, dt, track.sleeper_spacing, mg.element_length])
    assert greens.read_npz(path, key) is None                           # shapes of dt / 2
    assert greens.read_npz(path) is None
    _forge(path, mg_el, key=key)                                        # 4 elements a bay
    assert mg_el.g.shape == mg.g.shape and mg_el.dt == dt
    assert greens.read_npz(path, key) is None
    # in the cache folder, under the key's own name: recomputed, not used
    cache = tmp_path / "cache"
    cache.mkdir()
    _forge(cache / f"greens-{greens.key_hash(key)}.npz", mg_el, key=key)
    (got,) = greens.moving_greens(track, [v], dt, T, npos, cache=cache)
    np.testing.assert_array_equal(got.g, mg.g)
    assert greens.read_npz(cache / f"greens-{greens.key_hash(key)}.npz", key) is not None


# ------------------------------------------------------------------------ 10. round wheel, cache
def test_round_wheel_runs_once_for_all_depths(monkeypatch):
    """A round wheel and a new flat at two depths: the round wheel is run once per (speed,
    position), its numbers are those of every depth and equal wheelrail.simulate's; the new
    flat is run at both depths.  The progress total counts the runs simulated."""
    count = Counter()
    monkeypatch.setattr(backends, "_run_batch", count)
    totals = []
    ds = studies.sweep(coarse_model(), speeds=[100 * KMH], positions=2, flats=("none", "new"),
                       depths=[0.5e-3, 0.9e-3], workers=1,
                       progress=lambda done, total: totals.append(total))
    kinds = [m.flat.kind.value for m in count.models]
    assert kinds.count("none") == 2 and kinds.count("new") == 4
    assert set(totals) == {6} and ds.attrs["runs_computed"] == 6 and ds.attrs["n_runs"] == 8
    for v in VARS:
        np.testing.assert_array_equal(ds[v].values[0, 0], ds[v].values[0, 1], err_msg=v)
    assert not np.array_equal(ds["max_force"].values[1, 0], ds["max_force"].values[1, 1])
    direct = wheelrail.simulate(coarse_model().replace(kind="none", speed=100 * KMH,
                                                       impact_position=0.5))
    assert float(ds["max_force"].values[0, 1, 0, 1]) == direct["contact_force"].values.max()


def test_unwritable_cache_warns_once(tmp_path):
    """A cache folder that cannot be created (its parent is a file): one warning for the
    two tables, naming the folder and the ways out; the tables are still returned."""
    (tmp_path / "afile").write_text("")
    folder = tmp_path / "afile" / "cache"
    r = coarse_model().run
    with pytest.warns(WheelrailWarning) as record:
        mgs = greens.moving_greens(coarse_model().track, [20.0, 30.0], r.time_step, 0.01,
                                   r.n_positions, cache=folder)
    assert len(mgs) == 2
    msgs = [str(w.message) for w in record if issubclass(w.category, WheelrailWarning)]
    assert len(msgs) == 1, msgs
    assert str(folder) in msgs[0] and "WHEELRAIL_CACHE" in msgs[0] and "--no-cache" in msgs[0]


# ------------------------------------------------------------------------------ 11. leftovers
def _child_folder(tmp_path, exit_normally):
    """A process that makes its study's temporary folder in ``tmp_path`` and then exits
    without removing it (sys.exit) or is killed (SIGKILL); returns the folder."""
    script = textwrap.dedent(f"""
        import sys, time
        from wheelrail.studies.processes import study_folder
        print(study_folder(), flush=True)
        if {exit_normally!r}:
            sys.exit(0)
        time.sleep(60)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                            env=dict(os.environ, TMPDIR=str(tmp_path)))
    folder = proc.stdout.readline().strip()
    if not exit_normally:
        proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    return folder


def test_temporary_folders_are_removed(tmp_path, monkeypatch):
    """The pool's temporary folder goes at exit (atexit) and, when its process was killed,
    at the next study; a folder of a running process or of another machine stays."""
    gone = _child_folder(tmp_path, exit_normally=True)
    assert gone.startswith(str(tmp_path)) and not os.path.exists(gone)
    killed = _child_folder(tmp_path, exit_normally=False)
    assert os.path.isdir(killed)
    host = processes._host_tag()
    alive = tmp_path / f"wheelrail-sweep-{host}-{os.getppid()}-abc"
    other = tmp_path / "wheelrail-sweep-otherhost-999999-abc"
    alive.mkdir()
    other.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    studies.sweep(coarse_model(), **dict(STUDY, speeds=[100 * KMH]))
    assert not os.path.exists(killed)
    assert alive.is_dir() and other.is_dir()


def test_old_sidecar_and_tmp_removed_when_another_study_finishes(tmp_path, monkeypatch):
    """An unfinished study's sidecar of the same out, and a NetCDF temporary file of a killed
    process, are removed once another study is in out; nothing but out is left."""
    out = tmp_path / "s.nc"
    side = interrupted(out, monkeypatch, k=2)
    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True)
    stale = tmp_path / f".s.nc.{int(proc.stdout)}.tmp"
    stale.write_bytes(b"half a file")
    monkeypatch.undo()
    with pytest.warns(WheelrailWarning, match=f"removed {side.name}.*2 finished run"):
        studies.sweep(coarse_model(), out=out, **dict(STUDY, speeds=[100 * KMH]))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.nc"]


def test_no_warning_for_an_intact_resume(reference, tmp_path, monkeypatch):
    """An interrupted study resumed from its intact sidecar: no warning at all (and a record
    cut short by a kill is dropped quietly, as the write never finished)."""
    out = tmp_path / "s.nc"
    side = interrupted(out, monkeypatch)
    side.write_bytes(side.read_bytes()[:-7])     # the last record cut short
    with warnings.catch_warnings():
        warnings.simplefilter("error", WheelrailWarning)
        ds, n = resume(out, monkeypatch)
    assert n == N - 2
    assert_same_numbers(reference, ds)
