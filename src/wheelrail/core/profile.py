"""Numba kernels: the wheel profile z_W(phi, x') in the contact window (paper eqs 1-15).

Plain floats and arrays in SI units only.  Conventions (paper eq. 9): a material point at
angle psi from the flat's centre lies, for wheel angle phi, at the spatial angle
beta = psi - phi from the downward vertical (positive in the travel direction x'), at
x' = r(psi) sin(beta) and at the height z_W = R - r(psi) cos(beta) above the lowest point of
the round wheel.  phi = 0 puts the flat's centre at the bottom; as the wheel rolls on
(phi > 0) the flat moves behind the wheel centre (x' < 0).

Flat kinds: 0 round wheel, 1 new flat (a chord at distance R cos(Phi0/2) from the centre,
eq. 2), 2 rounded flat (r = R - d/2 (1 + cos(2 pi psi / Phi)), eq. 6).

A rounded flat's profile can also be read from a table of its contour
(:func:`rounded_flat_contour`, :func:`rounded_profile_table`): the contour points at fixed
material angles psi_k are rotated rigidly by the wheel angle (one sine and one cosine per
step instead of a Newton solve with trigonometric functions per spring) and the profile is
interpolated between them by cubic Hermite polynomials with the exact slopes.  With the
table's nodes at the flat's ends (where the contour's curvature jumps) and 256 intervals
over the flat the interpolation error is below (2 pi / 256)^4 d / 768 (4e-13 m for
d = 0.9 mm).

Several flats on one wheel (:func:`extra_flats_below`): flat k with its centre at the angle
theta_k from the reference point (the point at the bottom at phi = 0) is at the bottom when
phi = theta_k, so it is the single flat at the wheel angle phi - theta_k.  The wheel with
several flats is the intersection of the wheels with one flat each (every flat only removes
material), and the lower surface of an intersection is the pointwise maximum of the lower
surfaces:  z_W(phi, x') = max_k z_W,k(phi - theta_k, x').

The flat's mapping (:mod:`wheelrail.model.flats`): each flat k is read at the angle
``mapped_angle(phi - theta_k, scale_k)``; ``scale_k = 1`` is the paper's mapping (the reduced
flat turns with the wheel), ``scale_k = Phi*_k / Phi_k`` the time-preserving one (the reduced
flat turns about its own centre as much faster as it spans a larger angle, so it passes the
contact in its true time; the wheel keeps phi = x / R and its true circumference).
"""

import math

from numba import njit

from .roughness import sample_roughness

__all__ = ["mapped_angle", "round_profile", "wheel_profile", "wheel_profile_below", "rounded_flat_contour",
           "rounded_profile_table", "flat_in_window", "window_half_angle",
           "any_flat_in_window", "extra_flats_below", "gap_is_round", "window_gap",
           "KIND_NONE", "KIND_NEW", "KIND_ROUNDED"]

KIND_NONE = 0
KIND_NEW = 1
KIND_ROUNDED = 2


@njit(cache=True)
def _wrap(a):
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def mapped_angle(phi, scale):
    """The angle [rad] of a flat from the bottom on the contact's wheel, for the wheel angle
    ``phi`` [rad] from the flat's centre: ``phi`` itself for ``scale`` = 1 (the paper's
    mapping), else ``scale`` times ``phi`` wrapped to [-pi, pi), held at -+pi beyond.

    The time-preserving mapping (:mod:`wheelrail.model.flats`) turns each flat on the reduced wheel
    ``scale`` = Phi*/Phi times faster than the wheel about its own centre, so that it
    passes the contact in its true time while the wheel keeps its true circumference; held
    at -+pi (the top of the wheel) the flat stays out of every window between its passages.
    """
    if scale == 1.0:
        return phi
    a = _wrap(phi) * scale
    if a > math.pi:
        return math.pi
    if a < -math.pi:
        return -math.pi
    return a


@njit(cache=True)
def round_profile(xp, R, out):
    """Height of a round wheel of radius R [m] above its lowest point at x' [m].

    z = R - sqrt(R^2 - x'^2).

    Parameters
    ----------
    xp : ndarray (n,), m
        Window positions x'.
    R : float, m
        Radius of the wheel.
    out : ndarray (n,), m
        Written with z.
    """
    for j in range(xp.shape[0]):
        out[j] = R - math.sqrt(R * R - xp[j] * xp[j])


