"""Numba kernel: one Newmark step of the finite-element track for many load cases at once.

Plain floats and arrays in SI units only.  The impulse responses of the track's moving
Green's functions (:mod:`wheelrail.track.greens`) integrate M u'' + C u' + K u = 0 from an initial
velocity, one column per excitation position.  Average acceleration (gamma = 1/2,
beta = 1/4; N. M. Newmark, J. Eng. Mech. Div. ASCE 85 (1959) 67-94), with a0 = 4/dt^2,
a1 = 2/dt, a2 = 4/dt::

    (K + a0 M + a1 C) u_{n+1} = M (a0 u_n + a2 u'_n + u''_n) + C (a1 u_n + u'_n)
    u'_{n+1}  = a1 (u_{n+1} - u_n) - u'_n
    u''_{n+1} = a0 (u_{n+1} - u_n) - a2 u'_n - u''_n

K_eff = K + a0 M + a1 C is factorised once (banded Cholesky, A = U^T U in LAPACK upper band
storage, as ``scipy.linalg.cholesky_banded`` returns it).  The state arrays are (n_dof,
n_cols) in row order, so that every operation runs along the columns of a row: the load
cases advance together, each with the arithmetic of a single one.
"""

from numba import njit

__all__ = ["newmark_step"]


@njit(cache=True)
def newmark_step(M_ptr, M_ind, M_dat, C_ptr, C_ind, C_dat, U, dt, disp, vel, acc,
                 new_disp, new_vel, new_acc, work):
    """Advance the state (disp, vel, acc) by one step into (new_disp, new_vel, new_acc).

    Parameters
    ----------
    M_ptr, M_ind, M_dat : ndarray, CSR mass matrix [kg]
    C_ptr, C_ind, C_dat : ndarray, CSR damping matrix [N s/m]
    U : ndarray (bw + 1, n_dof), sqrt(N/m)
        Cholesky factor of K + (4/dt^2) M + (2/dt) C in upper band storage.
    dt : float, s
    disp, vel, acc : ndarray (n_dof, n_cols), m, m/s, m/s2
        State at step n (not changed).
    new_disp, new_vel, new_acc : ndarray (n_dof, n_cols)
        Written with the state at step n + 1 (may not alias the inputs).
    work : ndarray (2, n_dof, n_cols)
        Scratch space.
    """
    n, nc = disp.shape
    a0 = 4.0 / (dt * dt)
    a1 = 2.0 / dt
    a2 = 4.0 / dt
    t1 = work[0]
    t2 = work[1]
    for i in range(n):
        for c in range(nc):
            t1[i, c] = a0 * disp[i, c] + a2 * vel[i, c] + acc[i, c]
            t2[i, c] = a1 * disp[i, c] + vel[i, c]
    # right-hand side M t1 + C t2 into new_disp
    for i in range(n):
        for c in range(nc):
            new_disp[i, c] = 0.0
        for k in range(M_ptr[i], M_ptr[i + 1]):
            m = M_dat[k]
            j = M_ind[k]
            for c in range(nc):
                new_disp[i, c] += m * t1[j, c]
        for k in range(C_ptr[i], C_ptr[i + 1]):
            cc = C_dat[k]
            j = C_ind[k]
            for c in range(nc):
                new_disp[i, c] += cc * t2[j, c]
    # U^T y = rhs (forward), U x = y (backward), in place
    bw = U.shape[0] - 1
    for j in range(n):
        i0 = j - bw if j > bw else 0
        for i in range(i0, j):
            u = U[bw + i - j, j]
            for c in range(nc):
                new_disp[j, c] -= u * new_disp[i, c]
        d = U[bw, j]
        for c in range(nc):
            new_disp[j, c] /= d
    for i in range(n - 1, -1, -1):
        j1 = i + bw if i + bw < n else n - 1
        for j in range(i + 1, j1 + 1):
            u = U[bw + i - j, j]
            for c in range(nc):
                new_disp[i, c] -= u * new_disp[j, c]
        d = U[bw, i]
        for c in range(nc):
            new_disp[i, c] /= d
    for i in range(n):
        for c in range(nc):
            du = new_disp[i, c] - disp[i, c]
            new_vel[i, c] = a1 * du - vel[i, c]
            new_acc[i, c] = a0 * du - a2 * vel[i, c] - acc[i, c]
