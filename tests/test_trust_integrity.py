"""Trust in stored and compiled results, files and messages.

* stored studies whose numbers or attributes were altered are refused by the figures as by
  loading (their checksums cover the numbers, the coordinates and the attributes);
* one study at a time writes to an output file (a lock file with the process id);
* ``run --out``/``--plot`` do not replace an existing file without ``--overwrite``;
* relative roughness paths are resolved where they are given (the config's folder, the
  working folder of the command), and a result stores the absolute path;
* numba's cached kernels are refreshed in every folder numba may use (``NUMBA_CACHE_DIR``
  too), and a truncated cache file is recompiled, not unpickled;
* the messages of failures name the parameter that causes them.

Every altered file is made by hand here; the studies are 2 x 2 runs of the coarse model of
tests/conftest.py.
"""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr

from wheelrail import cli, studies
from wheelrail.errors import ParameterError, WheelrailWarning
from wheelrail.studies import store
from conftest import coarse_model

pytestmark = pytest.mark.usefixtures("isolated_greens_cache")

KMH = 1 / 3.6
MAP = dict(speeds=[60 * KMH, 140 * KMH], depths=[0.5e-3, 0.9e-3], positions=1,
           flats="rounded", workers=1, progress=False)


@pytest.fixture(scope="module")
def study_file(tmp_path_factory):
    """A finished 2 speeds x 2 depths study, written by sweep (its bytes, to copy)."""
    out = tmp_path_factory.mktemp("study") / "map.nc"
    studies.sweep(coarse_model(), out=out, **MAP)
    return out.read_bytes()


def _copy(study_file, tmp_path, name="s.nc"):
    p = tmp_path / name
    p.write_bytes(study_file)
    return p


def _cli_error(capsys, argv):
    """The one-line error of a command that must end with status 2."""
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


def _altered(path, change):
    """Rewrite the study in ``path`` with ``change(ds)`` applied, its checksums kept."""
    ds = xr.load_dataset(path)
    change(ds)
    ds.to_netcdf(path)


# ------------------------------------------------------------------ 3. altered stored numbers
@pytest.mark.parametrize("figure", ["fig6", "map"])
def test_figure_refuses_a_study_whose_numbers_were_altered(study_file, tmp_path, capsys,
                                                            figure):
    src = _copy(study_file, tmp_path)
    png = tmp_path / "f.png"
    assert cli.main(["figure", figure, "--from", str(src), "--out", str(png)]) == 0  # intact
    png.unlink()

    def scale(ds):
        ds["max_force"].values[0, 0, 0, 0] *= 1.5          # still plausible, but not computed
    _altered(src, scale)
    err = _cli_error(capsys, ["figure", figure, "--from", str(src), "--out", str(png)])
    assert "numbers do not match their checksum" in err and "not drawn" in err, err
    assert not png.exists()


# ------------------------------------------------------------------ 10. attributes covered
def test_attributes_are_covered_by_the_checksum(study_file, tmp_path, capsys, monkeypatch):
    """An edited static_force is refused by the figures and recomputed by the study."""
    src = _copy(study_file, tmp_path)
    ds = xr.load_dataset(src)
    assert ds.attrs["attrs_checksum"] == studies.attrs_checksum(ds)   # NetCDF keeps it
    assert studies.check_study(ds) is None

    def edit(ds):
        ds.attrs["static_force"] = 2 * ds.attrs["static_force"]
    _altered(src, edit)
    err = _cli_error(capsys, ["figure", "fig6", "--from", str(src), "--out",
                              str(tmp_path / "f.png")])
    assert "attributes" in err and "do not match their checksum" in err, err
    key = xr.load_dataset(src).attrs["study_key"]
    got = store._load_finished(src, key)
    assert got.status == "damaged" and "attributes" in got.why
    with pytest.warns(WheelrailWarning, match="attributes"):
        ds = studies.sweep(coarse_model(), out=src, **MAP)
    assert ds.attrs["static_force"] == coarse_model().wheel.preload
    assert studies.check_study(xr.load_dataset(src)) is None


def test_old_study_without_attribute_checksum_is_refused_clearly(study_file, tmp_path, capsys):
    src = _copy(study_file, tmp_path)
    _altered(src, lambda ds: ds.attrs.pop("attrs_checksum"))
    err = _cli_error(capsys, ["figure", "map", "--from", str(src), "--out",
                              str(tmp_path / "m.png")])
    assert "no checksum of its attributes" in err and "older wheelrail" in err, err