@njit(cache=True)
def window_half_angle(half_angle, half_window, R):
    """Largest |phi| [rad] (wrapped) at which any part of a flat can lie in the window
    |x'| <= a': the flat's half angle, the window's and a margin of 1e-3 rad.

    Parameters
    ----------
    half_angle : float, rad
        Half centre angle of the flat.
    half_window : float, m
        Half length a' of the window.
    R : float, m
        Radius of the (reduced) wheel.
    """
    return half_angle + math.asin(min(half_window / R, 1.0)) + 1e-3


@njit(cache=True)
def flat_in_window(phi, half_angle, half_window, R):
    """True when any part of the flat can lie in the window |x'| <= a' at wheel angle phi.

    Parameters
    ----------
    phi : float, rad
        Wheel angle; phi = 0 puts the flat's centre at the bottom.
    half_angle : float, rad
        Half centre angle of the flat.
    half_window : float, m
        Half length a' of the window.
    R : float, m
        Radius of the (reduced) wheel.
    """
    return abs(_wrap(phi)) < window_half_angle(half_angle, half_window, R)


@njit(cache=True)
def wheel_profile(phi, xp, R, kind, depth, half_angle, out):
    """Wheel profile z_W(phi, x') [m] on the window points ``xp`` [m] (eqs 9-15).

    Parameters
    ----------
    phi : float, rad
        Wheel angle; phi = 0 puts the flat's centre at the bottom.
    xp : ndarray (n,), m
        Window positions x'.
    R : float, m
        Radius of the (reduced) wheel.
    kind : int
        0 round, 1 new flat, 2 rounded flat.
    depth : float, m
        Flat depth d.
    half_angle : float, rad
        Half centre angle of the flat, Phi0/2 (new) or Phi/2 (rounded) on this wheel.
    out : ndarray (n,), m
        Written with z_W.
    """
    round_profile(xp, R, out)
    wheel_profile_below(phi, xp, R, kind, depth, half_angle, out, math.inf, out)


@njit(cache=True)
def wheel_profile_below(phi, xp, R, kind, depth, half_angle, base, limit, out):
    """Wheel profile where it can lie below ``limit`` [m]; elsewhere the round profile.

    A flat only removes material, so z_W >= z_round everywhere: a point whose round profile
    ``base[j]`` is at or above ``limit`` keeps ``base[j]`` (it cannot come into contact when
    ``limit`` bounds the approach).  Arguments as :func:`wheel_profile`; ``base`` is the
    round profile (:func:`round_profile`), which ``out`` may alias.

    Parameters
    ----------
    phi : float, rad
        Wheel angle; phi = 0 puts the flat's centre at the bottom.
    xp : ndarray (n,), m
        Window positions x'.
    R : float, m
        Radius of the (reduced) wheel.
    kind : int
        0 round, 1 new flat, 2 rounded flat.
    depth : float, m
        Flat depth d.
    half_angle : float, rad
        Half centre angle of the flat on this wheel.
    base : ndarray (n,), m
        Round profile at ``xp``.
    limit : float, m
        Height below which the profile must be exact.
    out : ndarray (n,), m
        Written with z_W; may alias ``base``.
    """
    n = xp.shape[0]
    for j in range(n):
        out[j] = base[j]
    amax = 0.0
    for j in range(n):
        amax = max(amax, abs(xp[j]))
    if kind == KIND_NONE or not flat_in_window(phi, half_angle, amax, R):
        return
    if kind == KIND_NEW:
        bf = _wrap(-phi)                  # spatial angle of the flat's centre
        h = R * math.cos(half_angle)      # distance of the chord from the centre
        sb, cb = math.sin(bf), math.cos(bf)
        for j in range(n):
            # chord: points p = (x', zc) with p . (sin bf, -cos bf) = h; zc measured up from centre
            z_line = R + (xp[j] * sb - h) / cb
            if z_line > out[j]:
                out[j] = z_line
        return
    # rounded flat: solve x' = r(beta + phi) sin(beta) for beta by Newton's method
    w = math.pi / half_angle
    have_prev = False
    beta = 0.0
    xprev = 0.0
    rc = R
    for j in range(n):
        if base[j] >= limit:
            have_prev = False
            continue
        if have_prev:
            beta = beta + (xp[j] - xprev) / (rc if rc > 0.0 else R)   # continuation
        else:
            beta = math.asin(xp[j] / R)
        r = R
        for _ in range(50):
            psi = _wrap(beta + phi)
            sb, cb = math.sin(beta), math.cos(beta)
            if abs(psi) < half_angle:
                cw = math.cos(w * psi)
                r = R - 0.5 * depth * (1.0 + cw)
                dr = 0.5 * depth * w * math.sin(w * psi)
            else:
                r = R
                dr = 0.0
            fp = dr * sb + r * cb
            step = (r * sb - xp[j]) / fp
            beta -= step
            if abs(step) < 1e-13:
                break
        psi = _wrap(beta + phi)
        if abs(psi) < half_angle:
            r = R - 0.5 * depth * (1.0 + math.cos(w * psi))
        else:
            r = R
        cb = math.cos(beta)
        out[j] = R - r * cb
        rc = r * cb
        xprev = xp[j]
        have_prev = True


