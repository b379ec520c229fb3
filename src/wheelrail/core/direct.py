"""Numba kernel: direct time integration of track, wheel and contact (verification solver).

Plain floats and arrays in SI units only.  The same model as the fast solver
(:mod:`wheelrail.core.stepping`, paper eqs 16-20), integrated without Green's functions:

Track (finite elements, displacements u downward, :mod:`wheelrail.track.fe`)::

    M u'' + C u' + K u = N(x_R(t)) F(t)

with N(x) the consistent load vector of a unit point load at the contact point
x_R(t) = origin + x(t) (element shape functions).  The rail displacement under the wheel is
read with the same functions plus the element-interior (shear kink) compliance c_int(x)::

    xi_R(t) = N(x_R)^T u(t) + c_int(x_R) F(t)                                  (18)

Wheel (2 DOF below the fixed suspension top, eq. 16; z = (u_M, u_m) upward, measured from
the static equilibrium under the preload P, see :mod:`wheelrail.wheel.twodof`)::

    M_W z'' + C_W z' + K_W z = e_m (F(t) - P),      xi_W(t) = xi_W0 - u_m(t)     (17)

Contact (eq. 19): the force of the contact model of the ``contact`` record as a monotone
function of the approach on the current geometry (:mod:`wheelrail.core.contact`), for the
paper's Winkler bedding::

    F = sum_j k dx' max(0, delta - s_j),   delta = xi_W - xi_R,
    s_j = z_W(phi, x'_j) - r(x + x'_j)

with z_W the profile of the wheel with all its flats and r the combined roughness table:
the same model functions and gap function as the fast kernel's
(:mod:`wheelrail.core.contact_models`, :func:`wheelrail.core.profile.window_gap`).  The
inputs are the records of :mod:`wheelrail.core.records`, built by :mod:`wheelrail.assembly.assemble`;
the run, contact, profile, roughness and output records are the fast kernel's.

Time stepping: Newmark average acceleration (gamma = 1/2, beta = 1/4; unconditionally
stable, no numerical damping) for track and wheel together.  With a0 = 4/dt^2, a1 = 2/dt,
each step solves::

    (K + a0 M + a1 C) u_{n+1} = M (a0 u_n + 4/dt u'_n + u''_n) + C (a1 u_n + u'_n)
                                + N_{n+1} F_{n+1}

and the same for the wheel.  Both are linear in the unknown force, so
u_{n+1} = u_pred + F_{n+1} u_unit with u_unit = K_eff^-1 N_{n+1} (and z_{n+1} =
z_pred + (F_{n+1} - P) z_unit), and the approach becomes delta = delta_hist - c F with

    c = z_unit,m + N_{n+1}^T u_unit + c_int(x_{n+1})

the compliance of the current force on wheel and rail.  The contact equation is then the
scalar monotone equation that :func:`wheelrail.core.contact.contact_solve` solves:
the force is converged within each step (fully implicit, no iteration between subsystems).
K_eff is factorised once (banded Cholesky, A = U^T U in LAPACK upper band storage); each
step costs two banded triangular solve pairs and two sparse matrix-vector products.

References: N. M. Newmark, J. Eng. Mech. Div. ASCE 85 (1959) 67-94; Pieringer, Kropp,
Nielsen (the paper in shared/paper), eqs 16-20.
"""

import math

import numpy as np
from numba import njit

from .contact_models import (contact_force, contact_geometry, contact_record, contact_solve,
                             contact_workspace)
from .stepping import STATUS_EDGE, STATUS_NO_CONVERGENCE, STATUS_OK, STATUS_UNSTABLE

__all__ = ["banded_cholesky_solve", "csr_matvec", "read_loads", "run_direct"]


@njit(cache=True)
def banded_cholesky_solve(U, b, first, out):
    """Solve U^T U x = b with U upper triangular in LAPACK upper band storage.

    Parameters
    ----------
    U : ndarray (bw + 1, n), sqrt of the units of A
        Cholesky factor, ``U[bw + i - j, j] = U_ij`` for j - bw <= i <= j (as returned by
        ``scipy.linalg.cholesky_banded(..., lower=False)``).
    b : ndarray (n,), units of A x
        Right-hand side.
    first : int, -
        Index of the first non-zero entry of ``b`` (0 if unknown); the forward
        substitution starts there.
    out : ndarray (n,), units of x
        Written with x (may not alias ``b``).
    """
    bw = U.shape[0] - 1
    n = U.shape[1]
    for j in range(first):
        out[j] = 0.0
    # forward: U^T y = b
    for j in range(first, n):
        acc = b[j]
        i0 = j - bw
        if i0 < first:
            i0 = first
        for i in range(i0, j):
            acc -= U[bw + i - j, j] * out[i]
        out[j] = acc / U[bw, j]
    # backward: U x = y
    for i in range(n - 1, -1, -1):
        acc = out[i]
        j1 = i + bw
        if j1 > n - 1:
            j1 = n - 1
        for j in range(i + 1, j1 + 1):
            acc -= U[bw + i - j, j] * out[j]
        out[i] = acc / U[bw, i]