# ------------------------------------------------------------------ 10. one study per file
def test_a_second_study_on_the_same_out_is_refused(tmp_path):
    out = tmp_path / "s.nc"
    lock = store.lock_path(out)
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        lock.write_text(f"{sleeper.pid}\n")              # a study of a running process
        with pytest.raises(ParameterError, match=r"another study \(process \d+\) is writing"):
            studies.sweep(coarse_model(), out=out, **MAP)
        assert not out.exists() and lock.read_text() == f"{sleeper.pid}\n"
    finally:
        sleeper.kill()
        sleeper.wait()
    # its process has ended: the lock is stale, taken over and removed at the end
    ds = studies.sweep(coarse_model(), out=out, **MAP)
    assert out.exists() and not lock.exists()
    assert ds["max_force"].shape == (1, 2, 2, 1)


def test_the_lock_is_released_when_a_study_fails(tmp_path, monkeypatch):
    out = tmp_path / "s.nc"
    from wheelrail.studies import backends

    held = []

    def boom(*a, **k):
        held.append(store.lock_path(out).read_text())      # while the study runs
        raise RuntimeError("a run failed")
    monkeypatch.setattr(backends, "_run_batch", boom)
    with pytest.raises(RuntimeError, match="a run failed"):
        studies.sweep(coarse_model(), out=out, **MAP)
    assert held == [f"{os.getpid()}\n"]
    assert not store.lock_path(out).exists()


def test_cli_second_study_is_one_line(tmp_path, capsys):
    out = tmp_path / "s.nc"
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        store.lock_path(out).write_text(f"{sleeper.pid}\n")
        err = _cli_error(capsys, ["sweep", "--speeds", "50", "--positions", "1", "--workers",
                                  "1", "--quiet", "--out", str(out)])
    finally:
        sleeper.kill()
        sleeper.wait()
    assert "another study" in err and str(sleeper.pid) in err, err


# ------------------------------------------------------------------ 10. run does not overwrite
CHEAP_RUN = ["--flat", "none", "--run-in", "0.3", "--distance", "0.5"]


@pytest.mark.parametrize("option, name", [("--out", "r.nc"), ("--plot", "r.png"),
                                          ("--spectrum", "r.pdf")])
def test_run_refuses_an_existing_output_without_overwrite(tmp_path, capsys, option, name):
    target = tmp_path / name
    target.write_bytes(b"a finished study, or a figure the user keeps")
    err = _cli_error(capsys, ["run", *CHEAP_RUN, option, str(target)])
    assert f"{option} {target}: the file exists; give --overwrite" in err, err
    assert target.read_bytes() == b"a finished study, or a figure the user keeps"
    assert cli.main(["run", *CHEAP_RUN, option, str(target), "--overwrite"]) == 0
    assert target.read_bytes() != b"a finished study, or a figure the user keeps"


def test_run_overwrite_without_an_output_is_refused(capsys):
    err = _cli_error(capsys, ["run", *CHEAP_RUN, "--overwrite"])
    assert "--overwrite" in err and "none is given" in err, err


# ------------------------------------------------------------------ 10. relative file paths
def _profile(path):
    path.write_text("-50,0\n50,1e-6\n")
    return path


def test_config_written_with_a_relative_path_reads_the_same_file(tmp_path, monkeypatch, capsys):
    """``wheelrail config`` in folder A with ``--rail-roughness rough.csv``: the config names
    A/rough.csv, read from another folder and from the config's own."""
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    _profile(a / "rough.csv")
    monkeypatch.chdir(a)
    (a / "cfg").mkdir()
    assert cli.main(["config", "cfg/c.toml", "--flat", "none",
                     "--rail-roughness", "rough.csv"]) == 0
    monkeypatch.chdir(b)
    from wheelrail import Model

    m = Model.from_toml(a / "cfg" / "c.toml")
    assert m.irregularities.rail_roughness[0].path == str(a / "rough.csv")
    capsys.readouterr()
    assert cli.main(["run", "--config", str(a / "cfg" / "c.toml"), "--run-in", "0.3",
                     "--distance", "0.5", "--json"]) == 0


