"""Numba kernels: a single non-linear Hertz spring between wheel and rail.

Plain floats and arrays in SI units only.  The contact force of a smooth wheel on a smooth
rail follows Hertz's law

    F = C_H max(0, delta - s)^1.5,   C_H = (4/3) E / (2 (1 - nu^2)) sqrt(R)

(Johnson, Contact Mechanics, eq. 4.23 for two equal bodies, a circular contact of radius
R), the law the paper's bedding on the reduced wheel R* = R/2 reproduces
(docs/model.md).  delta [m] is the approach of wheel and rail at the nominal contact point
and s [m] the spring's excitation, one of two (``HertzRecord.excitation``):

* ``EXCITATION_TRAJECTORY`` (``hertz``): the wheel-centre trajectory of the rigid wheel
  with all its flats rolling on a rigid flat rail, the lowest position the wheel centre can
  take at each wheel angle phi.  With the contour r(psi) of the true wheel (radius R,
  :mod:`wheelrail.core.profile`), a material point at psi lies at the spatial angle
  psi - phi from the downward vertical, so the wheel rests on the rail with its centre at
  the height

      h(phi) = max over psi of r(psi) cos(psi - phi)

  (the support function of the wheel in the downward direction) and the drop is
  s(phi) = R - h(phi) >= 0.  A new flat is a chord: the maximum lies at a corner, and the
  wheel pivots about it.  A rounded flat's maximum lies inside the flat or at its ends.
  The maximum is found by sampling the flat at 64 intervals and refining the best sample by
  a safeguarded Newton iteration on the derivative (exact derivatives of eqs 2 and 6);
* ``EXCITATION_PROFILE`` (``hertz-profile``): the depth of the flat at the nominal contact
  point, s(phi) = R - r(phi), the crude excitation that ignores the wheel's geometry around
  the contact point.

Further flats (ExtraFlat) add as the largest of the single-flat drops (exact while the
flats do not overlap); the combined roughness r(x) at the nominal contact point lowers the
excitation, s - r(x).  The spring has no window: nothing of the contact area is resolved.
"""

import math
from collections import namedtuple

import numpy as np
from numba import njit

from .contact import register_model
from .profile import KIND_NEW, KIND_NONE, KIND_ROUNDED
from .roughness import sample_roughness

__all__ = ["HertzRecord", "HertzWorkspace", "EXCITATION_TRAJECTORY", "EXCITATION_PROFILE",
           "flat_drop", "profile_depth", "excitation", "hertz_workspace", "hertz_geometry", "hertz_force",
           "hertz_approach_kernel", "hertz_record"]

EXCITATION_TRAJECTORY = 0
EXCITATION_PROFILE = 1

HertzRecord = namedtuple("HertzRecord", [
    "xp",             # ndarray (1,), m: the nominal contact point x' = 0 (where roughness is read)
    "constant",       # float, N/m^1.5: Hertz constant C_H
    "radius",         # float, m: effective radius R_e of the circular contact (a^2 = R_e u)
    "excitation",     # int: EXCITATION_TRAJECTORY or EXCITATION_PROFILE
])
HertzRecord.__doc__ = "A Hertz spring: its constant, the contact radius and its excitation."

HertzWorkspace = namedtuple("HertzWorkspace", [
    "s",              # ndarray (1,), m: the excitation less the roughness
    "rbuf",           # ndarray (1,), m: roughness at the nominal contact point
])
HertzWorkspace.__doc__ = "The Hertz spring's scratch of one kernel call (arrays, written)."

_SAMPLES = 64


@njit(cache=True)
def _wrap(a):
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def _contour(psi, R, kind, depth, half_angle):
    """r(psi), r'(psi), r''(psi) [m] of the flat's contour inside the flat (eqs 2, 6)."""
    if kind == KIND_NEW:
        c = math.cos(psi)
        sn = math.sin(psi)
        h = R * math.cos(half_angle)
        return h / c, h * sn / (c * c), h * (1.0 + sn * sn) / (c * c * c)
    w = math.pi / half_angle
    a = 0.5 * depth
    return (R - a * (1.0 + math.cos(w * psi)), a * w * math.sin(w * psi),
            a * w * w * math.cos(w * psi))


