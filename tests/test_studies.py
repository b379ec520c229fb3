"""Parameter studies: grid, values against direct simulations, execution backends, resuming.

All studies here use a coarse model and a few runs; the reference values come from calling
:func:`wheelrail.simulate` directly (not through the study code), from the paper's Figure 7
cases, from closed-form flat geometry, from hand-made data, or from numpy reductions of the
study's own per-run arrays.

The runs are simulated in :mod:`wheelrail.studies.backends` (``backends.run_one`` is what
the tests wrap) and the Green's functions are integrated in :mod:`wheelrail.studies.sweep`
(``sweep_mod.moving_greens``).  ``wheelrail.studies.sweep`` is the function (re-exported by
the package), so the module is taken from ``importlib.import_module``.
"""

import importlib
import io
import json
import math
import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest
import xarray as xr

import wheelrail
from wheelrail import Model, cli
from wheelrail import studies
from wheelrail.errors import ParameterError, StudyError, WheelrailError, WheelrailWarning
from wheelrail.studies import backends

from conftest import coarse_model  # noqa: E402  (after the import that names the real run_one)

_RUN_ONE = backends.run_one      # the real one, whatever a test patches in

sweep_mod = importlib.import_module("wheelrail.studies.sweep")
progress_mod = importlib.import_module("wheelrail.studies.progress")

KMH = 1 / 3.6
SPEEDS = [60 * KMH, 140 * KMH]
FLATS = ("new", "rounded")
N_POS = 3
VARS = ("max_force", "min_force", "loss_of_contact", "x_max_force")


pytestmark = pytest.mark.usefixtures("isolated_greens_cache")


@pytest.fixture(scope="module")
def reference():
    """The small study, serial, without output file."""
    return studies.sweep(coarse_model(), speeds=SPEEDS, positions=N_POS, flats=FLATS,
                         workers=1, progress=False)


def assert_same_numbers(a, b):
    for v in VARS:
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
    for c in ("flat", "depth", "speed", "position", "length"):
        np.testing.assert_array_equal(a[c].values, b[c].values, err_msg=c)


class Crash(RuntimeError):
    """A run that fails part way through a study (stands in for Ctrl-C or a crash)."""


class Counter:
    """Wraps backends.run_one: counts calls, optionally raises Crash after ``stop_after``."""

    def __init__(self, stop_after=None, delay=0.0):
        self.calls = []
        self.stop_after = stop_after
        self.delay = delay
        self._simulate = _RUN_ONE

    def __call__(self, model, **kw):
        if self.stop_after is not None and len(self.calls) >= self.stop_after:
            raise Crash(f"stopped after {self.stop_after} runs")
        self.calls.append((model.flat.kind.value, model.flat.depth, model.run.speed,
                           model.run.impact_position))
        if self.delay:
            time.sleep(self.delay)
        return self._simulate(model, **kw)


def sidecar_records(out):
    """Parse the sidecar next to ``out`` independently: (header, list of run indices)."""
    files = sorted(out.parent.glob(out.name + ".sweep-*.jsonl"))
    assert len(files) == 1, files
    lines = files[0].read_bytes().split(b"\n")
    head = json.loads(lines[0])
    runs = []
    for line in lines[1:]:
        try:
            runs.append(tuple(json.loads(line)["i"]))
        except ValueError:
            pass
    return files[0], head, runs


# ------------------------------------------------------------------------------- grid, values
def test_dataset_layout(reference):
    ds = reference
    assert ds[VARS[0]].dims == ("flat", "depth", "speed", "position")
    assert dict(ds.sizes) == dict(flat=2, depth=1, speed=2, position=N_POS)
    assert list(ds["flat"].values) == list(FLATS)
    np.testing.assert_allclose(ds["position"].values, [0, 1 / 3, 2 / 3])
    np.testing.assert_allclose(ds["speed"].values * 3.6, [60, 140])
    assert ds["loss_of_contact"].dtype == bool
    for name, unit in (("max_force", "N"), ("min_force", "N"), ("x_max_force", "m"),
                       ("speed", "m/s"), ("depth", "m"), ("length", "m")):
        assert ds[name].attrs["units"] == unit, name
    assert ds.attrs["wheel_preload"] == Model().wheel.preload
    assert ds.attrs["run_time_step"] == coarse_model().run.time_step
    assert "run_speed" not in ds.attrs   # swept: the coordinate holds it


