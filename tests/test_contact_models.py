"""The contact models side by side: the Winkler bedding, two Hertz springs, the
elastic half-space, and the flat's mapping onto the reduced wheel.

References: Hertz's law and contact ellipse (Johnson, Contact Mechanics, section 4.2, in
``analytical_contact.py``), the rigid wheel pivoting about a new flat's corners, the
rigid wheel's lowest position by its definition (a dense maximisation), and the direct
solver for every model.  Measured values are in the comments; tolerances are about twice
them (or the issue's where that is tighter).
"""

import json
import math

import numpy as np
import pytest

import analytical as an
import analytical_contact as ac
from wheelrail import Flat, Model, simulate, simulate_direct
from wheelrail.contact.rules import (halfspace_pressure, hertz_constant, static_approach,
                               window_needed)
from wheelrail.core.hertz import flat_drop, profile_depth
from wheelrail.core.stepping import run_fast
from wheelrail.errors import ParameterError
from wheelrail.model.flats import contour, flat_geometry
from wheelrail.solvers.fast import prepare_greens, prepare_steady
from wheelrail.solvers.start import assemble_steady, fill_steady
from wheelrail.solvers.steady import steady_key

MODELS = ("winkler", "hertz", "hertz-profile", "halfspace")
R = 0.45
P = 117.7e3


def _hertz_delta(ct, force):
    """Hertz's approach of the smooth wheel, (4/3) E* sqrt(R) delta^1.5 = F, inverted."""
    return (force / an.hertz_force(ct.youngs_modulus, ct.poisson_ratio, R, 1.0)) ** (2 / 3)


# ---------------------------------------------------------------- smooth wheel, static
#: |approach / Hertz - 1| bound per model and load; measured: bedding 1.0e-5, 6.7e-5,
#: 9.2e-5 (its spring-sum and circle terms, test_analytic); Hertz springs exact; half-space
#: -1.5e-3, -1.1e-4, -2.3e-4 at 1 mm elements (a = 4.9, 7.0, 9.0 elements)
APPROACH_TOL = {"winkler": (2e-4, 2e-4, 2e-4), "hertz": (1e-13,) * 3,
                "hertz-profile": (1e-13,) * 3, "halfspace": (3e-3, 3e-4, 5e-4)}
FORCES = (50e3, P, 250e3)


@pytest.mark.parametrize("model", MODELS)
def test_every_model_carries_the_load_at_hertzs_approach(model):
    ct = Model().replace(model=model).contact
    for force, tol in zip(FORCES, APPROACH_TOL[model]):
        d = static_approach(ct, R, force)
        assert abs(d / _hertz_delta(ct, force) - 1) <= tol
    # the criterion: the four agree within 0.5 % under the preload
    approaches = [static_approach(Model().replace(model=m).contact, R, P) for m in MODELS]
    assert max(approaches) / min(approaches) - 1 < 5e-3


def test_the_hertz_constant_is_the_bedding_law():
    ct = Model().contact
    assert hertz_constant(ct, R) == pytest.approx(
        an.hertz_force(ct.youngs_modulus, ct.poisson_ratio, R, 1.0), rel=1e-15)


# ---------------------------------------------------------------- half-space against Hertz
#: (rail transverse radius, measured errors at 1 mm of a, b, p0): the default circle
#: (-0.29 %, -0.29 %, +0.17 %) and two ellipses, b/a = 0.76 (+0.06, -0.25, +0.09 %) and
#: b/a = 0.48 (+0.14, -1.01, +0.32 %)
ELLIPSES = [(0.45, 0.0029, 0.0029, 0.0017), (0.3, 0.0006, 0.0025, 0.0009),
            (0.15, 0.0014, 0.0101, 0.0032)]