@njit(cache=True)
def _support(psi, phi, R, kind, depth, half_angle):
    """f = r cos(psi - phi) and its derivatives f', f'' in psi."""
    r, r1, r2 = _contour(psi, R, kind, depth, half_angle)
    c = math.cos(psi - phi)
    sn = math.sin(psi - phi)
    return r * c, r1 * c - r * sn, r2 * c - 2.0 * r1 * sn - r * c


@njit(cache=True)
def flat_drop(phi, R, kind, depth, half_angle):
    """Drop s(phi) = R - max_psi r(psi) cos(psi - phi) [m] of the rigid wheel's centre on a
    rigid flat rail (module docstring).

    Parameters
    ----------
    phi : float, rad
        Wheel angle; phi = 0 puts the flat's centre at the bottom.
    R : float, m
        Wheel radius.
    kind : int
        0 round, 1 new flat, 2 rounded flat.
    depth : float, m
    half_angle : float, rad
        Half centre angle of the flat on this wheel.
    """
    if kind == KIND_NONE:
        return 0.0
    p = _wrap(phi)
    if not abs(p) < half_angle:
        return 0.0                  # the lowest point lies on the round part: h = R
    # the flat's ends (r = R) and samples inside it
    best = -math.inf
    kbest = 0
    for k in range(_SAMPLES + 1):
        psi = -half_angle + 2.0 * half_angle * k / _SAMPLES
        f = R * math.cos(psi - p) if (k == 0 or k == _SAMPLES) else \
            _support(psi, p, R, kind, depth, half_angle)[0]
        if f > best:
            best = f
            kbest = k
    if kind == KIND_ROUNDED or kind == KIND_NEW:
        a = -half_angle + 2.0 * half_angle * max(kbest - 1, 0) / _SAMPLES
        b = -half_angle + 2.0 * half_angle * min(kbest + 1, _SAMPLES) / _SAMPLES
        # keep inside the flat (its contour formulas hold there; the ends are sampled)
        a = max(a, -half_angle * (1.0 - 1e-12))
        b = min(b, half_angle * (1.0 - 1e-12))
        da = _support(a, p, R, kind, depth, half_angle)[1]
        db = _support(b, p, R, kind, depth, half_angle)[1]
        if da > 0.0 and db < 0.0:
            # an interior maximum: f' = 0 in (a, b), f' decreasing through it
            psi = 0.5 * (a + b)
            for _ in range(100):
                f, d1, d2 = _support(psi, p, R, kind, depth, half_angle)
                if d1 > 0.0:
                    a = psi
                else:
                    b = psi
                new = psi - d1 / d2 if d2 < 0.0 else 0.5 * (a + b)
                if not (a < new < b):
                    new = 0.5 * (a + b)
                if abs(new - psi) <= 1e-15 * half_angle:
                    psi = new
                    break
                psi = new
            f = _support(psi, p, R, kind, depth, half_angle)[0]
            if f > best:
                best = f
    return max(R - best, 0.0)


@njit(cache=True)
def profile_depth(phi, R, kind, depth, half_angle):
    """Depth R - r(phi) [m] of the flat's contour at the nominal contact point.

    Parameters
    ----------
    phi : float, rad
        Wheel angle.
    R : float, m
        Wheel radius.
    kind : int
    depth : float, m
    half_angle : float, rad
    """
    if kind == KIND_NONE:
        return 0.0
    p = _wrap(phi)
    if not abs(p) < half_angle:
        return 0.0
    return R - _contour(p, R, kind, depth, half_angle)[0]


@njit(cache=True)
def excitation(mode, phi, prof):
    """The spring's excitation [m] at the wheel angle ``phi`` [rad] for all flats of the
    ProfileRecord ``prof`` (built on the true wheel): the largest single-flat drop
    (``mode`` EXCITATION_TRAJECTORY) or depth (EXCITATION_PROFILE)."""
    R = prof.radius
    if mode == EXCITATION_TRAJECTORY:
        s = flat_drop(phi, R, prof.kind, prof.depth, prof.half_angle)
    else:
        s = profile_depth(phi, R, prof.kind, prof.depth, prof.half_angle)
    for k in range(prof.extra_kind.shape[0]):
        ph = phi - prof.extra_angle[k]
        if mode == EXCITATION_TRAJECTORY:
            e = flat_drop(ph, R, prof.extra_kind[k], prof.extra_depth[k],
                          prof.extra_half_angle[k])
        else:
            e = profile_depth(ph, R, prof.extra_kind[k], prof.extra_depth[k],
                              prof.extra_half_angle[k])
        if e > s:
            s = e
    return s