@njit(cache=True)
def rounded_flat_contour(R, depth, half_angle, n_intervals, out):
    """Contour of a rounded flat in the wheel frame at n_intervals + 1 angles (eq. 6).

    Row k, at psi_k = -half_angle + 2 half_angle k / n_intervals (the first and the last
    at the flat's ends): r sin psi, r cos psi and their derivatives in psi [m], with
    r(psi) = R - (d/2)(1 + cos(2 pi psi / Phi)), Phi = 2 half_angle.

    Parameters
    ----------
    R : float, m
        Radius of the (reduced) wheel.
    depth : float, m
    half_angle : float, rad
        Half centre angle Phi/2 of the flat on this wheel.
    n_intervals : int
    out : ndarray (n_intervals + 1, 4), m
        Written with the table.
    """
    w = math.pi / half_angle
    for k in range(n_intervals + 1):
        psi = -half_angle + 2.0 * half_angle * k / n_intervals
        r = R - 0.5 * depth * (1.0 + math.cos(w * psi))
        dr = 0.5 * depth * w * math.sin(w * psi)
        sp, cp = math.sin(psi), math.cos(psi)
        out[k, 0] = r * sp
        out[k, 1] = r * cp
        out[k, 2] = dr * sp + r * cp
        out[k, 3] = dr * cp - r * sp


@njit(cache=True)
def _rotated(contour, k, cphi, sphi, R):
    """x', z and dz/dx' of contour row k at the wheel angle with cos, sin = cphi, sphi."""
    X, Z, dX, dZ = contour[k, 0], contour[k, 1], contour[k, 2], contour[k, 3]
    xk = X * cphi - Z * sphi
    zk = R - (Z * cphi + X * sphi)
    slope = -(dZ * cphi + dX * sphi) / (dX * cphi - dZ * sphi)
    return xk, zk, slope


@njit(cache=True)
def rounded_profile_table(phi, xp, R, contour, base, limit, out):
    """A rounded flat's profile from its contour table; elsewhere the round profile.

    The material point at psi is at the spatial angle beta = psi - phi:
    x' = r sin(psi - phi), z_W = R - r cos(psi - phi), so the table's rows rotate by phi.
    Springs between two rotated nodes get the cubic Hermite interpolant of z_W over x'
    with the nodes' exact slopes; springs outside the flat's range, or whose round
    profile ``base[j]`` is at or above ``limit``, keep ``base[j]`` (as in
    :func:`wheel_profile_below`, whose arguments these are, ``out`` may alias ``base``).

    Parameters
    ----------
    phi : float, rad
        Wheel angle.
    xp : ndarray (n,), m
        Window positions x' (increasing).
    R : float, m
        Radius of the (reduced) wheel.
    contour : ndarray (n_c, 4), m
        :func:`rounded_flat_contour`.
    base : ndarray (n,), m
        Round profile.
    limit : float, m
    out : ndarray (n,), m
        Written with z_W.
    """
    n = xp.shape[0]
    for j in range(n):
        out[j] = base[j]
    ph = _wrap(phi)
    cphi, sphi = math.cos(ph), math.sin(ph)
    nc = contour.shape[0]
    x_first = _rotated(contour, 0, cphi, sphi, R)[0]
    x_last = _rotated(contour, nc - 1, cphi, sphi, R)[0]
    j0 = 0
    while j0 < n and (xp[j0] <= x_first or base[j0] >= limit):
        j0 += 1
    if j0 == n or xp[j0] >= x_last:
        return
    # the interval of the first spring: bisection over the rows (x' increases with psi)
    lo, hi = 0, nc - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _rotated(contour, mid, cphi, sphi, R)[0] <= xp[j0]:
            lo = mid
        else:
            hi = mid
    x0, z0, s0 = _rotated(contour, lo, cphi, sphi, R)
    x1, z1, s1 = _rotated(contour, hi, cphi, sphi, R)
    for j in range(j0, n):
        xj = xp[j]
        if xj >= x_last:
            break
        if base[j] >= limit:
            if xj > 0.0:
                break
            continue
        while xj >= x1:
            lo = hi
            hi += 1
            x0, z0, s0 = x1, z1, s1
            x1, z1, s1 = _rotated(contour, hi, cphi, sphi, R)
        d = x1 - x0
        t = (xj - x0) / d
        t1 = 1.0 - t
        out[j] = (z0 * (1.0 + 2.0 * t) * t1 * t1 + s0 * d * t * t1 * t1
                  + z1 * t * t * (3.0 - 2.0 * t) - s1 * d * t * t * t1)