@pytest.mark.parametrize("idx", [(0, 0, 1, 2), (1, 0, 0, 1)])
def test_values_equal_direct_simulation(reference, idx):
    a, b, c, d = idx
    ds = reference
    m = coarse_model().replace(kind=FLATS[a], speed=SPEEDS[c], impact_position=d / N_POS)
    direct = wheelrail.simulate(m)
    F = direct["contact_force"].values
    got = ds.isel(flat=a, depth=b, speed=c, position=d)
    np.testing.assert_allclose(float(got["max_force"]), F.max(), rtol=1e-12)
    np.testing.assert_allclose(float(got["min_force"]), F.min(), rtol=1e-12, atol=1e-6)
    assert bool(got["loss_of_contact"]) == bool(np.any(F <= 0))
    np.testing.assert_allclose(float(got["x_max_force"]), direct["x"].values[np.argmax(F)],
                               atol=1e-9)


def test_loss_of_contact_paper_cases():
    """The paper's Figure 7 cases (rounded flat 0.9 mm x 100 mm, impact position 0.2) run as
    a study: at 150 km/h the wheel loses contact (the force reaches 0), at 50 km/h it does not
    and the lowest force is 48.6 kN (Fig. 7a, docs/validation.md)."""
    ds = studies.sweep(Model.paper(), speeds=[50 / 3.6, 150 / 3.6], positions=[0.2], flats="rounded",
                       workers=1, progress=False)
    slow, fast = (ds.isel(flat=0, depth=0, speed=c, position=0) for c in (0, 1))
    assert not bool(slow["loss_of_contact"])
    assert float(slow["min_force"]) / 1e3 == pytest.approx(48.6, abs=0.05)
    assert bool(fast["loss_of_contact"])
    assert float(fast["min_force"]) == 0.0


def test_length_ratio_and_fixed_length():
    m = coarse_model()
    R = m.wheel.radius
    depths = [0.5e-3, 1.2e-3]
    g = studies.make_grid(m, speeds=[10.0], positions=2, flats=("new", "rounded"),
                          depths=depths, length_ratio=1.76)
    l0 = [2 * math.sqrt(2 * R * d - d * d) for d in depths]   # chord of depth d
    np.testing.assert_allclose(g.lengths[0], l0, rtol=1e-12)
    np.testing.assert_allclose(g.lengths[1], [1.76 * x for x in l0], rtol=1e-12)
    over = g.overrides((1, 1, 0, 1))
    assert over == dict(kind="rounded", depth=1.2e-3, speed=10.0, impact_position=0.5,
                        length=pytest.approx(1.76 * l0[1], rel=1e-12))
    assert "length" not in g.overrides((0, 1, 0, 1))         # a new flat's follows from d
    g2 = studies.make_grid(m, speeds=[10.0], positions=[0.25], flats="rounded", depths=[1e-3],
                           length=0.12)
    assert g2.lengths == ((0.12,),)
    assert g2.positions == (0.25,)