def test_from_dataset_in_another_folder_reads_the_same_file(tmp_path, monkeypatch):
    from wheelrail import Model
    from wheelrail.model.irregularities import FileRoughness, Irregularities

    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    _profile(a / "rough.csv")
    _profile(b / "rough.csv").write_text("-50,0\n50,3e-6\n")     # another file, same name
    monkeypatch.chdir(a)
    m = Model().replace(irregularities=Irregularities(rail_roughness=(FileRoughness("rough.csv"),)))
    attrs = m.attrs()
    monkeypatch.chdir(b)
    back = Model.from_dataset(attrs)
    assert back.irregularities.rail_roughness[0].path == str(a / "rough.csv")
    assert back.irregularities.rail_roughness[0].values[-1] == 1e-6


# ------------------------------------------------------------------ 6. every cache location
def _fake_core(tmp_path):
    core = tmp_path / "core"
    core.mkdir()
    (core / "stepping.py").write_text("x = 1\n")
    (core / "hertz.py").write_text("y = 1\n")
    return core


def _cache_files(folder):
    import pickle

    folder.mkdir(parents=True, exist_ok=True)
    (folder / "stepping.run_fast-1.py311.nbi").write_bytes(pickle.dumps(1) + pickle.dumps("ix"))
    (folder / "stepping.run_fast-1.py311.1.nbc").write_bytes(pickle.dumps(b"compiled" * 50))


def test_cache_in_numba_cache_dir_is_refreshed_after_an_edit(tmp_path, monkeypatch):
    """With NUMBA_CACHE_DIR set numba caches in $NUMBA_CACHE_DIR/<folder>_<sha1 of the
    folder's path>: an edited kernel source (a contact model the stepping inlines) removes
    the compilations there as in the package's own cache."""
    import hashlib

    from wheelrail import kernel_cache

    core = _fake_core(tmp_path)
    root = tmp_path / "numba-cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(root))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    user = root / f"core_{hashlib.sha1(str(core).encode()).hexdigest()}"  # numba's own rule
    user_wide = tmp_path / "xdg" / "numba" / user.name
    assert kernel_cache.cache_dirs(core) == [user, core / "__pycache__", user_wide]
    user_wide.mkdir(parents=True)                   # a user-wide cache of earlier runs
    assert kernel_cache.refresh(core) is False                 # nothing cached yet: stamps
    for folder in (user, core / "__pycache__", user_wide):
        _cache_files(folder)
    assert kernel_cache.refresh(core) is False                 # the same sources: all kept
    assert len(list(user.glob("*.nb*"))) == 2 and len(list(user_wide.glob("*.nb*"))) == 2
    (core / "hertz.py").write_text("y = 2\n")                  # a model edited, stepping not
    assert kernel_cache.refresh(core) is True
    for folder in (user, core / "__pycache__", user_wide):
        assert not list(folder.glob("*.nb*")), folder


def test_a_truncated_cache_file_is_removed(tmp_path):
    from wheelrail import kernel_cache

    core = _fake_core(tmp_path)
    cache = core / "__pycache__"
    kernel_cache.refresh(core)
    _cache_files(cache)
    assert kernel_cache.refresh(core) is False
    nbc = cache / "stepping.run_fast-1.py311.1.nbc"
    nbc.write_bytes(nbc.read_bytes()[:200])                    # cut short
    assert kernel_cache.damaged(nbc) and not kernel_cache.damaged(
        cache / "stepping.run_fast-1.py311.nbi")
    assert kernel_cache.refresh(core) is True
    assert [p.name for p in cache.glob("*.nb*")] == ["stepping.run_fast-1.py311.nbi"]


