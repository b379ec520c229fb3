"""What a run needs of the machine: its memory and time, estimated before any heavy work.

:func:`estimate` gives the memory and time of one run of a model (the kernel's steps and
convolution lags, the direct solver's degrees of freedom, the Green's functions, the
roughness table, the contact model's own cost); :func:`check_resources` refuses a run that
needs more than its :class:`Limits` allow, saying what to change.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

from ..contact.registry import contact_law
from ..errors import ParameterError
from ..model.parameters import Model

__all__ = ["physical_memory", "Limits", "Estimate", "estimate", "check_resources"]


def physical_memory() -> float:
    """Physical memory of this machine [bytes] (8 GiB where it cannot be read)."""
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return 8.0 * 2 ** 30


@dataclass(frozen=True)
class Limits:
    """How much one run may take; :func:`check_model` refuses a model that needs more.

    Attributes
    ----------
    memory : float, bytes
        Memory of one run's arrays (kernel history and tables, outputs, spring forces, the
        Green's-function integration).  Default 4 GiB, or half of this machine's physical
        memory where that is less.
    seconds : float, s
        Estimated time of one run's time stepping plus its Green's functions on one core.
        Default 120 s (the paper's default case takes 0.04 s plus 3 s for its Green's
        functions).
    study_memory : float, bytes
        Memory of a whole parameter study (:func:`wheelrail.studies.sweep`): its grid and
        results, the Green's-function tables of all its speeds and track variants and its
        local worker processes together.  Default half of this machine's physical memory.
    study_seconds : float, s
        Estimated wall-clock time of a whole parameter study with its workers.  Default 24 h.
    """

    memory: float = field(default_factory=lambda: min(4.0 * 2 ** 30, 0.5 * physical_memory()))
    seconds: float = 120.0
    study_memory: float = field(default_factory=lambda: 0.5 * physical_memory())
    study_seconds: float = 86400.0

    def __post_init__(self):
        import numbers

        for f in self.__dataclass_fields__:
            v = getattr(self, f)
            if (isinstance(v, bool) or not isinstance(v, numbers.Real)
                    or not (math.isfinite(v) and v > 0)):
                raise ParameterError(f"Limits.{f} = {v!r} is outside the valid range (0, inf)",
                                     field=f"Limits.{f}")


@dataclass(frozen=True)
class Estimate:
    """What one run of a model costs, estimated before any work (:func:`estimate`).

    Attributes
    ----------
    n_steps : int
        Time steps of the run.
    n_lags : int
        Samples of each moving Green's function (the convolution length).
    memory : float, bytes
        Largest memory of one stage (Green's functions or time stepping).
    seconds : float, s
        Time of the Green's functions (when not cached) plus the time stepping, on one core.
    greens_memory : float, bytes
        Memory of the Green's-function integration for this speed (0 for the direct solver);
        an integration of several speeds at once takes this much per speed.
    greens_seconds : float, s
        The part of ``seconds`` that the Green's-function integration takes (0 for the direct
        solver); one integration serves every speed of a track.
    """

    n_steps: int
    n_lags: int
    memory: float
    seconds: float
    greens_memory: float = 0.0
    greens_seconds: float = 0.0


#: measured on the development machine (benchmarks/bench_single.py): time per step and
#: convolution lag of the fast kernel [s], per step of the direct kernel and degree of
#: freedom [s], per Green's-function step and excitation position at 70 bays x 8 elements [s]
_SECONDS_PER_STEP_LAG = 2.5e-9
_SECONDS_PER_DIRECT_STEP_DOF = 4e-8
_SECONDS_PER_GREENS_STEP_COLUMN = 5e-5
#: measured likewise (a contact model's own cost: ContactLaw.cost_seconds): the roughness
#: table per point and source [s] with its peak memory per point [bytes] while it is
#: evaluated (a 10 um defect: 310 ns, 33 bytes)
_SECONDS_PER_ROUGHNESS_POINT = 3.5e-7
_BYTES_PER_ROUGHNESS_POINT = 40.0
#: copies of the spring forces a run holds at once (the kernel's output; tests/test_resources.py
#: measures the fast solver's peak within 25 % of this)
_SPRING_COPIES = 1
#: the spring forces' share more that writing the result to NetCDF-4 holds at once (zlib
#: chunks and HDF5 buffers; measured above the run's own peak: 0.10 GiB for 0.56 GiB of
#: spring forces at 42 m)
_NETCDF_SPRING_COPIES = 0.25


def _roughness_cost(model: Model) -> tuple[float, float]:
    """Memory [bytes] and time [s] of the roughness table (and spectrum realisations)."""
    irr = model.irregularities
    if not irr.has_roughness:
        return 0.0, 0.0
    from ..model.irregularities.sources import SpectrumRoughness
    from ..model.irregularities.table import table_spacing

    ct, r = model.contact, model.run
    dx = table_spacing(model)
    span = min(r.run_in + r.run_out + 2 * ct.half_window + 6 * ct.spring_spacing, 1e18)
    n_table = min(span / dx, 1e18) + 1
    n_sources = max(1, len(irr.rail_roughness) + len(irr.wheel_roughness) + len(irr.rail_joints)
                    + len(irr.rail_defects) + (irr.out_of_roundness is not None))
    memory = _BYTES_PER_ROUGHNESS_POINT * n_table
    # a spectrum is realised by one inverse FFT over its period at the table spacing
    periods = [s.length for s in irr.rail_roughness if isinstance(s, SpectrumRoughness)]
    periods += [2 * math.pi * model.wheel.radius for s in irr.wheel_roughness
                if isinstance(s, SpectrumRoughness)]
    for period in periods:
        memory = max(memory, 8.0 * 4 * min(period / dx, 1e18))
    return memory, _SECONDS_PER_ROUGHNESS_POINT * n_table * n_sources


def estimate(model: Model, *, solver: str = "fast", spring_forces: bool = False,
             netcdf: bool = False) -> Estimate:
    """Steps, memory [bytes] and time [s] that one run of ``model`` needs (no heavy work).

    Parameters
    ----------
    model : Model
    solver : str
        ``"fast"`` or ``"direct"``.
    spring_forces : bool
        Whether the force of every spring at every step is stored.
    netcdf : bool
        Whether the result is then written to NetCDF (``wheelrail run --out``), which holds
        buffers of its own while the result is still in memory.
    """
    r, tr = model.run, model.track
    # bounded, so that a speed or time step of 1e-320 gives an estimate, not an OverflowError
    n_steps = int(math.ceil(min((r.run_in + r.run_out) / r.speed / r.time_step, 1e18))) + 1
    n_lags = int(round(min(r.greens_duration / r.time_step, 1e18))) + 1
    n_springs = model.contact.n_springs
    copies = _SPRING_COPIES + (_NETCDF_SPRING_COPIES if netcdf else 0.0)
    outputs = 8.0 * n_steps * (8 + (copies * n_springs if spring_forces else 0))
    n_elements = tr.n_bays * tr.elements_per_bay
    rough_memory, rough_seconds = _roughness_cost(model)
    contact_seconds = contact_law(model.contact).cost_seconds(model.contact, n_steps)
    if solver == "direct":
        n_dof = 3 * n_elements
        memory = outputs + 8.0 * n_steps * 9 + 8.0 * n_dof * 40 + rough_memory
        seconds = _SECONDS_PER_DIRECT_STEP_DOF * n_steps * n_dof + contact_seconds + rough_seconds
        return Estimate(n_steps, 0, memory, seconds)
    kernel = 8.0 * (12 * (n_steps + n_lags) + 2 * (r.n_positions + 1) * n_lags)
    # the integration reads out every position at every lag: element DOFs, shape values
    greens = 8.0 * 11 * r.n_positions * n_lags
    scale = n_elements / (70 * 8)
    greens_seconds = _SECONDS_PER_GREENS_STEP_COLUMN * scale * n_lags * r.n_positions
    seconds = (_SECONDS_PER_STEP_LAG * n_steps * n_lags + greens_seconds + contact_seconds
               + rough_seconds)
    return Estimate(n_steps, n_lags, max(outputs + kernel + rough_memory, greens), seconds,
                    greens_memory=greens, greens_seconds=greens_seconds)


def _gb(x: float) -> str:
    return f"{x / 2 ** 30:.3g} GiB"


def check_resources(model: Model, limits: Limits | None = None, *, solver: str = "fast",
                    spring_forces: bool = False, netcdf: bool = False) -> Estimate:
    """Raise ParameterError if one run of ``model`` needs more than ``limits`` allow.

    The message gives the estimate, the limit and what to change.

    Parameters
    ----------
    model : Model
    limits : Limits, optional
        Default :class:`Limits`.
    solver : str
        ``"fast"`` or ``"direct"``.
    spring_forces : bool
        Whether the spring forces are stored.
    netcdf : bool
        Whether the result is then written to NetCDF (see :func:`estimate`).

    Returns
    -------
    Estimate
    """
    limits = Limits() if limits is None else limits
    est = estimate(model, solver=solver, spring_forces=spring_forces, netcdf=netcdf)
    r = model.run
    what = (f"{est.n_steps} time steps (run_in + run_out = {r.run_in + r.run_out:g} m at "
            f"{r.speed:g} m/s with dt = {r.time_step:g} s)")
    if est.n_lags:
        what += f" and Green's functions of {est.n_lags} samples (greens_duration / dt)"
    fixes = ("shorten the run (Run.run_in, Run.run_out), raise the speed or the time step "
             "(Run.time_step, --dt), shorten the Green's functions (Run.greens_duration)")
    if spring_forces:
        what += (f", the force of each of {model.contact.n_springs} contact springs at every "
                 f"step" + (" and its NetCDF write" if netcdf else ""))
        fixes += " or do not store the spring forces (--springs)"
    hint = contact_law(model.contact).resource_hint(model.contact)
    if hint is not None:
        what += f", {hint[0]}"
        fixes += f", {hint[1]}"
    if model.irregularities.has_roughness:
        from ..model.irregularities.table import table_spacing

        what += (f", a roughness table at {table_spacing(model):.3g} m spacing (32 points per "
                 f"shortest wavelength or defect length)")
        fixes += (", use longer roughness wavelengths or defects, or a shorter spectrum "
                  "realisation (length)")
    if est.memory > limits.memory:
        raise ParameterError(
            f"the run needs about {_gb(est.memory)} of memory, more than the limit of "
            f"{_gb(limits.memory)}: {what}; {fixes}, or raise the limit "
            f"(Limits(memory=...), --max-memory)")
    if est.seconds > limits.seconds:
        raise ParameterError(
            f"the run would take about {est.seconds:.3g} s on one core, more than the limit of "
            f"{limits.seconds:g} s: {what}; {fixes}, or raise the limit "
            f"(Limits(seconds=...), --max-time)")
    return est