def test_envelopes_match_numpy(reference):
    ds = reference
    env = studies.envelopes(ds)
    mx = ds["max_force"].values
    np.testing.assert_array_equal(env["max_force"].values, mx.max(axis=3))
    np.testing.assert_array_equal(env["max_force_lowest"].values, mx.min(axis=3))
    np.testing.assert_array_equal(env["min_force"].values, ds["min_force"].values.min(axis=3))
    lost = ds["loss_of_contact"].values
    np.testing.assert_array_equal(env["n_loss_of_contact"].values, lost.sum(axis=3))
    for a in range(2):
        hits = [v for c, v in enumerate(ds["speed"].values) if lost[a, 0, c].any()]
        want = min(hits) if hits else math.nan
        got = float(env["first_loss_speed"].values[a, 0])
        assert (math.isnan(want) and math.isnan(got)) or got == want
    # the table prints every (flat, speed) row of the envelopes, in km/h, kN and mm
    table = studies.envelope_table(env)
    rows = [line.split() for line in table.splitlines()
            if line.split() and line.split()[0] in FLATS]
    assert len(rows) == len(FLATS) * len(SPEEDS)
    for a, flat in enumerate(FLATS):
        for c, v in enumerate(SPEEDS):
            row = rows[a * len(SPEEDS) + c]
            assert row[0] == flat
            assert float(row[1]) == pytest.approx(ds["depth"].values[0] * 1e3, abs=0.005)
            assert float(row[2]) == pytest.approx(ds["length"].values[a, 0] * 1e3, abs=0.05)
            assert float(row[3]) == pytest.approx(v * 3.6, abs=0.05)
            assert float(row[4]) == pytest.approx(mx[a, 0, c].max() / 1e3, abs=0.05)
            assert float(row[5]) == pytest.approx(mx[a, 0, c].min() / 1e3, abs=0.05)
            assert float(row[6]) == pytest.approx(ds["min_force"].values[a, 0, c].min() / 1e3,
                                                  abs=0.05)
            assert int(row[7]) == int(lost[a, 0, c].sum())
        hits = [v for c, v in enumerate(SPEEDS) if lost[a, 0, c].any()]
        where = f"{min(hits) * 3.6:g} km/h" if hits else "never"
        line = next(x for x in table.splitlines() if x.startswith(f"first loss of contact, {flat} "))
        assert line.endswith(": " + where)


def test_envelopes_first_loss_on_synthetic_study():
    """first_loss_speed on hand-made data: the lowest speed with any loss of contact."""
    shape = (1, 1, 3, 2)
    lost = np.zeros(shape, dtype=bool)
    lost[0, 0, 1, 1] = True
    lost[0, 0, 2, 0] = True
    ds = xr.Dataset(
        dict(max_force=(("flat", "depth", "speed", "position"), np.arange(6.0).reshape(shape)),
             min_force=(("flat", "depth", "speed", "position"), -np.arange(6.0).reshape(shape)),
             loss_of_contact=(("flat", "depth", "speed", "position"), lost)),
        coords=dict(flat=["new"], depth=[1e-3], speed=[10.0, 20.0, 30.0], position=[0.0, 0.5]))
    env = studies.envelopes(ds)
    assert float(env["first_loss_speed"].values[0, 0]) == 20.0
    np.testing.assert_array_equal(env["max_force"].values[0, 0], [1.0, 3.0, 5.0])
    np.testing.assert_array_equal(env["max_force_lowest"].values[0, 0], [0.0, 2.0, 4.0])
    np.testing.assert_array_equal(env["min_force"].values[0, 0], [-1.0, -3.0, -5.0])
    np.testing.assert_array_equal(env["n_loss_of_contact"].values[0, 0], [0, 1, 1])
    np.testing.assert_array_equal(env["loss_of_contact"].values[0, 0], [False, True, True])


