"""Studies that vary any model field: ``sweep(vary={"SECTION.FIELD": values})``, ``--vary``.

The reference values come from :func:`wheelrail.simulate` called directly on the model with
the varied value (with Green's functions the test computes itself), from physics (a stiffer
rail pad raises the impact force of a rounded flat; the preload sets the mean contact force
of a round wheel), from closed-form flat geometry and from numpy reductions of the study's
own per-run arrays.  The Green's-function integrations are counted by wrapping
``wheelrail.studies.sweep.moving_greens``, the runs by wrapping ``backends.run_one``.
"""

import dataclasses
import importlib
import json
import math

import numpy as np
import pytest
import xarray as xr

import wheelrail
from wheelrail import cli, studies
from wheelrail.errors import ParameterError, WheelrailWarning
from wheelrail.solvers.fast import prepare_greens
from wheelrail.studies import backends

from wheelrail.model.units import KMH
from conftest import coarse_model as _coarse

_RUN_ONE = backends.run_one      # the real one, whatever a test patches in


def coarse_model():
    """The coarse test model with the paper's mapping of the flat, under which the paper's
    rounded flat keeps contact at 100 km/h (the pad and preload studies below rely on it)."""
    return _coarse().replace(mapping="paper")

sweep_mod = importlib.import_module("wheelrail.studies.sweep")

pytestmark = pytest.mark.usefixtures("isolated_greens_cache")

PAD = "track.pad_stiffness"
PADS = [60e6, 120e6, 240e6]          # N/m: half, the paper's, twice
V100 = 100 * KMH
FLATS = ("new", "rounded")
N_POS = 2
VARS = ("max_force", "min_force", "loss_of_contact", "x_max_force")
PAD_STUDY = dict(speeds=[V100], positions=N_POS, flats=FLATS, vary={PAD: PADS})


def with_track(model, **fields):
    return model.replace(track=dataclasses.replace(model.track, **fields))


def assert_same_numbers(a, b):
    for v in VARS:
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
    for c in a.coords:
        np.testing.assert_array_equal(a[c].values, b[c].values, err_msg=c)
    assert a["max_force"].dims == b["max_force"].dims


class GreensCounter:
    """Wraps moving_greens: records (track, speeds, dt, duration, n_positions) of each call."""

    def __init__(self):
        self.calls = []
        self._real = sweep_mod.moving_greens

    def __call__(self, track, speeds, dt, duration, n_positions, **kw):
        self.calls.append((track, tuple(speeds), dt, duration, n_positions))
        return self._real(track, speeds, dt, duration, n_positions, **kw)


class Crash(RuntimeError):
    """A run that fails part way through a study."""


class RunCounter:
    """Wraps backends.run_one: records each run's model, raises Crash after ``stop_after``."""

    def __init__(self, stop_after=None):
        self.models = []
        self.stop_after = stop_after
        self._simulate = _RUN_ONE

    def __call__(self, model, **kw):
        if self.stop_after is not None and len(self.models) >= self.stop_after:
            raise Crash(f"stopped after {self.stop_after} runs")
        self.models.append(model)
        return self._simulate(model, **kw)


def boom(*a, **k):
    raise AssertionError("no Green's functions may be computed and no run simulated")


@pytest.fixture(scope="module")
def pad_study(tmp_path_factory):
    """Three pad stiffnesses x new and rounded flat x 2 positions at 100 km/h, serial, written
    to NetCDF and read back; with the Green's-function calls it made.  The paper's mapping of
    the flat, under which its rounded flat keeps contact at 100 km/h (the checks below)."""
    out = tmp_path_factory.mktemp("pads") / "pads.nc"
    count = GreensCounter()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sweep_mod, "moving_greens", count)
        ds = studies.sweep(coarse_model(), **PAD_STUDY, workers=1,
                           progress=False, cache=False, out=out)
    return ds, xr.load_dataset(out), count.calls


