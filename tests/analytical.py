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


# ------------------------------------------------------------ frequency domain, linear
def _moving_harmonic_polys(EI, kGA, rhoA, rhoI, k, c, v, omega):
    """Numerator and denominator of W(kappa) (:func:`moving_harmonic_receptance`) as
    numpy.poly1d in the wavenumber kappa [1/m]."""
    u = np.poly1d([-v, omega])                       # omega_beam = Omega - kappa v
    num = np.poly1d([EI, 0.0, kGA]) - rhoI * u * u
    den = (k + 1j * c * u - rhoA * u * u) * num + kGA * np.poly1d([1.0, 0.0, 0.0]) * (
        np.poly1d([EI, 0.0, 0.0]) - rhoI * u * u)
    return num, den


def moving_harmonic_receptance(EI, kGA, rhoA, rhoI, k, c, v, frequency, xi=0.0):
    """Complex steady deflection [m/N] at ``xi`` [m] ahead of (negative: behind) a unit
    harmonic point load e^(i Omega t), Omega = 2 pi f, moving at v [m/s] on the infinite
    Rayleigh-Timoshenko beam on a damped Winkler foundation of :func:`moving_load_deflection`
    (EI [N m2], kGA [N], rhoA [kg/m], rhoI [kg m], k [N/m2], c [N s/m2]; displacement and load
    positive downward).

    In the moving frame xi = x - v t the response is W(xi) e^(i Omega t); with
    w(xi) = (1/2 pi) int W(kappa) e^(i kappa xi) dkappa a material point sees the time
    derivative d/dt|_x = d/dt|_xi - v d/dxi -> i (Omega - kappa v) = i omega_beam (the
    Doppler-shifted frequency of the wave kappa in the beam's own frame), and the beam
    equations of :func:`moving_load_deflection` give

        W(kappa) = D / Q,  D = EI kappa^2 + kGA - rhoI omega_beam^2,
        Q = (k + i c omega_beam - rhoA omega_beam^2) D + kGA kappa^2 (EI kappa^2 - rhoI omega_beam^2),

    at Omega = 0 the D and Q of :func:`moving_load_deflection`, at v = 0 the stationary
    receptance.  With c > 0 Q has no real root below the critical speed (Im Q = c omega_beam D
    vanishes only where omega_beam = 0, and there Q = k D + kGA EI kappa^4 > 0), so W is
    smooth and decays as kappa^-2.  Folding kappa < 0 onto kappa > 0,

        w(xi) = (1/2 pi) int_0^inf [S(kappa) cos(kappa |xi|) + i sgn(xi) A(kappa) sin(kappa |xi|)] dkappa,

    S = W(kappa) + W(-kappa), A = W(kappa) - W(-kappa), each of the four real integrals by
    QUADPACK's QAWF (scipy.integrate.quad with weight 'cos' / 'sin' on [0, inf)), or at
    xi = 0 by QAGI.  The wavenumber is scaled by beta = (k / 4 EI)^(1/4).  QUADPACK's error
    estimates stay below 1e-9 of |w| (:func:`moving_harmonic_receptance_residues`, the
    closed form by residues, agrees within 1e-9 in the tests).
    """
    num, den = _moving_harmonic_polys(EI, kGA, rhoA, rhoI, k, c, v, 2 * np.pi * frequency)
    beta = (k / (4 * EI)) ** 0.25

    def W(q):
        return num(q) / den(q)

    def S(s):
        q = beta * s
        return beta * (W(q) + W(-q))

    def A(s):
        q = beta * s
        return beta * (W(q) - W(-q))

    opts = dict(epsabs=0.0, epsrel=1e-11, limit=400)
    if xi == 0.0:
        re = scipy.integrate.quad(lambda s: S(s).real, 0, np.inf, **opts)[0]
        im = scipy.integrate.quad(lambda s: S(s).imag, 0, np.inf, **opts)[0]
        return complex(re, im) / (2 * np.pi)
    # xi != 0: S less its tail 2 C / (kappa^2 + beta^2) (C = lim kappa^2 W, the shear's
    # 1 / (kGA - rhoA v^2)), whose transform is C e^(-beta |xi|) / (2 beta), then what is
    # left (~ kappa^-4) and A (~ kappa^-3) over [0, K_MAX beta] by QAWO; the tail beyond
    # is below K_MAX^-3 of |w|.
    C = num.coeffs[0] / den.coeffs[0]
    wv = beta * abs(xi)
    sg = np.sign(xi)

    def Sr(s):
        return S(s) - 2 * C * beta / (beta * beta * (s * s + 1))

    fo = dict(epsabs=1e-13 * abs(num(0) / den(0)) * beta, epsrel=1e-11, limit=4000)
    sc = [scipy.integrate.quad(lambda s, p=p: getattr(Sr(s), p), 0, _K_MAX, weight="cos",
                               wvar=wv, **fo)[0] for p in ("real", "imag")]
    ss = [scipy.integrate.quad(lambda s, p=p: getattr(A(s), p), 0, _K_MAX, weight="sin",
                               wvar=wv, **fo)[0] for p in ("real", "imag")]
    tail = C * np.exp(-beta * abs(xi)) / (2 * beta)
    return complex(sc[0] - sg * ss[1], sc[1] + sg * ss[0]) / (2 * np.pi) + tail