def test_run_with_a_truncated_numba_cache_file_recompiles(tmp_path):
    """The package's compiled kernels copied to a NUMBA_CACHE_DIR (numba's cache is keyed by
    the source's content, not its place), one cut in half: ``wheelrail run`` recompiles
    that kernel instead of failing with an UnpicklingError."""
    import shutil

    import wheelrail
    from wheelrail import kernel_cache

    core = os.path.join(os.path.dirname(os.path.abspath(wheelrail.__file__)), "core")
    root = tmp_path / "numba-cache"
    folder = root / kernel_cache._subpath(core)
    folder.mkdir(parents=True)
    for p in (kernel_cache.cache_dirs(core)[-2]).glob("*.nb*"):   # the package's own cache
        shutil.copy(p, folder / p.name)
    victims = sorted(folder.glob("roughness.sample_roughness-*.nbc"))
    if not victims:
        pytest.skip("the package's kernels are not compiled into its cache yet")
    victims[0].write_bytes(victims[0].read_bytes()[: victims[0].stat().st_size // 2])
    env = dict(os.environ, NUMBA_CACHE_DIR=str(root))
    r = subprocess.run([sys.executable, "-m", "wheelrail", "run", "--json", *CHEAP_RUN,
                        "--rail-roughness", "spectrum:iso3095"], capture_output=True,
                       text=True, timeout=600, env=env)
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-2000:]
    assert not kernel_cache.damaged(victims[0])                # compiled and written anew


# ------------------------------------------------------------------ 5. tracebacks left
def test_track_loads_on_a_rail_without_pads_is_one_line():
    """Pads of 1e-300 N/m leave the rail unsupported: the static loads (and a static start)
    have no equilibrium, said in one line naming the pads (it was a LinAlgError)."""
    from wheelrail import simulate

    m = coarse_model().replace(pad_stiffness=1e-300, start="static", n_positions=24)
    with pytest.raises(ParameterError, match=r"no static equilibrium.*Track.pad_stiffness = "
                                             r"1e-300 N/m") as info:
        simulate(m, track_loads=True, cache=False)
    assert info.value.field == "Track.pad_stiffness"


def test_unguarded_script_runs_serially_with_one_warning(tmp_path):
    """A script that calls sweep with 2 workers outside ``if __name__ == "__main__":``
    finishes (serially) and says what to do in one warning (it was 160 lines of
    tracebacks and a StudyError); the same call under the guard uses the workers."""
    body = textwrap.dedent("""\
        import sys
        sys.path.insert(0, {tests!r})
        import warnings
        import wheelrail as wr
        from conftest import coarse_model
        {call}
        """)
    call = ("ds = wr.sweep(coarse_model(), speeds=[15.0, 30.0], positions=1, flats='rounded', "
            "workers=2, progress=False)\nprint('backend', ds.attrs['backend'])")
    tests = os.path.dirname(os.path.abspath(__file__))
    script = tmp_path / "study.py"
    script.write_text(body.format(tests=tests, call=call))
    env = dict(os.environ, WHEELRAIL_CACHE=str(tmp_path / "cache"))
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       timeout=600, env=env, cwd=tmp_path)
    assert r.returncode == 0 and "Traceback" not in r.stderr, r.stderr[-3000:]
    assert "backend serial" in r.stdout
    warned = [line for line in r.stderr.splitlines() if "WheelrailWarning" in line]
    assert len(warned) == 1 and "if __name__ ==" in warned[0] and "2 workers" in warned[0]
    guarded = call.replace("ds = ", "    ds = ").replace("\nprint", "\n    print")
    script.write_text(body.format(tests=tests, call=f"if __name__ == '__main__':\n{guarded}"))
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       timeout=600, env=env, cwd=tmp_path)
    assert r.returncode == 0 and "backend processes" in r.stdout, r.stderr[-3000:]
    assert "WheelrailWarning" not in r.stderr


# ------------------------------------------------------------------ 12. messages that mislead
@pytest.mark.parametrize("fields, named, static", [
    (dict(pad_damping=0.0, ballast_damping=0.0),
     ["Track.pad_damping = 0 N s/m (no damping", "Track.ballast_damping = 0 N s/m",
      "give the track some damping"], True),
    # a value outside its plausibility band is named as the likely unit slip, and a static
    # start (which would run the same implausible track) is not offered
    (dict(mass_per_length=1e4), ["Track.mass_per_length = 10000 kg/m is far above the usual "
                                 "15-150 kg/m", "check its unit"], False),
])
def test_steady_start_failure_names_the_parameter(fields, named, static):
    from wheelrail import simulate
    from wheelrail.errors import NumericalInstabilityError

    with pytest.raises(NumericalInstabilityError, match="did not settle") as info:
        simulate(coarse_model().replace(**fields), cache=False)
    for words in named:
        assert words in str(info.value), str(info.value)
    assert ("--start static" in str(info.value)) == static


def test_likely_causes_of_stiff_pads():
    from wheelrail import Model
    from wheelrail.solvers.steady import likely_causes

    assert likely_causes(Model()) == ""
    text = likely_causes(Model().replace(pad_stiffness=1e12))
    assert "Track.pad_stiffness = 1e+12 N/m (8.33e+03 x the default 1.2e+08)" in text, text


