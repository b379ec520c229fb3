"""Convergence of the peak force: each refinement of a numerical setting changes it < 0.5 %.

The paper's Figure 7 cases (rounded flat 0.9 mm x 100 mm, impact position 0.2) at 50 and
150 km/h, and the new flat at 150 km/h (sharp corners, loss of contact).  Each setting is
refined from its default by the factor the issue's convergence table asks for.
"""

import pytest

from wheelrail import Model, simulate, summary
from wheelrail.greens import moving_greens
from wheelrail.assembly import max_time_step

CASES = {
    "rounded-50": Model().replace(speed=50 / 3.6),
    "rounded-150": Model().replace(speed=150 / 3.6),
    "new-150": Model().replace(speed=150 / 3.6, kind="new"),
}

REFINEMENTS = {
    "time_step": dict(time_step=1e-5),
    # the table of excitation positions refines with the mesh (4 per element)
    "elements_per_bay": dict(elements_per_bay=16, n_positions=64),
    "n_positions": dict(n_positions=64),
    "spring_spacing": dict(spring_spacing=5e-5),
    "greens_duration": dict(greens_duration=0.06),
    "run_in": dict(run_in=2.3),
}


def _warm(models):
    """Compute the Green's functions of all speeds of one track/dt setting in one integration."""
    by_setting = {}
    for m in models:
        r = m.run
        by_setting.setdefault((m.track, r.time_step, r.greens_duration, r.n_positions), set()).add(r.speed)
    for (track, dt, dur, npos), speeds in by_setting.items():
        moving_greens(track, sorted(speeds), dt, dur, npos)


@pytest.fixture(scope="module")
def peaks():
    models = {(c, None): m for c, m in CASES.items()}
    for c, m in CASES.items():
        for name, over in REFINEMENTS.items():
            models[(c, name)] = m.replace(**over)
    _warm(models.values())
    return {k: summary(simulate(m))["max_force_kN"] for k, m in models.items()}


@pytest.mark.parametrize("setting", list(REFINEMENTS))
@pytest.mark.parametrize("case", list(CASES))
def test_refinement_changes_peak_by_less_than_half_a_percent(peaks, case, setting):
    base = peaks[(case, None)]
    fine = peaks[(case, setting)]
    assert abs(fine - base) / base < 5e-3, f"{case}: {setting} {base:.2f} -> {fine:.2f} kN"


def test_too_few_positions_per_element_are_rejected():
    from wheelrail.errors import ParameterError

    with pytest.raises(ParameterError, match=r"Run.n_positions = 32 .*per beam element.*valid range \[64"):
        Model().replace(elements_per_bay=32)


def test_largest_accepted_time_step_is_accurate():
    """At the largest time step that check_time_step accepts, still within 0.5 % of dt = 1e-5 s."""
    m = CASES["new-150"]
    coarse = m.replace(time_step=max_time_step(m))
    fine = m.replace(time_step=1e-5)
    a = summary(simulate(coarse))["max_force_kN"]
    b = summary(simulate(fine))["max_force_kN"]
    assert abs(a - b) / b < 5e-3
