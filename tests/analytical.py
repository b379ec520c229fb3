"""Analytic and independent reference solutions for the tests (not used by the library).

Each function derives its result from beam theory, contact theory or a general-purpose
integrator, never from wheelrail's own numerics.
"""

import numpy as np
import scipy.integrate


def hertz_force(E, nu, R, delta):
    """Hertz force [N] of the 1-D bedding on the reduced wheel (NOTES.md).

    F = (4/3) E / (2 (1 - nu^2)) sqrt(R) delta^1.5 for a bedding of stiffness
    E / (2 (1 - nu^2)) per unit length on a parabola of radius R/2.
    """
    return 4.0 / 3.0 * E / (2 * (1 - nu ** 2)) * np.sqrt(R) * delta ** 1.5


def wheel_impulse_response_ivp(M, m, kS, cS, kW, cW, t):
    """Displacement of the contact mass per unit impulse on it, by an adaptive RK integrator.

    Initial velocity 1/m of the contact mass, everything else at rest.
    """
    def rhs(_, y):
        uM, um, vM, vm = y
        aM = (-kS * uM - cS * vM - kW * (uM - um) - cW * (vM - vm)) / M
        am = (-kW * (um - uM) - cW * (vm - vM)) / m
        return [vM, vm, aM, am]

    sol = scipy.integrate.solve_ivp(rhs, (0, t[-1]), [0, 0, 0, 1.0 / m], t_eval=t,
                                    method="DOP853", rtol=1e-10, atol=1e-16)
    return sol.y[1]


def wheel_receptance_2dof(M, m, kS, cS, kW, cW, f):
    """Receptance [m/N] of the contact mass from the 2x2 dynamic stiffness matrix."""
    w = 2 * np.pi * np.asarray(f)
    zS = kS + 1j * w * cS
    zW = kW + 1j * w * cW
    a = zS + zW - w ** 2 * M
    b = -zW
    d = zW - w ** 2 * m
    det = a * d - b * b
    return a / det


def ss_timoshenko_flexibility(L, EI, kGA, x, a):
    """Deflection [m/N] at x of a simply supported Timoshenko beam (span L) under a unit load at a.

    Bending (Euler-Bernoulli) part plus shear part, closed form.
    """
    x = np.asarray(x, dtype=float)
    a = np.asarray(a, dtype=float)
    lo = np.minimum(x, a)
    hi = np.maximum(x, a)
    b = L - hi
    bend = lo * b * (L ** 2 - b ** 2 - lo ** 2) / (6 * EI * L)
    shear = lo * b / (kGA * L)   # shear force a-side (L-a)/L, b-side -a/L
    return bend + shear


def discretely_supported_static(EI, kGA, k_support, spacing, n_bays, x_load, x_read, margin=10):
    """Static deflection [m/N] of a Timoshenko beam on discrete springs, by the flexibility method.

    The beam (n_bays bays, springs of stiffness ``k_support`` at every sleeper) is embedded in
    a simply supported span ``margin`` bays longer at each end; the spring reactions follow
    from compatibility with the closed-form Timoshenko flexibility.  Positions are measured
    from the first spring.
    """
    L = (n_bays + 2 * margin) * spacing
    xs = (np.arange(n_bays + 1) + margin) * spacing
    xl = x_load + margin * spacing
    xr = np.atleast_1d(x_read) + margin * spacing
    G = ss_timoshenko_flexibility(L, EI, kGA, xs[:, None], xs[None, :])
    g_load = ss_timoshenko_flexibility(L, EI, kGA, xs, xl)
    # w_j = g_load_j - sum_i G_ji R_i,  R_i = k w_i
    A = np.eye(len(xs)) + G * k_support
    w_s = np.linalg.solve(A, g_load)
    R = k_support * w_s
    return (ss_timoshenko_flexibility(L, EI, kGA, xr, xl)
            - ss_timoshenko_flexibility(L, EI, kGA, xr[:, None], xs[None, :]) @ R)