# ------------------------------------------------------------------------------ (a) values
def test_pad_variants_equal_direct_simulation(pad_study):
    """Every run of the study is bit for bit the run of wheelrail.simulate on the model with
    that pad stiffness (Green's functions computed here, for that track)."""
    ds, _, _ = pad_study
    base = coarse_model()
    for k, kp in enumerate(PADS):
        m_k = with_track(base, pad_stiffness=kp).replace(speed=V100)
        greens = prepare_greens(m_k, cache=False)
        for a, flat in enumerate(FLATS):
            for d in range(N_POS):
                direct = wheelrail.simulate(m_k.replace(kind=flat, impact_position=d / N_POS),
                                            greens=greens)
                F = direct["contact_force"].values
                got = ds.isel(flat=a, depth=0, speed=0, position=d, **{PAD: k})
                assert float(got["max_force"]) == F.max()
                assert float(got["min_force"]) == F.min()
                assert bool(got["loss_of_contact"]) == bool(np.any(F <= 0))
                assert float(got["x_max_force"]) == direct["x"].values[np.argmax(F)]
    # the variants really differ (a study that ignored the pad would fail above, too)
    peaks = ds["max_force"].isel(flat=1, depth=0, speed=0, position=0).values
    assert len(set(peaks.tolist())) == len(PADS)


def test_pad_study_layout_and_netcdf(pad_study):
    """The varied field is a dimension after position, named by its key, with the field's
    unit and description; the base model's value of it is not in attrs; NetCDF keeps it."""
    ds, back, _ = pad_study
    assert ds["max_force"].dims == ("flat", "depth", "speed", "position", PAD)
    assert dict(ds.sizes) == {"flat": 2, "depth": 1, "speed": 1, "position": 2, PAD: 3}
    np.testing.assert_array_equal(ds[PAD].values, PADS)
    assert ds[PAD].attrs == dict(units="N/m", long_name="rail pad stiffness")
    assert "track_pad_stiffness" not in ds.attrs          # the coordinate holds it
    assert ds.attrs["track_ballast_stiffness"] == 140e6   # the fields not varied stay
    assert ds.attrs["study_schema"] == 4
    assert_same_numbers(ds, back)
    assert back[PAD].attrs["units"] == "N/m"


# ------------------------------------------------------------------------------ (b, c) Green's
def test_greens_once_per_track_variant(pad_study):
    """Three pad stiffnesses, two flat types, two positions: three integrations, each for its
    own track only, and the runs share them."""
    _, _, calls = pad_study
    assert len(calls) == 3
    base = coarse_model()
    assert [c[0] for c in calls] == [with_track(base, pad_stiffness=k).track
                                     for k in PADS]
    for _track, speeds, dt, duration, npos in calls:
        assert speeds == (V100,)
        assert (dt, duration, npos) == (base.run.time_step, base.run.greens_duration,
                                        base.run.n_positions)


@pytest.fixture(scope="module")
def two_keys():
    """Two pad stiffnesses x two preloads x two speeds x two positions = 16 runs, serial (the
    paper's mapping: its rounded flat keeps contact, so the preload shows in every minimum)."""
    count = GreensCounter()
    kw = dict(speeds=[60 * KMH, V100], positions=N_POS, flats="rounded",
              vary={PAD: [60e6, 240e6], "wheel.preload": [100e3, 130e3]})
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sweep_mod, "moving_greens", count)
        ds = studies.sweep(coarse_model(), **kw, workers=1,
                           progress=False, cache=False)
    return ds, count.calls, kw


def test_greens_per_track_variant_not_per_wheel_variant(two_keys):
    """16 runs over 2 track x 2 wheel variants and 2 speeds: one integration per track
    variant, each giving both speeds."""
    ds, calls, _ = two_keys
    assert ds.attrs["n_runs"] == 16
    assert ds["max_force"].dims == ("flat", "depth", "speed", "position", PAD, "wheel.preload")
    assert len(calls) == 2
    assert sorted(c[0].pad_stiffness for c in calls) == [60e6, 240e6]
    assert all(c[1] == (60 * KMH, V100) for c in calls)
    # the heavier wheel presses harder at every run (the varied preload reached the runs)
    light, heavy = (ds["min_force"].isel({"wheel.preload": i}).values for i in (0, 1))
    assert np.all(heavy > light)


