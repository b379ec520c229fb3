"""Parameter studies with track loads: the per-run maxima of the pad and ballast forces and
of the rail bending moment.

The reference numbers come from :func:`wheelrail.simulate` with ``track_loads=True`` called
directly for the same model (its :func:`wheelrail.results.dataset.track_load_extrema`), from
:func:`wheelrail.track.loads.static_loads`, or from numpy reductions of the study's own
per-run arrays.  The model is the coarse one of tests/conftest.py with 3 tabulated positions
per element (what the track loads need, ``Run.n_positions = 24``); the grid is 2 flat types
x 2 speeds x 2 impact positions (8 runs).
"""

import dataclasses
import importlib
import json
import re

import numpy as np
import pytest
import xarray as xr

import wheelrail
from wheelrail import cli, studies
from wheelrail.errors import ParameterError, WheelrailWarning
from wheelrail.results.dataset import track_load_extrema
from wheelrail.studies import backends, sidecar, store
from wheelrail.track.loads import TrackLoads, static_loads
from conftest import coarse_model

sweep_mod = importlib.import_module("wheelrail.studies.sweep")

pytestmark = pytest.mark.usefixtures("isolated_greens_cache")

KMH = 1 / 3.6
SPEEDS = [60 * KMH, 140 * KMH]
FLATS = ("new", "rounded")
N_POS = 2
LOADS = ("max_pad_force", "min_pad_force", "max_ballast_force", "max_bending_moment")
STATIC = ("static_pad_force", "static_ballast_force", "static_bending_moment")
FORCES = ("max_force", "min_force", "loss_of_contact", "x_max_force")
_RUN_ONE = backends.run_one


def loads_model():
    """The coarse test model with the 3 positions per element that track loads need, and the
    paper's mapping of the flat (the Figure 7 cases of docs/validation.md)."""
    return coarse_model().replace(n_positions=24, mapping="paper")


STUDY = dict(speeds=SPEEDS, positions=N_POS, flats=FLATS, progress=False, track_loads=True)


@pytest.fixture(scope="module")
def reference():
    """The small study with track loads, serial, without output file."""
    return studies.sweep(loads_model(), workers=1, **STUDY)


def assert_same(a, b):
    for v in FORCES + LOADS + STATIC:
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)


class Crash(RuntimeError):
    """A run that fails part way through a study."""


class Counter:
    """Wraps backends.run_one: counts the runs, raises Crash after ``stop_after``."""

    def __init__(self, stop_after=None):
        self.calls = []
        self.stop_after = stop_after

    def __call__(self, model, **kw):
        if self.stop_after is not None and len(self.calls) >= self.stop_after:
            raise Crash(f"stopped after {self.stop_after} runs")
        self.calls.append((model.flat.kind.value, model.run.speed, model.run.impact_position))
        return _RUN_ONE(model, **kw)


def boom(*a, **k):
    raise AssertionError("nothing may be computed here")


# ------------------------------------------------------------------- values and layout
@pytest.mark.parametrize("idx", [(0, 0, 1, 1), (1, 0, 0, 0), (1, 0, 1, 1)])
def test_study_track_loads_equal_those_of_simulate(reference, idx):
    """Each run's maxima are those of simulate(model, track_loads=True) for its model, and
    its contact-force numbers those of the same run without track loads."""
    a, b, c, d = idx
    m = loads_model().replace(kind=FLATS[a], speed=SPEEDS[c], impact_position=d / N_POS)
    ds = wheelrail.simulate(m, track_loads=True)
    want = track_load_extrema(ds)
    got = reference.isel(flat=a, depth=b, speed=c, position=d)
    for name in LOADS:
        np.testing.assert_allclose(float(got[name]), want[name], rtol=1e-9, err_msg=name)
    F = wheelrail.simulate(m)["contact_force"].values
    np.testing.assert_allclose(float(got["max_force"]), F.max(), rtol=1e-12)
    np.testing.assert_allclose(float(got["min_force"]), F.min(), rtol=1e-12, atol=1e-6)
    # the study's static values are the highest static value of the run's points
    for name in STATIC:
        np.testing.assert_allclose(float(reference[name]), ds[name].values.max(), rtol=1e-12)


