"""What a result and a study of several wheels give out: the figure draws every wheel, the
NetCDF file keeps the wheels, a study stores each wheel's numbers beside the main wheel's.

Every number compared comes from an independent route: the study's per-wheel maxima are
those of :func:`wheelrail.simulate` of the same run (the same kernel, labelled by another
path: equal to the bit), the figure's curves the result's arrays, the file's values those
written.
"""

import numpy as np
import pytest
import xarray as xr

import wheelrail as wr
from wheelrail import Model
from wheelrail.errors import ParameterError
from wheelrail.model.vehicle import Vehicle
from wheelrail.results import plotting
from wheelrail.results.dataset import summary

SPEED = 50 / 3.6
BOGIE = Model().replace(run_in=0.5, vehicle=Vehicle(axles=2))


@pytest.fixture(scope="module")
def group():
    return wr.simulate(BOGIE.replace(vehicle=Vehicle(axles=2, flat_wheel=2)))


@pytest.fixture(autouse=True)
def close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def test_the_figure_draws_every_wheel_over_the_flat_wheels_x(group):
    fig = plotting.plot_result(group)
    top, bottom = fig.axes[:2]
    _, labels = bottom.get_legend_handles_labels()
    assert labels[:2] == ["wheel 1 (0 m)", "wheel 2 (-2.56 m, flat)"]
    lines = {ln.get_label(): ln for ln in bottom.get_lines()}
    for i, label in enumerate(labels[:2]):
        # over the flat wheel's x (one time axis for both), in kN, the flat wheel black
        np.testing.assert_array_equal(lines[label].get_xdata(), group["x"].values)
        np.testing.assert_array_equal(lines[label].get_ydata(),
                                      group.contact_force.isel(wheel=i).values / 1e3)
    assert lines["wheel 2 (-2.56 m, flat)"].get_color() == "k"
    assert lines["wheel 1 (0 m)"].get_color() != "k"
    # wheel and rail of each wheel: 4 curves, 2 named by wheel, the line styles explained
    _, top_labels = top.get_legend_handles_labels()
    assert top_labels == ["wheel 1 (0 m)", "wheel 2 (-2.56 m, flat)", "wheel (solid)",
                          "rail under it (dashed)"]
    assert "2 wheels" in top.get_title()
    assert "flat" in bottom.get_xlabel()


def test_a_group_result_survives_netcdf_and_plots_from_the_file(group, tmp_path):
    path = tmp_path / "group.nc"
    group.wheelrail.to_netcdf(path)
    with xr.open_dataset(path) as back:
        back = back.load()
    assert back.contact_force.dims == ("time", "wheel")
    np.testing.assert_array_equal(back.wheel.values, [1, 2])
    np.testing.assert_array_equal(back.wheel_offset.values, [0.0, -2.56])
    np.testing.assert_array_equal(back.attrs["static_wheel_positions"],
                                  group.attrs["static_wheel_positions"])
    assert int(back.attrs["flat_wheel"]) == 2
    assert summary(back)["wheels"] == summary(group)["wheels"]
    plotting.plot_result(back, path=tmp_path / "group.png")
    assert (tmp_path / "group.png").stat().st_size > 0


def test_run_plot_from_the_command_line_draws_a_group(tmp_path, monkeypatch):
    from wheelrail.cli import main

    (tmp_path / "bogie.toml").write_text("[vehicle]\naxles = 2\n[run]\nrun_in = 0.5\n")
    monkeypatch.chdir(tmp_path)
    assert main(["run", "--config", "bogie.toml", "--plot", "g.png", "--out", "g.nc"]) == 0
    with xr.open_dataset(tmp_path / "g.nc") as back:
        assert back.sizes["wheel"] == 2
    assert (tmp_path / "g.png").stat().st_size > 0


def _study(tmp_path, **kw):
    return wr.sweep(BOGIE, speeds=[SPEED], positions=[0.2], depths=[0.9e-3], progress=False,
                    workers=1, out=tmp_path / "study.nc", **kw)


