"""Numba kernel: direct time integration of several wheels on one finite-element rail.

The one-wheel direct kernel (:mod:`wheelrail.core.direct`) for a vehicle of N wheels at
fixed offsets along the rail.  Wheel i stands at x_n + rel[i] (x_n the position of the
wheel with the main flat) and loads the same finite-element track through its own contact
path (element DOFs, shape functions N_i and element-interior compliance c_int,i at its
position)::

    M u'' + C u' + K u = sum_j N_j(x_j(t)) F_j(t)

The vehicle is one linear system (:func:`wheelrail.wheel.vehicle.matrices`: the wheels'
2-DOF models and, with the bogie frame, the frames' bounce and pitch), q upward from the
static equilibrium under all preloads P, its contact masses at the DOFs 2 i + 1::

    M_V q'' + C_V q' + K_V q = E (F(t) - P),      xi_W,i = xi_W0,i - q_{2i+1}

Newmark's average acceleration for track and vehicle together (a0 = 4/dt^2, a1 = 2/dt).
Both are linear in the unknown forces of the step, so::

    u_{n+1} = u_pred + sum_j F_j u_unit,j,   u_unit,j = K_eff^-1 N_j(x_j,n+1)
    q_{n+1} = q_pred + K_V,eff^-1 E (F - P)

and the approaches of the step are delta_i = delta_hist,i - sum_j C_ij F_j with the
compliance matrix of the current forces

    C_ij = N_i^T u_unit,j + [K_V,eff^-1]_{2i+1, 2j+1} + delta_ij c_int,i

(symmetric positive definite: both Newmark matrices are).  The N contact equations
F_i = f_i(delta_hist,i - sum_j C_ij F_j), f_i monotone non-decreasing (the contact model),
are solved by Gauss-Seidel sweeps of the scalar solves of each wheel
(:func:`wheelrail.core.contact.contact_solve`) with the other wheels' latest forces, until a
sweep changes no force by more than :data:`SWEEP_TOLERANCE`.  Convergence: the scalar
solution s_i(h) of F = f_i(h - C_ii F) has ds_i/dh = f_i'/(1 + C_ii f_i') <= 1/C_ii for any
monotone f_i, so one sweep contracts the force error in the max norm at least by
rho = max_i sum_{j != i} |C_ij| / C_ii (:func:`coupling_ratio`); independently, the sweeps
are exact coordinate descent on the strictly convex energy sum_i G_i(F_i) + F^T C F / 2 -
delta_hist^T F (G_i' = f_i^-1), which converges for any SPD C.  In one Newmark step of the
default track and vehicle rho is far below 1e-9 (the track's cross terms decay within a few
elements at a0 M, the bogie's through two suspensions at the frame's a0 M), so two sweeps
end every step; more than :data:`MAX_SWEEPS` is reported as no convergence.

References: N. M. Newmark, J. Eng. Mech. Div. ASCE 85 (1959) 67-94; Pieringer, Kropp,
Nielsen (the paper in shared/paper), eqs 16-20; P. Tseng, J. Optim. Theory Appl. 109
(2001) 475-494 (coordinate descent).
"""

import math

import numpy as np
from numba import njit

from .contact_models import contact_force, contact_geometry, contact_record, contact_solve
from .direct import read_loads, banded_cholesky_solve, csr_matvec
from .stepping import STATUS_EDGE, STATUS_NO_CONVERGENCE, STATUS_OK, STATUS_UNSTABLE

__all__ = ["run_direct_group", "coupling_ratio", "solve_coupled", "MAX_SWEEPS",
           "SWEEP_TOLERANCE"]

#: Gauss-Seidel sweeps of a step's contacts before the step counts as not converged
MAX_SWEEPS = 50
#: a sweep that changes no force by more than this [N] ends the iteration
SWEEP_TOLERANCE = 1e-9