def test_invalid_arguments_fail_before_work(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("no Green's functions may be computed")

    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    m = coarse_model()
    kw = dict(speeds=SPEEDS, positions=2, progress=False)
    with pytest.raises(ParameterError, match="length_ratio"):
        studies.sweep(m, length=0.1, length_ratio=1.5, **kw)
    with pytest.raises(ParameterError, match="length_ratio"):
        studies.sweep(m, length_ratio=0.9, **kw)
    with pytest.raises(ParameterError, match="positions"):
        studies.sweep(m, speeds=SPEEDS, positions=[0.2, 1.0], progress=False)
    with pytest.raises(ParameterError, match="repeated"):
        studies.sweep(m, speeds=[10.0, 10.0], positions=2, progress=False)
    with pytest.raises(ParameterError, match="Flat.length"):      # shorter than the new flat
        studies.sweep(m, flats="rounded", depths=[2e-3], length=0.05, **kw)
    with pytest.raises(ParameterError, match="flat type"):
        studies.sweep(m, flats="square", **kw)
    with pytest.raises(ParameterError, match="client or scheduler"):
        studies.sweep(m, client=object(), scheduler="tcp://localhost:1", **kw)
    with pytest.raises(ParameterError, match="workers"):
        studies.sweep(m, workers=0, **kw)
    with pytest.raises(ParameterError, match="wheelrail.Model"):
        studies.sweep({"run": {}}, **kw)


def test_unreadable_greens_file_is_a_study_error(tmp_path):
    """A worker that cannot read its speed's Green's functions raises a WheelrailError."""
    bad = tmp_path / "greens-0.npz"
    bad.write_bytes(b"not an npz file")
    with pytest.raises(StudyError, match="cannot be read") as info:
        backends._run_batch_file(str(bad), coarse_model(), [])
    assert isinstance(info.value, WheelrailError)


# ------------------------------------------------------------------------------- backends
def test_serial_parallel_and_dask_identical(reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    m = coarse_model()
    kw = dict(speeds=SPEEDS, positions=N_POS, flats=FLATS, progress=False)
    par = studies.sweep(m, workers=2, out=tmp_path / "par.nc", **kw)
    assert par.attrs["backend"] == "processes"
    assert_same_numbers(reference, par)
    assert_same_numbers(reference, xr.load_dataset(tmp_path / "par.nc"))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            via_client = studies.sweep(m, client=client, **kw)
        via_address = studies.sweep(m, scheduler=cluster.scheduler_address, **kw)
    assert via_client.attrs["backend"] == "dask"
    assert_same_numbers(reference, via_client)
    assert_same_numbers(reference, via_address)


# ------------------------------------------------------------------------------- resuming
def test_interrupted_study_resumes_without_recomputing(reference, tmp_path, monkeypatch):
    out = tmp_path / "study.nc"
    m = coarse_model()
    kw = dict(speeds=SPEEDS, positions=N_POS, flats=FLATS, workers=1, out=out, progress=False)
    n = reference.attrs["n_runs"]
    k = 5
    first = Counter(stop_after=k)
    monkeypatch.setattr(backends, "run_one", first)
    with pytest.raises(Crash):
        studies.sweep(m, **kw)
    assert not out.exists()
    _, head, recorded = sidecar_records(out)
    assert len(recorded) == k and len(set(recorded)) == k

    second = Counter()
    monkeypatch.setattr(backends, "run_one", second)
    ds = studies.sweep(m, **kw)
    assert len(second.calls) == n - k
    assert not set(first.calls) & set(second.calls)          # no finished run twice
    assert len(set(first.calls) | set(second.calls)) == n
    assert_same_numbers(reference, ds)
    assert out.exists() and not list(tmp_path.glob("study.nc.sweep-*"))

    # a finished study is read, not recomputed (no Green's functions either)
    def boom(*a, **k):
        raise AssertionError("a finished study must not compute anything")

    monkeypatch.setattr(backends, "run_one", boom)
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    again = studies.sweep(m, **kw)
    assert_same_numbers(reference, again)


def test_sidecar_of_other_arguments_is_not_mixed_in(reference, tmp_path, monkeypatch):
    out = tmp_path / "study.nc"
    m = coarse_model()
    kw = dict(speeds=SPEEDS, flats=FLATS, workers=1, out=out, progress=False)
    # study A (other positions) interrupted, leaving its sidecar
    monkeypatch.setattr(backends, "run_one", Counter(stop_after=4))
    with pytest.raises(Crash):
        studies.sweep(m, positions=[0.1, 0.6], **kw)
    # study B with another model parameter, interrupted too
    m_b = m.replace(preload=100e3)
    monkeypatch.setattr(backends, "run_one", Counter(stop_after=3))
    with pytest.raises(Crash):
        studies.sweep(m_b, positions=N_POS, **kw)
    assert len(list(tmp_path.glob("study.nc.sweep-*.jsonl"))) == 2
    # the reference study shares neither sidecar: every run is computed
    count = Counter()
    monkeypatch.setattr(backends, "run_one", count)
    ds = studies.sweep(m, positions=N_POS, **kw)
    assert len(count.calls) == reference.attrs["n_runs"]
    assert_same_numbers(reference, ds)


def test_sidecar_with_wrong_header_or_cut_line(reference, tmp_path, monkeypatch):
    out = tmp_path / "study.nc"
    m = coarse_model()
    kw = dict(speeds=SPEEDS, positions=N_POS, flats=FLATS, workers=1, out=out, progress=False)
    n = reference.attrs["n_runs"]
    monkeypatch.setattr(backends, "run_one", Counter(stop_after=4))
    with pytest.raises(Crash):
        studies.sweep(m, **kw)
    path, head, recorded = sidecar_records(out)
    # a record cut short by a kill: not used, the run is computed again
    text = path.read_bytes()
    last = text.rstrip(b"\n").rsplit(b"\n", 1)[1]
    path.write_bytes(text[:-1 - len(last) // 2])
    count = Counter(stop_after=1)          # compute one more, then stop again
    monkeypatch.setattr(backends, "run_one", count)
    with pytest.raises(Crash):
        studies.sweep(m, **kw)
    _, _, recorded2 = sidecar_records(out)
    assert len(set(recorded2)) == 4        # 3 intact + 1 new; the cut one is gone
    # a damaged header (another key: its checksum fails): every record carries a checksum of
    # this study's key, so the 4 are still resumed, with a warning
    lines = path.read_bytes().split(b"\n")
    lines[0] = json.dumps(dict(head, key="0" * 64)).encode()
    path.write_bytes(b"\n".join(lines))
    count = Counter()
    monkeypatch.setattr(backends, "run_one", count)
    with pytest.warns(WheelrailWarning, match="header is damaged; resuming the 4 records"):
        ds = studies.sweep(m, **kw)
    assert len(count.calls) == n - 4
    assert_same_numbers(reference, ds)


def test_parallel_study_interrupted_resumes(reference, tmp_path, monkeypatch):
    """Ctrl-C during a 2-worker study (raised from the progress callback) keeps every batch
    that finished; the resumed study computes only the rest and equals the reference.

    The interrupt comes at the first finished batch; on a loaded machine the workers may have
    finished every batch by the time the study handles it (all are then kept), so the study
    is tried up to three times until the interrupt leaves runs to resume."""
    m = coarse_model()
    n = reference.attrs["n_runs"]

    def stop(done, total):
        raise KeyboardInterrupt

    for attempt in range(3):
        out = tmp_path / f"study-{attempt}.nc"
        kw = dict(speeds=SPEEDS, positions=N_POS, flats=FLATS, out=out)
        with pytest.raises(KeyboardInterrupt):
            studies.sweep(m, workers=2, progress=stop, **kw)
        _, _, recorded = sidecar_records(out)
        assert 1 <= len(recorded) <= n and len(set(recorded)) == len(recorded)
        if len(recorded) < n:
            break
    assert len(recorded) < n, "the workers finished every run before each of 3 interrupts"
    count = Counter()
    monkeypatch.setattr(backends, "run_one", count)
    ds = studies.sweep(m, workers=1, progress=False, **kw)
    assert len(count.calls) == n - len(recorded)
    assert_same_numbers(reference, ds)


def test_killed_process_resumes(reference, tmp_path, monkeypatch):
    """SIGKILL a study in another process part way; resume it here (and in parallel)."""
    out = tmp_path / "killed.nc"
    run = reference.attrs
    script = textwrap.dedent(f"""
        import time, wheelrail
        from wheelrail import Model, Run, studies
        from wheelrail.studies import backends
        real = backends.run_one
        def slow(model, **kw):
            time.sleep(0.15)
            return real(model, **kw)
        backends.run_one = slow
        if __name__ == "__main__":
            m = Model(run=Run(time_step={run['run_time_step']!r}, greens_duration=0.02,
                              n_positions=16, run_in=1.0, run_out=0.2))
            studies.sweep(m, speeds={SPEEDS!r}, positions={N_POS}, flats={FLATS!r},
                          workers=1, out={str(out)!r}, progress=False)
    """)
    (tmp_path / "job.py").write_text(script)
    proc = subprocess.Popen([sys.executable, str(tmp_path / "job.py")], env=dict(os.environ),
                            start_new_session=True)
    n = run["n_runs"]
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            files = list(tmp_path.glob("killed.nc.sweep-*.jsonl"))
            if files and files[0].read_bytes().count(b"\n") >= 1 + 4:
                break
            assert proc.poll() is None, "the study ended before it was killed"
            time.sleep(0.02)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    assert not out.exists()
    _, _, recorded = sidecar_records(out)
    assert 4 <= len(recorded) < n and len(set(recorded)) == len(recorded)
    count = Counter()
    monkeypatch.setattr(backends, "run_one", count)
    ds = studies.sweep(coarse_model(), speeds=SPEEDS, positions=N_POS, flats=FLATS,
                       workers=1, out=out, progress=False)
    assert len(count.calls) == n - len(recorded)
    assert_same_numbers(reference, ds)


def _group_alive(pgid):
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def test_killed_parallel_study_leaves_no_workers_and_resumes(tmp_path, monkeypatch):
    """SIGKILL only the main process of a 2-worker study: its workers exit by themselves,
    the finished batches are kept, and the resumed study equals an uninterrupted one."""
    out = tmp_path / "par.nc"
    grid = dict(speeds=[30 * KMH, 40 * KMH], positions=16, flats=("rounded",))
    dt = coarse_model().run.time_step
    script = textwrap.dedent(f"""
        from wheelrail import Model, Run, studies
        if __name__ == "__main__":
            m = Model(run=Run(time_step={dt!r}, greens_duration=0.02, n_positions=16,
                              run_in=1.0, run_out=0.2))
            studies.sweep(m, **{grid!r}, workers=2, out={str(out)!r}, progress=False)
    """)
    (tmp_path / "job.py").write_text(script)
    proc = subprocess.Popen([sys.executable, str(tmp_path / "job.py")], env=dict(os.environ),
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            files = list(tmp_path.glob("par.nc.sweep-*.jsonl"))
            if files and files[0].read_bytes().count(b"\n") >= 1 + 6:
                break
            assert proc.poll() is None, "the study ended before it was killed"
            time.sleep(0.01)
        os.kill(proc.pid, signal.SIGKILL)          # the main process only
        proc.wait(timeout=30)
        deadline = time.monotonic() + 15
        while _group_alive(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        orphans = _group_alive(proc.pid)
    finally:
        if _group_alive(proc.pid):
            os.killpg(proc.pid, signal.SIGKILL)
    assert not orphans, "worker processes outlived the killed study"
    assert not out.exists()
    _, _, recorded = sidecar_records(out)
    n = 2 * 16
    assert 6 <= len(recorded) < n and len(set(recorded)) == len(recorded)
    count = Counter()
    monkeypatch.setattr(backends, "run_one", count)
    resumed = studies.sweep(coarse_model(), **grid, workers=1, out=out, progress=False)
    assert len(count.calls) == n - len(recorded)
    monkeypatch.undo()
    whole = studies.sweep(coarse_model(), **grid, workers=2, progress=False)
    assert_same_numbers(whole, resumed)


# ------------------------------------------------------------------------------- progress
class FakeClock:
    """Stands in for the ``time`` module of the progress bar: ``monotonic`` returns ``now``."""

    def __init__(self, now=100.0):
        self.now = now

    def monotonic(self):
        return self.now


def test_progress_bar_rate_and_time_left(monkeypatch):
    """4 runs resumed, 3 more in 3 s: 1 run/s over the new runs only, 3 runs (3 s) left."""
    clock = FakeClock()
    monkeypatch.setattr(progress_mod, "time", clock)
    s = io.StringIO()
    bar = studies.ProgressBar(10, done=4, stream=s, interval=0.0)
    clock.now += 3.0
    bar.update(3)
    bar.close()
    line = s.getvalue().strip().splitlines()[-1]
    m = re.search(r"\[([#-]+)\] (\d+)/(\d+) runs \((\d+) resumed\)\s+([\d.]+) runs/s\s+"
                  r"elapsed (\S+)\s+left (\S+)", line)
    assert m, line
    bar_text, done, total, resumed, rate, elapsed, left = m.groups()
    assert (int(done), int(total), int(resumed)) == (7, 10, 4)
    assert bar_text == "#" * 16 + "-" * 8          # 7/10 of 24 characters
    assert float(rate) == 1.0 and elapsed == "00:03" and left == "00:03"


def test_progress_bar_writes_a_line_per_tenth_off_a_terminal(monkeypatch):
    clock = FakeClock()
    monkeypatch.setattr(progress_mod, "time", clock)
    s = io.StringIO()
    bar = studies.ProgressBar(40, stream=s, interval=0.0)
    for _ in range(40):
        clock.now += 1.0
        bar.update(1)
    lines = s.getvalue().splitlines()
    # the first run, then every 10 %
    assert [int(re.search(r"(\d+)/40 runs", x).group(1)) for x in lines] == [1, *range(4, 41, 4)]
    assert lines[-1].endswith("left 00:00")


# ------------------------------------------------------------------------------- command line
def test_cli_sweep(reference, tmp_path, capsys):
    cfg = tmp_path / "coarse.toml"
    coarse_model().to_toml(cfg)
    out = tmp_path / "cli.nc"
    rc = cli.main(["sweep", "--config", str(cfg), "--speeds", "60:140:80", "--positions",
                   str(N_POS), "--flat", "new,rounded", "--out", str(out), "--workers", "1",
                   "--quiet"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "= 12 runs" in text and "first loss of contact" in text
    ds = xr.load_dataset(out)
    assert_same_numbers(reference, ds)
    # lists, depth ranges and the length ratio
    rc = cli.main(["sweep", "--config", str(cfg), "--speeds", "100", "--positions", "0.25",
                   "--flat", "rounded", "--depths", "0.5:0.9:0.2", "--length-ratio", "1.76",
                   "--out", str(tmp_path / "d.nc"), "--workers", "1", "--quiet"])
    assert rc == 0
    d = xr.load_dataset(tmp_path / "d.nc")
    np.testing.assert_allclose(d["depth"].values, [0.5e-3, 0.7e-3, 0.9e-3], rtol=1e-12)
    np.testing.assert_allclose(d["position"].values, [0.25])
    R = Model().wheel.radius
    np.testing.assert_allclose(
        d["length"].values[0], [1.76 * 2 * math.sqrt(2 * R * x - x * x) for x in d["depth"].values])
    assert d.attrs["length_ratio"] == 1.76
    # a bad range is a one-line error
    assert cli.main(["sweep", "--speeds", "200:20:10", "--quiet"]) == 2
    assert "STEP" in capsys.readouterr().err
