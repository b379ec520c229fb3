"""Hostile values typed by a user: each is refused in one line,
exit status 2, no traceback, before any work (``wheelrail config`` builds the model and
runs nothing)."""

import pytest

from wheelrail.cli import main
from wheelrail.cli.overrides import parse_set

#: values that TOML took for --set: a second key on a new line, integers in hex, octal and
#: binary, escapes, arrays, tables, dates, two values
HOSTILE_SET = [
    "run.speed=10\nrun.run_in=1",
    "run.speed=10\r\ntrack.n_bays=20",
    "track.n_bays=0x20",
    "track.n_bays=0o17",
    "track.n_bays=0b101",
    'flat.kind="\\u006eew"',
    "flat.kind='ne\\x77'",
    "run.speed=[10, 20]",
    "run.speed={v = 10}",
    "run.speed=1979-05-27",
    "run.speed=10 20",
    "run.speed=10,20",
    "run.speed=10=20",
    "run.speed=",
    "run.speed=\"\"",
    "run.speed='1'",
    "run.speed=\"0x10\"",
    "run.speed=\x00",
    "run.speed=1e400 km/h",
    "flat.kind=new; rm -rf /",
    "run.speed=50 km/h/h/h",
    "track.pad_stiffness=120 MN",
    "run.speed=50 kg",
    "run.speed=nan km/h",
    "track.n_bays=70.5",
    "track.n_bays=7e1 m",
    "flat.kind=12 mm",
    "run.start=true",
]


@pytest.mark.parametrize("text", HOSTILE_SET)
def test_hostile_set_values_are_refused_in_one_line(text, capsys):
    assert main(["config", "--set", text]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wheelrail: error: "), err
    assert "Traceback" not in err


@pytest.mark.parametrize("text, value", [
    ("run.speed=13.5", 13.5), ("track.n_bays=60", 60), ("run.speed=1_0", 10),
    ("flat.kind=new", "new"), ("flat.kind='new'", "new"), ("run.speed=\"50 km/h\"", "50 km/h"),
    ("flat.mapping=time-preserving", "time-preserving"), ("a.b=true", True), ("a.b=-5", -5),
])
def test_one_value_forms_are_read(text, value):
    assert parse_set(text)[1] == value and type(parse_set(text)[1]) is type(value)


@pytest.mark.parametrize("argv", [
    ["--vary", "track.pad_stiffness=60,120 km/h"],
    ["--vary", "track.pad_stiffness=60,120 blorbs"],
    ["--vary", "flat.kind=1,2 mm"],
    ["--vary", "track.pad_stiffness=60:240:60 MN/m\nrun.speed=1"],
])
def test_hostile_vary_units_are_refused_in_one_line(argv, capsys):
    assert main(["sweep", "--speeds", "50", *argv]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wheelrail: error: "), err


@pytest.mark.parametrize("text", ['"50"', '"50 kg"', '"fast"', '"0x10 m/s"', '"50 km/h/h"', '"-inf km/h"'])
def test_hostile_config_quantities_are_refused_in_one_line(text, tmp_path, capsys):
    cfg = tmp_path / "m.toml"
    cfg.write_text(f"[run]\nspeed = {text}\n")
    assert main(["config", "--config", str(cfg)]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wheelrail: error: Run.speed = "), err