def test_wheel_variant_shares_one_table(monkeypatch):
    """Three preloads of a round wheel: one integration; the mean contact force, midway
    between the extremes of the sleeper-passing ripple, is the preload (within 0.5 %; the
    ripple is +-3 % with the coarse table)."""
    count = GreensCounter()
    monkeypatch.setattr(sweep_mod, "moving_greens", count)
    loads = [80e3, 117.7e3, 150e3]
    ds = studies.sweep(coarse_model(), speeds=[V100], positions=N_POS, flats="none",
                       vary={"wheel.preload": loads}, workers=1, progress=False)
    assert len(count.calls) == 1
    assert ds["wheel.preload"].attrs == dict(units="N", long_name="static wheel load")
    assert "static_force" not in ds.attrs and "wheel_preload" not in ds.attrs
    mx = ds["max_force"].isel(flat=0, depth=0, speed=0).values       # (position, preload)
    mn = ds["min_force"].isel(flat=0, depth=0, speed=0).values
    P = np.array(loads)[None, :]
    assert np.all(mx > P) and np.all(mn < P)
    np.testing.assert_allclose((mx + mn) / 2 / P, 1.0, atol=5e-3)


# ------------------------------------------------------------------------------ (d) physics
def test_stiffer_pad_raises_rounded_flat_impact_force(pad_study):
    """The paper's rounded flat (0.9 mm x 100 mm) at 100 km/h stays in contact; the wheel
    follows the dip and the force as it climbs out is set by how stiffly the rail is held
    under the contact: a stiffer pad gives a higher peak at every impact position.

    The new flat is not checked: at 100 km/h its sharp edge throws the wheel off the rail
    (``loss_of_contact`` with the paper's and the stiffer pad at both positions), and the
    peak is the landing after a flight whose length and height depend on how far the rail
    springs back, which a softer pad increases; there the peak need not rise with the pad
    stiffness (here it does not: 248, 221, 225 kN at a sleeper).
    """
    ds, _, _ = pad_study
    rounded = ds.sel(flat="rounded").isel(depth=0, speed=0)
    assert not rounded["loss_of_contact"].values.any()
    peaks = rounded["max_force"].values                    # (position, pad)
    assert np.all(np.diff(peaks, axis=1) > 0)
    # and the dip is deeper: the lowest force falls with stiffer pads
    assert np.all(np.diff(rounded["min_force"].values, axis=1) < 0)
    assert ds.sel(flat="new")["loss_of_contact"].isel({PAD: [1, 2]}).values.all()


def test_envelopes_keep_the_varied_dimension(pad_study):
    ds, _, _ = pad_study
    env = studies.envelopes(ds)
    assert env["max_force"].dims == ("flat", "depth", "speed", PAD)
    assert env["first_loss_speed"].dims == ("flat", "depth", PAD)
    mx = ds["max_force"].values                           # (flat, depth, speed, pos, pad)
    np.testing.assert_array_equal(env["max_force"].values, mx.max(axis=3))
    np.testing.assert_array_equal(env["max_force_lowest"].values, mx.min(axis=3))
    np.testing.assert_array_equal(env["min_force"].values, ds["min_force"].values.min(axis=3))
    lost = ds["loss_of_contact"].values
    np.testing.assert_array_equal(env["n_loss_of_contact"].values, lost.sum(axis=3))
    first = env["first_loss_speed"].values
    for a in range(2):
        for k in range(3):
            want = V100 if lost[a, 0, 0, :, k].any() else math.nan
            assert (math.isnan(want) and math.isnan(first[a, 0, k])) or first[a, 0, k] == want
    # one block per pad stiffness, headed by its value in SI with its unit
    table = studies.envelope_table(env)
    blocks = table.split("\n\n" + PAD)
    assert len(blocks) == 3
    for k, (kp, block) in enumerate(zip(PADS, blocks)):
        lines = block.splitlines()
        assert lines[0].lstrip(PAD) == f" = {kp:g} N/m"
        rows = [x.split() for x in lines if x.split() and x.split()[0] in FLATS]
        assert len(rows) == 2
        for a, row in enumerate(rows):
            assert row[0] == FLATS[a]
            assert float(row[4]) == pytest.approx(mx[a, 0, 0, :, k].max() / 1e3, abs=0.05)
            assert float(row[6]) == pytest.approx(ds["min_force"].values[a, 0, 0, :, k].min() / 1e3,
                                                  abs=0.05)


