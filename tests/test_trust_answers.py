"""Answers a user expects, the input in the output, small things.

Numbers come from independent computations: a synthetic study whose highest force is a known
function of depth (its limit depth is solved by hand), the realisation's own harmonics (the
band levels and the RMS that the spectrum prescribes), direct summation of the cosines.
"""

import json
import math

import numpy as np
import pytest
import xarray as xr

from wheelrail import figures
from wheelrail.cli import main
from wheelrail.studies import limit_depths, study_checksum

KMH = 1 / 3.6
DEPTHS = np.round(np.arange(0.2, 2.01, 0.1), 10) * 1e-3
SPEEDS = np.array([20.0, 50.0, 100.0, 150.0, 200.0]) * KMH
SLOPE = {"rounded": 1.0, "new": 1.3}        # kN per mm of depth per 100 km/h


def _force(flat, d, v, power=1.0):
    """The highest contact force [N] of the synthetic study: 100 kN + a (d/mm)^p (v/100 km/h)."""
    return 100e3 + SLOPE[flat] * 100e3 * (d / 1e-3) ** power * (v / (100 * KMH))


def _study(power=1.0, flats=("rounded", "new"), vary=None):
    """A synthetic study over (flat, depth, speed, position[, vary]): position 0 holds the
    highest force, position 1 5 % less; a varied field scales the forces by value / 1e8."""
    dims = ("flat", "depth", "speed", "position")
    mx = np.array([[[[_force(f, d, v, power) * (1 - 0.05 * p) for p in range(2)]
                     for v in SPEEDS] for d in DEPTHS] for f in flats])
    coords = dict(flat=list(flats), depth=DEPTHS, speed=SPEEDS, position=[0.0, 0.5])
    if vary is not None:
        key, values = vary
        mx = mx[..., None] * (np.asarray(values) / 1e8)
        dims = dims + (key,)
        coords[key] = (key, np.asarray(values, dtype=float), dict(units="N/m"))
    ds = xr.Dataset(dict(max_force=(dims, mx), min_force=(dims, mx / 4),
                         loss_of_contact=(dims, np.zeros(mx.shape, bool))), coords=coords)
    ds.attrs["study_checksum"] = study_checksum(ds)
    return ds


# ------------------------------------------------------------------------------ item 13
def test_limit_depth_of_a_force_linear_in_depth_is_solved_exactly():
    """F = 100 kN + a d v: the limit depth is (L - 100 kN) / (a v), exact under linear
    interpolation; below the limit at 2 mm: "not reached"; above it at 0.2 mm: "exceeded"."""
    ds = _study()
    lim = limit_depths(ds, 250e3)
    for flat, a in SLOPE.items():
        for v in SPEEDS:
            want = (250e3 - 100e3) / (a * 100e3 * v / (100 * KMH)) * 1e-3
            got = lim.sel(flat=flat, speed=v)
            if want > DEPTHS[-1]:
                assert str(got["limit_status"].values) == "not reached"
                assert np.isnan(float(got["limit_depth"]))
            else:
                assert str(got["limit_status"].values) == "reached"
                assert float(got["limit_depth"]) == pytest.approx(want, rel=1e-12)
    # 120 kN is reached at 0.2 mm already at 200 km/h (100 + 1.3 * 0.2 * 2 * 100 = 152 kN)
    low = limit_depths(ds, 120e3)
    assert str(low["limit_status"].sel(flat="new", speed=SPEEDS[-1]).values) == "exceeded"
    assert np.isnan(float(low["limit_depth"].sel(flat="new", speed=SPEEDS[-1])))
    assert lim.attrs["depth_min"] == pytest.approx(0.2e-3)
    assert lim.attrs["depth_max"] == pytest.approx(2.0e-3)


def test_limit_depth_of_a_curved_force_is_within_the_interpolation_error():
    """F = 100 kN + a (d/mm)^2 v: the exact limit depth sqrt((L - 100 kN) / (a v)); linear
    interpolation between depths h = 0.1 mm apart errs by at most F'' h^2 / 8 / F'."""
    ds = _study(power=2.0)
    lim = limit_depths(ds, 250e3)
    h = 0.1e-3
    for flat, a in SLOPE.items():
        for v in SPEEDS[2:]:
            c = a * 100e3 * (v / (100 * KMH)) / 1e-6             # F = 100 kN + c d^2
            want = math.sqrt(150e3 / c)
            bound = (2 * c) * h ** 2 / 8 / (2 * c * (want - h))
            got = float(lim["limit_depth"].sel(flat=flat, speed=v))
            assert abs(got - want) <= bound
            assert got <= want + 1e-15           # the chord of a convex curve lies above it


