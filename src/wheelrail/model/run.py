"""The run's settings: speed, time step, impact position, run-in and run-out, start.

Every quantity is in SI units; each field carries its unit, its symbol in the paper and its
valid range (:mod:`wheelrail.model.validation`).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from .validation import coerce_enum, param, validate

__all__ = ["Start", "Run"]


class Start(str, enum.Enum):
    """How a run starts (:attr:`Run.start`)."""

    #: from the periodic steady state of the round wheel (:mod:`wheelrail.solvers.steady`): the
    #: time stepping begins shortly before the first flat enters the contact window and
    #: ends when the response has decayed back to the steady state; the rest of the
    #: stretch is the periodic solution.  A model whose combined roughness is not empty
    #: (roughness, joints, defects, out-of-roundness: nothing periodic over a bay) has no
    #: such state and starts as ``STATIC`` (noted in the result's attributes).
    STEADY = "steady"
    #: from static equilibrium under the preload at the start of the run-in
    STATIC = "static"


@dataclass(frozen=True)
class Run:
    """Settings of one simulation run.

    The wheel centre travels from ``impact_position * L_S - run_in`` to
    ``impact_position * L_S + run_out``, x = 0 at a sleeper.  The wheel angle is
    phi = (x - impact_position * L_S) / R (eq. 15 with the true radius), so the flat's centre
    is at the bottom when the wheel centre stands at ``impact_position`` of a bay.

    Attributes
    ----------
    speed : float, m/s
        Train speed v.
    time_step : float, s
        Time step dt of the time stepping and of the Green's functions.
    impact_position : float, -
        Fraction of a sleeper bay, from a sleeper, where the wheel centre stands when
        phi = 0 (the flat's centre at the bottom).
    run_in : float, m
        Distance travelled from the start (static equilibrium) to the impact position.
    run_out : float, m
        Distance travelled after the impact position.
    greens_duration : float, s
        Length of the track's moving Green's functions; at least 0.01 s (shorter ones cut
        off the track's response: 0.005 s already errs by 1.7 % RMS, docs/accuracy.md).
    n_positions : int, -
        Number of excitation positions x0 per sleeper bay at which the moving Green's
        functions are tabulated (linear interpolation in between).  They vary within a beam
        element, so refine it with the mesh: at least 2 per element are required, 4 (the
        default with 8 elements per bay) keep the peak force within 0.1 % of a converged
        table.
    start : Start
        ``"steady"`` (default): the run starts from the periodic steady state of the round
        wheel, with a time step of at most ``time_step`` that makes a sleeper bay a whole
        number of steps (:func:`wheelrail.plan.timeline.run_time_step`); ``"static"``: from static
        equilibrium under the preload, ``run_in`` before the impact position, at
        ``time_step``.
    """

    # band=: train speeds 5-400 km/h (a shunting move to a high-speed line), run lengths of
    # 1 cm to 50 m, Green's functions of 10-500 ms (the time step has none: the check of
    # its contact resonance and the estimate of the run's time bound it).
    speed: float = param(50.0 / 3.6, "m/s", 0.0, 150.0, "train speed", symbol="v",
                         band=(5 / 3.6, 400 / 3.6, "km/h"))
    time_step: float = param(2e-5, "s", 0.0, 1e-3, "time step", symbol="dt")
    impact_position: float = param(0.2, "-", 0.0, 1.0, "impact position in a bay", lo_open=False, hi_open=True)
    run_in: float = param(2.0, "m", 0.0, 100.0, "run-in distance",
                          band=(0.1, 50.0, "m"))
    run_out: float = param(0.3, "m", 0.0, 100.0, "run-out distance",
                           band=(0.01, 50.0, "m"))
    greens_duration: float = param(0.04, "s", 0.01, 2.0, "Green's function length", lo_open=False,
                                   band=(0.01, 0.5, "s"))
    n_positions: int = param(32, "-", 2, 1024, "excitation positions per bay", lo_open=False, integer=True)
    start: Start = Start.STEADY

    def __post_init__(self):
        validate(self)
        coerce_enum(self, "start", Start)
