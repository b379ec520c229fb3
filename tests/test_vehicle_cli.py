"""The vehicle on the command line and in config files: --vehicle, --wheels, --flat-wheel,
[vehicle] with a preset or a list of wheels, the per-wheel JSON, and the refusals."""

import json

import pytest
import xarray as xr

from wheelrail import Model
from wheelrail.cli import main
from wheelrail.model.vehicle import Frame, Vehicle


def _json(capsys, *args):
    assert main(["run", "--json", "--run-in", "0.5", *args]) == 0
    return json.loads(capsys.readouterr().out)


def test_wheels_and_flat_wheel_give_per_wheel_json(capsys):
    out = _json(capsys, "--wheels", "0,-2.5", "--flat-wheel", "2")
    assert [w["offset_m"] for w in out["wheels"]] == [0.0, -2.5]
    for w in out["wheels"]:
        assert set(w) == {"offset_m", "max_force_kN", "min_force_kN", "loss_of_contact"}
    # the top-level keys are the flat wheel's: wheel 2 carries the impact
    assert out["max_force_kN"] == out["wheels"][1]["max_force_kN"] > 1.5 * 117.7
    assert out["wheels"][0]["max_force_kN"] < 1.2 * 117.7


def test_vehicle_presets_set_the_frame_and_the_layout(capsys, tmp_path):
    nc = tmp_path / "bogie.nc"
    out = _json(capsys, "--vehicle", "bogie", "--out", str(nc))
    assert [w["offset_m"] for w in out["wheels"]] == [0.0, -2.56]
    ds = xr.open_dataset(nc)
    assert ds.contact_force.dims == ("time", "wheel")
    model = Model.from_dataset(ds)
    assert model.vehicle.frame is Frame.BOGIE and model.vehicle.offsets == (0.0, -2.56)
    # explicit wheels under a preset's frame replace its layout
    out = _json(capsys, "--vehicle", "bogie", "--wheels", "0,-3")
    assert [w["offset_m"] for w in out["wheels"]] == [0.0, -3.0]


def test_the_car_lengthens_a_default_track_and_says_so(capsys, no_heavy_work):
    from wheelrail.cli import build_parser
    from wheelrail.cli.build import build_model
    from wheelrail.plan.checks import check_model

    args = build_parser().parse_args(["run", "--vehicle", "car"])
    model, notes = build_model(args)
    assert model.vehicle.offsets == (0.0, -2.56, -19.0, -21.56)
    assert model.track.n_bays == 81 and "Track.n_bays raised from 70 to 81" in notes[-1]
    check_model(model)                            # the lengthened track holds the car
    with pytest.raises(Exception, match="too few"):
        check_model(model.replace(n_bays=80))     # and it is the fewest bays that do
    # a track the user chose stays his: refused before any work, with the bays it needs
    assert main(["run", "--vehicle", "car", "--set", "track.n_bays=70"]) == 2
    err = capsys.readouterr().err
    assert "too few for the Green's functions" in err and "at least 81 bays" in err


def test_a_config_file_with_a_vehicle_section(tmp_path, capsys):
    cfg = tmp_path / "car.toml"
    cfg.write_text('[vehicle]\npreset = "bogie"\nwheels = [0.0, -2.8]\nflat_wheel = 2\n'
                   '[run]\nrun_in = 0.5\n')
    assert main(["run", "--json", "--config", str(cfg)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [w["offset_m"] for w in out["wheels"]] == [0.0, -2.8]
    assert out["max_force_kN"] == out["wheels"][1]["max_force_kN"]
    model = Model.from_toml(cfg)
    back = tmp_path / "back.toml"
    model.to_toml(back)
    assert Model.from_toml(back) == model
    assert model.vehicle == Vehicle(wheels=(0.0, -2.8), frame="bogie", flat_wheel=2)


@pytest.mark.parametrize("args, match", [
    (["--wheels", "0,-0.5"], "overlap"),
    (["--wheels", "0,x"], "separated by commas"),
    (["--flat-wheel", "3", "--wheels", "0,-2.5"], "flat_wheel = 3"),
    (["--vehicle", "bogie", "--wheels", "0,-2.5,-5"], "even number of wheels"),
])
def test_bad_vehicle_options_are_one_line_errors(capsys, args, match):
    assert main(["run", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert match in err and len(err.splitlines()) == 1, err


def test_a_default_model_writes_no_vehicle():
    assert "[vehicle]" not in Model().to_toml_text()
    assert not any(k.startswith("vehicle_") for k in Model().attrs())