def test_the_map_contour_passes_through_the_limit_depths(tmp_path):
    """The figure's contour line, at each speed of the grid, is at the printed depth."""
    import matplotlib.pyplot as plt

    ds = _study(power=2.0)
    result = figures.map_figure(study=ds, limit=250e3)
    f = result.findings
    for flat in ("rounded", "new"):
        segs = np.concatenate(result.data["limit_lines"][flat].allsegs[0])
        for v, d, state in zip(f["speeds_kmh"], f[flat]["limit_depth_mm"], f[flat]["status"]):
            on = segs[np.isclose(segs[:, 0], v)]
            if state == "reached":
                assert on[:, 1] == pytest.approx([d] * len(on), rel=1e-9)
            else:
                assert len(on) == 0
    plt.close(result.figure)
    # where the limit lies outside the depths, the speeds are marked at the edge it lies past
    result = figures.map_figure(study=_study(), limit=120e3)
    fig, f = result.figure, result.findings
    for ax, flat in zip(fig.axes[:2], ("rounded", "new")):
        marks = {ln.get_gid(): ln.get_xdata() for ln in ax.get_lines()}
        want = [v for v, st in zip(f["speeds_kmh"], f[flat]["status"]) if st == "exceeded"]
        assert list(marks["limit exceeded"]) == pytest.approx(want) and want
        assert any("reached at 0.2 mm already" in t.get_text() for t in ax.texts)
    plt.close(fig)


