"""The track model must be long enough for its damping.

Waves reflected at the free rail ends of the finite-element track come back into the fast
solver's moving Green's functions; every tabulated impulse sits in the same middle bay, so
they add up.  On a lightly damped track (pad damping 5 kN s/m) 70 bays gave +0.66 % in the
peak force against the direct solver.  ``wheelrail.track.ends.check_ends`` estimates the reflected
part from the track's Floquet waves (decay per bay and group velocity) before any work and
refuses with the number of bays that suffices; that number must bring the solvers into
test_direct.py's agreement.
"""

import re

import numpy as np
import pytest

import wheelrail.track.ends as ends
from wheelrail import Model
from wheelrail.plan.checks import check_model
from wheelrail.cli import main
from wheelrail.errors import ParameterError
from wheelrail.model.parameters import Track
from wheelrail.track.ends import bay_waves
from wheelrail.solvers.verification import verify

from test_direct import PEAK_TOL_PCT, RMS_TOL_PCT

LIGHT_ARGS = ["verify", "--flat", "none", "--speed", "138", "--start", "static",
              "--set", "track.pad_damping=5e3"]


def _light(n_bays=70):
    return Model().replace(kind="none", speed=138 / 3.6, start="static", pad_damping=5e3,
                           n_bays=n_bays)


def test_free_rail_waves_are_those_of_an_euler_bernoulli_beam():
    """A rail on (almost) nothing, shear-rigid and without rotary inertia: the waves do not
    decay and advance k L_S per bay, k = (w^2 m' / EI)^(1/4)."""
    tr = Track(pad_stiffness=1e-6, pad_damping=0.0, ballast_damping=0.0,
               shear_stiffness=1e13, rotary_inertia=0.0, elements_per_bay=16)
    f = np.array([50.0, 200.0, 500.0, 1000.0])
    decay, phase = bay_waves(tr, f)
    k = (((2 * np.pi * f) ** 2) * tr.mass_per_length / tr.bending_stiffness) ** 0.25
    assert np.all(k * tr.sleeper_spacing < np.pi)
    np.testing.assert_allclose(phase, k * tr.sleeper_spacing, rtol=1e-3)
    assert np.all(decay < 1e-6)


def test_more_damping_decays_the_waves_faster():
    f = np.linspace(500.0, 2000.0, 7)
    light, paper = bay_waves(Track(pad_damping=5e3), f)[0], bay_waves(Track(), f)[0]
    assert np.all(light < paper)


def test_light_pad_damping_is_refused_before_work_with_the_bays_needed(capsys, no_heavy_work):
    code = main(LIGHT_ARGS)                       # refused before the Green's functions
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert "Track.n_bays = 70 is too few" in err, err
    need = int(re.search(r"use at least (\d+) bays", err).group(1))
    assert 70 < need <= 1000


def test_suggested_bays_bring_fast_and_direct_into_agreement(monkeypatch):
    with pytest.raises(ParameterError, match="Track.n_bays = 70") as exc:
        check_model(_light())
    need = int(re.search(r"use at least (\d+) bays", str(exc.value)).group(1))
    check_model(_light(need))
    with pytest.raises(ParameterError):
        check_model(_light(need - 1))
    r = verify(_light(need), cache=False)
    assert abs(r["max_force_diff_pct"]) <= PEAK_TOL_PCT, r
    assert r["rms_diff_pct"] <= RMS_TOL_PCT, r
    # the refusal is warranted: at 70 bays the solvers disagree beyond the tolerance
    monkeypatch.setattr(ends, "MAX_END_RETURN", 1.0)
    r70 = verify(_light(), cache=False)
    assert abs(r70["max_force_diff_pct"]) > 2 * PEAK_TOL_PCT, r70


@pytest.mark.parametrize("kmh", [20, 80, 138, 200])
@pytest.mark.parametrize("over", [{}, {"pad_stiffness": 60e6}, {"pad_stiffness": 240e6},
                                  {"ballast_stiffness": 70e6}, {"pad_damping": 10e3}])
def test_paper_track_and_its_variants_pass(over, kmh):
    """The paper's track (and the README's variants) keep their 70 bays; pad damping of
    10 kN s/m (fast against direct at 138 km/h: +0.088 %) passes too."""
    m = Model().replace(speed=kmh / 3.6, **over)
    check_model(m)
    if not over:
        got = ends.end_return(m.track, m.run.speed, m.run.greens_duration)
        assert got < ends.MAX_END_RETURN / 3


def test_check_needs_no_finite_element_solve(no_heavy_work):
    """The check reads the waves of one bay (an eigenproblem of its 4 x 4 end stiffness per
    frequency): no factorisation of the track and no table.  Its cost is in
    ``benchmarks/bench_checks.py``."""
    ends._end_waves.cache_clear()
    ends.check_ends(Model().track, 138 / 3.6, 0.04)


def test_waves_that_return_after_the_greens_functions_do_not_count():
    """40 bays: a 25 m round trip, which the waves (about 1-2.2 km/s above 400 Hz) do not
    make in 0.01 s; within 0.04 s they come back."""
    tr = Track(n_bays=40)
    assert ends.end_return(tr, 1.0, 0.01) < ends.MAX_END_RETURN / 10
    assert ends.end_return(tr, 1.0, 0.04) > ends.MAX_END_RETURN