def test_varied_radius_sets_the_flat_lengths():
    """A varied wheel radius changes the new flat's length l0 = 2 sqrt(2 R d - d^2) and, with
    a length ratio, the rounded one's; the runs get the length of their radius."""
    m = coarse_model()
    d = 0.9e-3
    radii = [0.40, 0.50]
    g = studies.make_grid(m, speeds=[V100], positions=[0.25], flats=FLATS, depths=[d],
                          length_ratio=1.76, vary={"wheel.radius": radii})
    l0 = [2 * math.sqrt(2 * R * d - d * d) for R in radii]
    assert g.overrides((1, 0, 0, 0, 1))["length"] == pytest.approx(1.76 * l0[1], rel=1e-12)
    assert g.overrides((1, 0, 0, 0, 0))["length"] == pytest.approx(1.76 * l0[0], rel=1e-12)
    ds = studies.sweep(m, speeds=[V100], positions=[0.25], flats=FLATS, depths=[d],
                       length_ratio=1.76, vary={"wheel.radius": radii}, workers=1,
                       progress=False)
    assert ds["length"].dims == ("flat", "depth", "wheel.radius")
    np.testing.assert_allclose(ds["length"].values[0, 0], l0, rtol=1e-12)
    np.testing.assert_allclose(ds["length"].values[1, 0], [1.76 * x for x in l0], rtol=1e-12)
    # the rounded flat on the larger wheel, run directly with the length of its coordinate
    # (1.76 l0 of R = 0.5 m, checked above; 5 % longer than on the base wheel)
    big = m.replace(wheel=dataclasses.replace(m.wheel, radius=0.50))
    length = float(ds["length"].values[1, 0, 1])
    direct = wheelrail.simulate(big.replace(kind="rounded", depth=d, length=length,
                                            speed=V100, impact_position=0.25))
    got = ds.isel(flat=1, depth=0, speed=0, position=0, **{"wheel.radius": 1})
    assert float(got["max_force"]) == direct["contact_force"].values.max()


# ------------------------------------------------------------------------------ backends
def test_vary_on_process_pool_and_dask(two_keys):
    """The process pool (per-worker table files) and a Dask cluster give the serial numbers,
    with one integration per track variant in the study's process."""
    distributed = pytest.importorskip("distributed")
    ref, _, kw = two_keys
    m = coarse_model()
    count = GreensCounter()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sweep_mod, "moving_greens", count)
        par = studies.sweep(m, **kw, workers=2, progress=False)
    assert par.attrs["backend"] == "processes"
    assert len(count.calls) == 2
    assert_same_numbers(ref, par)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            via_dask = studies.sweep(m, **kw, client=client, progress=False)
    assert via_dask.attrs["backend"] == "dask"
    assert_same_numbers(ref, via_dask)


# ------------------------------------------------------------------------------ (e) resuming
def test_resume_with_vary(pad_study, tmp_path, monkeypatch):
    ref, _, _ = pad_study
    m = coarse_model()
    out = tmp_path / "pads.nc"
    kw = dict(**PAD_STUDY, workers=1, out=out, progress=False)
    n, k = ref.attrs["n_runs"], 5
    first = RunCounter(stop_after=k)
    monkeypatch.setattr(backends, "run_one", first)
    with pytest.raises(Crash):
        studies.sweep(m, **kw)
    (side,) = tmp_path.glob("pads.nc.sweep-*.jsonl")
    lines = side.read_bytes().split(b"\n")
    head = json.loads(lines[0])
    assert head["wheelrail_sweep"] == 4
    assert head["shape"] == [2, 1, 1, 2, 3]
    assert head["dims"] == ["flat", "depth", "speed", "position", PAD]
    recorded = [tuple(json.loads(x)["i"]) for x in lines[1:] if x]
    assert len(set(recorded)) == k and all(len(i) == 5 for i in recorded)

    # another study (other pad values) shares nothing with it: all its runs are computed;
    # once it is in pads.nc the first one's sidecar is removed (it could only be resumed by
    # overwriting pads.nc), with a warning, and the first study no longer writes there
    other = RunCounter()
    monkeypatch.setattr(backends, "run_one", other)
    with pytest.warns(WheelrailWarning, match=f"removed {side.name}.*{k} finished run"):
        b = studies.sweep(m, speeds=[V100], positions=N_POS, flats=FLATS, vary={PAD: PADS[:2]},
                          workers=1, out=tmp_path / "pads.nc", progress=False)
    assert len(other.models) == b.attrs["n_runs"] == 8
    for v in VARS:
        np.testing.assert_array_equal(b[v].values, ref[v].isel({PAD: [0, 1]}).values)
    assert not side.exists()
    with pytest.raises(ParameterError, match="another study"):
        studies.sweep(m, **kw)

    # the base model's own pad stiffness does not matter (the grid sets it): same study,
    # it resumes and computes only the missing runs
    kw["out"] = out = tmp_path / "pads2.nc"
    first = RunCounter(stop_after=k)
    monkeypatch.setattr(backends, "run_one", first)
    with pytest.raises(Crash):
        studies.sweep(m, **kw)
    (side,) = tmp_path.glob("pads2.nc.sweep-*.jsonl")
    second = RunCounter()
    monkeypatch.setattr(backends, "run_one", second)
    ds = studies.sweep(with_track(m, pad_stiffness=200e6), **kw)
    assert len(second.models) == n - k
    done = {(x.flat.kind.value, x.run.impact_position, x.track.pad_stiffness)
            for x in first.models + second.models}
    assert len(done) == n                                  # no run twice
    assert_same_numbers(ref, ds)
    assert not side.exists()


