"""Assembly: the one place where a Model becomes the kernels' inputs.

Data flow: parameters (:class:`~wheelrail.parameters.Model`) -> assembly (this module) ->
kernel (:mod:`wheelrail.core`) -> results (:mod:`wheelrail.results`).  Both solvers call
:func:`check_model` before any heavy work, then :func:`assemble_fast` or
:func:`assemble_direct`, which build the kernel records (the namedtuples of
:mod:`wheelrail.core.records`: plain floats and arrays in SI units).  What the two solvers
share (the run, the contact, the wheel profile, the roughness, the outputs) is built by the
same code; only the track and the wheel differ: tabulated moving Green's functions and the
wheel's exact discretisation for the fast kernel, finite-element matrices along the contact
path and the wheel's Newmark matrices for the direct one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import wheel as wheel_mod
from .contact import (WINDOW_CLEARANCE, WINDOW_MARGIN, linear_contact_stiffness, round_gap,
                      static_approach, suggested_half_window, window_needed)
from .core.contact import approach_for_force
from .core.records import (ContactRecord, DirectState, FETrack, GreensTrack, NewmarkWheel,
                           OutputRecord, ProfileRecord, RoughnessRecord, RunRecord,
                           StateSpaceWheel)
from .core.roughness import sample_roughness
from .core.stepping import STATUS_EDGE, STATUS_UNSTABLE
from .errors import NumericalInstabilityError, ParameterError
from .flats import FlatGeometry, FlatKind, flat_geometry
from .greens import MovingGreens
from .track import TrackModel
from .irregularities import roughness_table
from .parameters import Model

__all__ = ["Assembly", "assemble_fast", "assemble_direct", "check_model", "check_time_step",
           "check_window", "max_time_step", "run_positions", "raise_for_status",
           "convolution_weights", "excitation_arrays", "extra_flat_arrays", "start_approach",
           "FORCE_LIMIT_FACTOR", "STEPS_PER_CONTACT_PERIOD", "END_MARGIN_BAYS"]

#: a contact force above this many times the preload is taken as numerical divergence: no
#: wheel/rail impact comes near it (the paper's largest is 2.7 P), and a run-away must be
#: caught before its contact zone spreads to the edge of the window
FORCE_LIMIT_FACTOR = 20.0

#: time steps per period of the contact resonance required by :func:`check_time_step`
STEPS_PER_CONTACT_PERIOD = 4

#: bays of track that must stay between the contact window and either end of the
#: finite-element model in the direct solver
END_MARGIN_BAYS = 5


# ----------------------------------------------------------------------------- checks
def max_time_step(model: Model) -> float:
    """Largest time step [s] accepted for the contact stiffness.

    T_c / STEPS_PER_CONTACT_PERIOD, with T_c the period of the contact mass m_W on the wheel
    stiffness k_W plus the linearised Hertz contact stiffness at twice the preload (the
    stiffest contact state of a typical impact).  The coupling of force and displacements
    is implicit, so the scheme stays stable beyond this step; the limit is one of accuracy.

    Parameters
    ----------
    model : Model
    """
    w = model.wheel
    kc = linear_contact_stiffness(model.contact, w.radius, 2.0 * w.preload)
    omega = math.sqrt((kc + w.stiffness) / w.contact_mass)
    return 2 * math.pi / omega / STEPS_PER_CONTACT_PERIOD


def check_window(model: Model) -> None:
    """Raise ParameterError if a new flat's corners do not fit in the contact window.

    The rule is :func:`wheelrail.contact.window_needed`, for the main flat and the extra
    flats together.

    Parameters
    ----------
    model : Model
    """
    flats = [model.flat] + [ef.flat for ef in model.irregularities.extra_flats]
    required, suggested = window_needed(flats, model.wheel.radius)
    a = model.contact.half_window
    if required > a:
        deepest = max(fl.depth for fl in flats if fl.kind is FlatKind.NEW)
        raise ParameterError(
            f"Contact.half_window = {a!r} m is too short for a new flat {deepest * 1e3:g} mm "
            f"deep: its corners lie {(required - WINDOW_CLEARANCE) * 1e3:.1f} mm either side of its centre "
            f"on the reduced wheel; valid range [{required * 1e3:.1f} mm, R/2); use e.g. "
            f"{suggested:g} m (--half-window {suggested * 1e3:g})")


def check_time_step(model: Model) -> None:
    """Raise ParameterError if the time step is too coarse for the contact stiffness.

    Parameters
    ----------
    model : Model
    """
    dt_max = max_time_step(model)
    dt = model.run.time_step
    if dt > dt_max:
        raise ParameterError(
            f"Run.time_step = {dt!r} s is too coarse for the contact stiffness: the contact "
            f"resonance needs at least {STEPS_PER_CONTACT_PERIOD} steps per period; valid range "
            f"(0, {dt_max:.3g}] s (use --dt {dt_max / 2:.1e} or smaller)")


def check_model(model: Model) -> None:
    """All checks that must pass before any heavy work: time step and contact window.

    Parameters
    ----------
    model : Model
    """
    check_time_step(model)
    check_window(model)


def raise_for_status(status, step, x, dt, force_limit, contact, geom, what) -> None:
    """Turn a kernel's status code into the error that tells the user what to change.

    Parameters
    ----------
    status : int
        Kernel status (:mod:`wheelrail.core.stepping`: 0 ok, 1 unstable, 2 window edge).
    step : int
        Step at which the kernel stopped.
    x : ndarray, m
        Wheel-centre positions of the steps.
    dt : float, s
    force_limit : float, N
        Force above which the run counts as unstable.
    contact : Contact
    geom : FlatGeometry
        The main flat on the reduced wheel.
    what : str
        Name of the integration for the message ("time stepping", ...).
    """
    if status == STATUS_UNSTABLE:
        raise NumericalInstabilityError(
            f"the {what} went numerically unstable at t = {step * dt:.4g} s "
            f"(x = {x[step]:.4g} m): the contact force left the range [0, {force_limit:.3g}] N. "
            f"Reduce the time step (Run.time_step = {dt:g} s, --dt), e.g. to {dt / 2:.2g} s")
    if status == STATUS_EDGE:
        need = max(contact.half_window + WINDOW_MARGIN, suggested_half_window(geom.length / 2))
        raise ParameterError(
            f"Contact.half_window = {contact.half_window!r} m is too short: the contact reached "
            f"the edge of the window at x = {x[step]:.4g} m; the window must hold the whole "
            f"flat (reduced length {geom.length * 1e3:.3g} mm) and the contact patch; use a "
            f"larger half_window, e.g. {need:g} m (--half-window {need * 1e3:g})")


# ----------------------------------------------------------------------------- the run
def run_positions(model: Model):
    """Where the run goes: x_impact [m] (phi = 0) and the wheel-centre positions x [m].

    The run starts ``run_in`` before ``x_impact = impact_position * L_S`` and ends at least
    ``run_out`` after it, one position per time step.

    Parameters
    ----------
    model : Model

    Returns
    -------
    x_impact : float, m
    x : ndarray (n_steps,), m
    """
    r = model.run
    x_impact = r.impact_position * model.track.sleeper_spacing
    n_steps = int(math.ceil((r.run_in + r.run_out) / (r.speed * r.time_step))) + 1
    return x_impact, x_impact - r.run_in + r.speed * r.time_step * np.arange(n_steps)


def extra_flat_arrays(model: Model):
    """The extra flats of ``model`` as kernel arrays on the reduced wheel.

    Returns
    -------
    kinds : ndarray (n_f,), int64
    depths : ndarray (n_f,), m
    half_angles : ndarray (n_f,), rad
    angles : ndarray (n_f,), rad
        See :func:`wheelrail.core.profile.extra_flats_below`.
    """
    extra = model.irregularities.extra_flats
    geoms = [flat_geometry(ef.flat, model.wheel.radius) for ef in extra]
    return (np.array([g.code for g in geoms], dtype=np.int64),
            np.array([g.depth for g in geoms], dtype=float),
            np.array([g.half_angle for g in geoms], dtype=float),
            np.array([ef.wrapped_angle for ef in extra], dtype=float))


def excitation_arrays(model: Model, x_start: float, x_end: float, roughness=None):
    """Roughness table and extra flats of ``model`` (a Model) as the kernels take them.

    The table covers the wheel-centre positions ``x_start`` .. ``x_end`` [m] with the
    contact window and a margin (:func:`wheelrail.irregularities.roughness_table`); an
    explicit ``roughness`` table (x0, dx, values) is added to it, interpolated onto its grid
    (or used as it is when the model has none).

    Returns
    -------
    rough : ndarray, m
        Combined roughness (empty: none).
    r_x0, r_dx : float, m
    extra : tuple of four ndarrays
        See :func:`extra_flat_arrays`.
    """
    ct = model.contact
    xp = ct.positions
    table = None
    if model.irregularities.has_roughness:
        pad = 3 * ct.spring_spacing
        table = roughness_table(model, x_start + xp[0] - pad, x_end + xp[-1] + pad)
    if roughness is not None:
        e_x0, e_dx, e_val = roughness
        e_val = np.ascontiguousarray(e_val, dtype=float)
        if table is None:
            table = (float(e_x0), float(e_dx), e_val)
        else:
            x0, dx, val = table
            extra_r = np.empty(len(val))      # the kernels' interpolation of the given table
            sample_roughness(e_val, float(e_x0), float(e_dx), 0.0,
                             x0 + dx * np.arange(len(val)), extra_r)
            table = (x0, dx, val + extra_r)
    if table is None:
        rough, r_x0, r_dx = np.zeros(0), 0.0, 1.0
    else:
        r_x0, r_dx, rough = table
        rough = np.ascontiguousarray(rough, dtype=float)
        if rough.shape[0] < 2:
            raise ParameterError("a roughness table needs at least 2 samples")
    return rough, float(r_x0), float(r_dx), extra_flat_arrays(model)


def start_approach(model: Model, x_start: float, rough, r_x0: float, r_dx: float) -> float:
    """Approach [m] at which the bedding carries the preload at the start position.

    The smooth reduced wheel (:func:`wheelrail.contact.static_approach`); with roughness,
    on the gap of the round profile minus the roughness under the window at the start, so
    that the run starts from F = P exactly.

    Parameters
    ----------
    model : Model
    x_start : float, m
        Wheel-centre position at the start.
    rough : ndarray, m
        Combined roughness table (empty: none).
    r_x0, r_dx : float, m
        Its first position and spacing.
    """
    ct, w = model.contact, model.wheel
    if rough.shape[0] == 0:
        return static_approach(ct, w.radius, w.preload)
    xp = np.ascontiguousarray(ct.positions)
    r = np.empty(len(xp))
    sample_roughness(rough, r_x0, r_dx, float(x_start), xp, r)
    kdx = ct.bedding_stiffness * ct.spring_spacing
    return float(approach_for_force(float(w.preload), round_gap(ct, w.radius) - r, kdx))


# ----------------------------------------------------------------------------- records
@dataclass(frozen=True, eq=False)
class Assembly:
    """A model as one kernel call takes it, and what labels the result.

    Attributes
    ----------
    run : RunRecord
    track : GreensTrack or FETrack
    wheel : StateSpaceWheel or NewmarkWheel
    contact : ContactRecord
    profile : ProfileRecord
    roughness : RoughnessRecord
    out : OutputRecord
    state : DirectState or None
        The direct kernel's state (None for the fast kernel).
    x : ndarray (n_steps,), m
        Wheel-centre position of each step.
    geometry : FlatGeometry
        The main flat on the reduced wheel (for messages).
    """

    run: RunRecord
    track: tuple
    wheel: tuple
    contact: ContactRecord
    profile: ProfileRecord
    roughness: RoughnessRecord
    out: OutputRecord
    state: DirectState | None
    x: np.ndarray
    geometry: FlatGeometry

    def kernel_args(self) -> tuple:
        """The records in the order the kernels take them after their own arguments."""
        head = (self.run, self.track, self.wheel, self.contact, self.profile, self.roughness)
        return head + ((self.state,) if self.state is not None else ()) + (self.out,)


def _foh_weights(g: np.ndarray, dt: float, n_lags: int) -> np.ndarray:
    """First-order-hold weights of lags 0 .. n_lags-1 from samples g[:, 0 ..] (zero beyond)."""
    gp = np.zeros((g.shape[0], n_lags + 1))
    k = min(g.shape[1], n_lags + 1)
    gp[:, :k] = g[:, :k]
    W = np.empty((g.shape[0], n_lags))
    W[:, 1:] = dt * (gp[:, :-2][:, :n_lags - 1] + 4 * gp[:, 1:n_lags] + gp[:, 2:n_lags + 1]) / 6.0
    W[:, 0] = dt * (2 * gp[:, 0] + gp[:, 1]) / 6.0
    return np.ascontiguousarray(np.vstack([W, W[:1]]))


def convolution_weights(mg: MovingGreens):
    """Track convolution weights [m/N]: the main table and the finer near-field table.

    For F and g both linear between samples, int F(tau) g(t_n - tau) dtau = sum_m W[m] F_{n-m}
    with W[m] = dt (g[m-1] + 4 g[m] + g[m+1]) / 6 for m >= 1 and W[0] = dt g[1] / 6
    (g[0] = 0 for an impulse response).  The last row of each table repeats the first
    (periodic bay).

    Parameters
    ----------
    mg : MovingGreens

    Returns
    -------
    W : ndarray, shape (n_positions + 1, n_samples)
        Weights of all lags at the main positions (the kernel uses lags >= n_near).
    W_near : ndarray, shape (n_near_positions + 1, n_near)
        Weights of lags 0 .. n_near - 1 at the near-field positions.
    """
    n_near = mg.g_near.shape[1] - 1
    return _foh_weights(mg.g, mg.dt, mg.g.shape[1]), _foh_weights(mg.g_near, mg.dt, n_near)


def _shared(model: Model, roughness, spring_forces: bool):
    """The records both kernels take: run, contact, profile, roughness and outputs."""
    run, w, ct = model.run, model.wheel, model.contact
    x_impact, x = run_positions(model)
    n_steps = len(x)
    rough, r_x0, r_dx, extra = excitation_arrays(model, float(x[0]), float(x[-1]), roughness)
    geom = flat_geometry(model.flat, w.radius)
    xp = np.ascontiguousarray(ct.positions, dtype=float)
    run_rec = RunRecord(
        n_steps=int(n_steps), dt=float(run.time_step), speed=float(run.speed),
        x_start=float(x[0]), x_impact=float(x_impact), preload=float(w.preload),
        static_approach=float(start_approach(model, float(x[0]), rough, r_x0, r_dx)),
        force_limit=float(FORCE_LIMIT_FACTOR * w.preload))
    contact = ContactRecord(xp=xp, kdx=float(ct.bedding_stiffness * ct.spring_spacing))
    profile = ProfileRecord(
        radius=float(geom.radius), kind=int(geom.code), depth=float(geom.depth),
        half_angle=float(geom.half_angle), true_radius=float(w.radius), extra_kind=extra[0],
        extra_depth=extra[1], extra_half_angle=extra[2], extra_angle=extra[3])
    rough_rec = RoughnessRecord(values=rough, x0=r_x0, dx=r_dx,
                                max=float(rough.max()) if rough.shape[0] else 0.0)
    out = OutputRecord(force=np.zeros(n_steps), xi_wheel=np.zeros(n_steps),
                       xi_rail=np.zeros(n_steps), contact_length=np.zeros(n_steps),
                       springs=np.zeros((n_steps if spring_forces else 0, len(xp))),
                       xi_wheel0=np.zeros(1))
    return dict(run=run_rec, contact=contact, profile=profile, roughness=rough_rec, out=out,
                x=x, geometry=geom)


def assemble_fast(model: Model, greens: MovingGreens, *, roughness=None,
                  spring_forces: bool = False) -> Assembly:
    """The fast kernel's inputs (:func:`wheelrail.core.stepping.run_fast`).

    Parameters
    ----------
    model : Model
        A checked model (:func:`check_model`).
    greens : MovingGreens
        The track's moving Green's functions for this model (checked here).
    roughness : tuple (x0, dx, values), optional
        Extra combined roughness [m] over track position [m] (see :func:`excitation_arrays`).
    spring_forces : bool
        Allocate the output of the force in each spring.
    """
    r = model.run
    greens.check_for(model.track, r.speed, r.time_step, r.greens_duration, r.n_positions)
    W, W_near = convolution_weights(greens)
    track = GreensTrack(W=W, W_near=W_near,
                        interior=np.ascontiguousarray(np.append(greens.interior, greens.interior[0])),
                        element_length=float(greens.element_length),
                        sleeper_spacing=float(greens.sleeper_spacing))
    Phi, G0, G1, C = wheel_mod.discretise(model.wheel, r.time_step)
    wheel = StateSpaceWheel(Phi=np.ascontiguousarray(Phi), G0=np.ascontiguousarray(G0),
                            G1=np.ascontiguousarray(G1), C=np.ascontiguousarray(C, dtype=float))
    return Assembly(track=track, wheel=wheel, state=None, **_shared(model, roughness, spring_forces))


def _csr(A):
    A = A.tocsr()
    A.sort_indices()
    return (np.ascontiguousarray(A.indptr, dtype=np.int64),
            np.ascontiguousarray(A.indices, dtype=np.int64),
            np.ascontiguousarray(A.data, dtype=float))


def assemble_direct(model: Model, *, roughness=None, spring_forces: bool = False) -> Assembly:
    """The direct kernel's inputs (:func:`wheelrail.core.direct.run_direct`).

    Assembles the finite-element track, factorises its Newmark matrix
    K + (4/dt^2) M + (2/dt) C (banded Cholesky), locates the contact path in the elements and
    sets the initial state: the static deflection under P at the start position, the wheel
    at rest in its static equilibrium.

    Parameters
    ----------
    model : Model
        A checked model (:func:`check_model`).
    roughness : tuple (x0, dx, values), optional
        Extra combined roughness [m] over track position [m] (see :func:`excitation_arrays`).
    spring_forces : bool
        Allocate the output of the force in each spring.

    Raises
    ------
    ParameterError
        The run leaves the track model (with END_MARGIN_BAYS bays kept free at either end).
    """
    shared = _shared(model, roughness, spring_forces)
    x = shared["x"]
    tr, dt = model.track, model.run.time_step
    tm = TrackModel(tr)
    margin = END_MARGIN_BAYS * tr.sleeper_spacing + model.contact.half_window
    lo, hi = tm.origin + x[0], tm.origin + x[-1]
    if lo < margin or hi > tm.length - margin:
        raise ParameterError(
            f"the run from x = {x[0]:.4g} m to {x[-1]:.4g} m leaves the track model (origin "
            f"{tm.origin:g} m, length {tm.length:g} m, {END_MARGIN_BAYS} bays kept free at "
            f"either end); shorten Run.run_in / Run.run_out or use more bays (Track.n_bays = "
            f"{tr.n_bays})")
    bw = tm.bandwidth
    a0, a1 = 4.0 / dt ** 2, 2.0 / dt
    U = scipy.linalg.cholesky_banded(tm.banded(tm.K + a0 * tm.M + a1 * tm.C, bw))
    Mp, Mi, Md = _csr(tm.M)
    Cp, Ci, Cd = _csr(tm.C)
    dofs, Nw, cint = tm.contact_path(tm.origin + x)
    track = FETrack(U=np.ascontiguousarray(U), M_ptr=Mp, M_ind=Mi, M_dat=Md, C_ptr=Cp,
                    C_ind=Ci, C_dat=Cd, dofs=dofs, Nw=Nw, cint=cint,
                    x=np.ascontiguousarray(x, dtype=float))
    Mw, Cw, Kw = wheel_mod.matrices(model.wheel)
    wheel = NewmarkWheel(M=Mw, C=Cw, K_eff_inv=np.ascontiguousarray(np.linalg.inv(Kw + a0 * Mw + a1 * Cw)))
    # static equilibrium under P at the start position
    f0 = tm.load_vector([tm.origin + x[0]])[:, 0] * model.wheel.preload
    Ks = scipy.linalg.cholesky_banded(tm.banded(tm.K, bw))
    u = np.ascontiguousarray(scipy.linalg.cho_solve_banded((Ks, False), f0))
    state = DirectState(u=u, ud=np.zeros_like(u), udd=np.zeros_like(u), z=np.zeros(2),
                        zd=np.zeros(2), zdd=np.zeros(2), work=np.zeros((4, len(u))))
    return Assembly(track=track, wheel=wheel, state=state, **shared)
