"""Parameter validation and TOML input/output."""

import dataclasses
import inspect
import re

import numpy as np
import pytest

from wheelrail import Contact, Flat, Model, Run, Track, Wheel
from wheelrail.errors import ConfigError, ParameterError


def test_defaults_are_the_papers():
    m = Model()
    w, t = m.wheel, m.track
    assert (w.mass, w.contact_mass, w.suspension_stiffness, w.suspension_damping) == (592.5, 3.0, 1.12e6, 13.2e3)
    assert (w.stiffness, w.damping, w.radius, w.preload) == (2.4e9, 155e3, 0.45, 117.7e3)
    assert (t.bending_stiffness, t.shear_stiffness, t.mass_per_length) == (6.4e6, 250e6, 60.0)
    assert (t.pad_stiffness, t.pad_damping, t.sleeper_mass) == (120e6, 16e3, 125.0)
    assert (t.ballast_stiffness, t.ballast_damping, t.sleeper_spacing, t.n_bays) == (140e6, 165e3, 0.65, 70)
    assert m.flat.kind.value == "rounded" and m.flat.depth == 0.9e-3 and m.flat.length == 0.1
    assert m.run.speed == pytest.approx(50 / 3.6) and m.run.impact_position == 0.2
    # NOTES.md: steel E, nu; rho I = rho EI / E of the UIC60 rail; a' = 25 mm
    c = m.contact
    assert (c.youngs_modulus, c.poisson_ratio, c.half_window) == (210e9, 0.3, 0.025)
    assert t.rotary_inertia == pytest.approx(7850.0 * 6.4e6 / 210e9, rel=1e-12)


@pytest.mark.parametrize("cls, field, value", [
    (Wheel, "mass", -1.0), (Wheel, "radius", 0.0), (Wheel, "preload", float("nan")),
    (Track, "n_bays", 5), (Track, "elements_per_bay", 2.5), (Track, "sleeper_spacing", 10.0),
    (Contact, "poisson_ratio", 0.5), (Contact, "spring_spacing", 0.0),
    (Flat, "depth", 0.02), (Run, "speed", 0.0), (Run, "impact_position", 1.0),
    (Run, "time_step", -1e-5), (Run, "n_positions", 1), (Wheel, "mass", "heavy"),
    (Run, "greens_duration", 0.005),
])
def test_invalid_field_names_field_value_and_range(cls, field, value):
    with pytest.raises(ParameterError) as exc:
        cls(**{field: value})
    msg = str(exc.value)
    assert f"{cls.__name__}.{field}" in msg
    assert repr(value) in msg or str(value) in msg
    assert "range" in msg


def test_flat_kind_must_be_known():
    with pytest.raises(ParameterError, match="Flat.kind = 'oval'"):
        Flat(kind="oval")


def test_run_in_must_end_before_one_revolution():
    with pytest.raises(ParameterError, match="Run.run_in = 3.0"):
        Model(run=Run(run_in=3.0))
    Model(run=Run(run_in=3.0), flat=Flat(kind="none"))   # a round wheel has no such limit


def test_toml_round_trip(tmp_path):
    m = Model().replace(speed=30.0, kind="new", depth=1.2e-3, n_bays=60)
    p = tmp_path / "m.toml"
    m.to_toml(p)
    assert Model.from_toml(p) == m


def test_toml_partial_file_uses_defaults(tmp_path):
    p = tmp_path / "m.toml"
    p.write_text("[run]\nspeed = 20.0\n[flat]\nkind = 'new'\n")
    m = Model.from_toml(p)
    assert m.run.speed == 20.0 and m.flat.kind.value == "new" and m.wheel == Wheel()


@pytest.mark.parametrize("text, match", [
    ("[run]\nsped = 20.0\n", r"unknown key\(s\) \['sped'\] in \[run\]"),
    ("[rails]\nspeed = 20.0\n", r"unknown section"),
    ("[run\nspeed = 20.0\n", "not valid TOML"),
])
def test_toml_errors(tmp_path, text, match):
    p = tmp_path / "m.toml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=match):
        Model.from_toml(p)


def test_toml_bad_value_is_parameter_error(tmp_path):
    p = tmp_path / "m.toml"
    p.write_text("[wheel]\nmass = -3.0\n")
    with pytest.raises(ParameterError, match=r"Wheel.mass = -3.0"):
        Model.from_toml(p)