def test_a_study_over_the_wheelbase_stores_each_wheels_numbers(tmp_path):
    bases = [2.0, 2.56]
    st = _study(tmp_path, vary={"vehicle.wheelbase": bases})
    assert st.max_force_wheel.dims == ("flat", "depth", "speed", "position",
                                       "vehicle.wheelbase", "wheel")
    np.testing.assert_array_equal(st.wheel.values, [1, 2])
    np.testing.assert_array_equal(st.wheel_offset.values, [[0.0, -2.0], [0.0, -2.56]])
    for j, a in enumerate(bases):
        ds = wr.simulate(BOGIE.replace(vehicle=Vehicle(axles=2, wheelbase=a),
                                       speed=SPEED, impact_position=0.2))
        at = dict(flat=0, depth=0, speed=0, position=0)
        run = st.isel(**at, **{"vehicle.wheelbase": j})
        F = ds.contact_force.values
        np.testing.assert_array_equal(run.max_force_wheel.values, F.max(axis=0))
        np.testing.assert_array_equal(run.min_force_wheel.values, F.min(axis=0))
        assert not run.loss_of_contact_wheel.values.any()
        # each wheel's own position at its maximum: the flat wheel's x plus its offset
        own = ds.x.values[F.argmax(axis=0)] + np.array([0.0, -a])
        np.testing.assert_array_equal(run.x_max_force_wheel.values, own)
        # the main numbers are the flat wheel's, as a one-wheel study's are its wheel's
        assert float(run.max_force) == float(run.max_force_wheel.sel(wheel=1))
        assert float(run.x_max_force) == float(run.x_max_force_wheel.sel(wheel=1))
    # read back from the file: verified (checksums cover the per-wheel numbers), not rerun
    again = _study(tmp_path, vary={"vehicle.wheelbase": bases})
    assert again.attrs["study_checksum"] == st.attrs["study_checksum"]
    with xr.open_dataset(tmp_path / "study.nc") as f:
        assert f.wheel_offset.dims == ("vehicle.wheelbase", "wheel")


def test_the_main_numbers_follow_the_flat_wheel(tmp_path):
    model = BOGIE.replace(vehicle=Vehicle(axles=2, flat_wheel=2))
    st = wr.sweep(model, speeds=[SPEED], positions=[0.2], depths=[0.9e-3], progress=False,
                  workers=1)
    run = st.isel(flat=0, depth=0, speed=0, position=0)
    assert float(run.max_force) == float(run.max_force_wheel.sel(wheel=2))
    np.testing.assert_array_equal(st.wheel_offset.values, [0.0, -2.56])
    assert float(run.max_force_wheel.sel(wheel=2)) > 1.3 * float(
        run.max_force_wheel.sel(wheel=1))        # the impact is the flat wheel's


def test_a_resumed_group_study_reads_its_sidecar(tmp_path):
    from wheelrail.studies.grid import make_grid
    from wheelrail.studies.records import result_names
    from wheelrail.studies.sidecar import _parse_record, _record_line

    grid = make_grid(BOGIE, speeds=[SPEED], positions=[0.2])
    names = result_names(grid)
    assert names[4:] == ("max_force_wheel", "min_force_wheel", "loss_of_contact_wheel",
                         "x_max_force_wheel")
    values = (2e5, 5e4, False, 0.17, (2e5, 1.3e5), (5e4, 1.1e5), (False, False), (0.17, -2.2))
    line = _record_line("k", (0, 0, 0, 0), values)
    assert _parse_record(line, "k", grid.shape, np.inf, 4, 2) == ((0, 0, 0, 0), values)
    bad = _record_line("k", (0, 0, 0, 0), (*values[:5], (5e4, 0.0), (False, False),
                                           values[7]))
    why = _parse_record(bad, "k", grid.shape, np.inf, 4, 2)
    assert why.startswith("wheel 2: loss_of_contact False with min_force 0 N")


def test_a_vehicle_field_that_changes_the_number_of_wheels_is_refused():
    with pytest.raises(ParameterError, match="gives a vehicle of 4 wheels"):
        wr.sweep(BOGIE, speeds=[SPEED], positions=[0.2], vary={"vehicle.axles": [2, 4]},
                 progress=False)