#: upper limit of the wavenumber integral, in beta (:func:`moving_harmonic_receptance`)
_K_MAX = 2000.0


def moving_harmonic_receptance_residues(EI, kGA, rhoA, rhoI, k, c, v, frequency, xi=0.0):
    """:func:`moving_harmonic_receptance` in closed form, by residues as in
    :func:`moving_load_deflection`: i sum of D/Q' e^(i kappa_j xi) over the two roots of Q in
    the upper half plane for xi >= 0, minus the sum over the lower ones for xi < 0."""
    num, den = _moving_harmonic_polys(EI, kGA, rhoA, rhoI, k, c, v, 2 * np.pi * frequency)
    roots = den.roots
    up = roots[roots.imag > 0]
    if len(up) != 2 or np.any(np.abs(roots.imag) < 1e-12 * np.abs(roots)):
        raise ValueError("a root of the characteristic equation is real: at or above a critical speed")
    half, sign = (up, 1.0) if xi >= 0 else (roots[roots.imag < 0], -1.0)
    return complex(sign * 1j * np.sum(num(half) / den.deriv()(half) * np.exp(1j * half * xi)))


def winkler_beam_receptance(EI, rhoA, k, c, frequency, x):
    """Stationary receptance [m/N] of the infinite Euler-Bernoulli beam on a damped Winkler
    foundation at distance x [m] from a harmonic unit load of ``frequency`` [Hz].

    EI w'''' + (k + i omega c - rhoA omega^2) w = delta(x): w = e^(-lam |x|) (cos lam|x| +
    sin lam|x|) / (8 EI lam^3), lam^4 = (k + i omega c - rhoA omega^2) / (4 EI) with the
    principal root (|arg lam| < pi/4, both waves decay); at omega = 0
    :func:`winkler_beam_deflection`.
    """
    w = 2 * np.pi * frequency
    lam = ((k + 1j * w * c - rhoA * w * w) / (4 * EI)) ** 0.25
    ax = abs(x)
    return complex(np.exp(-lam * ax) * (np.cos(lam * ax) + np.sin(lam * ax)) / (8 * EI * lam ** 3))


def track_receptance_matrix(EI, kGA, rhoA, rhoI, k, c, v, frequency, offsets, stationary=False):
    """H_R[i, j] [m/N]: the rail under wheel i per unit harmonic load at wheel j, wheels at
    ``offsets`` [m] (positive ahead) moving at v together: :func:`moving_harmonic_receptance`
    at xi = offsets[i] - offsets[j] (``stationary``: at v = 0, the error of ignoring the
    motion)."""
    x = np.asarray(offsets, dtype=float)
    vv = 0.0 if stationary else v
    return np.array([[moving_harmonic_receptance(EI, kGA, rhoA, rhoI, k, c, vv, frequency,
                                                 xi=float(a - b)) for b in x] for a in x])