def discretely_supported_static_loads(EI, kGA, k_support, spacing, n_bays, x_load, x_read,
                                      margin=10):
    """Spring reactions and bending moment [per unit load] of :func:`discretely_supported_static`.

    The same flexibility method; the reference beam (simply supported, ``margin`` bays longer
    at each end) is statically determinate, so its bending moment under the unit load and the
    spring reactions is closed form: M(x) = M_ss(x; x_load) - sum_i R_i M_ss(x; x_i) with
    M_ss(x; a) = (L - a) x / L for x <= a, a (L - x) / L beyond (sagging positive).

    Returns
    -------
    R : ndarray (n_bays + 1,)
        Reaction of each spring (positive carrying the load).
    M : ndarray, m
        Bending moment at the positions ``x_read`` (measured from the first spring).
    """
    L = (n_bays + 2 * margin) * spacing
    xs = (np.arange(n_bays + 1) + margin) * spacing
    xl = x_load + margin * spacing
    xr = np.atleast_1d(np.asarray(x_read, dtype=float)) + margin * spacing
    G = ss_timoshenko_flexibility(L, EI, kGA, xs[:, None], xs[None, :])
    g_load = ss_timoshenko_flexibility(L, EI, kGA, xs, xl)
    w_s = np.linalg.solve(np.eye(len(xs)) + G * k_support, g_load)
    R = k_support * w_s

    def m_ss(x, a):
        return np.where(x <= a, (L - a) * x / L, a * (L - x) / L)

    M = m_ss(xr, xl) - (m_ss(xr[:, None], xs[None, :]) @ R)
    return R, M


def winkler_beam_deflection(EI, k_foundation, x):
    """Deflection [m/N] of an infinite Euler-Bernoulli beam on a Winkler foundation, unit load at 0.

    w(x) = beta / (2 k) exp(-beta |x|) (cos beta|x| + sin beta|x|), beta = (k / 4EI)^(1/4).
    """
    beta = (k_foundation / (4 * EI)) ** 0.25
    ax = np.abs(np.asarray(x, dtype=float))
    return beta / (2 * k_foundation) * np.exp(-beta * ax) * (np.cos(beta * ax) + np.sin(beta * ax))


def rotated_contour_profile(r_func, phi, R, x_prime, n=200001):
    """Wheel profile by eq. (9) of the paper: rotate a densely sampled contour, interpolate.

    The contour r(psi) is sampled at n angles around the bottom, rotated by phi + pi/2 and
    lifted by (0, R); the lower surface is interpolated at ``x_prime``.
    """
    psi = phi + np.linspace(-0.6, 0.6, n)
    r = r_func(psi)
    c, s = np.cos(phi + np.pi / 2), np.sin(phi + np.pi / 2)
    X, Y = r * np.cos(psi), r * np.sin(psi)
    xq = c * X + s * Y
    zq = -s * X + c * Y + R
    order = np.argsort(xq)
    return np.interp(x_prime, xq[order], zq[order])


def bedding_force_on_circle(k, R_star, delta):
    """Force [N] of a continuous bedding k [N/m2] on a circle of radius R_star [m] at approach delta [m].

    F = k int_{-c}^{c} (delta - (R* - sqrt(R*^2 - x^2))) dx,  c^2 = R*^2 - (R* - delta)^2,
    by adaptive quadrature: the limit of the discrete springs as their spacing tends to zero.
    """
    c = np.sqrt(R_star ** 2 - (R_star - delta) ** 2)
    val, _ = scipy.integrate.quad(lambda x: delta - (R_star - np.sqrt(R_star ** 2 - x ** 2)), -c, c,
                                  epsabs=0.0, epsrel=1e-13, limit=200)
    return k * val


def circle_versus_parabola(R_star, delta):
    """Relative change [-] of the bedding force from the Hertz parabola to the true circle.

    z = x^2/(2R*) + x^4/(8R*^3) + ...: the quartic term takes int x^4/(8R*^3) dx = a^5/(20 R*^3)
    from the parabola's (4/3) delta a (a^2 = 2 R* delta), i.e. -(3/40) (a/R*)^2 to leading order.
    """
    a2 = 2 * R_star * delta
    return -3.0 / 40.0 * a2 / R_star ** 2