@njit(cache=True)
def coupling_ratio(Cm):
    """rho = max_i sum_{j != i} |C_ij| / C_ii, the bound on one Gauss-Seidel sweep's
    contraction of the force error (module docstring; inf where a C_ii is not positive).

    Parameters
    ----------
    Cm : ndarray (n_wheels, n_wheels), m/N
    """
    rho = 0.0
    for i in range(Cm.shape[0]):
        s = 0.0
        for j in range(Cm.shape[0]):
            if j != i:
                s += abs(Cm[i, j])
        if not Cm[i, i] > 0.0:
            return math.inf
        rho = max(rho, s / Cm[i, i])
    return rho


@njit(cache=True)
def solve_coupled(contact, wss, dh, Cm, F, dl, nc):
    """Solve F_i = f_i(dh_i - sum_j C_ij F_j) for all wheels by Gauss-Seidel sweeps.

    Parameters
    ----------
    contact : contact record
    wss : tuple of workspaces
        Each wheel's contact scratch, its geometry set.
    dh : ndarray (n_wheels,), m
        The approaches the past leaves, delta_hist.
    Cm : ndarray (n_wheels, n_wheels), m/N
        The compliance matrix of the current forces.
    F : ndarray (n_wheels,), N
        In: the starting guess (the previous step's forces); out: the forces.
    dl : ndarray (n_wheels,), m
        Out: the approaches.
    nc : ndarray (n_wheels,), int64
        Out: the contact model's counts (springs in contact).

    Returns
    -------
    status : int
        STATUS_OK or STATUS_NO_CONVERGENCE.
    wheel : int
        The wheel whose scalar solve failed (-1: none; 0 when the sweeps did not settle).
    sweeps : int
        Sweeps made.
    """
    n_w = F.shape[0]
    for sweep in range(MAX_SWEEPS):
        change = 0.0
        for i in range(n_w):
            h = dh[i]
            for j in range(n_w):
                if j != i:
                    h -= Cm[i, j] * F[j]
            f, delta, n_c = contact_solve(contact, wss[i], h, Cm[i, i])
            if n_c < 0:
                return STATUS_NO_CONVERGENCE, i, sweep + 1
            change = max(change, abs(f - F[i]))
            F[i], dl[i], nc[i] = f, delta, n_c
        if n_w == 1 or (sweep > 0 and change <= SWEEP_TOLERANCE):
            return STATUS_OK, -1, sweep + 1
    return STATUS_NO_CONVERGENCE, 0, MAX_SWEEPS


@njit(cache=True)
def _track_predictor(track, state, a0, a1, a2, rhs, u_pred):
    """u_pred = K_eff^-1 (M (a0 u + a2 u' + u'') + C (a1 u + u')), the force-free part;
    ``rhs`` is left zero."""
    u, ud, udd = state.u, state.ud, state.udd
    tmp_a, tmp_b = state.work[0], state.work[1]
    for i in range(u.shape[0]):
        tmp_a[i] = a0 * u[i] + a2 * ud[i] + udd[i]
        tmp_b[i] = a1 * u[i] + ud[i]
    csr_matvec(track.M_ptr, track.M_ind, track.M_dat, tmp_a, rhs)
    csr_matvec(track.C_ptr, track.C_ind, track.C_dat, tmp_b, tmp_a)
    for i in range(u.shape[0]):
        rhs[i] += tmp_a[i]
    banded_cholesky_solve(track.U, rhs, 0, u_pred)
    for i in range(u.shape[0]):
        rhs[i] = 0.0                    # left zero for the unit responses


@njit(cache=True)
def _unit_response(track, j, n, rhs, out):
    """out = K_eff^-1 N_j(x_j,n): the track's response to a unit force of wheel j."""
    first = rhs.shape[0]
    for k in range(4):
        d = track.dofs[j, n, k]
        rhs[d] += track.Nw[j, n, k]
        if d < first:
            first = d
    banded_cholesky_solve(track.U, rhs, first, out)
    for k in range(4):
        rhs[track.dofs[j, n, k]] = 0.0


@njit(cache=True)
def _read(track, i, n, v):
    """N_i(x_i,n)^T v: the rail displacement of ``v`` at wheel i's contact."""
    acc = 0.0
    for k in range(4):
        acc += track.Nw[i, n, k] * v[track.dofs[i, n, k]]
    return acc