def test_figure_map_limit_prints_the_depth_per_speed_and_json(tmp_path, capsys):
    path = tmp_path / "map.nc"
    _study().to_netcdf(path)
    out = str(tmp_path / "m.png")
    assert main(["figure", "map", "--from", str(path), "--out", out, "--limit", "250"]) == 0
    text = capsys.readouterr().out
    rows = {line.split()[0]: line.split()[1:] for line in text.splitlines()
            if line.strip() and line.split()[0] in ("20", "50", "100", "150", "200")}
    assert rows["100"][:2] == ["1.500", f"{150 / 130:.3f}"]
    assert rows["200"][:2] == ["0.750", f"{150 / 260:.3f}"]
    assert rows["20"] == [">", "2", "(not", "reached)"] * 2
    assert "reaches 250 kN" in text and "0.2 .. 2 mm" in text
    assert main(["figure", "map", "--from", str(path), "--out", out, "--limit", "250",
                 "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    f = j["findings"]
    assert f["limit_kN"] == 250 and f["speeds_kmh"] == [20, 50, 100, 150, 200]
    assert f["rounded"]["limit_depth_mm"] == pytest.approx([None, None, 1.5, 1.0, 0.75])
    assert f["new"]["status"] == ["not reached", "not reached", "reached", "reached", "reached"]
    assert main(["figure", "map", "--from", str(path), "--out", out, "--limit", "120",
                 "--json"]) == 0
    f = json.loads(capsys.readouterr().out)["findings"]
    assert f["new"]["status"][-1] == "exceeded" and f["new"]["limit_depth_mm"][-1] is None


def test_a_varied_study_is_drawn_by_selecting_a_variant_or_overlaid(tmp_path, capsys):
    import matplotlib.pyplot as plt

    key = "track.pad_stiffness"
    full = _study(vary=(key, [1e8, 2e8]))
    full.to_netcdf(tmp_path / "map.nc")
    ds = full.isel(depth=[7])                                  # the 0.9 mm flats of Figure 6
    ds.attrs["study_checksum"] = study_checksum(ds)
    path = tmp_path / "vary.nc"
    ds.to_netcdf(path)
    out = str(tmp_path / "f.png")
    assert main(["figure", "fig6", "--from", str(path), "--out", out,
                 "--select", f"{key}=200e6"]) == 0
    capsys.readouterr()
    one = ds.sel({key: 2e8})
    result = figures.fig6(study=path, select={key: 2e8})
    fig = result.figure
    assert result.findings == figures.fig6_findings(one)
    assert result.findings["rounded"]["max_force_kN"] == pytest.approx(
        list(one["max_force"].sel(flat="rounded").isel(depth=0).max("position").values / 1e3))
    assert "track.pad_stiffness = 2e+08 N/m" in fig.axes[0].get_title()
    plt.close(fig)
    # overlaid: one labelled line per flat type and variant (and one of the minima each)
    result = figures.fig6(study=path)
    fig = result.figure
    lines = fig.axes[0].get_lines()
    labels = [ln.get_label() for ln in lines if not ln.get_label().startswith("_")]
    assert len(lines) == 2 * 2 * 2 and len(labels) == 4
    assert any("rounded flat" in s and "1e+08 N/m" in s for s in labels)
    assert set(result.findings) >= {f"{key} = 1e+08 N/m", f"{key} = 2e+08 N/m"}
    plt.close(fig)
    assert main(["figure", "fig6", "--from", str(path), "--out", out]) == 0
    capsys.readouterr()
    # the map and fig9 draw one variant and say how to choose it; bad choices name the values
    mpath = str(tmp_path / "map.nc")
    cases = [(["figure", "map", "--from", mpath, "--out", out], "--select track.pad_stiffness=VALUE"),
             (["figure", "fig6", "--from", str(path), "--out", out, "--select", f"{key}=3e8"],
              "its values: 1e+08, 2e+08"),
             (["figure", "fig6", "--from", str(path), "--out", out, "--select", "track.rail_mass=60"],
              "does not vary track.rail_mass"),
             (["figure", "fig6", "--from", str(path), "--out", out, "--select", f"{key}=1e8,2e8"],
              "not one finite number"),
             (["figure", "fig6", "--from", str(path), "--out", out, "--select", key],
              "give SECTION.FIELD=VALUE"),
             (["figure", "fig7", "--out", out, "--select", f"{key}=1e8"], "does not take --select")]
    for argv, words in cases:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert words in err and len(err.splitlines()) == 1, (argv, err)
    assert main(["figure", "map", "--from", mpath, "--out", out, "--select", f"{key}=1e8",
                 "--limit", "250", "--json"]) == 0
    f = json.loads(capsys.readouterr().out)["findings"]
    # forces scaled by 1e8 / 1e8 = 1: the limit depths of the unvaried study
    assert f["rounded"]["limit_depth_mm"] == pytest.approx([None, None, 1.5, 1.0, 0.75])


def test_track_load_findings_are_those_of_the_quantity():
    """The pad force peaks at another speed than the contact force: its findings follow it."""
    v = np.array([20, 30, 40, 50, 60, 70]) * KMH
    contact = np.array([100, 150, 200, 180, 170, 175]) * 1e3      # local max at 40 km/h
    pad = np.array([60, 70, 65, 90, 80, 85]) * 1e3                # local max at 30 and 50
    dims = ("flat", "depth", "speed", "position")
    shape = (1, 1, len(v), 1)
    ds = xr.Dataset(dict(max_force=(dims, contact.reshape(shape)),
                         min_force=(dims, (contact / 4).reshape(shape)),
                         loss_of_contact=(dims, np.zeros(shape, bool)),
                         max_pad_force=(dims, pad.reshape(shape)),
                         min_pad_force=(dims, (-pad / 10).reshape(shape))),
                    coords=dict(flat=["rounded"], depth=[0.9e-3], speed=v, position=[0.0]))
    f = figures.fig6_findings(ds, "pad_force")
    assert f["quantity"] == "pad_force"
    assert f["rounded"]["local_max_kmh"] == pytest.approx([30, 50])
    assert f["rounded"]["local_min_kmh"] == pytest.approx([40, 60])
    assert f["rounded"]["max_pad_force_kN"] == pytest.approx(pad / 1e3)
    assert f["rounded"]["min_pad_force_kN"] == pytest.approx(-pad / 1e4)
    assert "max_force_kN" not in f["rounded"]
    c = figures.fig6_findings(ds)
    assert c["rounded"]["local_max_kmh"] == pytest.approx([40])


# ------------------------------------------------------------------------------ item 15
def _roughness_model():
    import wheelrail as wr
    from wheelrail.model.irregularities import Irregularities, SineRoughness

    irr = Irregularities(rail_roughness=[SineRoughness(wavelength=0.08, amplitude=5e-6,
                                                       phase=0.3)],
                         wheel_roughness=[SineRoughness(wavelength=0.05, amplitude=2e-6)])
    return wr.Model().replace(kind="none", irregularities=irr, run_out=0.6)


@pytest.mark.parametrize("solver", ["fast", "direct"])
def test_the_result_holds_the_roughness_the_wheel_met(solver):
    """Rail and wheel sines: the parts are the sines themselves at x and s = x - x_impact
    (the wheel's wavelength rounded to C / n); the combined roughness is their sum within
    the table's linear interpolation error A k^2 dx^2 / 8."""
    import wheelrail as wr
    from wheelrail.model.irregularities import table_spacing

    m = _roughness_model()
    ds = (wr.simulate if solver == "fast" else wr.simulate_direct)(m)
    x = ds["x"].values
    rail = 5e-6 * np.sin(2 * np.pi * x / 0.08 + 0.3)
    C = 2 * np.pi * m.wheel.radius
    lam_w = C / round(C / 0.05)
    x_ref = m.run.impact_position * m.track.sleeper_spacing
    wheel = 2e-6 * np.sin(2 * np.pi * (x - x_ref) / lam_w)
    assert ds["rail_roughness"].values == pytest.approx(rail, abs=1e-18)
    assert ds["wheel_roughness"].values == pytest.approx(wheel, abs=1e-18)
    dx = table_spacing(m)
    bound = (5e-6 * (2 * np.pi / 0.08) ** 2 + 2e-6 * (2 * np.pi / lam_w) ** 2) * dx ** 2 / 8
    assert np.abs(ds["roughness"].values - (rail + wheel)).max() <= bound
    for name in ("roughness", "rail_roughness", "wheel_roughness"):
        assert ds[name].dims == ("time",)
        assert ds[name].attrs["units"] == "m" and "contact point" in ds[name].attrs["long_name"]


def test_a_result_without_roughness_has_no_roughness_variables():
    import wheelrail as wr

    ds = wr.simulate(wr.Model().replace(run_out=0.3))
    assert not {"roughness", "rail_roughness", "wheel_roughness"} & set(ds.data_vars)


def test_rail_roughness_of_500k_points_is_the_exact_sum():
    """ISO 3095 over 100 m (35 000 cosines): 500 000 points by FFT agree with the direct sum
    of the cosines (its time, against the direct sum's, is ``benchmarks/bench_roughness.py``)."""
    from wheelrail.model.irregularities import Irregularities, SpectrumRoughness, rail_roughness

    src = SpectrumRoughness(name="iso3095", seed=7)
    irr = Irregularities(rail_roughness=[src])
    X = np.linspace(-30.0, 170.0, 500_000)            # over more than one period of 100 m
    r = rail_roughness(irr, X)
    real = src.realisation()
    pick = np.random.default_rng(0).choice(X.size, 400, replace=False)
    direct = np.cos(2 * np.pi * np.outer(X[pick], real.wavenumber) + real.phase) @ real.amplitude
    assert np.abs(r[pick] - direct).max() <= 1e-9 * direct.std()


def test_the_realised_spectrum_is_the_target_and_its_rms_the_integral():
    """Sampled over one period, the DFT of the realisation holds in each one-third-octave
    band the band's mean square 10^(L/10) r0^2 (the spectrum's integral over the band), and
    the RMS is the root of their sum; the roughness is Gaussian-like (the excess kurtosis of
    a sum of 35 000 random-phase cosines is small)."""
    from wheelrail.model.irregularities import Irregularities, SpectrumRoughness, rail_roughness
    from wheelrail.model.irregularities.sources import R0, _HALF_BAND

    src = SpectrumRoughness(name="iso3095", seed=11, length=100.0)
    D, N = 100.0, 2 ** 20
    r = rail_roughness(Irregularities(rail_roughness=[src]), np.arange(N) * (D / N))
    c = np.fft.rfft(r) / N
    power = 2 * np.abs(c) ** 2                           # mean square of each line n / D
    n = np.arange(c.size)
    ks, levels = src.bands()
    for k, L in zip(ks, levels):
        lo, hi = 10 ** (k / 10 - _HALF_BAND) * D, 10 ** (k / 10 + _HALF_BAND) * D
        band = power[(n >= lo) & (n < hi)].sum()
        assert 10 * np.log10(band / R0 ** 2) == pytest.approx(L, abs=1e-6)
    assert power[(n < 10 ** (ks.min() / 10 - _HALF_BAND) * D)].sum() < 1e-20 * power.sum()
    target = R0 * math.sqrt(np.sum(10 ** (levels / 10)))
    assert r.std() == pytest.approx(target, rel=1e-6)
    z = (r - r.mean()) / r.std()
    assert abs(np.mean(z ** 4) - 3.0) < 0.3


# ------------------------------------------------------------------------------ item 17
def test_the_half_space_corner_pressure_of_a_new_flat_comes_with_its_caveat(capsys):
    argv = ["run", "--contact", "halfspace", "--set", "run.run_out=0.1"]
    assert main(argv + ["--flat", "new"]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if "peak pressure" in x and "MPa" in x)
    note = out.splitlines()[out.splitlines().index(line) + 1]
    assert "not converged" in note and "singular" in note
    assert main(argv + ["--flat", "new", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert "singular" in s["peak_pressure_note"]
    # a rounded flat's peak pressure converges in the element size: no caveat
    assert main(argv + ["--json"]) == 0
    assert "peak_pressure_note" not in json.loads(capsys.readouterr().out)


def _speed_depth_study(flats=("none", "new", "rounded")):
    d = np.round(np.arange(0.2, 2.01, 0.1), 10) * 1e-3
    v = np.arange(20, 201, 10) * KMH
    dims = ("flat", "depth", "speed", "position")
    mx = (150e3 + 1e8 * d[None, :, None, None] + 500 * v[None, None, :, None]
          + np.zeros((len(flats), 1, 1, 2)))
    mx[0] = mx[0, :1]                                   # a round wheel: no depth dependence
    mn = np.where(v[None, None, :, None] > 40, 0.0, 30e3) + 0 * mx
    return xr.Dataset(dict(max_force=(dims, mx), min_force=(dims, mn),
                           loss_of_contact=(dims, mn <= 0)),
                      coords=dict(flat=list(flats), depth=d, speed=v, position=[0.0, 0.5]))


def test_the_map_study_prints_a_compact_matrix_and_round_wheel_rows_show_no_depth():
    from wheelrail.studies import envelope_table, envelopes

    ds = _speed_depth_study()
    text = envelope_table(envelopes(ds))
    lines = text.splitlines()
    assert len(lines) < 60                              # 3 x 19 x 19 = 1083 rows before
    new = lines[lines.index("new flat") + 2:lines.index("new flat") + 21]
    assert new[0].split()[0] == "0.2" and new[-1].split()[0] == "2"
    # the cell at 1.0 mm, 100 km/h: 150 + 100 + 13.9 kN, contact kept; at 150 km/h lost
    row = new[8].split()
    assert row[0] == "1" and row[1 + 8] == f"{(150e3 + 1e5 + 500 * 100 * KMH) / 1e3:.0f}"
    assert row[1 + 13].endswith("*") and not row[1 + 2].endswith("*")
    wheel = lines[lines.index("round wheel (no depth)") + 2]
    assert wheel.split()[0] == "-" and lines[lines.index("round wheel (no depth)") + 3] == ""
    # a small study keeps its table; the round wheel's rows, one per speed, show no depth
    small = envelope_table(envelopes(ds.isel(depth=[0, 1], speed=[0, 1, 2])))
    rows = [r.split() for r in small.splitlines() if r.startswith("none")]
    assert len(rows) == 3 and all(r[1:3] == ["-", "-"] for r in rows)
    assert "first loss of contact, round wheel: never" in small
    assert "none flat" not in small


def test_early_time_left_is_not_guessed(monkeypatch):
    import io

    from wheelrail.studies import ProgressBar, progress as progress_mod

    class Clock:
        now = 100.0

        def monotonic(self):
            return self.now

    clock = Clock()
    monkeypatch.setattr(progress_mod, "time", clock)
    bar = ProgressBar(1000, stream=io.StringIO())
    clock.now += 0.5
    bar.done = 2                                        # 2 runs in 0.5 s: 4 runs/s
    assert "left estimating" in bar.text()
    clock.now += 10.0
    bar.done = 20                                       # 2 % of the runs: still estimating
    assert "left estimating" in bar.text()
    bar.done = 42                                       # 4.2 %, 10.5 s: 4 runs/s
    assert "left 04:00" in bar.text()                   # 958 runs at 4 runs/s = 239.5 s


def test_ctrl_c_says_how_many_runs_are_saved_and_that_rerunning_resumes(tmp_path, monkeypatch,
                                                                        capsys):
    """The 17th run (serial: one a call) is interrupted: the 16 finished ones are in the
    sidecar, and the same command again resumes from them."""
    from wheelrail.studies import backends

    real = backends._run_batch
    calls = {"n": 0}

    def interrupted(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] == 17:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(backends, "_run_batch", interrupted)
    out = tmp_path / "s.nc"
    argv = ["sweep", "--speeds", "50,100,150", "--positions", "8", "--workers", "1",
            "--set", "run.run_out=0.3", "--out", str(out)]
    assert main(argv) == 130
    err = capsys.readouterr().err.strip().splitlines()[-1]
    saved = int(err.split(": ", 2)[2].split(" of ")[0])
    assert saved == 16 and "of 24 runs are saved" in err
    assert "run the same study again" in err and "resume" in err
    monkeypatch.setattr(backends, "_run_batch", real)
    assert main(argv) == 0
    assert "resuming, 16 of 24 runs already done" in capsys.readouterr().err


def test_the_first_run_says_it_compiles(tmp_path):
    """A fresh numba cache: the run says that it compiles, on stderr; the next one loads."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    argv = [sys.executable, "-m", "wheelrail", "run", "--flat", "none",
            "--set", "run.run_out=0.1"]
    first = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    assert "compiling the numba kernel run_fast" in first.stderr
    assert "compiling" not in first.stdout
    again = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0 and "compiling" not in again.stderr, again.stderr


def test_a_first_make_does_not_claim_a_broken_venv(tmp_path):
    """No .venv yet: the set-up makes one without saying that one is broken."""
    import shutil

    pytest.importorskip("test_makefile")
    from test_makefile import BASE_PYTHON, ROOT, _script, make

    if shutil.which("make") is None:
        pytest.skip("make is not installed")
    for name in ("Makefile", "pyproject.toml"):
        shutil.copy(ROOT / name, tmp_path / name)
    (tmp_path / "requirements").mkdir()
    shutil.copy(ROOT / "requirements" / "lock.txt", tmp_path / "requirements" / "lock.txt")
    base = _script(tmp_path / "bin" / "base-python", BASE_PYTHON)
    r = make(tmp_path, "setup", f"PYTHON={base}")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "no working Python" not in r.stdout + r.stderr
    assert (tmp_path / ".venv" / ".installed").exists()


def test_dt_help_gives_the_default_of_the_model(capsys):
    from wheelrail.model.parameters import Run

    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    import re

    m = re.search(r"--dt S time step \[s\] \(default ([0-9.e+-]+);", text)
    assert m and float(m.group(1)) == Run().time_step, text


def test_the_result_carries_its_speed_in_kmh():
    import wheelrail as wr

    ds = wr.simulate(wr.Model().replace(speed=150 * KMH, run_out=0.2))
    assert ds.attrs["speed_kmh"] == 150.0
    assert ds.attrs["speed_kmh"] == pytest.approx(ds.attrs["run_speed"] * 3.6, rel=1e-12)


def test_readme_times_are_those_of_the_speed_table():
    """The intro's time of one run is the speed table's (not 30-45 ms)."""
    from pathlib import Path

    text = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    assert "30-45 ms" not in text
    assert "1.5 minutes" not in text


def test_a_compilation_is_announced_only_when_numba_cache_lacks_it(tmp_path, monkeypatch):
    """A small cached kernel in a fresh folder: the cache lacks it (announced), then holds it;
    a second dispatcher of the same source loads it (not announced)."""
    import importlib.util
    import sys

    from wheelrail.core.jit import ensure_compiled, in_disk_cache

    src = tmp_path / "tiny_kernel.py"
    src.write_text("from numba import njit\n\n@njit(cache=True)\ndef twice(x):\n"
                   "    return 2.0 * x\n")

    def load(name):
        spec = importlib.util.spec_from_file_location(name, src)
        mod = importlib.util.module_from_spec(spec)
        monkeypatch.setitem(sys.modules, name, mod)
        spec.loader.exec_module(mod)
        return mod.twice

    said = []
    first = load("tiny_kernel")
    assert in_disk_cache(first) is False
    assert ensure_compiled(first, (1.0,), said.append) > 0 and said == ["twice"]
    assert first(2.0) == 4.0 and in_disk_cache(first) is True
    second = load("tiny_kernel_again")
    assert in_disk_cache(second) is True
    ensure_compiled(second, (1.0,), said.append)
    assert said == ["twice"]