@pytest.mark.parametrize("ry, ea, eb, ep", ELLIPSES)
def test_halfspace_reproduces_hertzs_ellipse_at_the_element_size_used(ry, ea, eb, ep):
    """Semi-axes from the pressure's second moments (a^2 = 5 sum x^2 p / sum p for Hertz's
    p0 sqrt(1 - x^2/a^2 - y^2/b^2)) and the peak pressure within 2 % (the issue's bound; the
    worst measured error is 1.0 %) at the default element size of 1 mm."""
    m = Model().replace(model="halfspace", rail_transverse_radius=ry)
    assert m.contact.element_size == 1e-3
    hp = halfspace_pressure(m.contact, R, P)
    a, b, p0, delta = ac.hertz_ellipse(R, ry, m.contact.bedding_stiffness, P)
    ah, bh = hp.semi_axes()
    for got, want, measured in ((ah, a, ea), (bh, b, eb), (hp.pressure.max(), p0, ep)):
        assert abs(got / want - 1) < 0.02
        assert abs(got / want - 1) < 1.5 * measured + 2e-4
    assert hp.force == pytest.approx(P, rel=1e-12)
    assert abs(hp.approach / delta - 1) < 2e-3


def test_halfspace_converges_at_second_order_in_the_element_size():
    """The peak pressure of uniform-pressure elements collocated at their centres converges
    as h^2 (measured errors at 2, 1.4, 1, 0.7, 0.5 mm: +0.61, +0.35, +0.17, +0.075,
    +0.039 %: fitted order 1.99); the semi-axes follow (-0.44 % at 2 mm, -0.06 % at 0.5 mm)."""
    ct0 = Model().replace(model="halfspace", half_window=0.012, half_width=0.012).contact
    a, _, p0, _ = ac.hertz_ellipse(R, R, ct0.bedding_stiffness, P)
    hs = np.array([2e-3, 1.4e-3, 1e-3, 0.7e-3, 0.5e-3])
    ep, ea = [], []
    for h in hs:
        hp = halfspace_pressure(Model().replace(model="halfspace", half_window=0.012,
                                                half_width=0.012, element_size=h).contact, R, P)
        ep.append(hp.pressure.max() / p0 - 1)
        ea.append(hp.semi_axes()[0] / a - 1)
    order = float(np.polyfit(np.log(hs), np.log(np.abs(ep)), 1)[0])
    assert 1.7 < order < 2.3
    assert abs(ep[-1]) < 1e-3 and abs(ea[-1]) < 1.5e-3 < abs(ea[0])


def test_halfspace_elements_lift_off_anywhere():
    """A lifted wheel carries nothing; under load no element pulls (pressures >= 0) and the
    contact patch lies inside the rigid overlap."""
    ct = Model().replace(model="halfspace").contact
    hp = halfspace_pressure(ct, R, P)
    assert hp.pressure.min() >= 0.0
    gap = (R - np.sqrt(R * R - hp.x ** 2))[:, None] + (0.45 - np.sqrt(0.45 ** 2 - hp.y ** 2))[None, :]
    assert np.all(gap[hp.pressure > 0] < hp.approach)
    assert static_approach(ct, R, 1e-9) > 0        # a vanishing load: a vanishing approach
    assert static_approach(ct, R, 1e-9) < 1e-8


# ---------------------------------------------------------------- the Hertz springs' excitation
def test_new_flat_trajectory_is_the_pivot_about_its_corners():
    """The rigid wheel with a new flat drops by R (1 - cos(Phi0/2 - |phi|)): exact to
    rounding (measured 5e-17 m)."""
    d = 0.9e-3
    g = flat_geometry(Flat(kind="new", depth=d), R, reduced=False)
    phi = np.linspace(-1.2 * g.half_angle, 1.2 * g.half_angle, 241)
    got = np.array([flat_drop(p, R, g.code, d, g.half_angle) for p in phi])
    assert np.max(np.abs(got - ac.new_flat_trajectory(phi, R, d))) < 1e-15
    assert flat_drop(0.0, R, g.code, d, g.half_angle) == pytest.approx(d, rel=1e-12)