def test_preload_without_roughness_blames_the_preload():
    """A 10^4 kN preload on a round wheel without roughness: the patch under the preload
    alone is longer than the window; the message says so (it blamed the roughness)."""
    import math

    from wheelrail import simulate
    from wheelrail.contact.rules import hertz_approach

    m = coarse_model().replace(preload=1e7)
    with pytest.raises(ParameterError) as info:
        simulate(m, cache=False)
    msg = str(info.value)
    R_red = m.wheel.radius / 2
    a_p = math.sqrt(2 * R_red * hertz_approach(m.contact, m.wheel.radius, 1e7))
    assert "roughness or irregularities rise" not in msg, msg
    assert "meets no roughness" in msg and "Wheel.preload = 1e+07 N (10000 kN)" in msg, msg
    assert f"is {2 * a_p * 1e3:.3g} mm long" in msg


def test_map_limit_beyond_the_largest_force_speaks_kn(study_file, tmp_path, capsys):
    src = _copy(study_file, tmp_path)
    err = _cli_error(capsys, ["figure", "map", "--from", str(src), "--limit", "1e308",
                              "--out", str(tmp_path / "m.png")])
    assert err.endswith("--limit 1e308: outside the valid range (0, 1.798e+305] kN"), err


def test_extra_flat_angle_is_blamed_not_the_radius():
    from wheelrail import Model
    from wheelrail.model.irregularities import ExtraFlat, Irregularities

    with pytest.raises(ParameterError) as info:
        Model().replace(irregularities=Irregularities(extra_flats=(ExtraFlat(angle=-1.0),)))
    msg = str(info.value)
    assert info.value.field == "Irregularities.extra_flats[0].angle", msg
    assert "Wheel.radius" not in msg
    # the range given is the one that works: its ends are accepted, beyond is refused
    th_max = 2 * np.pi - (2.0 + 0.5) / 0.45
    assert f"valid range (0, {th_max:.4g}]" in msg
    Model().replace(irregularities=Irregularities(extra_flats=(ExtraFlat(angle=th_max - 1e-9),)))
    Model().replace(irregularities=Irregularities(extra_flats=(ExtraFlat(angle=-2 * np.pi + th_max - 1e-9),)))


def test_scheduler_at_a_web_server_stops_after_the_timeout(monkeypatch):
    """A local web server (127.0.0.1) accepts the connection and waits for a request line:
    the study stops after the scheduler time-out (1 s here), in one line."""
    import http.server
    import threading
    import time

    from wheelrail.errors import StudyError
    from wheelrail.studies import backends

    sweep_mod = __import__("importlib").import_module("wheelrail.studies.sweep")
    monkeypatch.setattr(backends, "SCHEDULER_TIMEOUT", 1.0)
    monkeypatch.setattr(sweep_mod, "moving_greens", lambda *a, **k: pytest.fail("worked"))
    class Handler(http.server.SimpleHTTPRequestHandler):
        timeout = 8.0                      # the server drops a silent client after 8 s

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        address = f"tcp://127.0.0.1:{server.server_address[1]}"
        t0 = time.perf_counter()
        with pytest.raises(StudyError) as info:
            studies.sweep(coarse_model(), speeds=[15.0], positions=1, progress=False,
                          scheduler=address)
        assert time.perf_counter() - t0 < 4.0
    finally:
        server.shutdown()
        server.server_close()
    msg = str(info.value)
    assert f"cannot connect to the Dask scheduler at {address}" in msg and "\n" not in msg
    assert "did not answer as a Dask scheduler" in msg and "waited at most 1 s" in msg


def test_simulate_with_limits_not_a_limits_names_the_argument():
    from wheelrail import simulate

    with pytest.raises(ParameterError, match="limits = 'big' must be a wheelrail.plan.resources.Limits"):
        simulate(coarse_model(), limits="big")


def test_from_dataset_with_a_broken_irregularities_attribute_names_it():
    from wheelrail import Model
    from wheelrail.errors import ConfigError

    attrs = Model().attrs()
    attrs["irregularities_rail_joints"] = '[{"position": 1.0'         # cut short
    with pytest.raises(ConfigError, match="the attribute irregularities_rail_joints is not "
                                          "the JSON text"):
        Model.from_dataset(attrs)
