"""Outputs a user can trust later: the version that made them, lossless compressed NetCDF,
and run times that do not include numba's compilation."""

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr

import wheelrail
from wheelrail import studies
from wheelrail._version import __version__
from conftest import coarse_model

pytestmark = pytest.mark.usefixtures("isolated_greens_cache")


@pytest.fixture(scope="module")
def result():
    return wheelrail.simulate(coarse_model().replace(kind="new"), spring_forces=True)


def test_a_result_names_the_version_that_made_it(result):
    assert result.attrs["wheelrail_version"] == __version__ == wheelrail.__version__


def test_result_netcdf_is_compressed_and_reads_back_equal(result, tmp_path):
    path, plain = tmp_path / "r.nc", tmp_path / "plain.nc"
    result.wheelrail.to_netcdf(path)
    back = xr.load_dataset(path)
    xr.testing.assert_equal(back, result)                # the values, bit for bit
    for name in ("contact_force", "spring_force", "x", "time"):
        assert back[name].encoding["zlib"] is True, name
    assert back.attrs["wheelrail_version"] == __version__
    for k, v in result.attrs.items():                 # numbers and text come back as written
        if isinstance(v, (int, float, str)):
            assert back.attrs[k] == v, k
    result.to_netcdf(plain, engine="netcdf4")
    # the spring forces are mostly zeros (springs out of contact) and compress well
    assert path.stat().st_size < 0.5 * plain.stat().st_size


def test_study_netcdf_names_the_version_is_compressed_and_reads_back_equal(tmp_path):
    out = tmp_path / "study.nc"
    ds = studies.sweep(coarse_model(), speeds=[100 / 3.6], positions=2, flats=("new", "rounded"),
                       workers=1, progress=False, out=out)
    assert ds.attrs["wheelrail_version"] == __version__
    back = xr.load_dataset(out)
    assert back.attrs["wheelrail_version"] == __version__
    for name in ("max_force", "min_force", "loss_of_contact", "x_max_force", "speed", "length"):
        assert back[name].encoding["zlib"] is True, name
        np.testing.assert_array_equal(back[name].values, ds[name].values, err_msg=name)
    assert list(back["flat"].values) == ["new", "rounded"]
    # run again with the same arguments: the finished study is read back, the same numbers
    again = studies.sweep(coarse_model(), speeds=[100 / 3.6], positions=2,
                          flats=("new", "rounded"), workers=1, progress=False, out=out)
    xr.testing.assert_equal(again[list(ds.data_vars)], ds[list(ds.data_vars)])


_FIRST_AND_LATER = textwrap.dedent("""
    import json, sys
    sys.path.insert(0, sys.argv[1])
    import wheelrail
    from conftest import coarse_model
    m = coarse_model().replace(kind="new", run_out=0.4)
    out = {}
    # the direct solver from static equilibrium: its steady start rolls 0.4 s of round wheel
    # first, longer than numba's compilation, which would hide the split this test checks
    for name, solve, mm in (("fast", wheelrail.simulate, m),
                            ("direct", wheelrail.simulate_direct, m.replace(start="static"))):
        runs = [solve(mm).attrs for _ in range(3)]
        # with the steady start the kernel first compiles while the steady state is computed
        out[name] = [(a["wall_time_s"], a.get("compile_time_s") or a.get("steady_time_s"))
                     for a in runs]
    print(json.dumps(out))
""")


def test_first_run_wall_time_excludes_numba_compilation(tmp_path):
    """In a fresh process with an empty numba cache the kernels compile on the first run
    (seconds); ``wall_time_s`` of that run is still the time stepping alone, within a factor
    of the later runs', and the compilation is reported as ``compile_time_s`` (or, with the
    steady start, inside ``steady_time_s``, the steady state's computation, which runs the
    kernel first)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    r = subprocess.run([sys.executable, "-c", _FIRST_AND_LATER,
                        os.path.dirname(os.path.abspath(__file__))],
                       capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    for name, runs in out.items():
        (first, compile_time), *later = runs
        best_later = min(w for w, _ in later)
        # numba compiles for longer than a whole coarse run takes: the split is visible
        assert compile_time is not None and compile_time > 5 * best_later, (name, runs)
        assert all(not c for _, c in later), (name, runs)          # none again
        # the first run's wall time holds no compilation (seconds): well below it,
        # and near the later runs' (the steady start's runs take 2 ms, so the allowance is
        # the scheduling noise of a 2-core machine running the rest of the suite beside it)
        assert first < 0.5 * compile_time, (name, runs)
        assert first < 3 * best_later + 0.05, (name, runs)