@njit(cache=True)
def read_loads(track, u, ud, n_dof, out):
    """out[i] = sum_j R[i, j] [u; ud]_j with the CSR readout of ``track`` (FETrack.R_*).

    Parameters
    ----------
    track : FETrack
    u, ud : ndarray (n_dof,), m and m/s
        The track's displacements and velocities.
    n_dof : int
    out : ndarray (n_points,)
        Written with the loads (their units).
    """
    for i in range(out.shape[0]):
        acc = 0.0
        for k in range(track.R_ptr[i], track.R_ptr[i + 1]):
            j = track.R_ind[k]
            acc += track.R_dat[k] * (u[j] if j < n_dof else ud[j - n_dof])
        out[i] = acc


@njit(cache=True)
def csr_matvec(indptr, indices, data, x, out):
    """out = A x for a CSR matrix.

    Parameters
    ----------
    indptr, indices : ndarray, int, -
        CSR row pointers and column indices.
    data : ndarray, units of A
        CSR values.
    x : ndarray (n,), units of x
    out : ndarray (n,), units of A x
        Written with A x.
    """
    for i in range(indptr.shape[0] - 1):
        acc = 0.0
        for k in range(indptr[i], indptr[i + 1]):
            acc += data[k] * x[indices[k]]
        out[i] = acc