@njit(cache=True)
def any_flat_in_window(phi, kinds, half_angles, scales, angles, half_window, R):
    """True when any of the flats ``kinds[k]`` at ``angles[k]`` [rad] can lie in the window.

    Parameters
    ----------
    phi : float, rad
        Wheel angle.
    kinds : ndarray (n_f,), int
        Flat kind codes (0 entries are skipped).
    half_angles : ndarray (n_f,), rad
        Half centre angles on the (reduced) wheel.
    scales : ndarray (n_f,)
        Each flat's angle scale (:func:`mapped_angle`; 1 with the paper's mapping).
    angles : ndarray (n_f,), rad
        Angle theta_k of each flat's centre from the reference point.
    half_window : float, m
        Largest |x'| of the window.
    R : float, m
        Radius of the (reduced) wheel.
    """
    for k in range(kinds.shape[0]):
        if kinds[k] != KIND_NONE and flat_in_window(mapped_angle(phi - angles[k], scales[k]),
                                                    half_angles[k], half_window, R):
            return True
    return False


@njit(cache=True)
def extra_flats_below(phi, xp, R, kinds, depths, half_angles, scales, angles, base, limit, out,
                      work):
    """Raise ``out`` [m] to the profile of further flats at the angles ``angles`` [rad].

    ``out[j] = max(out[j], z_W,k(phi_k, x'_j))`` with phi_k the flat's angle
    ``mapped_angle(phi - angles[k], scales[k])`` for every flat k that can lie in
    the window (see the module docstring); with ``out`` holding the profile of the wheel's
    other flats (or the round profile ``base``) it becomes the profile of the wheel with all
    of them.  The single-flat kernel :func:`wheel_profile_below` does the work, with the
    same meaning of ``base`` and ``limit``.

    Parameters
    ----------
    phi : float, rad
        Wheel angle (phi = 0: the reference point at the bottom).
    xp : ndarray (n,), m
        Window positions x'.
    R : float, m
        Radius of the (reduced) wheel.
    kinds : ndarray (n_f,), int
        Flat kind codes, 0 round (skipped), 1 new, 2 rounded.
    depths : ndarray (n_f,), m
    half_angles : ndarray (n_f,), rad
        Half centre angles on this wheel.
    scales : ndarray (n_f,)
        Each flat's angle scale (:func:`mapped_angle`; 1 with the paper's mapping).
    angles : ndarray (n_f,), rad
        Angle theta_k of each flat's centre from the reference point.
    base : ndarray (n,), m
        Round profile (:func:`round_profile`).
    limit : float, m
        Points whose round profile is at or above ``limit`` are not evaluated.
    out : ndarray (n,), m
        Profile so far; raised in place.
    work : ndarray (n,), m
        Scratch space (may not alias ``out``).
    """
    amax = 0.0
    for j in range(xp.shape[0]):
        amax = max(amax, abs(xp[j]))
    for k in range(kinds.shape[0]):
        if kinds[k] == KIND_NONE:
            continue
        phk = mapped_angle(phi - angles[k], scales[k])
        if not flat_in_window(phk, half_angles[k], amax, R):
            continue
        wheel_profile_below(phk, xp, R, kinds[k], depths[k], half_angles[k], base, limit, work)
        for j in range(xp.shape[0]):
            if work[j] > out[j]:
                out[j] = work[j]


