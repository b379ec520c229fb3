"""The run plan of a model from Python (:mod:`wheelrail.plan.policy`): the same run-in,
run-out and contact window as the command line gives the same model.

The numbers asserted come from the geometry: an extra flat at the arc length s after the
main flat hits s after the impact position, and its earlier hit lies 2 pi R - s before it
(the run-in must start 0.5 m after that hit); a new flat of depth d is a chord of the
reduced wheel R/2 (paper eq. 1).
"""

import math

import pytest

from wheelrail import Model, Wheel
from wheelrail.cli import build_parser
from wheelrail.cli.build import build_model
from wheelrail.errors import ParameterError
from wheelrail.model.flats import Flat
from wheelrail.model.irregularities import ExtraFlat, Irregularities, RailJoint
from wheelrail.model.parameters import Run
from wheelrail.plan.policy import choose_window, cover_run, fit_run_in

R = 0.45               # default wheel radius [m]
X_IMPACT = 0.2 * 0.65  # default impact position x sleeper spacing [m]
RUN_OUT = 0.3          # default run-out [m]
ARC = 1.4              # arc length [m] from the main flat to the extra flat


def _cli(*argv, **kwargs):
    """The model that ``wheelrail run ARGV`` would run."""
    return build_model(build_parser().parse_args(["run", *argv]), **kwargs)[0]


def _extra_flat_model():
    """The default model with an extra flat ARC metres on, built from Python: its run-in
    from :func:`fit_run_in`, its run-out from :func:`cover_run`."""
    irr = Irregularities(extra_flats=[ExtraFlat(angle=ARC / R)])
    run_in = fit_run_in(Flat(), R, irr)
    return cover_run(Model(run=Run(run_in=run_in), irregularities=irr))


def test_extra_flat_gets_the_run_in_and_run_out_of_the_command_line():
    model = _extra_flat_model()
    # the earlier hit lies 2 pi R - ARC before the impact; 0.5 m margin; whole decimetres
    free = 2 * math.pi * R - ARC - 0.5
    assert model.run.run_in == pytest.approx(math.floor(free * 10) / 10) == pytest.approx(0.9)
    # the run goes on the default run-out after the extra flat's impact, ARC after x_impact
    assert model.run.run_out == pytest.approx(ARC + RUN_OUT)
    cli = _cli("--extra-flat", f"angle={ARC / R!r}")
    assert (cli.run.run_in, cli.run.run_out) == (model.run.run_in, model.run.run_out)


def test_the_model_of_a_fitted_run_in_is_valid_and_the_default_is_not():
    irr = Irregularities(extra_flats=[ExtraFlat(angle=ARC / R)])
    with pytest.raises(ParameterError, match="Run.run_in"):
        Model(irregularities=irr)
    assert fit_run_in(Model(run=Run(run_in=0.1), irregularities=irr)) == pytest.approx(0.9)


def test_a_run_in_that_fits_stays():
    # one flat: 2 pi R - 0.5 m = 2.33 m free, more than the default 2 m
    assert fit_run_in(Flat(), R) == 2.0
    assert fit_run_in(Flat(), R, run_in=1.3) == 1.3


def test_a_wheel_too_small_for_the_run_in_is_not_fitted():
    # R = 0.3 m: one turn leaves 2 pi 0.3 - 0.5 = 1.38 m, less than 2 m, with no extra flat
    with pytest.raises(ParameterError, match="main flat alone leaves 1.385 m"):
        fit_run_in(Flat(), 0.3)
    # an extra flat 0.05 m short of a full turn leaves 0.05 - 0.5 < 0.1 m: none fits
    irr = Irregularities(extra_flats=[ExtraFlat(angle=(2 * math.pi * R - 0.05) / R)])
    with pytest.raises(ParameterError, match="Run.run_in"):
        fit_run_in(Flat(), R, irr)


def test_a_rail_joint_is_covered_at_every_impact_position_as_the_command_line_does():
    joint = RailJoint(position=3.0, length=0.4, depth=1e-3)
    model = Model(irregularities=Irregularities(rail_joints=[joint]))
    # at the first position (x_impact = 0) the far end 3.2 m lies 3.2 m after the impact
    covered = cover_run(model, positions=[0.0, 0.5])
    assert covered.run.run_out == pytest.approx(3.2 + RUN_OUT)
    cli = _cli("--rail-joint", "x=3,length=0.4,depth=1e-3", positions=[0.0, 0.5])
    assert cli.run.run_out == covered.run.run_out
    # at the model's own position x_impact = 0.13 m
    assert cover_run(model).run.run_out == pytest.approx(3.2 - X_IMPACT + RUN_OUT)
    plain = Model()                   # no discrete irregularity: the model itself
    assert cover_run(plain, positions=[0.0, 0.5]) is plain
    with pytest.raises(ParameterError, match="after the run's end"):
        cover_run(model, extend=False)


def test_a_default_window_is_widened_for_a_deep_new_flat_and_a_chosen_one_is_checked():
    depth = 2e-3
    rs = R / 2
    half_length = math.sqrt(rs ** 2 - (rs - depth) ** 2)   # 29.9 mm, more than 25 mm
    model = Model(flat=Flat(kind="new", depth=depth))
    wider, note = choose_window(model)
    assert wider.contact.half_window > half_length > model.contact.half_window
    assert note.startswith("contact window widened to a' = ")
    assert _cli("--flat", "new", "--depth", "2").contact.half_window == wider.contact.half_window
    with pytest.raises(ParameterError, match="Contact.half_window"):
        choose_window(model, chosen=True)
    # a study's deeper flat: the round wheel's window must hold it too
    with pytest.raises(ParameterError, match="too short for a new flat 2 mm deep"):
        choose_window(Model(flat=Flat(kind="none")), [depth], chosen=True)
    same, none = choose_window(Model(wheel=Wheel()))
    assert none is None and same.contact == Model().contact
