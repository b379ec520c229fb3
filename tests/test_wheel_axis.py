"""The wheel axis of a one-wheel result: the scalar coordinates ``wheel`` and ``wheel_offset``.

A one-wheel result is the squeezed form of the layout over (time, wheel) of a result with
several wheels (:mod:`wheelrail.results.dataset`); these tests pin the coordinates on the
fast, the steady-state-filled and the direct result, the expanded layout, that the values do
not change, that NetCDF keeps the coordinates, the summary's and ``--json``'s ``wheels``, and
the steady state's arrays over (phase, wheel).
"""

import dataclasses
import json

import numpy as np
import pytest
import xarray as xr

from conftest import coarse_model
from wheelrail import simulate, simulate_direct
from wheelrail.cli import main
from wheelrail.results.dataset import PER_WHEEL_VARIABLES, summary, wheel_summaries
from wheelrail.solvers.fast import prepare_greens, prepare_steady
from wheelrail.solvers.steady import STEADY_SCHEMA, read_steady, write_steady


@pytest.fixture(scope="module")
def fast_static():
    return simulate(coarse_model().replace(start="static"))


@pytest.fixture(scope="module")
def fast_steady():
    ds = simulate(coarse_model().replace(start="steady"))
    assert ds.attrs["start"] == "steady"                 # filled from the steady state
    return ds


@pytest.fixture(scope="module")
def direct():
    return simulate_direct(coarse_model().replace(start="static", run_in=0.3))


@pytest.mark.parametrize("name", ["fast_static", "fast_steady", "direct"])
def test_one_wheel_carries_its_wheel_coordinates(name, request):
    ds = request.getfixturevalue(name)
    assert ds["wheel"].dims == () and int(ds["wheel"]) == 1
    assert ds["wheel"].dtype.kind == "i"
    assert ds["wheel_offset"].dims == () and float(ds["wheel_offset"]) == 0.0
    assert ds["wheel_offset"].attrs["units"] == "m"
    assert "wheel" not in ds.dims                        # squeezed: over time only
    assert ds.contact_force.dims == ("time",)


@pytest.mark.parametrize("name", ["fast_static", "fast_steady", "direct"])
def test_expanded_layout_is_time_by_wheel_with_the_same_values(name, request):
    ds = request.getfixturevalue(name)
    e = ds.expand_dims("wheel", axis=-1)
    for var in PER_WHEEL_VARIABLES:
        if var in ds:
            assert e[var].dims == ("time", "wheel"), var
            np.testing.assert_array_equal(e[var].values[:, 0], ds[var].values)
    assert e.sizes["wheel"] == 1 and list(e["wheel"].values) == [1]
    back = e.sel(wheel=1)                                # the first wheel, squeezed again
    xr.testing.assert_identical(back.contact_force, ds.contact_force)


def test_netcdf_keeps_the_wheel_coordinates(fast_steady, tmp_path):
    path = tmp_path / "one.nc"
    fast_steady.wheelrail.to_netcdf(path)
    with xr.open_dataset(path) as back:
        back.load()
    assert "wheel" in back.coords and "wheel_offset" in back.coords
    assert int(back["wheel"]) == 1 and float(back["wheel_offset"]) == 0.0
    assert back["wheel"].attrs == fast_steady["wheel"].attrs
    np.testing.assert_array_equal(back.contact_force.values, fast_steady.contact_force.values)


@pytest.mark.parametrize("name", ["fast_static", "direct"])
def test_summary_has_one_wheel_entry_equal_to_the_top_level(name, request):
    ds = request.getfixturevalue(name)
    s = summary(ds)
    assert isinstance(s["wheels"], list) and len(s["wheels"]) == 1
    (w,) = s["wheels"]
    assert set(w) == {"offset_m", "max_force_kN", "min_force_kN", "loss_of_contact"}
    assert w["offset_m"] == 0.0
    assert w["max_force_kN"] == s["max_force_kN"] == float(ds.contact_force.max()) / 1e3
    assert w["min_force_kN"] == s["min_force_kN"] == float(ds.contact_force.min()) / 1e3
    assert w["loss_of_contact"] is s["loss_of_contact"]


def test_summary_reads_a_result_over_several_wheels(fast_static):
    """Over the dimension ``wheel`` (here the one wheel and a copy at -2.5 m with half the
    force), one entry per wheel in order, each with its own offset and extremes."""
    e = fast_static.expand_dims("wheel", axis=-1)
    half = e.assign_coords(wheel=[2], wheel_offset=-2.5)
    half["contact_force"] = half.contact_force / 2
    two = xr.concat([e.assign_coords(wheel_offset=0.0), half], dim="wheel",
                    data_vars=["contact_force"], coords="different", compat="equals")
    two = two.assign_coords(wheel_offset=("wheel", [0.0, -2.5]))
    s = wheel_summaries(two)
    assert [w["offset_m"] for w in s] == [0.0, -2.5]
    assert s[1]["max_force_kN"] == pytest.approx(s[0]["max_force_kN"] / 2, rel=1e-15)


def test_run_json_lists_the_wheels(capsys):
    assert main(["run", "--preset", "paper", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["wheels"] == [dict(offset_m=0.0, max_force_kN=out["max_force_kN"],
                                  min_force_kN=out["min_force_kN"],
                                  loss_of_contact=out["loss_of_contact"])]


def test_steady_state_arrays_are_per_wheel_and_the_old_layout_is_not_read(tmp_path):
    """The steady state's arrays are (phase, wheel); a cache file of the layout before the
    wheel axis (arrays over phase only) is not read, under its own schema or the current."""
    m = coarse_model()
    g = prepare_greens(m)
    st = prepare_steady(m, g)
    n = st.steps_per_bay
    for name in ("force", "contact_force", "wheel_displacement", "rail_displacement",
                 "contact_length", "rail_history", "wheel_history"):
        assert getattr(st, name).shape == (n, 1), name
    assert st.key["schema"] == STEADY_SCHEMA >= 2
    path = tmp_path / "s.npz"
    write_steady(st, path)
    assert read_steady(path, st.key) is not None
    flat = dataclasses.replace(st, **{a: getattr(st, a)[:, 0] for a in (
        "force", "contact_force", "wheel_displacement", "rail_displacement",
        "contact_length", "rail_history", "wheel_history")})
    for key in (st.key, {**st.key, "schema": 1}):
        write_steady(dataclasses.replace(flat, key=key), path)
        assert read_steady(path, key) is None