@njit(cache=True)
def _newmark_update(x, xd, xdd, x_new, a0, a1, a2):
    """Newmark's average-acceleration update of a state to the displacement ``x_new``."""
    for i in range(x.shape[0]):
        dx = x_new[i] - x[i]
        xd_new = a1 * dx - xd[i]
        xdd[i] = a0 * dx - a2 * xd[i] - xdd[i]
        xd[i] = xd_new
        x[i] = x_new[i]


@njit(cache=True)
def _static_step(run, track, group, contact, wss, state, out):
    """Step 0: the static wheel positions xi_W0 (the bedding carries P at the start) and
    the outputs of the static state; returns the status and the failing wheel."""
    P = run.preload
    for i in range(group.rel.shape[0]):
        xr = track.cint[i, 0] * P + _read(track, i, 0, state.u)
        xi_w0 = group.static_approach[i] + xr
        out.xi_wheel0[i] = xi_w0
        delta = xi_w0 - state.z[2 * i + 1] - xr
        F, _, n_c = contact_force(contact, wss[i], delta)
        if not (F <= run.force_limit) or not math.isfinite(delta):
            return STATUS_UNSTABLE, i
        out.force[0, i] = F
        out.xi_wheel[0, i] = xi_w0 - state.z[2 * i + 1]
        out.xi_rail[0, i] = xr
        if contact_record(contact, wss[i], 0, delta, n_c, out,
                          out.springs.shape[0] == out.force.shape[0] and i == group.main, i):
            return STATUS_EDGE, i
    return STATUS_OK, -1