def test_impacts_load_the_sleepers_beyond_their_static_load(reference):
    """A 0.9 mm flat raises the contact force well above the preload (max_force > P), so the
    sleeper under the impact carries more than its static share in every run; the static
    pad and ballast forces are equal (the sleeper's mass adds no static load) and each
    carries a share of the preload P below P."""
    P = loads_model().wheel.preload
    assert (reference["max_force"].values > 1.2 * P).all()
    for q in ("pad_force", "ballast_force", "bending_moment"):
        assert (reference[f"max_{q}"].values > reference[f"static_{q}"].values).all(), q
    sp, sb = float(reference["static_pad_force"]), float(reference["static_ballast_force"])
    assert sb == pytest.approx(sp, rel=1e-9)
    assert 0.3 * P < sp < P
    assert (reference["min_pad_force"].values < reference["max_pad_force"].values).all()


def test_layout_units_and_points(reference):
    ds = reference
    for name in LOADS:
        assert ds[name].dims == ("flat", "depth", "speed", "position")
        assert ds[name].attrs["units"] == ("N m" if name == "max_bending_moment" else "N")
        assert ds[name].attrs["long_name"]
    for name in STATIC:
        assert ds[name].dims == ()
        assert ds[name].attrs["units"] == ("N m" if name.endswith("moment") else "N")
    L = loads_model().track.sleeper_spacing
    np.testing.assert_allclose(ds.attrs["track_load_sleepers"], [-L, 0.0, L, 2 * L])
    np.testing.assert_allclose(ds.attrs["track_load_rail_points"],
                               np.arange(-2, 5) * L / 2)
    assert ds.attrs["study_schema"] == studies.STUDY_SCHEMA == 4
    assert ds.attrs["study_checksum"] == studies.study_checksum(ds)
    # the numbers count in the checksum
    changed = ds.copy(deep=True)
    changed["max_pad_force"].values[0, 0, 0, 0] *= 1.0 + 1e-12
    assert studies.study_checksum(changed) != ds.attrs["study_checksum"]


def test_static_loads_of_a_varied_track_follow_the_variant():
    """With the pad stiffness varied the static loads are over that dimension: each the
    highest static value of the variant's own track (static_loads of its model)."""
    pads = [60e6, 240e6]
    ds = studies.sweep(loads_model(), speeds=[100 * KMH], positions=1, flats="rounded",
                       vary={"track.pad_stiffness": pads}, workers=1, progress=False,
                       track_loads=True)
    base = loads_model()
    for k, kp in enumerate(pads):
        m = base.replace(track=dataclasses.replace(base.track, pad_stiffness=kp))
        st = static_loads(m, TrackLoads())
        for name in STATIC:
            np.testing.assert_allclose(ds[name].values[k], st[name[len("static_"):]].max(),
                                       rtol=1e-12, err_msg=name)
    # a softer pad spreads the load over more sleepers: the highest pad force is lower,
    # the rail's moment higher (a beam on a softer foundation)
    sp, sm = ds["static_pad_force"].values, ds["static_bending_moment"].values
    assert sp[0] < sp[1] and sm[0] > sm[1]


def test_parallel_without_cache_equals_serial(reference, tmp_path, monkeypatch):
    """Two worker processes that read the point tables from the study's temporary folder
    (cache=False) give the serial study's numbers bit for bit; the folder is removed."""
    monkeypatch.setattr("tempfile.tempdir", str(tmp_path))
    ds = studies.sweep(loads_model(), workers=2, cache=False, **STUDY)
    assert ds.attrs["backend"] == "processes"
    assert_same(reference, ds)
    assert not list(tmp_path.glob("wheelrail-sweep-*"))