def _documented_unit(cls, name):
    """The unit written in the class docstring's entry ``name : type, unit``."""
    m = re.search(rf"^{name} : ([^\n]*)$", inspect.getdoc(cls), re.M)
    assert m, f"{cls.__name__}.{name} undocumented"
    parts = [p.strip() for p in m.group(1).split(",")]
    return parts[1] if len(parts) > 1 else None


@pytest.mark.parametrize("cls", [Wheel, Track, Contact, Flat, Run])
def test_every_field_is_documented_with_its_declared_unit(cls):
    """The unit in the docstring is the one the field declares (and error messages print)."""
    for f in dataclasses.fields(cls):
        unit = f.metadata.get("unit")
        if unit is not None:
            assert _documented_unit(cls, f.name) == unit, f"{cls.__name__}.{f.name}"


# SI base dimensions (kg, m, s) of the unit strings the fields declare
_BASE = {"kg": (1, 0, 0), "m": (0, 1, 0), "s": (0, 0, 1), "N": (1, 1, -2), "Pa": (1, -1, -2)}


def _dimension(unit):
    """(kg, m, s) exponents of a unit such as 'N s/m', 'N m2', 'kg/m', '-'."""
    if unit == "-":
        return (0, 0, 0)
    num, _, den = unit.partition("/")
    out = np.zeros(3, dtype=int)
    for sign, part in ((1, num), (-1, den)):
        for tok in part.split():
            m = re.fullmatch(r"([A-Za-z]+)(\d*)", tok)
            out += sign * int(m.group(2) or 1) * np.array(_BASE[m.group(1)])
    return tuple(int(v) for v in out)


def _dim(cls, name):
    """Dimension of the field ``name`` of ``cls`` from its declared unit."""
    return np.array(_dimension(cls.__dataclass_fields__[name].metadata["unit"]))


def test_declared_units_are_dimensionally_consistent():
    """The paper's physical groups, from the declared units: natural frequencies sqrt(k/m),
    damping ratios c/sqrt(k m), the rail's shear parameter EI/(kGA L^2), bending-wave
    frequency sqrt(EI/m')/L^2, the radius of gyration rho I/m', the Hertz force
    E delta sqrt(R delta) and the travel per step v dt."""
    freq = np.array([0, 0, -1])
    none = np.array([0, 0, 0])
    W, T, C, R = Wheel, Track, Contact, Run
    for k, m in ((_dim(W, "suspension_stiffness"), _dim(W, "mass")),
                 (_dim(W, "stiffness"), _dim(W, "contact_mass")),
                 (_dim(T, "pad_stiffness"), _dim(T, "sleeper_mass")),
                 (_dim(T, "ballast_stiffness"), _dim(T, "sleeper_mass"))):
        assert np.array_equal(k - m, 2 * freq)
    for c, k, m in ((_dim(W, "suspension_damping"), _dim(W, "suspension_stiffness"), _dim(W, "mass")),
                    (_dim(T, "pad_damping"), _dim(T, "pad_stiffness"), _dim(T, "sleeper_mass")),
                    (_dim(T, "ballast_damping"), _dim(T, "ballast_stiffness"), _dim(T, "sleeper_mass"))):
        assert np.array_equal(2 * c - k - m, none)
    EI, kGA, mp, L = _dim(T, "bending_stiffness"), _dim(T, "shear_stiffness"), _dim(T, "mass_per_length"), _dim(T, "sleeper_spacing")
    assert np.array_equal(EI - kGA - 2 * L, none)
    assert np.array_equal(EI - mp - 4 * L, 2 * freq)
    assert np.array_equal(_dim(T, "rotary_inertia") - mp, 2 * L)
    # Hertz: (4/3) E/(2(1-nu^2)) sqrt(R) delta^1.5 is a force
    assert np.array_equal(2 * _dim(C, "youngs_modulus") + _dim(W, "radius") + 3 * _dim(Flat, "depth"),
                          2 * _dim(W, "preload"))
    assert np.array_equal(_dim(C, "poisson_ratio"), none)
    assert np.array_equal(_dim(R, "speed") + _dim(R, "time_step"), _dim(R, "run_in"))


def test_replace_rejects_unknown_keyword():
    with pytest.raises(TypeError, match="unknown keyword"):
        Model().replace(sped=3.0)
