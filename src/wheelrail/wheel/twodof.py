"""The 2-DOF wheel: state-space form, exact Green's function and receptance.

Degrees of freedom (both positive in the direction of the contact force on the wheel, i.e.
upward): u_M of the wheel mass M_W and u_m of the contact mass m_W.  The top of the primary
suspension is fixed (eq. 16).  Equations of motion::

    M_W u_M'' + c_S u_M' + k_S u_M + c_W (u_M' - u_m') + k_W (u_M - u_m) = 0
    m_W u_m'' + c_W (u_m' - u_M') + k_W (u_m - u_M)                     = F(t)

The Green's function g_W(t) is the displacement u_m per unit impulse on m_W at t = 0
(eq. 17); it is evaluated exactly with the matrix exponential, g_W(t) = C exp(A t) B.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..model.parameters import Wheel

__all__ = ["matrices", "state_space", "greens_function", "receptance", "static_receptance",
           "discretise"]


def matrices(wheel: Wheel):
    """Mass, damping and stiffness matrices of the 2-DOF wheel, DOFs (u_M, u_m) upward.

    The equations of motion of the module docstring: M z'' + C z' + K z = e_m F.

    Parameters
    ----------
    wheel : Wheel

    Returns
    -------
    M : ndarray, shape (2, 2), kg
    C : ndarray, shape (2, 2), N s/m
    K : ndarray, shape (2, 2), N/m
    """
    kS, cS = wheel.suspension_stiffness, wheel.suspension_damping
    kW, cW = wheel.stiffness, wheel.damping
    M = np.diag([wheel.mass, wheel.contact_mass])
    C = np.array([[cS + cW, -cW], [-cW, cW]])
    K = np.array([[kS + kW, -kW], [-kW, kW]])
    return M, C, K


def state_space(wheel: Wheel):
    """State-space matrices of the wheel, x = (u_M, u_m, u_M', u_m').

    Returns
    -------
    A : ndarray, shape (4, 4), 1/s and 1/s2
    B : ndarray, shape (4,), 1/kg (force on the contact mass)
    C : ndarray, shape (4,), - (picks u_m [m])
    """
    Mm, Cd, K = matrices(wheel)
    Minv = np.linalg.inv(Mm)
    A = np.zeros((4, 4))
    A[:2, 2:] = np.eye(2)
    A[2:, :2] = -Minv @ K
    A[2:, 2:] = -Minv @ Cd
    B = np.array([0.0, 0.0, 0.0, 1.0 / wheel.contact_mass])
    C = np.array([0.0, 1.0, 0.0, 0.0])
    return A, B, C


def greens_function(wheel: Wheel, dt: float, duration: float):
    """Green's function g_W(t) of the wheel at the contact point (paper Fig. 4a).

    Parameters
    ----------
    wheel : Wheel
    dt : float, s
        Sampling interval.
    duration : float, s
        Length of the returned function.

    Returns
    -------
    t : ndarray, shape (n,), s
    g : ndarray, shape (n,), m/(N s)
        Displacement of the contact point per unit impulse there, exact at the samples.
    """
    A, B, C = state_space(wheel)
    n = int(round(duration / dt)) + 1
    phi = scipy.linalg.expm(A * dt)
    x = B.copy()
    g = np.empty(n)
    for k in range(n):
        g[k] = C @ x
        x = phi @ x
    return np.arange(n) * dt, g


def receptance(wheel: Wheel, frequency):
    """Point receptance of the wheel at the contact point.

    Parameters
    ----------
    wheel : Wheel
    frequency : array_like, Hz

    Returns
    -------
    ndarray of complex, m/N
        H(f) = C (i 2 pi f I - A)^-1 B, the Fourier transform of g_W.
    """
    A, B, C = state_space(wheel)
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    out = np.empty(f.shape, dtype=complex)
    eye = np.eye(4)
    for i, fi in enumerate(f):
        out[i] = C @ np.linalg.solve(2j * np.pi * fi * eye - A, B)
    return out


def static_receptance(wheel: Wheel) -> float:
    """Static compliance at the contact point, 1/k_S + 1/k_W [m/N] (the integral of g_W).

    Parameters
    ----------
    wheel : Wheel
    """
    return 1.0 / wheel.suspension_stiffness + 1.0 / wheel.stiffness


def discretise(wheel: Wheel, dt: float):
    """Exact first-order-hold discretisation of the wheel for the time stepping.

    With the contact force F varying linearly over each step (the same assumption as the
    trapezoidal convolution of eq. 17), the state obeys exactly::

        x[n+1] = Phi x[n] + G0 F[n] + G1 F[n+1],   u_m[n] = C x[n]

    which is the convolution of F with g_W evaluated recursively (O(1) per step instead of
    O(length of g_W)).

    Parameters
    ----------
    wheel : Wheel
    dt : float, s
        Time step.

    Returns
    -------
    Phi : ndarray, shape (4, 4)
    G0, G1 : ndarray, shape (4,), per N
    C : ndarray, shape (4,)
    """
    A, B, C = state_space(wheel)
    n = 4
    aug = np.zeros((n + 2, n + 2))
    aug[:n, :n] = A * dt
    aug[:n, n] = B * dt
    aug[n, n + 1] = 1.0
    E = scipy.linalg.expm(aug)
    Phi = E[:n, :n]
    Gam1 = E[:n, n]        # int_0^dt e^{As} ds B
    Gam2 = E[:n, n + 1]    # int_0^dt e^{As} (dt - s) ds B / dt
    # u(t_n + s) = F_n + (F_{n+1} - F_n) s / dt  ->  x_{n+1} = Phi x_n + Gam1 F_n + Gam2 (F_{n+1} - F_n)
    G0 = Gam1 - Gam2
    G1 = Gam2
    return Phi, G0, G1, C