def test_old_schema_sidecar_is_ignored(pad_study, tmp_path, monkeypatch):
    """A sidecar of schema 1 (records indexed (flat, depth, speed, position)) with this
    study's key and shape is not read: every run is computed."""
    ref, _, _ = pad_study
    m = coarse_model()
    out = tmp_path / "old.nc"
    grid = studies.make_grid(m, **PAD_STUDY)
    key = grid.key(m)
    side = studies.sidecar_path(out, key)
    side.write_text("\n".join(json.dumps(x) for x in [
        dict(wheelrail_sweep=1, key=key, shape=list(grid.shape)),
        dict(i=[0, 0, 0, 0], r=[1.0, 0.5, 0, 0.0]),
        dict(i=[0, 0, 0, 0, 0], r=[1.0, 0.5, 0, 0.0])]) + "\n")
    count = RunCounter()
    monkeypatch.setattr(backends, "run_one", count)
    ds = studies.sweep(m, **PAD_STUDY, workers=1, out=out, progress=False)
    assert len(count.models) == ref.attrs["n_runs"]
    assert_same_numbers(ref, ds)


# ------------------------------------------------------------------------------ (f) bad input
@pytest.mark.parametrize("vary, words", [
    ({"track.pad": [1e8]}, ["unknown key", "track.pad_stiffness", "wheel.preload",
                            "contact.half_window", "run.time_step"]),
    ({"pad_stiffness": [1e8]}, ["did you mean track.pad_stiffness"]),
    ({"run.speed": [10.0]}, ["run.speed", "speeds="]),
    ({"flat.depth": [1e-3]}, ["flat.depth", "depths="]),
    ({"flat.length": [0.1]}, ["length_ratio="]),
    ({PAD: [60e6, -1.0]}, ["track.pad_stiffness", "-1.0", "(0, 1e+12] N/m"]),
    ({"wheel.radius": [0.45, 3.0]}, ["wheel.radius", "3.0", "(0.05, 2] m"]),
    ({"track.n_bays": [70, 70.5]}, ["track.n_bays", "70.5", "integer"]),
    ({PAD: []}, ["track.pad_stiffness", "non-empty"]),
    ({PAD: ["stiff"]}, ["track.pad_stiffness", "numbers"]),
    ({PAD: [60e6, 60e6]}, ["track.pad_stiffness", "repeated"]),
    ([(PAD, [60e6])], ["mapping"]),
    # cross-field checks of the whole run's model name the variant
    ({"run.n_positions": [16, 8]}, ["run.n_positions = 8", "Run.n_positions", "per beam element"]),
    ({"run.time_step": [2e-5, 1e-4]}, ["run.time_step = 0.0001", "too coarse"]),
])
def test_bad_vary_fails_before_any_work(monkeypatch, vary, words):
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    monkeypatch.setattr(backends, "run_one", boom)
    with pytest.raises(ParameterError) as info:
        studies.sweep(coarse_model(), speeds=[V100], positions=2, vary=vary, progress=False)
    msg = str(info.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_error_not_of_the_variant_reads_as_without_vary(monkeypatch):
    """A grid that fails whatever the varied value (a new flat too deep for the contact
    window) gives the message of the same study without vary, not one blaming a variant."""
    monkeypatch.setattr(sweep_mod, "moving_greens", boom)
    kw = dict(speeds=[V100], positions=2, flats="new", depths=[1.2e-3], progress=False)
    short = coarse_model().replace(half_window=0.024)   # chosen: not sized automatically
    with pytest.raises(ParameterError) as plain:
        studies.sweep(short, **kw)
    with pytest.raises(ParameterError) as varied:
        studies.sweep(short, **kw, vary={"wheel.preload": [100e3, 120e3]})
    assert "Contact.half_window" in str(plain.value)
    assert str(varied.value) == str(plain.value)


def test_study_plots_take_one_variant(pad_study):
    """The study plots (Figs 6 and 9) draw one variant: a whole varied study is a one-line
    error naming the varied key; one variant is drawn with its own forces."""
    from wheelrail.figures import study_plots

    ds, _, _ = pad_study
    with pytest.raises(ParameterError, match=r"varies track\.pad_stiffness"):
        study_plots.plot_study_speed(ds)
    fig = study_plots.plot_study_speed(ds.isel({PAD: 2}))
    ys = np.concatenate([line.get_ydata() for line in fig.axes[0].lines if len(line.get_ydata())])
    want = np.concatenate([ds[v].isel({PAD: 2}).values.ravel() for v in ("max_force", "min_force")])
    assert set(np.round(want / 1e3, 9)) <= set(np.round(ys, 9))


# ------------------------------------------------------------------------------ (g) command line
def test_cli_vary(pad_study, tmp_path, capsys):
    """``wheelrail sweep --vary`` end to end: 2 positions x 2 pad stiffnesses, the numbers of
    the library's study, a block per variant, ranges, one-line errors (exit status 2)."""
    ref, _, _ = pad_study
    r = coarse_model().run
    cfg = tmp_path / "coarse.toml"
    cfg.write_text(f"preset = \"paper\"\n"
                   f"[run]\ntime_step = {r.time_step!r}\ngreens_duration = {r.greens_duration!r}\n"
                   f"n_positions = {r.n_positions}\nrun_in = {r.run_in!r}\nrun_out = {r.run_out!r}\n")
    out = tmp_path / "cli.nc"
    rc = cli.main(["sweep", "--config", str(cfg), "--speeds", "100", "--positions", "2",
                   "--flat", "rounded", "--vary", "track.pad_stiffness=60e6,120e6",
                   "--out", str(out), "--workers", "1", "--quiet"])
    assert rc == 0
    text = capsys.readouterr().out
    assert "x 2 track.pad_stiffness value(s) = 4 runs" in text
    assert "track.pad_stiffness = 6e+07 N/m" in text and "track.pad_stiffness = 1.2e+08 N/m" in text
    ds = xr.load_dataset(out)
    want = ref.sel(flat=["rounded"]).isel({PAD: [0, 1]})
    for v in VARS:
        np.testing.assert_array_equal(ds[v].values, want[v].values, err_msg=v)
    np.testing.assert_array_equal(ds[PAD].values, PADS[:2])
    # a range of an integer field, and a second key
    rc = cli.main(["sweep", "--config", str(cfg), "--speeds", "100", "--positions", "0.5",
                   "--flat", "none", "--vary", "wheel.preload=100e3:120e3:20e3",
                   "--vary", "run.n_positions=16:32:16", "--out", str(tmp_path / "r.nc"),
                   "--workers", "1", "--quiet"])
    assert rc == 0
    assert "x 2 wheel.preload value(s) x 2 run.n_positions value(s) = 4 runs" in capsys.readouterr().out
    r2 = xr.load_dataset(tmp_path / "r.nc")
    np.testing.assert_array_equal(r2["wheel.preload"].values, [100e3, 120e3])
    np.testing.assert_array_equal(r2["run.n_positions"].values, [16, 32])
    assert r2["run.n_positions"].dtype.kind == "i"
    # one-line errors, exit status 2
    for bad, word in ((["--vary", "track.pad_stiffness=-1"], "track.pad_stiffness"),
                      (["--vary", "track.pad_stiffness"], "SECTION.FIELD=VALUES"),
                      (["--vary", "track.pad_stiffness=a,b"], "STEP"),
                      (["--vary", "track.nope=1"], "valid keys"),
                      (["--vary", "wheel.preload=1e5", "--vary", "wheel.preload=2e5"], "twice")):
        assert cli.main(["sweep", "--speeds", "100", "--quiet", *bad]) == 2
        err = capsys.readouterr().err.strip()
        assert word in err and len(err.splitlines()) == 1, err