@njit(cache=True)
def gap_is_round(phi, kind, half_angle, scale, radius, n_extra, n_rough, half_window):
    """True when the gap function is the round profile: no roughness table (``n_rough``
    samples), no further flats (``n_extra``) and the main flat out of the window.

    Parameters
    ----------
    phi : float, rad
        Wheel angle.
    kind : int
        Main flat's kind code.
    half_angle : float, rad
        Main flat's half centre angle on the reduced wheel.
    scale : float, -
        Main flat's angle scale (:func:`mapped_angle`; 1 with the paper's mapping).
    radius : float, m
        Radius of the reduced wheel.
    n_extra : int
        Number of further flats.
    n_rough : int
        Samples of the roughness table.
    half_window : float, m
        Largest |x'| of the window.
    """
    return (n_rough == 0 and n_extra == 0
            and (kind == KIND_NONE
                 or not flat_in_window(mapped_angle(phi, scale), half_angle, half_window, radius)))


@njit(cache=True)
def window_gap(phi, x, xp, prof, rough, base, bound, rbuf, z, zx, s, s_is_base):
    """Gap function s_j = z_W(phi, x'_j) - r(x + x'_j) [m] over the window (paper eq. 19).

    z_W is the profile of the wheel with all its flats (the main flat of ``prof`` at the
    angle 0 and its further flats, :func:`extra_flats_below`), r the combined roughness
    table ``rough`` (:func:`wheelrail.core.roughness.sample_roughness`).  The one gap
    function of both time-stepping kernels.

    A flat only removes material (z_W >= the round profile), so a spring whose round profile
    minus roughness lies at or above ``bound`` [m] cannot come into contact when the
    approach is at most ``bound``; its flat profile is not evaluated (pass ``math.inf`` to
    evaluate every spring).

    Parameters
    ----------
    phi : float, rad
        Wheel angle.
    x : float, m
        Wheel-centre position.
    xp : ndarray (n,), m
        Spring positions x' (symmetric, increasing).
    prof : ProfileRecord
    rough : RoughnessRecord
    base : ndarray (n,), m
        Round profile of the reduced wheel (:func:`round_profile`).
    bound : float, m
        Upper bound of the approach.
    rbuf, z, zx : ndarray (n,), m
        Scratch space.
    s : ndarray (n,), m
        Written with the gap function.
    s_is_base : bool
        ``s`` holds the round profile already (as returned by the previous call): then a
        round gap (:func:`gap_is_round`) leaves it as it is.  The kernels skip the call
        altogether in that case.

    Returns
    -------
    bool
        Whether ``s`` now holds the round profile ``base`` (pass it to the next call).
    """
    ns = xp.shape[0]
    if gap_is_round(phi, prof.kind, prof.half_angle, prof.scale, prof.radius,
                    prof.extra_kind.shape[0], rough.values.shape[0], xp[ns - 1]):
        if not s_is_base:
            for j in range(ns):
                s[j] = base[j]
        return True
    use_rough = rough.values.shape[0] > 0
    if use_rough:
        sample_roughness(rough.values, rough.x0, rough.dx, x, xp, rbuf)
    a = xp[ns - 1]
    R = prof.radius
    phm = mapped_angle(phi, prof.scale)
    main_here = prof.kind != KIND_NONE and flat_in_window(phm, prof.half_angle, a, R)
    extra_here = (prof.extra_kind.shape[0] > 0
                  and any_flat_in_window(phi, prof.extra_kind, prof.extra_half_angle,
                                         prof.extra_scale, prof.extra_angle, a, R))
    if main_here or extra_here:
        # bound per spring: base - r < bound  <=>  base < bound + r  (r <= rough.max)
        limit = bound + rough.max if use_rough else bound
        if main_here and prof.kind == KIND_ROUNDED and prof.contour.shape[0] > 1:
            rounded_profile_table(phm, xp, R, prof.contour, base, limit, z)
        elif main_here:
            wheel_profile_below(phm, xp, R, prof.kind, prof.depth, prof.half_angle, base, limit, z)
        else:
            for j in range(ns):
                z[j] = base[j]
        if extra_here:
            extra_flats_below(phi, xp, R, prof.extra_kind, prof.extra_depth,
                              prof.extra_half_angle, prof.extra_scale, prof.extra_angle, base,
                              limit, z, zx)
        if use_rough:
            for j in range(ns):
                s[j] = z[j] - rbuf[j]
        else:
            for j in range(ns):
                s[j] = z[j]
        return False
    for j in range(ns):            # roughness, no flat in the window
        s[j] = base[j] - rbuf[j]
    return False