@njit(cache=True)
def run_direct(n0, n1, run, track, wheel, contact, prof, rough, state, out):
    """Integrate steps n0 .. n1 - 1 (step n0 > 0 advances from the state at n0 - 1).

    Step 0 only evaluates the initial state (static equilibrium under P: the static wheel
    position xi_W0 is set so that the bedding carries P) and writes its outputs.  The state
    is updated in place, so a run can be split into chunks.

    Parameters
    ----------
    n0, n1 : int, -
        First step and one past the last step of this chunk.
    run : RunRecord
        Time step [s], positions [m], preload P [N], static approach [m], force limit [N].
    track : FETrack
        Banded Cholesky factor of K_eff = K + (4/dt^2) M + (2/dt) C [sqrt(N/m)], the track
        mass [kg] and damping [N s/m] matrices in CSR form, and along the contact path the
        element DOFs, deflection shape functions, element-interior compliance [m/N] and the
        wheel-centre positions [m].
    wheel : NewmarkWheel
        Wheel mass [kg] and damping [N s/m] matrices, DOFs (u_M, u_m) upward, and the
        inverse [m/N] of its Newmark matrix K_W + (4/dt^2) M_W + (2/dt) C_W.
    contact : ContactRecord, HertzRecord or HalfspaceRecord
        The contact model's record (:mod:`wheelrail.core.contact_models`).
    prof : ProfileRecord
        Wheel profile with all flats on the reduced wheel.
    rough : RoughnessRecord
        Combined roughness table [m] (empty: none).
    state : DirectState
        Track displacement [m], velocity [m/s], acceleration [m/s2] (downward), wheel state
        from the static equilibrium (upward) and scratch space; updated in place.
    out : OutputRecord
        Written with force [N], wheel and rail displacement at the contact point [m]
        (downward), contact length [m], spring forces [N] (if stored) and xi_W0 [m].

    Returns
    -------
    status : int, -
        0 ok, 1 unstable (force not finite or above ``run.force_limit``), 2 the contact
        reached the edge of the window, 3 the contact equation did not converge.
    step : int, -
        Step at which the run stopped (n1 when ok).
    """
    dt = run.dt
    P = run.preload
    u = state.u
    ud = state.ud
    udd = state.udd
    z = state.z
    zd = state.zd
    zdd = state.zdd
    U = track.U
    dofs = track.dofs
    Nw = track.Nw
    cint = track.cint
    x = track.x
    Mw = wheel.M
    Cw = wheel.C
    Kw_inv = wheel.K_eff_inv
    n_dof = u.shape[0]
    a0 = 4.0 / (dt * dt)
    a1 = 2.0 / dt
    a2 = 4.0 / dt
    store_springs = out.springs.shape[0] == out.force.shape[0]
    tmp_a = state.work[0]
    tmp_b = state.work[1]
    u_pred = state.work[2]
    u_unit = state.work[3]
    rhs = np.empty(n_dof)
    zr = np.empty(2)
    ws = contact_workspace(contact, prof)
    xi_w0 = out.xi_wheel0[0]
    for n in range(n0, n1):
        phi = (x[n] - run.x_impact) * prof.angle_rate
        contact_geometry(contact, ws, phi, x[n], math.inf, prof, rough)
        if n == 0:
            xr = cint[0] * P
            for k in range(4):
                xr += Nw[0, k] * u[dofs[0, k]]
            xi_w0 = run.static_approach + xr
            out.xi_wheel0[0] = xi_w0
            delta = xi_w0 - z[1] - xr
            F, _, n_c = contact_force(contact, ws, delta)
            xir = xr
            if not (F <= run.force_limit) or not math.isfinite(delta):
                return STATUS_UNSTABLE, n
        else:
            # --- track predictor (force-free part) and unit response
            for i in range(n_dof):
                tmp_a[i] = a0 * u[i] + a2 * ud[i] + udd[i]
                tmp_b[i] = a1 * u[i] + ud[i]
            csr_matvec(track.M_ptr, track.M_ind, track.M_dat, tmp_a, rhs)
            csr_matvec(track.C_ptr, track.C_ind, track.C_dat, tmp_b, tmp_a)
            for i in range(n_dof):
                rhs[i] += tmp_a[i]
            banded_cholesky_solve(U, rhs, 0, u_pred)
            for i in range(n_dof):
                rhs[i] = 0.0
            first = n_dof
            for k in range(4):
                d = dofs[n, k]
                rhs[d] += Nw[n, k]
                if d < first:
                    first = d
            banded_cholesky_solve(U, rhs, first, u_unit)
            for k in range(4):
                rhs[dofs[n, k]] = 0.0
            c_rail = cint[n]
            r_pred = 0.0
            for k in range(4):
                c_rail += Nw[n, k] * u_unit[dofs[n, k]]
                r_pred += Nw[n, k] * u_pred[dofs[n, k]]
            # --- wheel predictor and unit response (force F - P on the contact mass)
            for q in range(2):
                acc = 0.0
                for r in range(2):
                    acc += Mw[q, r] * (a0 * z[r] + a2 * zd[r] + zdd[r]) + Cw[q, r] * (a1 * z[r] + zd[r])
                zr[q] = acc
            zm_pred = Kw_inv[1, 0] * zr[0] + Kw_inv[1, 1] * zr[1]
            c_wheel = Kw_inv[1, 1]
            # delta = xi_w0 - (zm_pred + c_wheel (F - P)) - (r_pred + c_rail F)
            delta_hist = xi_w0 - zm_pred + c_wheel * P - r_pred
            F, delta, n_c = contact_solve(contact, ws, delta_hist, c_wheel + c_rail)
            if n_c < 0:
                return STATUS_NO_CONVERGENCE, n
            if not (F <= run.force_limit) or not math.isfinite(delta):
                return STATUS_UNSTABLE, n
            # --- update track and wheel
            for i in range(n_dof):
                un = u_pred[i] + F * u_unit[i]
                du = un - u[i]
                ud_new = a1 * du - ud[i]
                udd[i] = a0 * du - a2 * ud[i] - udd[i]
                ud[i] = ud_new
                u[i] = un
            for q in range(2):
                zn = Kw_inv[q, 0] * zr[0] + Kw_inv[q, 1] * (zr[1] + F - P)
                dz = zn - z[q]
                zd_new = a1 * dz - zd[q]
                zdd[q] = a0 * dz - a2 * zd[q] - zdd[q]
                zd[q] = zd_new
                z[q] = zn
            xir = r_pred + c_rail * F
        out.force[n, 0] = F                       # one wheel: column 0
        out.xi_wheel[n, 0] = xi_w0 - z[1]
        out.xi_rail[n, 0] = xir
        if out.track_loads.shape[0]:
            read_loads(track, u, ud, n_dof, out.track_loads[n])
        if contact_record(contact, ws, n, delta, n_c, out, store_springs, 0):
            return STATUS_EDGE, n
    return STATUS_OK, n1