@pytest.mark.parametrize("ratio", [1.76, 1.3])
def test_rounded_flat_trajectory_is_the_wheels_lowest_position(ratio):
    """Against the definition (the largest r(psi) cos(psi - phi) of the densely sampled
    contour, 4e5 points): measured 1e-16 m; l = 1.3 l0 is concave at its centre, where the
    wheel bridges the dip on two points."""
    d = 0.9e-3
    l0 = 2 * math.sqrt(R ** 2 - (R - d) ** 2)
    g = flat_geometry(Flat(kind="rounded", depth=d, length=ratio * l0), R, reduced=False)
    phi = np.linspace(-1.1 * g.half_angle, 1.1 * g.half_angle, 45)
    got = np.array([flat_drop(p, R, g.code, d, g.half_angle) for p in phi])
    want = ac.support_drop(lambda psi: contour(g, psi), phi, R, g.half_angle)
    assert np.max(np.abs(got - want)) < 1e-12
    # the crude excitation, the depth at the nominal contact point, is the contour's
    depth = np.array([profile_depth(p, R, g.code, d, g.half_angle) for p in phi])
    assert np.max(np.abs(depth - (R - contour(g, phi)))) < 1e-15
    assert np.all(depth >= got - 1e-15)       # the wheel never sinks deeper than the flat


def test_hertz_runs_on_the_trajectory_at_low_speed():
    """At 10 km/h, wherever the wheel is in contact, the excitation recovered from the
    result, delta - (F / C_H)^(2/3), is the corner-pivot trajectory (measured 7e-17 m)."""
    m = Model().replace(model="hertz", kind="new", speed=10 / 3.6)
    ds = simulate(m)
    F = ds.contact_force.values
    delta = (ds.wheel_displacement - ds.rail_displacement).values
    on = F > 0
    s = delta[on] - (F[on] / hertz_constant(m.contact, R)) ** (2 / 3)
    phi = (ds.x.values[on] - ds.attrs["x_impact"]) / R
    assert np.max(np.abs(s - ac.new_flat_trajectory(phi, R, 0.9e-3))) < 1e-12
    assert np.max(s) == pytest.approx(0.9e-3, rel=2e-3)       # the flat's centre was met


# ---------------------------------------------------------------- fast against direct
#: fast vs direct peak force [%], measured: hertz rounded 50 km/h -0.026, hertz-profile new
#: 50 km/h +0.015, half-space rounded 50 km/h -0.046 and new 150 km/h +0.021, Winkler with
#: the time-preserving mapping new 150 km/h (below); the issue asks for 0.5 %
FAST_DIRECT = [("hertz", "rounded", 50), ("hertz-profile", "new", 50),
               ("halfspace", "rounded", 50), ("halfspace", "new", 150)]
PEAK_TOL_PCT = 0.1


def _case(model, kind, kmh, **over):
    m = Model().replace(model=model, kind=kind, speed=kmh / 3.6, **over)
    if model == "halfspace" and kind == "new":
        m = m.replace(half_window=0.039)
    return m


@pytest.fixture(scope="module")
def fast_and_direct():
    out = {}
    for case in FAST_DIRECT:
        m = _case(*case)
        out[case] = (simulate(m), simulate_direct(m))
    m = _case("winkler", "new", 150, mapping="time-preserving")
    out["time-preserving"] = (simulate(m), simulate_direct(m))
    return out


@pytest.mark.parametrize("case", FAST_DIRECT + ["time-preserving"],
                         ids=lambda c: c if isinstance(c, str) else "-".join(map(str, c)))
def test_fast_agrees_with_direct_for_every_model(fast_and_direct, case):
    fast, direct = fast_and_direct[case]
    pf, pd = fast.contact_force.max().item(), direct.contact_force.max().item()
    assert abs(pf - pd) <= PEAK_TOL_PCT / 100 * pf
    assert pf > 1.5 * P                                         # an impact happened
    diff = np.abs(fast.contact_force.values - direct.contact_force.values).max()
    assert diff <= 0.5e-2 * pf                                  # measured 0.12-0.22 %


