"""Assembly: the one place where a Model becomes the kernels' inputs.

Data flow: parameters (:class:`~wheelrail.model.parameters.Model`) -> assembly (this module) ->
kernel (:mod:`wheelrail.core`) -> results (:mod:`wheelrail.results.dataset`).  Both solvers check a
model first (:func:`wheelrail.plan.checks.check_model`), then call :func:`assemble_fast` or
:func:`assemble_direct`, which build the kernel records (the namedtuples of
:mod:`wheelrail.core.records`: plain floats and arrays in SI units).  What the two solvers
share (the run, the contact, the wheel profile, the roughness, the outputs) is built by the
same code; only the track and the wheel differ: tabulated moving Green's functions and the
wheel's exact discretisation for the fast kernel, finite-element matrices along the contact
path and the wheel's Newmark matrices for the direct one.

Where a run starts, its time step and the positions it covers come from its plan
(:class:`wheelrail.plan.runplan.RunPlan`), which the solvers compute once and hand down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse

from ..wheel import twodof as wheel_mod
from ..contact.registry import contact_law
from ..contact.rules import kernel_record, static_approach
from ..core.profile import KIND_ROUNDED, rounded_flat_contour
from ..core.records import (DirectState, FETrack, GreensTrack, HistoryRecord,
                           NewmarkWheel, OutputRecord, ProfileRecord, RoughnessRecord, RunRecord,
                           StateSpaceWheel)
from ..core.roughness import sample_roughness
from ..errors import NumericalInstabilityError, ParameterError
from ..memo import PerObjectCache
from ..model.flats import FlatGeometry, angle_scale, flat_geometry
from ..track.greens import MovingGreens
from ..model.irregularities import roughness_table
from ..model.irregularities.profile_files import MAX_PROFILE_VALUE
from ..model.parameters import Model
from ..plan.runplan import RunPlan, extra_flat_arrays, plan_run
from ..track.fe import TrackModel

__all__ = ["Assembly", "assemble_fast", "assemble_direct", "continue_direct", "convolution_weights", "foh_weights", "shared_records", "readout_csr", "carry_last_output", "excitation_arrays", "start_approach", "static_history", "fast_track_wheel", "check_greens", "FORCE_LIMIT_FACTOR", "CONTOUR_INTERVALS", "compile_note"]

#: a contact force above this many times the preload is taken as numerical divergence: no
#: wheel/rail impact comes near it (the paper's largest is 2.7 P), and a run-away must be
#: caught before its contact zone spreads to the edge of the window
FORCE_LIMIT_FACTOR = 20.0

#: intervals of the contour table of a rounded flat (:func:`wheelrail.core.profile.
#: rounded_profile_table`) for the steady start; interpolation error below 4e-13 m at 0.9 mm
CONTOUR_INTERVALS = 256


def compile_note(kernel_name: str) -> None:
    """Say, on the ``logging`` logger "wheelrail" (INFO; the command line shows it on stderr),
    that a numba kernel is being compiled, not loaded from numba's cache: the first run of a
    machine pauses for it (the solvers' ``before_compile`` of
    :func:`wheelrail.core.jit.ensure_compiled`).

    Parameters
    ----------
    kernel_name : str
    """
    import logging

    logging.getLogger("wheelrail").info(
        f"compiling the numba kernel {kernel_name} for this machine (the first run only, "
        f"typically 20-60 s; later runs load it from numba's cache)")




def static_history(n_pre: int, preload: float) -> HistoryRecord:
    """The fast kernel's history of the static start: n_pre steps of the force P [N].

    Parameters
    ----------
    n_pre : int
        Steps of prehistory (the length of the Green's functions).
    preload : float, N
    """
    z1 = np.zeros(1)
    return HistoryRecord(pre_force=np.full(int(n_pre), float(preload)), wheel_state=np.zeros(4),
                         wheel_input=0.0, ref_force=z1, ref_input=z1, ref_rail=z1,
                         ref_wheel=z1, phase0=0, xi_wheel0=math.nan, settle_force=-1.0,
                         settle_disp=-1.0, settle_steps=0, settle_after=0)



def excitation_arrays(model: Model, x_start: float, x_end: float, roughness=None):
    """Roughness table and extra flats of ``model`` (a Model) as the kernels take them.

    The table covers the wheel-centre positions ``x_start`` .. ``x_end`` [m] with the
    contact window and a margin (:func:`wheelrail.model.irregularities.roughness_table`); an
    explicit ``roughness`` table (x0, dx, values) is added to it, interpolated onto its grid
    (or used as it is when the model has none).

    Returns
    -------
    rough : ndarray, m
        Combined roughness (empty: none).
    r_x0, r_dx : float, m
    extra : tuple of five ndarrays
        See :func:`wheelrail.plan.runplan.extra_flat_arrays`.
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
        if not (math.isfinite(float(e_x0)) and float(e_dx) > 0 and math.isfinite(float(e_dx))):
            raise ParameterError(
                f"roughness table: x0 = {e_x0!r} m and dx = {e_dx!r} m must be finite, dx > 0")
        if e_val.ndim != 1 or e_val.shape[0] < 2:
            raise ParameterError(
                f"roughness table: values must be one row of at least 2 samples, got shape "
                f"{e_val.shape}")
        bad = ~np.isfinite(e_val) | (np.abs(e_val) > MAX_PROFILE_VALUE)
        if bad.any():
            i = int(np.argmax(bad))
            raise ParameterError(
                f"roughness table: value [{i}] = {float(e_val[i])!r} m is outside the valid range "
                f"[-{MAX_PROFILE_VALUE:g}, {MAX_PROFILE_VALUE:g}] m")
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
    """Approach [m] at which the contact model carries the preload at the start position.

    The smooth wheel (:func:`wheelrail.contact.rules.static_approach`); with roughness, on the gap
    of the round profile minus the roughness under the contact at the start, so that the run
    starts from F = P exactly.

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
    delta = static_approach(ct, w.radius, w.preload, roughness=(rough, r_x0, r_dx),
                            x=float(x_start))
    if not math.isfinite(delta):
        raise NumericalInstabilityError(
            f"no approach of the bedding carries the preload P = {w.preload:g} N at the start "
            f"x = {x_start:.4g} m: the roughness under the contact window holds non-finite or "
            f"absurd values; check the roughness and irregularities of the model")
    return delta


# ----------------------------------------------------------------------------- records
@dataclass(frozen=True, eq=False)
class Assembly:
    """A model as one kernel call takes it, and what labels the result.

    Attributes
    ----------
    run : RunRecord
    track : GreensTrack or FETrack
    wheel : StateSpaceWheel or NewmarkWheel
    contact : ContactRecord, HertzRecord or HalfspaceRecord
        The contact model's record (:func:`wheelrail.contact.rules.kernel_record`).
    profile : ProfileRecord
    roughness : RoughnessRecord
    out : OutputRecord
    state : DirectState or HistoryRecord
        The direct kernel's state, or the fast kernel's history.
    x : ndarray (n_steps,), m
        Wheel-centre position of each step.
    geometry : FlatGeometry
        The main flat on the reduced wheel (for messages).
    first : int
        Index in ``x`` of the kernel's step 0 (the steady start steps only part of the run).
    """

    run: RunRecord
    track: tuple
    wheel: tuple
    contact: tuple
    profile: ProfileRecord
    roughness: RoughnessRecord
    out: OutputRecord
    state: tuple
    x: np.ndarray
    geometry: FlatGeometry
    first: int = 0

    def kernel_args(self) -> tuple:
        """The records in the order the kernels take them after their own arguments."""
        head = (self.run, self.track, self.wheel, self.contact, self.profile, self.roughness)
        return head + (self.state, self.kernel_out())

    def kernel_out(self) -> OutputRecord:
        """The output record of the kernel's steps: ``out`` from step ``first`` on."""
        if not self.first:
            return self.out
        o, f = self.out, self.first
        return o._replace(force=o.force[f:], xi_wheel=o.xi_wheel[f:], xi_rail=o.xi_rail[f:],
                          contact_length=o.contact_length[f:],
                          springs=o.springs[f:] if o.springs.shape[0] else o.springs,
                          track_loads=(o.track_loads[f:] if o.track_loads.shape[0]
                                       else o.track_loads),
                          contact_area=(o.contact_area[f:] if o.contact_area.shape[0]
                                        else o.contact_area),
                          peak_pressure=(o.peak_pressure[f:] if o.peak_pressure.shape[0]
                                         else o.peak_pressure))


def foh_weights(g: np.ndarray, dt: float, n_lags: int) -> np.ndarray:
    """First-order-hold weights [m/N] of lags 0 .. n_lags-1 from samples g[:, 0 ..] (zero
    beyond), the last row repeating the first (:func:`convolution_weights`).

    Parameters
    ----------
    g : ndarray (n_positions, n_samples), m/(N s)
        A moving Green's function over the excitation positions.
    dt : float, s
    n_lags : int
    """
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
    g, g_near = mg.g[0], mg.g_near[0]                # offset 0: at the load point
    return foh_weights(g, mg.dt, g.shape[1]), foh_weights(g_near, mg.dt, g_near.shape[1] - 1)


def shared_records(model: Model, plan: RunPlan, roughness, spring_forces: bool, x=None,
                   contour: bool = False, n_loads: int = 0):
    """The records both kernels take: run, contact, profile, roughness and outputs (a dict;
    for several wheels one per wheel, :mod:`wheelrail.assembly.group`).

    Parameters
    ----------
    model : Model
    plan : RunPlan
        The run's plan (time step, impact position and positions).
    roughness : tuple (x0, dx, values), optional
        An explicit roughness table (:func:`excitation_arrays`).
    spring_forces : bool
    x : ndarray, m, optional
        The wheel-centre positions of the steps (default ``plan.x``).
    contour : bool
        Give a rounded main flat its contour table (the steady start's profile).
    n_loads : int
        The track loads the output holds per step (:mod:`wheelrail.track.loads`).
    """
    run, w, ct = model.run, model.wheel, model.contact
    x = plan.x if x is None else np.asarray(x, dtype=float)
    n_steps = len(x)
    rough, r_x0, r_dx, extra = excitation_arrays(model, float(x[0]), float(x[-1]), roughness)
    geom = flat_geometry(model.flat, w.radius, reduced=ct.reduced_wheel)
    contact = kernel_record(ct, w.radius)
    run_rec = RunRecord(
        n_steps=int(n_steps), dt=float(plan.dt), speed=float(run.speed),
        x_start=float(x[0]), x_impact=float(plan.x_impact), preload=float(w.preload),
        static_approach=float(start_approach(model, float(x[0]), rough, r_x0, r_dx)),
        force_limit=float(FORCE_LIMIT_FACTOR * w.preload))
    table = np.zeros((0, 4))
    if contour and geom.code == KIND_ROUNDED:
        table = np.empty((CONTOUR_INTERVALS + 1, 4))
        rounded_flat_contour(float(geom.radius), float(geom.depth), float(geom.half_angle),
                             CONTOUR_INTERVALS, table)
    profile = ProfileRecord(
        radius=float(geom.radius), kind=int(geom.code), depth=float(geom.depth),
        half_angle=float(geom.half_angle), true_radius=float(w.radius),
        angle_rate=1.0 / float(w.radius),
        scale=float(angle_scale(model.flat, w.radius, ct.reduced_wheel)), extra_kind=extra[0],
        extra_depth=extra[1], extra_half_angle=extra[2], extra_angle=extra[3],
        extra_scale=extra[4], contour=table)
    rough_rec = RoughnessRecord(values=rough, x0=r_x0, dx=r_dx,
                                max=float(rough.max()) if rough.shape[0] else 0.0)
    added = contact_law(ct).result_variables          # the model's result variables
    n_wheels = 1                                      # the per-wheel outputs' columns
    per_wheel = (n_steps, n_wheels)
    out = OutputRecord(force=np.zeros(per_wheel), xi_wheel=np.zeros(per_wheel),
                       xi_rail=np.zeros(per_wheel), contact_length=np.zeros(per_wheel),
                       springs=np.zeros((n_steps if spring_forces else 0, len(contact.xp))),
                       xi_wheel0=np.zeros(1), state=np.zeros(5),
                       track_loads=np.zeros((n_steps if n_loads else 0, int(n_loads))),
                       contact_area=np.zeros((n_steps if "contact_area" in added else 0,
                                              n_wheels)),
                       peak_pressure=np.zeros((n_steps if "peak_pressure" in added else 0,
                                               n_wheels)))
    return dict(run=run_rec, contact=contact, profile=profile, roughness=rough_rec, out=out,
                x=x, geometry=geom)


#: per table of Green's functions, the track and wheel records of its last 8 wheels
_TRACK_WHEEL = PerObjectCache(8)


def fast_track_wheel(model: Model, greens: MovingGreens):
    """The fast kernel's track and wheel records of ``model`` with the table ``greens``.

    Remembered for as long as ``greens`` lives (the convolution weights are the same for
    every run with that table), per wheel.

    Parameters
    ----------
    model : Model
    greens : MovingGreens
        Checked for the model by the caller.

    Returns
    -------
    GreensTrack, StateSpaceWheel
    """
    per_table = _TRACK_WHEEL.of(greens)
    key = (model.wheel, float(greens.dt))
    if key in per_table:
        return per_table[key]
    W, W_near = convolution_weights(greens)          # pair 0 only: one wheel
    track = GreensTrack(W=np.ascontiguousarray(W[np.newaxis]),
                        W_near=np.ascontiguousarray(W_near[np.newaxis]),
                        interior=np.ascontiguousarray(np.append(greens.interior, greens.interior[0])),
                        element_length=float(greens.element_length),
                        sleeper_spacing=float(greens.sleeper_spacing))
    Phi, G0, G1, C = wheel_mod.discretise(model.wheel, greens.dt)
    wheel = StateSpaceWheel(Phi=np.ascontiguousarray(Phi), G0=np.ascontiguousarray(G0),
                            G1=np.ascontiguousarray(G1), C=np.ascontiguousarray(C, dtype=float))
    return per_table.put(key, (track, wheel))


def check_greens(model: Model, greens: MovingGreens, plan: RunPlan | None = None) -> None:
    """Raise ParameterError unless ``greens`` is the table a run of ``model`` needs.

    Sampled at the run's time step (``plan.dt``), integrated at ``Run.time_step``.

    Parameters
    ----------
    model : Model
    greens : MovingGreens
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    from ..track.coupling import pair_offsets

    r = model.run
    dt = (plan_run(model) if plan is None else plan).dt
    offsets = None if model.vehicle.is_single else list(pair_offsets(model.vehicle.offsets)[0])
    greens.check_for(model.track, r.speed, dt, r.greens_duration,
                     r.n_positions, r.time_step, offsets=offsets)


def assemble_fast(model: Model, greens: MovingGreens, *, roughness=None,
                  spring_forces: bool = False, x=None, history: HistoryRecord | None = None,
                  contour: bool = False, first: int = 0,
                  plan: RunPlan | None = None) -> Assembly:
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
    x : ndarray, m, optional
        Wheel-centre positions of the output (default ``plan.x``).
    history : HistoryRecord, optional
        Where the kernel starts from (default the static start, :func:`static_history`).
    contour : bool
        Read a rounded main flat's profile from its contour table.
    first : int
        The kernel steps the positions ``x[first:]`` only (the output arrays cover all).
    plan : RunPlan, optional
        The run's plan: time step, impact position, positions (default
        :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    plan = plan_run(model) if plan is None else plan
    check_greens(model, greens, plan)
    track, wheel = fast_track_wheel(model, greens)
    shared = shared_records(model, plan, roughness, spring_forces, x=x, contour=contour)
    if history is None:
        history = static_history(track.W.shape[2], model.wheel.preload)
    xs = shared["x"]
    if first:
        shared["run"] = shared["run"]._replace(
            n_steps=int(len(xs) - first), x_start=float(xs[first]) if first < len(xs) else 0.0)
    return Assembly(track=track, wheel=wheel, state=history, first=int(first), **shared)


def readout_csr(readout) -> dict:
    """The FETrack fields R_ptr, R_ind, R_dat of a readout (D, V); an empty one for None.

    Parameters
    ----------
    readout : (D, V) or None
        Sparse matrices (n_points, n_dof) over the displacements and velocities.
    """
    if readout is None:
        return dict(R_ptr=np.zeros(1, dtype=np.int64), R_ind=np.zeros(0, dtype=np.int64),
                    R_dat=np.zeros(0))
    R = scipy.sparse.hstack([scipy.sparse.csr_matrix(a) for a in readout]).tocsr()
    p, i, d = TrackModel.csr_arrays(R)
    return dict(R_ptr=p, R_ind=i, R_dat=d)


def assemble_direct(model: Model, *, roughness=None, spring_forces: bool = False,
                    x=None, readout=None, plan: RunPlan | None = None) -> Assembly:
    """The direct kernel's inputs (:func:`wheelrail.core.direct.run_direct`).

    Assembles the finite-element track, factorises its Newmark matrix
    K + (4/dt^2) M + (2/dt) C (banded Cholesky) at the run's time step dt
    (``plan.dt``, the step the kernel takes), locates the contact path in the elements and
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
    x : ndarray, m, optional
        Wheel-centre positions of the steps (default ``plan.x``).
    readout : (D, V), optional
        Loads at fixed points of the track to record at every step: sparse matrices
        (n_points, n_dof) over the model's displacements and velocities
        (:meth:`wheelrail.track.fe.TrackModel.readout`), into ``out.track_loads``.
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    plan = plan_run(model) if plan is None else plan
    shared = shared_records(model, plan, roughness, spring_forces, x=x,
                     n_loads=0 if readout is None else readout[0].shape[0])
    x = shared["x"]
    # the run's time step (the steady start's grid step where it is shorter than
    # Run.time_step): the Newmark matrices must be those of the step the kernel takes
    tr, dt = model.track, shared["run"].dt
    tm = TrackModel(tr)
    a0, a1 = 4.0 / dt ** 2, 2.0 / dt                 # the wheel's Newmark matrix, as the track's
    U = tm.newmark_factor(dt)
    Mp, Mi, Md = tm.csr_arrays(tm.M)
    Cp, Ci, Cd = tm.csr_arrays(tm.C)
    dofs, Nw, cint = tm.contact_path(tm.origin + x)
    track = FETrack(U=np.ascontiguousarray(U), M_ptr=Mp, M_ind=Mi, M_dat=Md, C_ptr=Cp,
                    C_ind=Ci, C_dat=Cd, dofs=dofs, Nw=Nw, cint=cint,
                    x=np.ascontiguousarray(x, dtype=float), **readout_csr(readout))
    Mw, Cw, Kw = wheel_mod.matrices(model.wheel)
    wheel = NewmarkWheel(M=Mw, C=Cw, K_eff_inv=np.ascontiguousarray(np.linalg.inv(Kw + a0 * Mw + a1 * Cw)))
    # static equilibrium under P at the start position
    f0 = tm.load_vector([tm.origin + x[0]])[:, 0] * model.wheel.preload
    Ks = tm.static_factor()
    u = np.ascontiguousarray(scipy.linalg.cho_solve_banded((Ks, False), f0))
    state = DirectState(u=u, ud=np.zeros_like(u), udd=np.zeros_like(u), z=np.zeros(2),
                        zd=np.zeros(2), zdd=np.zeros(2), work=np.zeros((4, len(u))))
    return Assembly(track=track, wheel=wheel, state=state, **shared)


def carry_last_output(out: OutputRecord, before: OutputRecord) -> None:
    """Step 0 of a continued direct run's outputs ``out``: the last step of ``before`` (and
    its static wheel positions).

    Parameters
    ----------
    out, before : OutputRecord
    """
    out.xi_wheel0[:] = before.xi_wheel0
    out.force[0], out.xi_wheel[0], out.xi_rail[0] = (before.force[-1], before.xi_wheel[-1],
                                                     before.xi_rail[-1])
    out.contact_length[0] = before.contact_length[-1]
    if out.contact_area.shape[0]:
        out.contact_area[0], out.peak_pressure[0] = (before.contact_area[-1],
                                                     before.peak_pressure[-1])
    if out.track_loads.shape[0]:
        out.track_loads[0] = before.track_loads[-1]


def continue_direct(model: Model, before: Assembly, x, *, spring_forces: bool = False,
                    plan: RunPlan | None = None) -> Assembly:
    """The direct kernel's inputs to go on from the state of ``before`` with ``model``.

    The same finite-element matrices and state (updated in place by the kernel); the
    contact path, profile and outputs of the positions ``x`` [m], whose first is the last
    position of ``before``: the kernel steps from 1 (step 0 holds ``before``'s last output).

    Parameters
    ----------
    model : Model
        The model to go on with (its wheel profile may differ from ``before``'s).
    before : Assembly
        From :func:`assemble_direct`, after the kernel ran to its end.
    x : ndarray (n,), m
    spring_forces : bool
    plan : RunPlan, optional
        The run's plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    plan = plan_run(model) if plan is None else plan
    shared = shared_records(model, plan, None, spring_forces, x=x,
                     n_loads=before.out.track_loads.shape[1])
    tm = TrackModel(model.track)
    dofs, Nw, cint = tm.contact_path(tm.origin + shared["x"])
    track = before.track._replace(dofs=dofs, Nw=Nw, cint=cint,
                                  x=np.ascontiguousarray(shared["x"], dtype=float))
    carry_last_output(shared["out"], before.out)
    return Assembly(track=track, wheel=before.wheel, state=before.state, **shared)
