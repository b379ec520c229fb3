"""The vehicle as one linear system: its wheels' 2-DOF models and what is above them.

With N wheels (:class:`~wheelrail.model.vehicle.Vehicle`) the inputs are the N contact
forces (upward on each contact mass) and the outputs the N contact-mass displacements
(upward).  Degrees of freedom, all upward: per wheel i its wheel mass u_M,i and contact mass
u_m,i (:mod:`wheelrail.wheel.twodof`), and with the bogie frame per bogie b its bounce z_b
and pitch theta_b (nose up at the front, positive offsets ahead).  The primary suspension of
wheel i joins u_M,i to the frame's point z_b + a_i theta_b, a_i the wheel's offset from the
bogie's centre; the secondary suspension joins z_b to the car body, held at its static
position.  With the preload frame each suspension's top is held (eq. 16) and the system is
N independent 2-DOF wheels.

The Green's-function matrix g[i, j](t) is the displacement of contact mass i per unit
impulse on contact mass j (:func:`greens_matrix`), its Fourier transform the receptance
matrix (:func:`receptance_matrix`); both exact with the matrix exponential.  The fast
kernel takes the exact first-order-hold discretisation (:func:`discretise`), the direct one
the matrices (:func:`matrices`).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..model.vehicle import Frame, Vehicle
from ..model.wheel import Wheel
from . import twodof

__all__ = ["matrices", "state_space", "discretise", "greens_matrix", "receptance_matrix",
           "static_compliance", "contact_dofs"]


def contact_dofs(vehicle: Vehicle) -> np.ndarray:
    """Indices of the contact masses' DOFs u_m,i in :func:`matrices` (wheel order).

    Parameters
    ----------
    vehicle : Vehicle
    """
    return 2 * np.arange(vehicle.n_wheels) + 1


def matrices(wheel: Wheel, vehicle: Vehicle):
    """Mass, damping and stiffness matrices of the vehicle (module docstring).

    DOFs: (u_M,1, u_m,1, ..., u_M,N, u_m,N) and with the bogie frame (z_1, theta_1, ...).

    Parameters
    ----------
    wheel : Wheel
        Every wheel's parameters.
    vehicle : Vehicle

    Returns
    -------
    M : ndarray (n_dof, n_dof), kg and kg m2
    C : ndarray (n_dof, n_dof), N s/m (N s and N m s on the pitch)
    K : ndarray (n_dof, n_dof), N/m (N and N m on the pitch)
    E : ndarray (n_dof, N)
        The contact forces' input (1 at u_m,i for wheel i's force).
    """
    n_w = vehicle.n_wheels
    bogies = vehicle.bogies
    n = 2 * n_w + 2 * len(bogies)
    M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    Mw, Cw, Kw = twodof.matrices(wheel)
    kS, cS = wheel.suspension_stiffness, wheel.suspension_damping
    for i in range(n_w):
        s = slice(2 * i, 2 * i + 2)
        M[s, s], C[s, s], K[s, s] = Mw, Cw, Kw
    x = vehicle.offsets
    for b, (members, centre) in enumerate(bogies):
        z, th = 2 * n_w + 2 * b, 2 * n_w + 2 * b + 1
        M[z, z], M[th, th] = vehicle.frame_mass, vehicle.frame_pitch_inertia
        K[z, z] += vehicle.secondary_stiffness
        C[z, z] += vehicle.secondary_damping
        for i in members:
            # the suspension joins u_M,i (dof 2i) to z + a theta: its stiffness over the
            # relative displacement e.q with e = (1 at u_M,i, -1 at z, -a at theta)
            e = np.zeros(n)
            e[2 * i], e[z], e[th] = 1.0, -1.0, -(x[i] - centre)
            K += kS * np.outer(e, e)
            C += cS * np.outer(e, e)
            K[2 * i, 2 * i] -= kS                     # twodof's matrices already hold it
            C[2 * i, 2 * i] -= cS
    E = np.zeros((n, n_w))
    E[contact_dofs(vehicle), np.arange(n_w)] = 1.0
    return M, C, K, E


def state_space(wheel: Wheel, vehicle: Vehicle):
    """State-space matrices, x = (q, q') with q the DOFs of :func:`matrices`.

    Parameters
    ----------
    wheel : Wheel
    vehicle : Vehicle

    Returns
    -------
    A : ndarray (2 n_dof, 2 n_dof)
    B : ndarray (2 n_dof, N), per kg
    C : ndarray (N, 2 n_dof), picks the contact masses' displacements [m]
    """
    M, Cd, K, E = matrices(wheel, vehicle)
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ K
    A[n:, n:] = -Minv @ Cd
    B = np.vstack([np.zeros_like(E), Minv @ E])
    Cout = np.hstack([E.T, np.zeros_like(E.T)])
    return A, B, Cout


def discretise(wheel: Wheel, vehicle: Vehicle, dt: float):
    """The exact first-order-hold discretisation of the vehicle for the fast kernel.

    x[n+1] = Phi x[n] + G0 F[n] + G1 F[n+1], u_m[n] = C x[n], with F the N contact forces
    linear over each step.  With the preload frame the blocks of the wheels are those of
    :func:`wheelrail.wheel.twodof.discretise` exactly (states (u_M, u_m, u_M', u_m') per
    wheel); with the bogie frame the states are those of :func:`state_space`.

    Parameters
    ----------
    wheel : Wheel
    vehicle : Vehicle
    dt : float, s

    Returns
    -------
    Phi : ndarray (n, n)
    G0, G1 : ndarray (n, N), per N
    C : ndarray (N, n)
    """
    n_w = vehicle.n_wheels
    if vehicle.frame is Frame.PRELOAD:
        phi, g0, g1, c = twodof.discretise(wheel, dt)
        Phi, G0, G1, C = (np.zeros((4 * n_w, 4 * n_w)), np.zeros((4 * n_w, n_w)),
                          np.zeros((4 * n_w, n_w)), np.zeros((n_w, 4 * n_w)))
        for i in range(n_w):
            s = slice(4 * i, 4 * i + 4)
            Phi[s, s], G0[s, i], G1[s, i], C[i, s] = phi, g0, g1, c
        return Phi, G0, G1, C
    A, B, C = state_space(wheel, vehicle)
    n, m = A.shape[0], n_w
    aug = np.zeros((n + 2 * m, n + 2 * m))
    aug[:n, :n] = A * dt
    aug[:n, n:n + m] = B * dt
    aug[n:n + m, n + m:] = np.eye(m)
    Ex = scipy.linalg.expm(aug)
    Phi, Gam1, Gam2 = Ex[:n, :n], Ex[:n, n:n + m], Ex[:n, n + m:]
    return Phi, Gam1 - Gam2, Gam2, C


def greens_matrix(wheel: Wheel, vehicle: Vehicle, dt: float, duration: float):
    """The vehicle's Green's-function matrix g[i, j](t) [m/(N s)] at the samples t = k dt.

    Parameters
    ----------
    wheel : Wheel
    vehicle : Vehicle
    dt : float, s
    duration : float, s

    Returns
    -------
    t : ndarray (n_t,), s
    g : ndarray (n_t, N, N), m/(N s)
        Displacement of contact mass i per unit impulse on contact mass j.
    """
    A, B, C = state_space(wheel, vehicle)
    n_t = int(round(duration / dt)) + 1
    phi = scipy.linalg.expm(A * dt)
    x = B.copy()
    g = np.empty((n_t, C.shape[0], B.shape[1]))
    for k in range(n_t):
        g[k] = C @ x
        x = phi @ x
    return np.arange(n_t) * dt, g


def receptance_matrix(wheel: Wheel, vehicle: Vehicle, frequency):
    """Receptance matrix H[i, j](f) [m/N] of the contact masses (upward displacement of i per
    unit upward force on j), the Fourier transform of :func:`greens_matrix`.

    Parameters
    ----------
    wheel : Wheel
    vehicle : Vehicle
    frequency : array_like, Hz

    Returns
    -------
    ndarray of complex (n_f, N, N), m/N
    """
    M, Cd, K, E = matrices(wheel, vehicle)
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    out = np.empty((f.size, E.shape[1], E.shape[1]), dtype=complex)
    for k, fk in enumerate(f):
        w = 2 * np.pi * fk
        out[k] = E.T @ np.linalg.solve(K - w * w * M + 1j * w * Cd, E)
    return out


def static_compliance(wheel: Wheel, vehicle: Vehicle) -> np.ndarray:
    """Static compliance matrix [m/N] of the contact masses, E^T K^-1 E (N, N).

    Parameters
    ----------
    wheel : Wheel
    vehicle : Vehicle
    """
    M, Cd, K, E = matrices(wheel, vehicle)
    return E.T @ np.linalg.solve(K, E)