def test_halfspace_result_carries_area_and_peak_pressure(fast_and_direct):
    """Before the flat arrives the patch is the smooth wheel's: the peak pressure is Hertz's
    p0 of the current force (measured +0.2 %), the area Hertz's pi a^2 plus the elements cut
    by the edge (+4 % at 1 mm); at the impact both grow.  The fast kernel's area and peak
    pressure agree with the direct solver's."""
    _, direct = fast_and_direct[("halfspace", "rounded", 50)]
    ct = Model().replace(model="halfspace").contact
    x = direct.x.values
    before = x < direct.attrs["x_impact"] - 0.15
    F = direct.contact_force.values[before]
    a = (3 * F * R / (4 * ct.bedding_stiffness)) ** (1 / 3)
    p0 = 3 * F / (2 * np.pi * a * a)
    assert np.max(np.abs(direct.peak_pressure.values[before] / p0 - 1)) < 5e-3
    area = direct.contact_area.values[before] / (np.pi * a * a) - 1
    assert np.all((area > 0) & (area < 0.08))
    assert direct.peak_pressure.attrs["units"] == "Pa" and direct.contact_area.attrs["units"] == "m2"
    # the fast kernel's outputs (assembled as simulate assembles them)
    m = _case("halfspace", "rounded", 50)
    g = prepare_greens(m)
    st = prepare_steady(m, g)
    asm = assemble_steady(m, g, st)
    status, step = run_fast(*asm.kernel_args())
    assert status == 0
    fill_steady(asm, st, step)
    i = int(np.argmax(asm.out.force[:, 0]))                  # the one wheel: column 0
    peak = asm.out.peak_pressure[:, 0]
    assert peak[i] == pytest.approx(direct.peak_pressure.values[i], rel=2e-3)
    assert np.max(peak) > 1.1 * np.max(direct.peak_pressure.values[before])
    assert np.all(asm.out.contact_area[:, 0] > 0)


# ---------------------------------------------------------------- the smooth wheel, rolling
def test_the_round_wheels_steady_state_is_the_same_for_every_model():
    """By construction: on the smooth wheel all models follow Hertz's law.  At 150 km/h, near
    the wheel-on-track resonance, the sleeper-passing force of the Hertz spring differs from
    the bedding's by at most 4 N, the half-space's by 22 N (1.9e-4 P: its approach differs
    from Hertz's by 1e-4); the steady state is cached per model."""
    base = Model().replace(speed=150 / 3.6)
    g = prepare_greens(base)
    ref = prepare_steady(base, g)
    keys = {str(steady_key(base, g))}
    for model, tol in (("hertz", 8.0), ("halfspace", 45.0)):
        m = base.replace(model=model)
        st = prepare_steady(m, g)
        keys.add(str(steady_key(m, g)))
        assert np.max(np.abs(st.contact_force - ref.contact_force)) < tol
    assert len(keys) == 3
    assert np.ptp(ref.contact_force) > 0.1 * P          # the sleeper passing is there


# ---------------------------------------------------------------- what is refused
def test_bad_combinations_are_refused_with_the_field_and_range():
    with pytest.raises(ParameterError, match="Flat.mapping = 'paper'.*'hertz'"):
        Model().replace(model="hertz", mapping="paper")
    with pytest.raises(ParameterError, match=r"Contact.model = 'elastic' is not one of"):
        Model().replace(model="elastic")
    with pytest.raises(ParameterError, match=r"Contact.element_size = 0.0002 m gives 251 x 151"):
        Model().replace(model="halfspace", element_size=2e-4)
    with pytest.raises(ParameterError, match=r"Contact.half_width = 0.05 m must be shorter"):
        Model().replace(model="halfspace", rail_transverse_radius=0.04, half_width=0.05)
    with pytest.raises(ParameterError, match="flat rail head under a flat tread"):
        Model().replace(model="halfspace", rail_transverse_radius=0.0)
    with pytest.raises(ParameterError, match="spring forces.*'hertz' has none"):
        simulate(Model().replace(model="hertz"), spring_forces=True)


def test_the_window_rule_follows_the_contact_models_wheel():
    """A new flat's corners lie l0*/2 = 20.1 mm from its centre on the reduced wheel, l0/2 =
    28.5 mm on the true wheel of the half-space; the Hertz springs need no window."""
    fl = [Flat(kind="new", depth=0.9e-3)]
    for model, half in (("winkler", 0.0201), ("halfspace", 0.0285)):
        need, _ = window_needed(fl, R, Model().replace(model=model).contact)
        assert need - 2e-3 == pytest.approx(half, abs=1e-4)
    assert window_needed(fl, R, Model().replace(model="hertz").contact) == (0.0, 0.0)
    # a window the user chose (the default is sized automatically)
    with pytest.raises(ParameterError, match="true wheel"):
        simulate(Model().replace(model="halfspace", kind="new", half_window=0.026))