def bernoulli2(theta):
    """Periodic Bernoulli polynomial B2({theta}) = t^2 - t + 1/6, t the fractional part of theta."""
    t = np.mod(theta, 1.0)
    return t * t - t + 1.0 / 6.0


def spring_sum_error(k, R_star, delta, h, theta):
    """Leading error [N] of the spring sum h sum_j f(j h) against the integral of f (Euler-Maclaurin).

    f = k (delta - z)_+ is smooth except at the contact edges +-c, where its slope jumps by
    J = k c / sqrt(R*^2 - c^2).  Each such kink adds -(h^2/2) J B2(theta) to the trapezoidal
    sum over the whole line (theta: the edge's distance from the nearest spring inside the
    contact, in spacings); both edges of the symmetric contact sit at the same theta.
    """
    c = np.sqrt(R_star ** 2 - (R_star - delta) ** 2)
    J = k * c / np.sqrt(R_star ** 2 - c ** 2)
    return -h ** 2 * J * bernoulli2(theta)


def pinned_pinned_euler_bernoulli(EI, rhoA, L, rhoI=0.0):
    """First bending frequency [Hz] of a simply supported Rayleigh (rhoI > 0) or Euler-Bernoulli span L.

    w^2 = EI k^4 / (rhoA + rhoI k^2),  k = pi / L  (no shear deformation).
    """
    k = np.pi / L
    return float(np.sqrt(EI * k ** 4 / (rhoA + rhoI * k ** 2)) / (2 * np.pi))


def moving_load_deflection(EI, kGA, rhoA, rhoI, k, c, v, xi=0.0):
    """Steady deflection [m/N] under a unit constant load moving at v [m/s] on an infinite
    Rayleigh-Timoshenko beam on a damped Winkler foundation (k [N/m2], c [N s/m2]).

    In the frame moving with the load, xi = x - v t, d/dt = -v d/dxi, the Fourier transform
    (d/dxi -> i kappa) of
        rhoA w_tt - kGA (w'' - psi') + c w_t + k w = delta(xi),
        rhoI psi_tt - EI psi'' - kGA (w' - psi) = 0
    gives W(kappa) = D(kappa) / Q(kappa) with D = (EI - rhoI v^2) kappa^2 + kGA and
    Q = kGA (EI - rhoI v^2) kappa^4 + (k - i c v kappa - rhoA v^2 kappa^2) D, of degree 4
    (Fryba, "Vibration of solids and structures under moving loads", ch. 1 and 4, for the
    Euler-Bernoulli limit kGA -> inf, rhoI = 0).  Below the critical speed, with c > 0, no root
    of Q is real, and w(0) = (1/2 pi) int W dkappa = i sum over the roots kappa_j in the upper
    half plane of D(kappa_j) / Q'(kappa_j) (two of them; D/Q ~ kappa^-2: the arc vanishes).
    At a distance ``xi`` [m] ahead of the load (negative: behind), w(xi) = (1/2 pi) int W
    e^(i kappa xi) dkappa: the residues of the upper half plane for xi >= 0 and minus those of
    the lower one for xi < 0, each with its factor e^(i kappa_j xi), which decays there.
    """
    a = EI - rhoI * v ** 2
    D = np.array([a, 0.0, kGA], dtype=complex)
    Q = (np.polymul([kGA * a, 0, 0, 0, 0], [1.0])
         + np.polymul([-rhoA * v ** 2, -1j * c * v, k], D))
    roots = np.roots(Q)
    up = roots[roots.imag > 0]
    if len(up) != 2:
        raise ValueError("a root of the characteristic equation is real: at or above a critical speed")
    half, sign = (up, 1.0) if xi >= 0 else (roots[roots.imag < 0], -1.0)
    w = sign * 1j * np.sum(np.polyval(D, half) / np.polyval(np.polyder(Q), half)
                           * np.exp(1j * half * xi))
    return float(w.real)
