"""The kernels as Python: the pipeline on a tiny model, run again with numba's JIT disabled.

``make test-nojit`` runs the tests marked ``nojit`` (this module) with
``NUMBA_DISABLE_JIT=1``: every kernel of :mod:`wheelrail.core` (the Green's functions'
Newmark steps, the fast and the direct time stepping, the steady state, every contact model
through the generic functions of :mod:`wheelrail.core.contact`) then runs as the Python it
is written in, which the compiled runs never execute.  The ordinary test run checks the
compiled kernels on the same tiny model, with the same tolerances.

The tiny model: 33 sleeper bays of 2 beam elements, Green's functions of 10 ms at 4
positions per bay, a time step of 40 us, 0.3 m of run-in; a rounded flat 0.9 mm x 100 mm
(the default), 50 km/h.  Measured values are in the comments, tolerances about twice them.
"""

import os

import numpy as np
import pytest

from wheelrail import Model, Run, Track, simulate, simulate_direct
from wheelrail.contact.rules import static_approach
from wheelrail.core import contact as contact_interface
from wheelrail.core.stepping import run_fast
from wheelrail.solvers.fast import prepare_greens, prepare_steady

pytestmark = pytest.mark.nojit

#: whether numba's JIT is disabled in this process (``make test-nojit``)
JIT_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0")

MODELS = ("winkler", "hertz", "hertz-profile", "halfspace")


def tiny(**fields) -> Model:
    """The tiny model of the module docstring, with ``fields`` replaced."""
    m = Model(track=Track(n_bays=33, elements_per_bay=2),
              run=Run(time_step=4e-5, greens_duration=0.01, n_positions=4, run_in=0.3,
                      run_out=0.1))
    return m.replace(**fields) if fields else m


def _model(name: str) -> Model:
    # the half-space on 2.5 mm elements: 21 x 13 of them, a few in contact
    return tiny(model=name, element_size=2.5e-3) if name == "halfspace" else tiny(model=name)


@pytest.fixture(scope="module")
def greens(isolated_greens_cache):
    """The tiny model's Green's functions, computed by this process (its own cache)."""
    m = tiny()
    return m, prepare_greens(m, cache=isolated_greens_cache)


def test_the_kernels_run_as_the_environment_asks():
    """With NUMBA_DISABLE_JIT=1 the kernels are the Python functions (nothing compiled),
    otherwise numba dispatchers."""
    assert hasattr(run_fast, "py_func") is not JIT_DISABLED
    assert hasattr(contact_interface.solve_monotone, "py_func") is not JIT_DISABLED


@pytest.mark.parametrize("name", MODELS)
def test_every_model_carries_the_static_load_near_hertzs_approach(name):
    """The static approach of each model under P through the generic functions is Hertz's,
    (4/3) E* sqrt(R) delta^1.5 = P (measured: bedding 6.7e-5, Hertz springs exact,
    half-space on 2.5 mm elements 9.5e-4), and a larger load needs a larger approach."""
    m = _model(name)
    ct, R, P = m.contact, m.wheel.radius, m.wheel.preload
    e_star = ct.youngs_modulus / (2 * (1 - ct.poisson_ratio ** 2))
    hertz = (P / (4 / 3 * e_star * np.sqrt(R))) ** (2 / 3)
    d = static_approach(ct, R, P)
    assert abs(d / hertz - 1) < {"winkler": 2e-4, "halfspace": 2e-3}.get(name, 1e-13)
    assert static_approach(ct, R, 1.5 * P) > d


@pytest.mark.parametrize("name", MODELS)
def test_a_short_run_of_every_model_meets_the_flat(greens, name):
    """The fast solver (steady start) with each model, rounded flat at 50 km/h: the impact
    is there (peak 1.70 P bedding, 1.73 P Hertz, 1.86 P Hertz on the profile, 1.71 P
    half-space, measured), the force finite and never negative, the contact length 0
    exactly where the force is."""
    _, g = greens
    m = _model(name)
    ds = simulate(m, greens=g, cache=False)
    F, a = ds.contact_force.values, ds.contact_length.values
    assert np.all(np.isfinite(F)) and F.min() >= 0.0
    assert 1.6 < F.max() / m.wheel.preload < 2.0
    assert np.array_equal(F > 0, a > 0)


def test_the_fast_solver_agrees_with_the_direct_one(greens):
    """The fast and the direct solver on the tiny track from static equilibrium 0.3 m before
    the impact, the bedding, rounded flat at 50 km/h: peak forces within 0.1 % (measured
    -0.024 %; the other models against the direct solver: tests/test_contact_models.py)."""
    _, g = greens
    m = tiny(start="static")
    Ff = simulate(m, greens=g, cache=False).contact_force.values
    Fd = simulate_direct(m).contact_force.values
    assert np.all(np.isfinite(Fd))
    assert abs(Ff.max() / Fd.max() - 1) < 1e-3


def test_the_steady_state_carries_the_preload(greens):
    """The round wheel's periodic steady state on the tiny track: converged, and its mean
    force is the preload within 0.5 % (measured: residual 6e-4 N, mean -0.034 % of P, a
    sleeper-passing swing of 2.6 kN)."""
    m, g = greens
    st = prepare_steady(m, g, cache=False)
    assert st.residual < 0.01
    assert abs(st.mean_force / m.wheel.preload - 1) < 7e-4
    assert np.ptp(st.contact_force) > 1e3


def test_a_static_start_settles_at_the_preload(greens):
    """From static equilibrium the round wheel starts at F = P exactly and stays near it
    (the sleeper-passing response of the tiny track over 1.2 m, measured 1.4 % of P)."""
    m, g = greens
    s = m.replace(kind="none", start="static", impact_position=0.0, run_in=1.2)
    F = simulate(s, greens=g, cache=False).contact_force.values
    P = m.wheel.preload
    assert F[0] == pytest.approx(P, rel=1e-9)
    assert np.max(np.abs(F / P - 1)) < 0.03