# ---------------------------------------------------------------- the figure and the command line
def test_contact_models_figure_saves_reads_back_and_shows_the_mapping(tmp_path, capsys):
    """`wheelrail figure contact-models` on a reduced grid: five studies in one file, read back
    by --from; at 140 km/h the bedding with the paper's mapping lies below the time-preserving
    one for both flats (its flat passes sqrt(2) times too slowly: measured 196.8 against
    264.1 kN rounded, 259.1 against 297.5 kN new over 40 positions)."""
    import xarray as xr

    from wheelrail.cli import main
    from wheelrail.figures import CONTACT_SERIES

    save, png = tmp_path / "cm.nc", tmp_path / "cm.png"
    assert main(["figure", "contact-models", "--speeds", "140", "--positions", "1",
                 "--workers", "1", "--quiet", "--save", str(save), "--out", str(png)]) == 0
    assert png.stat().st_size > 20000
    with xr.open_dataset(save) as f:
        ds = f.load()
    assert list(ds["contact"].values) == list(CONTACT_SERIES)
    top = ds["max_force"].max("position").isel(depth=0, speed=0)
    for flat in ("rounded", "new"):
        paper = float(top.sel(contact="winkler paper", flat=flat))
        kept = float(top.sel(contact="winkler time-preserving", flat=flat))
        assert paper < 0.95 * kept
    capsys.readouterr()
    assert main(["figure", "contact-models", "--from", str(save), "--out",
                 str(tmp_path / "again.png")]) == 0
    assert "halfspace" in capsys.readouterr().out
    # a study of one model is not one of the figure's
    one = tmp_path / "winkler.nc"
    assert main(["sweep", "--speeds", "140", "--positions", "1", "--workers", "1", "--quiet",
                 "--out", str(one)]) == 0
    assert main(["figure", "contact-models", "--from", str(one), "--out",
                 str(tmp_path / "no.png")]) == 2
    assert "not a contact-models study" in capsys.readouterr().err


def test_the_command_line_takes_contact_and_mapping(capsys):
    from wheelrail.cli import main

    assert main(["run", "--contact", "hertz-profile", "--json"]) == 0
    assert main(["run", "--mapping", "paper", "--contact", "halfspace"]) == 2
    err = capsys.readouterr().err
    assert "--mapping paper: applies to the Winkler bedding only" in err
    assert main(["run", "--mapping", "time-preserving", "--contact", "halfspace", "--json"]) == 0
    assert "run-in" not in capsys.readouterr().err          # the wheel keeps its circumference


def test_summary_and_run_name_the_contact_model(capsys):
    """What a person reads says which contact model ran, and the half-space's pressure."""
    from wheelrail import cli

    assert cli.main(["run", "--contact", "halfspace", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["contact_model"] == "halfspace" and s["flat_mapping"] == "time-preserving"
    # the run passes the preload on the smooth wheel and the impact's higher forces: at
    # least Hertz's peak pressure and contact area under P (area within the 4 % that whole
    # elements add at 1 mm, pressure within its 0.17 % discretisation error)
    ct = Model().replace(model="halfspace").contact
    a, b, p0, _ = ac.hertz_ellipse(R, ct.rail_transverse_radius, ct.bedding_stiffness, P)
    assert s["max_peak_pressure_MPa"] > 0.99 * p0 / 1e6
    assert s["max_contact_area_mm2"] > 0.95 * math.pi * a * b * 1e6
    assert cli.main(["run", "--mapping", "paper"]) == 0
    assert "model             winkler bedding, the paper's mapping of the flat" in (
        capsys.readouterr().out)
    assert cli.main(["run", "--contact", "halfspace"]) == 0
    assert "model             halfspace contact (on the true wheel" in capsys.readouterr().out