def test_dask_equals_serial(reference):
    """A Dask worker process takes the points and the tables' folder with each task and
    gives the serial study's numbers bit for bit."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            ds = studies.sweep(loads_model(), client=client, **STUDY)
    assert ds.attrs["backend"] == "dask"
    assert_same(reference, ds)


# ------------------------------------------------------------------- store and resume
def test_interrupted_study_resumes_with_its_track_loads(reference, tmp_path, monkeypatch):
    out = tmp_path / "loads.nc"
    kw = dict(STUDY, workers=1, out=out)
    k = 3
    first = Counter(stop_after=k)
    monkeypatch.setattr(backends, "run_one", first)
    with pytest.raises(Crash):
        studies.sweep(loads_model(), **kw)
    (side,) = tmp_path.glob("loads.nc.sweep-*.jsonl")
    lines = side.read_bytes().split(b"\n")
    head = json.loads(lines[0])
    assert head["wheelrail_sweep"] == 4
    assert head["r"] == list(FORCES + LOADS)
    recs = [json.loads(x) for x in lines[1:] if x]
    assert len(recs) == k and all(len(r["r"]) == 8 for r in recs)
    # a record's numbers are the run's: its pad maximum is the reference's
    i = tuple(recs[0]["i"])
    assert recs[0]["r"][4] == float(reference["max_pad_force"].values[i])

    second = Counter()
    monkeypatch.setattr(backends, "run_one", second)
    ds = studies.sweep(loads_model(), **kw)
    assert len(second.calls) == reference.attrs["n_runs"] - k
    assert not set(first.calls) & set(second.calls)
    assert_same(reference, ds)
    back = xr.load_dataset(out)
    assert_same(reference, back)
    assert back["max_bending_moment"].attrs["units"] == "N m"

    # a finished study is read back, not recomputed
    monkeypatch.setattr(backends, "run_one", boom)
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    assert_same(reference, studies.sweep(loads_model(), **kw))
    # the same grid without track loads is another study (another key): it does not take
    # the file, and a finished one with its loads removed is damaged
    with pytest.raises(ParameterError, match="another study"):
        studies.sweep(loads_model(), **dict(kw, track_loads=False))
    # (its checksum fails; and with the checksum made anew, the missing variable is found)
    grid = studies.make_grid(loads_model(), speeds=SPEEDS, positions=N_POS, flats=FLATS,
                             track_loads=True)
    stripped = back.drop_vars(["max_pad_force"])
    stripped.to_netcdf(tmp_path / "stripped.nc")
    got = store._load_finished(tmp_path / "stripped.nc", back.attrs["study_key"], grid)
    assert (got.status, got.why) == ("damaged", "its numbers do not match their checksum")
    stripped.attrs["study_checksum"] = studies.study_checksum(stripped)
    stripped.to_netcdf(tmp_path / "forged.nc")
    got = store._load_finished(tmp_path / "forged.nc", back.attrs["study_key"], grid)
    assert (got.status, got.why) == ("damaged", "it lacks the track loads max_pad_force")


@pytest.mark.parametrize("r, words", [
    ([2e5, 9e4, 0, 0.1], "results are not 8 numbers"),
    ([2e5, 9e4, 0, 0.1, 8e4, 9e4, 9e4, 3e4], "min_pad_force 90000 N > max_pad_force 80000 N"),
    ([2e5, 9e4, 0, 0.1, 8e4, -1e4, float("inf"), 3e4], "checksum does not match"),
    ([2e5, 9e4, 0, 0.1, 8e4, -1e4, "9e4", 3e4], "are not numbers"),
])
def test_wrong_track_load_record_is_not_used(reference, tmp_path, monkeypatch, r, words):
    """A record of a track-load study with its checksum right but impossible numbers (the
    width of a study without track loads, min above max, not a number) is not used: the
    run is computed again, with a warning."""
    out = tmp_path / "s.nc"
    kw = dict(STUDY, workers=1, out=out)
    monkeypatch.setattr(backends, "run_one", Counter(stop_after=1))
    with pytest.raises(Crash):
        studies.sweep(loads_model(), **kw)
    (side,) = tmp_path.glob("s.nc.sweep-*.jsonl")
    lines = side.read_bytes().split(b"\n")
    key = json.loads(lines[0])["key"]
    idx = json.loads(lines[1])["i"]
    try:
        c = sidecar.record_checksum(key, idx, r)
    except ValueError:                        # infinity is not JSON: no valid checksum
        c = "0" * 16
    lines[1] = json.dumps({"i": idx, "r": r, "c": c}).encode()
    side.write_bytes(b"\n".join(lines))
    count = Counter()
    monkeypatch.setattr(backends, "run_one", count)
    with pytest.warns(WheelrailWarning, match=words):
        ds = studies.sweep(loads_model(), **kw)
    assert len(count.calls) == reference.attrs["n_runs"]
    assert_same(reference, ds)


def test_check_results_track_load_rules_by_hand():
    ok = dict(max_force=2e5, min_force=9e4, loss_of_contact=False, x_max_force=0.1)
    assert studies.check_results(**ok, track_loads=(9e4, -1e4, 1e5, 3e4)) is None
    assert "min_pad_force" in studies.check_results(**ok, track_loads=(1e4, 2e4, 1e5, 3e4))
    assert "max_ballast_force nan is not finite" in studies.check_results(
        **ok, track_loads=(9e4, -1e4, float("nan"), 3e4))
    arr = np.array([[9e4, 9e4]])
    why = studies.check_results(np.full((1, 2), 2e5), np.full((1, 2), 9e4),
                                np.zeros((1, 2), bool), np.zeros((1, 2)),
                                track_loads=(arr, np.array([[0.0, 1e5]]), arr, arr))
    assert why == "min_pad_force 100000 N > max_pad_force 90000 N at (0, 1)"


# ------------------------------------------------------------------- envelopes
def test_envelopes_include_the_track_loads(reference):
    env = studies.envelopes(reference)
    for name, how in (("max_pad_force", np.max), ("min_pad_force", np.min),
                      ("max_ballast_force", np.max), ("max_bending_moment", np.max)):
        want = how(reference[name].transpose("flat", "depth", "speed", "position").values,
                   axis=-1)
        np.testing.assert_array_equal(env[name].transpose("flat", "depth", "speed").values,
                                      want, err_msg=name)
        assert env[name].attrs["units"] == reference[name].attrs["units"]
    for name in STATIC:
        assert float(env[name]) == float(reference[name])
    table = studies.envelope_table(env)
    head, units = table.splitlines()[:2]
    assert head.split()[-4:] == ["pad", "pad", "ballast", "moment"]
    assert units.split()[-8:] == ["max", "kN", "min", "kN", "max", "kN", "kN", "m"]
    row = table.splitlines()[2].split()
    assert float(row[-4]) == pytest.approx(float(env["max_pad_force"].values[0, 0, 0]) / 1e3,
                                           abs=0.05)
    assert float(row[-1]) == pytest.approx(
        float(env["max_bending_moment"].values[0, 0, 0]) / 1e3, abs=0.05)
    # a study without track loads keeps its table
    plain = reference.drop_vars(list(LOADS + STATIC))
    assert "pad" not in studies.envelope_table(studies.envelopes(plain))


# ------------------------------------------------------------------- bad input, CLI
@pytest.mark.parametrize("track_loads, model, pattern", [
    ("yes", loads_model(), re.escape("track_loads = 'yes': True, False or a")),
    (TrackLoads(sleepers=(0.3,)), loads_model(),
     re.escape("TrackLoads.sleepers: 0.3 m is not a sleeper position")),
    (True, coarse_model(), re.escape("Run.n_positions (= 16)") + ".*at least 3 positions"),
    (TrackLoads(sleepers=(13.0,)), loads_model(),
     r"TrackLoads.sleepers: the point at 13 m is \S+ m from the run"),
])
def test_bad_track_loads_fail_before_any_work(monkeypatch, track_loads, model, pattern):
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    monkeypatch.setattr(backends, "run_one", boom)
    with pytest.raises(ParameterError, match=pattern):
        studies.sweep(model, speeds=SPEEDS, positions=N_POS, workers=1, progress=False,
                      track_loads=track_loads)


def test_cli_sweep_track_loads(reference, tmp_path, capsys):
    cfg = tmp_path / "coarse24.toml"
    loads_model().to_toml(cfg)
    out = tmp_path / "cli.nc"
    rc = cli.main(["sweep", "--config", str(cfg), "--speeds", "60,140", "--positions", "2",
                   "--flat", "new,rounded", "--track-loads", "--out", str(out), "--workers",
                   "1", "--quiet"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "= 8 runs" in text and "ballast" in text and "kN m" in text
    assert_same(reference, xr.load_dataset(out))
    # the coarse model has too few positions per element: one line, status 2, before work
    cfg16 = tmp_path / "coarse16.toml"
    coarse_model().to_toml(cfg16)
    rc = cli.main(["sweep", "--config", str(cfg16), "--speeds", "60", "--positions", "2",
                   "--track-loads", "--workers", "1", "--quiet"])
    assert rc == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Run.n_positions" in err and "run.n_positions=32" in err