def vehicle_receptance(M, m, kS, cS, kW, cW, frequency, offsets, bogie=None):
    """Receptance matrix H_W[i, j] [m/N] of the vehicle's contact masses: the displacement of
    contact mass i per unit force on contact mass j, both in one direction (up or down).

    Each wheel i (offset ``offsets[i]`` [m], ahead positive) is the 2-DOF wheel of
    :func:`wheel_receptance_2dof`: the contact mass m [kg] on the wheel mass M [kg] through
    kW, cW, the wheel mass on the primary suspension kS, cS, whose top y_i is

    * ``bogie`` None (the preload frame): held, y_i = 0; H_W is diagonal;
    * ``bogie = (M_B [kg], J_B [kg m2], k_2 [N/m], c_2 [N s/m])``: the point z + a_i theta
      of a rigid frame (bounce z, pitch theta) per consecutive pair of wheels, a_i the wheel's
      offset from the pair's centre, on the secondary suspension k_2, c_2 to a fixed car body.

    Derived by substructures, not by assembling the full matrices.  Upward positive, with
    z_S = kS + i w cS, z_W = kW + i w cW: the wheel with its top at y_i and the force F_i on
    its contact mass is the 2x2 system

        [z_W - w^2 m, -z_W; -z_W, z_W + z_S - w^2 M] (u_c, u_M) = (F_i, z_S y_i),

    solved as u_c = g_cF F_i + g_cy y_i, u_M = g_MF F_i + g_My y_i.  The suspension pushes the
    frame up by z_S (u_M - y_i); with e_i = (1, a_i), y_i = e_i . q, q = (z, theta), the frame

        (diag(z_2 - w^2 M_B, -w^2 J_B) + sum_i z_S (1 - g_My,i) e_i e_i^T) q = sum_i z_S g_MF e_i F_i,

    so H_W = diag(g_cF) + diag(g_cy) E^T Z^-1 E z_S g_MF per bogie (E = [e_i] columns).
    """
    w = 2 * np.pi * frequency
    zS, zW = kS + 1j * w * cS, kW + 1j * w * cW
    a11, a12, a22 = zW - w * w * m, -zW, zW + zS - w * w * M
    det = a11 * a22 - a12 * a12
    # inverse of the 2x2: [[a22, -a12], [-a12, a11]] / det applied to (F, zS y)
    g_cF, g_cy = a22 / det, -a12 * zS / det
    g_MF, g_My = -a12 / det, a11 * zS / det
    x = np.asarray(offsets, dtype=float)
    n = len(x)
    H = np.diag(np.full(n, g_cF, dtype=complex))
    if bogie is None:
        return H
    MB, JB, k2, c2 = bogie
    z2 = k2 + 1j * w * c2
    if n % 2:
        raise ValueError("the bogie frame pairs the wheels: give an even number")
    for b in range(0, n, 2):
        idx = [b, b + 1]
        a = x[idx] - 0.5 * (x[b] + x[b + 1])
        E = np.vstack([np.ones(2), a])                  # columns e_i
        Z = np.diag([z2 - w * w * MB, -w * w * JB]).astype(complex)
        Z = Z + zS * (1 - g_My) * (E @ E.T)
        H[np.ix_(idx, idx)] += g_cy * (E.T @ np.linalg.solve(Z, E)) * zS * g_MF
    return H


def linear_group_forces(H_track, H_wheel, k_contact, offsets, wavelength, amplitude=1.0):
    """Complex amplitudes f_j [N] of the dynamic contact forces of N wheels on a rail of
    roughness r(x) = amplitude cos(2 pi x / wavelength) (asperity positive, [m]).

    Wheel j stands at x + offsets[j] (x the position of the wheel at offset 0) and meets
    r_j = Re[amplitude e^(i 2 pi offsets[j] / wavelength) e^(i 2 pi x / wavelength)]; its force
    is F_j = P + Re[f_j e^(i 2 pi x / wavelength)], with x = v t at the frequency v / wavelength.
    Downward positive: the rail under wheel i moves by xi_R,i = sum_j H_track[i, j] f_j (the
    force pushes the rail down), the wheel by xi_W,i = -sum_j H_wheel[i, j] f_j (it pushes
    the wheel up), and the linearised contact f_i = k_H (xi_W,i - xi_R,i + r_i) gives

        (I / k_H + H_wheel + H_track) f = r.
    """
    d = np.asarray(offsets, dtype=float)
    r = amplitude * np.exp(2j * np.pi * d / wavelength)
    A = np.eye(len(d)) / k_contact + np.asarray(H_wheel) + np.asarray(H_track)
    return np.linalg.solve(A, r)
