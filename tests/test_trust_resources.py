"""The pre-run estimates count the contact model, the roughness table and its spectrum realisations,
and roughness files are read in a bounded way.

Bounds are computed from the inputs: the half-space's elements, the roughness table's points
(32 per shortest wavelength or defect length over the run), the spring-force array."""

import math

import pytest

from wheelrail import Model
from wheelrail.plan.resources import Limits, check_resources, estimate
from wheelrail.errors import ConfigError, ParameterError
from wheelrail.model.irregularities import Irregularities
from wheelrail.model.irregularities.profile_files import MAX_PROFILE_FILE_BYTES, read_profile_csv


def _defect(length):
    return Model().replace(kind="none", irregularities=Irregularities.from_dict(
        {"rail_defects": [{"position": 0.1, "length": length, "height": -1e-5}]}))


def test_halfspace_time_grows_with_its_elements():
    """At least 1e-10 s per step and (grid element)^2 (measured 2e-10 on a round wheel)."""
    base = Model().replace(kind="none", model="halfspace", run_in=60.0)
    fine = base.replace(element_size=0.5e-3)
    e_base, e_fine = estimate(base), estimate(fine)
    n_el = (2 * round(0.025 / 0.5e-3) + 1) * (2 * round(0.015 / 0.5e-3) + 1)     # 101 x 61
    assert e_fine.seconds - estimate(Model().replace(kind="none", run_in=60.0)).seconds >= \
        1e-10 * e_fine.n_steps * n_el ** 2
    assert e_fine.seconds > 120 and e_fine.seconds > 10 * e_base.seconds
    with pytest.raises(ParameterError, match="Contact.element_size") as exc:
        check_resources(fine)
    assert "120 s" in str(exc.value)
    check_resources(Model().replace(model="halfspace"))      # the default half-space runs


def test_roughness_table_is_counted():
    """A 1 um defect: a table at 1e-6 / 32 m over the run, 8 bytes a point at least."""
    m = _defect(1e-6)
    r = m.run
    n_points = (r.run_in + r.run_out) / (1e-6 / 32)
    est = estimate(m)
    assert est.memory >= 8.0 * n_points > 0.5 * 2 ** 30
    assert est.seconds >= 1e-7 * n_points
    with pytest.raises(ParameterError, match="roughness table"):
        check_resources(m, Limits(memory=2 ** 30, seconds=10))
    check_resources(_defect(0.05))                               # a 5 cm defect runs


def test_spectrum_realisation_is_counted():
    """A spectrum of 10 km down to 0.1 mm wavelengths: one FFT of 1e4 / (1e-4 / 32) points."""
    irr = Irregularities.from_dict({"rail_roughness": [
        {"type": "spectrum", "wavelengths": [1e-4, 1e-3], "levels": [0.0, 0.0], "length": 1e4}]})
    m = Model().replace(kind="none", irregularities=irr)
    assert estimate(m).memory >= 8.0 * 1e4 / (1e-4 / 32)
    with pytest.raises(ParameterError, match="memory"):
        check_resources(m)


def test_profile_files_are_read_in_a_bounded_way(tmp_path):
    big = tmp_path / "big.csv"
    with open(big, "wb") as fh:
        fh.truncate(MAX_PROFILE_FILE_BYTES + 1)
    with pytest.raises(ConfigError, match="larger than"):
        read_profile_csv(big)
    with pytest.raises(ConfigError, match="larger than"):
        read_profile_csv("/dev/zero")                      # endless: read only to the bound
    ok = tmp_path / "ok.csv"
    ok.write_text("0.0,0.0\n0.1,1e-6\n")
    x, v = read_profile_csv(ok)
    assert list(x) == [0.0, 0.1] and math.isclose(v[1], 1e-6)


def test_spring_forces_and_their_netcdf_write_are_counted():
    """100 m with every spring's force: n_steps x n_springs x 8 bytes, once for the run and
    a quarter more while the NetCDF write holds its buffers (measured: 1.37 GiB for the run,
    0.11 GiB more for the write)."""
    from wheelrail.plan.resources import _NETCDF_SPRING_COPIES, _SPRING_COPIES

    m = Model().replace(run_out=98.0)
    r = m.run
    n_steps = (r.run_in + r.run_out) / (r.speed * r.time_step)
    forces = 8.0 * n_steps * m.contact.n_springs
    plain = estimate(m, spring_forces=True).memory
    written = estimate(m, spring_forces=True, netcdf=True).memory
    assert plain >= forces * _SPRING_COPIES
    assert written >= forces * (_SPRING_COPIES + _NETCDF_SPRING_COPIES) >= 1.25 * forces
    assert written - plain == pytest.approx(_NETCDF_SPRING_COPIES * forces, rel=1e-3)
    limit = Limits(memory=0.5 * (plain + written))            # the run fits, the write not
    check_resources(m, limit, spring_forces=True)
    with pytest.raises(ParameterError, match=r"--springs") as exc:
        check_resources(m, limit, spring_forces=True, netcdf=True)
    assert "--max-memory" in str(exc.value) and "NetCDF" in str(exc.value)