@njit(cache=True)
def hertz_workspace(rec, prof):
    """The spring's scratch (:class:`HertzWorkspace`): the excitation s [m] (1,) and a
    roughness buffer (1,).

    Parameters
    ----------
    rec : HertzRecord
        The Hertz spring.
    prof : ProfileRecord
        Wheel profile (unused).
    """
    return HertzWorkspace(np.zeros(1), np.zeros(1))


@njit(cache=True)
def hertz_geometry(rec, ws, phi, x, bound, prof, rough):
    """The excitation at the wheel angle ``phi`` [rad], less the roughness at ``x`` [m].

    Parameters
    ----------
    rec : HertzRecord
        The Hertz spring.
    ws : HertzWorkspace
        Its scratch (:func:`hertz_workspace`), written.
    phi : float, rad
        Wheel angle.
    x : float, m
        Wheel-centre position.
    bound : float, m
        Approaches up to which the geometry must be exact (unused: it is exact everywhere).
    prof : ProfileRecord
        Wheel profile.
    rough : RoughnessRecord
        Combined roughness of rail and wheel.
    """
    s, rbuf = ws.s, ws.rbuf
    e = excitation(rec.excitation, phi, prof)
    if rough.values.shape[0] > 0:
        sample_roughness(rough.values, rough.x0, rough.dx, x, rec.xp, rbuf)
        e -= rbuf[0]
    s[0] = e


@njit(cache=True)
def hertz_force(rec, ws, delta):
    """F = C_H u^1.5 [N], dF/d delta = 1.5 C_H u^0.5 [N/m] with u = delta - s [m].

    Parameters
    ----------
    rec : HertzRecord
        The Hertz spring.
    ws : HertzWorkspace
        Its scratch, geometry set (:func:`hertz_geometry`).
    delta : float, m
        Approach.
    """
    u = delta - ws.s[0]
    if not u > 0.0:
        return 0.0, 0.0, 0
    r = math.sqrt(u)
    return rec.constant * u * r, 1.5 * rec.constant * r, 1


@njit(cache=True)
def hertz_approach_kernel(rec, ws, P):
    """Approach s + (P / C_H)^(2/3) [m] under the load ``P`` [N] (NaN for P <= 0).

    Parameters
    ----------
    rec : HertzRecord
        The Hertz spring.
    ws : HertzWorkspace
        Its scratch, geometry set (:func:`hertz_geometry`).
    P : float, N
        Load to carry.
    """
    if not (P > 0.0 and rec.constant > 0.0 and math.isfinite(ws.s[0])):
        return math.nan
    return ws.s[0] + (P / rec.constant) ** (2.0 / 3.0)


@njit(cache=True)
def hertz_record(rec, ws, n, delta, n_c, out, store_springs, col):
    """Contact length 2 a = 2 sqrt(R_e u) [m] of the Hertz circle; never at an edge.

    Parameters
    ----------
    rec : HertzRecord
        The Hertz spring.
    ws : HertzWorkspace
        Its scratch, geometry set (:func:`hertz_geometry`).
    n : int
        Step.
    delta : float, m
        Approach of the step.
    n_c : int
        Springs in contact (unused).
    out : OutputRecord
        Output arrays, written at step ``n`` in column ``col``.
    store_springs : bool
        Whether spring forces are stored (unused: the spring has none).
    col : int
        The wheel: the column of the per-wheel outputs.
    """
    u = delta - ws.s[0]
    out.contact_length[n, col] = 2.0 * math.sqrt(rec.radius * u) if u > 0.0 else 0.0
    return False


register_model(HertzRecord, workspace=hertz_workspace, geometry=hertz_geometry,
               force=hertz_force, approach=hertz_approach_kernel, record=hertz_record)