@njit(cache=True)
def run_direct_group(n0, n1, run, track, vehicle, group, contact, wss, profs, roughs, state,
                     out):
    """Integrate steps n0 .. n1 - 1 of all wheels (step n0 > 0 advances from step n0 - 1).

    Step 0 evaluates the initial state (static equilibrium under every wheel's P: xi_W0 of
    each wheel set so that its bedding carries P) and writes its outputs.  The state is
    updated in place, so a run can be split into chunks.

    Parameters
    ----------
    n0, n1 : int, -
        First step and one past the last step of this chunk.
    run : RunRecord
        Of the wheel with the main flat: time step [s], impact position [m], preload P [N],
        force limit [N] (the static approaches are per wheel in ``group``).
    track : FETrack
        As :func:`wheelrail.core.direct.run_direct`'s, its contact path per wheel:
        ``dofs`` and ``Nw`` (n_wheels, n_steps, 4), ``cint`` [m/N] and ``x`` [m]
        (n_wheels, n_steps), each wheel's own positions.
    vehicle : NewmarkWheel
        The vehicle's mass [kg] and damping [N s/m] matrices (n_v, n_v) and the inverse of
        its Newmark matrix K_V + a0 M_V + a1 C_V [m/N]; DOFs of
        :func:`wheelrail.wheel.vehicle.matrices`, the contact masses at 2 i + 1.
    group : GroupRecord
        ``rel`` [m], ``static_approach`` [m] per wheel and ``main`` (the table fields are not
        read).
    contact : contact record
        The contact model (the same for every wheel).
    wss : tuple of workspaces
        The contact model's scratch per wheel.
    profs, roughs : tuple of ProfileRecord, RoughnessRecord
        Each wheel's profile (the main flat on wheel ``group.main``) and the roughness it
        meets over its own position [m].
    state : DirectState
        Track state [m, m/s, m/s2] (downward), the vehicle's state from its static
        equilibrium (upward), scratch ``work`` (3 + n_wheels, n_dof); updated in place.
    out : OutputRecord
        Per-wheel columns: force [N], wheel and rail displacement at each contact [m]
        (downward), contact length [m], the main wheel's spring forces [N] (if stored),
        the track loads (if any) and ``xi_wheel0`` (n_wheels,) [m].

    Returns
    -------
    status : int, -
        As :func:`wheelrail.core.direct.run_direct`'s.
    step : int, -
        Step at which the run stopped (n1 when ok).
    wheel : int, -
        The wheel whose contact stopped it (-1: none).
    """
    dt, P = run.dt, run.preload
    n_w = group.rel.shape[0]
    u, ud, udd = state.u, state.ud, state.udd
    z, zd, zdd = state.z, state.zd, state.zdd
    Mv, Cv, Kv_inv = vehicle.M, vehicle.C, vehicle.K_eff_inv
    n_dof, n_v = u.shape[0], z.shape[0]
    a0, a1, a2 = 4.0 / (dt * dt), 2.0 / dt, 4.0 / dt
    store_springs = out.springs.shape[0] == out.force.shape[0]
    u_pred, u_new = state.work[2], state.work[1]
    units = state.work[3:3 + n_w]
    rhs = np.zeros(n_dof)
    zr, z_new = np.empty(n_v), np.empty(n_v)
    Cm, Ct = np.empty((n_w, n_w)), np.empty((n_w, n_w))
    dh, r_pred = np.empty(n_w), np.empty(n_w)
    F, dl = np.empty(n_w), np.empty(n_w)
    nc = np.zeros(n_w, dtype=np.int64)
    for n in range(n0, n1):
        for i in range(n_w):
            x = track.x[i, n]
            contact_geometry(contact, wss[i], (x - run.x_impact) * profs[i].angle_rate, x,
                             math.inf, profs[i], roughs[i])
        if n == 0:
            status, bad = _static_step(run, track, group, contact, wss, state, out)
            if status != STATUS_OK:
                return status, n, bad
            continue
        # --- track: the force-free predictor and each wheel's unit response
        _track_predictor(track, state, a0, a1, a2, rhs, u_pred)
        for j in range(n_w):
            _unit_response(track, j, n, rhs, units[j])
        # --- vehicle: its predictor from the static equilibrium (forces F - P on it)
        for q in range(n_v):
            acc = 0.0
            for r in range(n_v):
                acc += Mv[q, r] * (a0 * z[r] + a2 * zd[r] + zdd[r]) + Cv[q, r] * (a1 * z[r] + zd[r])
            zr[q] = acc
        for i in range(n_w):
            zm_pred = 0.0
            for r in range(n_v):
                zm_pred += Kv_inv[2 * i + 1, r] * zr[r]
            r_pred[i] = _read(track, i, n, u_pred)
            dh[i] = out.xi_wheel0[i] - zm_pred - r_pred[i]
            for j in range(n_w):
                cw = Kv_inv[2 * i + 1, 2 * j + 1]
                dh[i] += cw * P
                Ct[i, j] = _read(track, i, n, units[j])
                Cm[i, j] = cw + Ct[i, j]
            Cm[i, i] += track.cint[i, n]
            F[i] = out.force[n - 1, i]
        # --- the coupled contact equations
        status, bad, _ = solve_coupled(contact, wss, dh, Cm, F, dl, nc)
        if status != STATUS_OK:
            return status, n, bad
        for i in range(n_w):
            if not (F[i] <= run.force_limit) or not math.isfinite(dl[i]):
                return STATUS_UNSTABLE, n, i
        # --- update track and vehicle
        for k in range(n_dof):
            acc = u_pred[k]
            for j in range(n_w):
                acc += F[j] * units[j][k]
            u_new[k] = acc
        _newmark_update(u, ud, udd, u_new, a0, a1, a2)
        for q in range(n_v):
            acc = 0.0
            for r in range(n_v):
                acc += Kv_inv[q, r] * zr[r]
            for j in range(n_w):
                acc += Kv_inv[q, 2 * j + 1] * (F[j] - P)
            z_new[q] = acc
        _newmark_update(z, zd, zdd, z_new, a0, a1, a2)
        for i in range(n_w):
            xir = r_pred[i] + track.cint[i, n] * F[i]
            for j in range(n_w):
                xir += Ct[i, j] * F[j]
            out.force[n, i] = F[i]
            out.xi_wheel[n, i] = out.xi_wheel0[i] - z[2 * i + 1]
            out.xi_rail[n, i] = xir
            if contact_record(contact, wss[i], n, dl[i], nc[i], out,
                              store_springs and i == group.main, i):
                return STATUS_EDGE, n, i
        if out.track_loads.shape[0]:
            read_loads(track, u, ud, n_dof, out.track_loads[n])
    return STATUS_OK, n1, -1
