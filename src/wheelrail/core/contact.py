"""Numba kernels: the contact models' one interface, and the Winkler bedding (paper eq. 19).

The interface
-------------
Every contact model plugs into both time-stepping kernels (:mod:`wheelrail.core.stepping`,
:mod:`wheelrail.core.direct`) the same way.  A model is a kernel record, a namedtuple of
plain floats and arrays whose *type* selects the model when numba compiles a kernel, and
six functions registered for that type with :func:`register_model`:

``workspace(rec, prof) -> ws``
    the model's scratch arrays for one kernel call (a tuple), ``prof`` the wheel profile;
``geometry(rec, ws, phi, x, bound, prof, rough)``
    the current geometry: the gap between wheel and rail at the wheel angle ``phi`` [rad]
    and the wheel-centre position ``x`` [m], from the wheel profile ``prof`` (ProfileRecord)
    and the combined roughness ``rough`` (RoughnessRecord); it needs to be exact only where
    the surfaces can touch at approaches up to ``bound`` [m] (``math.inf``: everywhere);
``force(rec, ws, delta) -> (F, k, n)``
    the normal force F [N] at the approach ``delta`` [m] (wheel minus rail position at the
    nominal contact point, downward positive) on that geometry: a monotone non-decreasing
    function of delta, 0 while the surfaces are apart; its slope k = dF/d delta [N/m] and
    the number n of springs or elements in contact;
``solve(rec, ws, delta_hist, c) -> (F, delta, n)``
    the implicit equation of a time step, ``delta = delta_hist - c F(delta)``, with
    c [m/N] > 0 the compliance with which the current force moves wheel and rail apart and
    delta_hist [m] the approach the past forces leave (n = -1: no convergence);
    :func:`solve_monotone` solves it for any model from ``force``; a model may register an
    exact solver of its own;
``approach(rec, ws, P) -> delta``
    the approach [m] at which the model carries the load P [N] on the current geometry
    (NaN for non-finite or absurd inputs);
``record(rec, ws, n, delta, n_c, out, store_springs) -> edge``
    the outputs of step n into the OutputRecord ``out`` (contact length; the spring forces
    of the bedding; the contact area and peak pressure of the half-space); True when the
    contact reached the edge of the model's area (the window is too short).

The kernels call :func:`contact_workspace`, :func:`contact_geometry`, :func:`contact_solve`
(or :func:`contact_force` at a given approach), :func:`contact_record` and
:func:`contact_approach`; numba resolves them for the record's type at compile time
(``numba.extending.overload``), so the time stepping compiles once per model and runs
without any dispatch.  Without numba (``NUMBA_DISABLE_JIT=1``) the same functions dispatch
in Python.  Adding a model means adding one kernel module that defines its record and
registers its functions, and naming it in :mod:`wheelrail.core.contact_models`.  (numba's
disk cache of a kernel checks only the kernel's own source file; :mod:`wheelrail.kernel_cache`
removes the cached kernels whenever any kernel module changed.)

The Winkler bedding
-------------------
Spring j at x'_j has the deflection  dzeta_j = delta - s_j  with the gap function
s_j = z_W(x'_j) - r(x + x'_j) (wheel profile on the reduced wheel minus combined
roughness).  A spring carries k dx' dzeta_j when dzeta_j >= 0 and nothing in tension:

    F_n = sum_j k dx' max(0, delta - s_j),   k = E / (2 (1 - nu^2)).

Its record is :class:`~wheelrail.core.records.ContactRecord` (spring positions, spring
stiffness).
"""

import math

import numpy as np
from numba import njit
from numba.extending import overload

from .profile import gap_is_round, round_profile, window_gap
from .records import ContactRecord

__all__ = ["bedding_force", "solve_contact", "approach_for_force", "register_model",
           "registered_models", "contact_workspace", "contact_geometry", "contact_force",
           "contact_solve", "contact_approach", "contact_record", "solve_monotone",
           "static_contact_approach", "winkler_workspace", "winkler_geometry",
           "winkler_force", "winkler_solve", "winkler_approach", "winkler_record"]


@njit(cache=True, fastmath=True)
def bedding_force(delta, s, kdx):
    """Normal force [N] and number of springs in contact for approach ``delta`` [m].

    Parameters
    ----------
    delta : float, m
    s : ndarray (n,), m
        Gap function z_W - r at the springs.
    kdx : float, N/m
        Stiffness of one spring, k dx'.
    """
    f = 0.0
    n = 0
    for j in range(s.shape[0]):
        d = delta - s[j]
        f += max(d, 0.0)
        n += 1 if d >= 0.0 else 0
    return kdx * f, n


@njit(cache=True)
def solve_contact(delta_hist, c, s, kdx, work):
    """Solve the implicit contact equation  delta = delta_hist - c F(delta).

    ``c`` [m/N] is the compliance with which the current force moves wheel and rail apart
    (the current-step weight of the convolutions plus the element-interior compliance).
    The residual g(delta) = delta - delta_hist + c F(delta) is convex, increasing and
    piecewise linear; Newton's method started at delta_hist (where g >= 0) decreases
    monotonically to the root and is exact once the set of springs in contact repeats.
    Since delta <= delta_hist, only springs with s_j < delta_hist can carry force; they are
    gathered into ``work`` (length >= len(s)) first.

    Each Newton step that does not end the iteration takes at least one spring out of
    contact, so at most (number of candidates + 1) steps are needed; ``n_contact = -1``
    reports that this bound was reached (only non-finite inputs can do that).

    Parameters
    ----------
    delta_hist : float, m
        Approach the past forces leave.
    c : float, m/N
        Compliance of the current force (>= 0).
    s : ndarray (n,), m
        Gap function at the springs.
    kdx : float, N/m
        Stiffness of one spring, k dx'.
    work : ndarray (>= n,)
        Scratch for the candidate springs.

    Returns
    -------
    force : float, N
    delta : float, m
    n_contact : int
        Springs in contact; -1 if the iteration did not converge.
    """
    m = 0
    for j in range(s.shape[0]):
        if s[j] < delta_hist:
            work[m] = s[j]
            m += 1
    if m == 0:
        return 0.0, delta_hist, 0
    cand = work[:m]
    delta = delta_hist
    F, n = bedding_force(delta, cand, kdx)
    if c == 0.0:
        return F, delta, n
    for _ in range(m + 2):
        g = delta - delta_hist + c * F
        delta = delta - g / (1.0 + c * kdx * n)
        F_new, n_new = bedding_force(delta, cand, kdx)
        if n_new == n:
            return F_new, delta, n_new
        F, n = F_new, n_new
    return F, delta, -1


@njit(cache=True)
def approach_for_force(P, s, kdx):
    """Approach delta [m] at which the bedding carries the force ``P`` [N] (P > 0).

    Brackets the root from above by doubling (at most 200 times) and then follows Newton's
    method down, which is exact once the set of springs in contact repeats (at most
    len(s) + 2 steps).  Returns NaN when either bound is reached (non-finite or absurd
    inputs) instead of looping.

    Parameters
    ----------
    P : float, N
        Load to carry.
    s : ndarray (n,), m
        Gap function at the springs.
    kdx : float, N/m
        Stiffness of one spring, k dx'.
    """
    lo = np.min(s)
    if not (math.isfinite(lo) and P > 0.0 and kdx > 0.0):
        return math.nan
    step = max(1.0, 8.0 * 2.220446049250313e-16 * abs(lo))   # at least a few ulps of lo
    hi = lo + step
    bracketed = False
    for _ in range(200):
        if bedding_force(hi, s, kdx)[0] >= P:
            bracketed = True
            break
        step *= 2.0
        hi = lo + step
    if not bracketed:
        return math.nan
    for _ in range(s.shape[0] + 2):
        # exact in the linear piece: Newton from the upper side (F convex increasing)
        F, n = bedding_force(hi, s, kdx)
        new = hi - (F - P) / (kdx * n)
        if abs(new - hi) <= 1e-16 + 1e-13 * abs(hi):
            return new
        hi = new
    return math.nan


# ----------------------------------------------------------------------------- the interface
#: record class -> {"workspace": ..., "geometry": ..., "force": ..., "solve": ...,
#: "approach": ..., "record": ...} (numba functions)
_MODELS = {}

_FUNCTIONS = ("workspace", "geometry", "force", "solve", "approach", "record")


def register_model(record_class, *, workspace, geometry, force, approach, record, solve=None):
    """Register the kernel functions of the contact model whose record is ``record_class``.

    The functions and their contracts are those of the module docstring; ``solve`` defaults
    to :func:`solve_monotone` (safeguarded Newton iteration on ``force``).

    Parameters
    ----------
    record_class : namedtuple class
        The model's kernel record.
    workspace, geometry, force, approach, record : numba functions
    solve : numba function, optional
    """
    _MODELS[record_class] = dict(workspace=workspace, geometry=geometry, force=force,
                                 solve=solve_monotone if solve is None else solve,
                                 approach=approach, record=record)


def registered_models() -> tuple:
    """The record classes of the registered contact models."""
    return tuple(_MODELS)


def _python(name, rec):
    try:
        return _MODELS[type(rec)][name]
    except KeyError:
        raise TypeError(f"{type(rec).__name__} is not the record of a registered contact "
                        f"model (registered: {[c.__name__ for c in _MODELS]})") from None


def _implementation(name, rec):
    """The registered numba function ``name`` of the model whose record type is ``rec``."""
    cls = getattr(rec, "instance_class", None)
    entry = _MODELS.get(cls)
    return None if entry is None else entry[name]


def contact_workspace(rec, prof):
    """The model's scratch arrays for one kernel call (module docstring).

    Parameters
    ----------
    rec : contact record
    prof : ProfileRecord
    """
    return _python("workspace", rec)(rec, prof)


def contact_geometry(rec, ws, phi, x, bound, prof, rough):
    """Set the current gap in ``ws`` (module docstring).

    Parameters
    ----------
    rec : contact record
    ws : tuple
        From :func:`contact_workspace`.
    phi : float, rad
        Wheel angle.
    x : float, m
        Wheel-centre position.
    bound : float, m
        Largest approach that must be exact.
    prof : ProfileRecord
    rough : RoughnessRecord
    """
    return _python("geometry", rec)(rec, ws, phi, x, bound, prof, rough)


def contact_force(rec, ws, delta):
    """Force [N], its slope [N/m] and the elements in contact at approach ``delta`` [m].

    Parameters
    ----------
    rec : contact record
    ws : tuple
    delta : float, m
    """
    return _python("force", rec)(rec, ws, delta)


def contact_solve(rec, ws, delta_hist, c):
    """Solve delta = delta_hist - c F(delta): returns force [N], approach [m], elements.

    Parameters
    ----------
    rec : contact record
    ws : tuple
    delta_hist : float, m
    c : float, m/N
    """
    return _python("solve", rec)(rec, ws, delta_hist, c)


def contact_approach(rec, ws, P):
    """Approach [m] at which the model carries the load ``P`` [N] on the current geometry.

    Parameters
    ----------
    rec : contact record
    ws : tuple
    P : float, N
    """
    return _python("approach", rec)(rec, ws, P)


def contact_record(rec, ws, n, delta, n_c, out, store_springs):
    """Write the outputs of step ``n``; True when the contact reached the area's edge.

    Parameters
    ----------
    rec : contact record
    ws : tuple
    n : int
    delta : float, m
    n_c : int
    out : OutputRecord
    store_springs : bool
    """
    return _python("record", rec)(rec, ws, n, delta, n_c, out, store_springs)


@overload(contact_workspace, inline="always")
def _ov_workspace(rec, prof):
    impl = _implementation("workspace", rec)
    if impl is not None:
        return impl.py_func


@overload(contact_geometry, inline="always")
def _ov_geometry(rec, ws, phi, x, bound, prof, rough):
    impl = _implementation("geometry", rec)
    if impl is not None:
        return impl.py_func


@overload(contact_force, inline="always")
def _ov_force(rec, ws, delta):
    impl = _implementation("force", rec)
    if impl is not None:
        return impl.py_func


@overload(contact_solve, inline="always")
def _ov_solve(rec, ws, delta_hist, c):
    impl = _implementation("solve", rec)
    if impl is not None:
        return impl.py_func


@overload(contact_approach, inline="always")
def _ov_approach(rec, ws, P):
    impl = _implementation("approach", rec)
    if impl is not None:
        return impl.py_func


@overload(contact_record, inline="always")
def _ov_record(rec, ws, n, delta, n_c, out, store_springs):
    impl = _implementation("record", rec)
    if impl is not None:
        return impl.py_func


@njit(cache=True)
def solve_monotone(rec, ws, delta_hist, c):
    """Solve delta = delta_hist - c F(delta) for any model, from its ``force``.

    g(delta) = delta - delta_hist + c F(delta) increases strictly (F is monotone, c > 0);
    g(delta_hist) = c F(delta_hist) >= 0 and g(delta_hist - c F(delta_hist)) <= 0 bracket
    the root.  Newton's method from the upper end, kept inside the bracket (bisection when a
    step leaves it), until the step is below 1e-15 of the approach; for a convex F (Hertz)
    it decreases monotonically to the root.

    Parameters
    ----------
    rec : namedtuple
        The model's kernel record (its type selects the model's ``force``).
    ws : tuple
        The model's scratch (``workspace``), geometry already set.
    delta_hist : float, m
        Approach the past forces leave.
    c : float, m/N
        Compliance of the current force.

    Returns
    -------
    force : float, N
    delta : float, m
    n_contact : int
        -1 when c < 0 or the iteration did not converge within 200 steps.
    """
    F, k, n = contact_force(rec, ws, delta_hist)
    if not F > 0.0:
        return 0.0, delta_hist, 0
    if c == 0.0:
        return F, delta_hist, n
    if not c > 0.0:
        return F, delta_hist, -1
    hi = delta_hist
    lo = delta_hist - c * F
    delta = delta_hist
    for _ in range(200):
        g = delta - delta_hist + c * F
        if g > 0.0:
            hi = delta
        elif g < 0.0:
            lo = delta
        else:
            return F, delta, n
        new = delta - g / (1.0 + c * k)
        if not (lo <= new <= hi):
            new = 0.5 * (lo + hi)
        step = abs(new - delta)
        delta = new
        F, k, n = contact_force(rec, ws, delta)
        if step <= 1e-15 * abs(delta) + 1e-300:
            return F, delta, n
    return F, delta, -1


@njit(cache=True)
def static_contact_approach(rec, prof, rough, x, P):
    """Approach [m] under the load ``P`` [N] of the wheel ``prof`` at the position ``x`` [m].

    The geometry at the wheel angle 0 (pass a round profile for the smooth wheel) with the
    roughness under the contact at ``x``; the model's ``approach`` (NaN for non-finite or
    absurd inputs).

    Parameters
    ----------
    rec : namedtuple
        The model's kernel record (its type selects the model).
    prof : ProfileRecord
        Wheel profile.
    rough : RoughnessRecord
        Combined roughness of rail and wheel.
    x : float, m
        Wheel-centre position.
    P : float, N
        Static load.
    """
    ws = contact_workspace(rec, prof)
    contact_geometry(rec, ws, 0.0, x, math.inf, prof, rough)
    return contact_approach(rec, ws, P)


# ----------------------------------------------------------------------------- Winkler
@njit(cache=True)
def winkler_workspace(rec, prof):
    """The bedding's scratch: round profile of the reduced wheel ``base``, the gap ``s``,
    buffers, and ``ints`` = (gap is the round profile, first, one past the last spring that
    can touch).

    Parameters
    ----------
    rec : ContactRecord
        The bedding (spring positions, spring stiffness).
    prof : ProfileRecord
        Wheel profile (its radius).
    """
    ns = rec.xp.shape[0]
    base = np.empty(ns)
    round_profile(rec.xp, prof.radius, base)
    ints = np.zeros(3, dtype=np.int64)
    ints[2] = ns
    return (base, np.empty(ns), np.empty(ns), np.empty(ns), np.empty(ns), np.zeros(ns), ints)


@njit(cache=True)
def _below(base, bound):
    """One past the last index j >= centre with base[j] < bound (base symmetric, increasing
    away from the centre)."""
    c = base.shape[0] // 2
    if not base[c] < bound:
        return c
    lo, hi = c, base.shape[0]          # base[lo] < bound; base[hi] >= bound (or the end)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if base[mid] < bound:
            lo = mid
        else:
            hi = mid
    return hi


@njit(cache=True, inline="always")
def winkler_geometry(rec, ws, phi, x, bound, prof, rough):
    """The gap function s_j over the window (:func:`wheelrail.core.profile.window_gap`),
    skipped while it stays the round profile, and the springs that can touch below
    ``bound`` [m]: a central range without roughness (a flat only removes material), all
    of them with it.

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : tuple
        Its scratch (:func:`winkler_workspace`), written.
    phi : float, rad
        Wheel angle.
    x : float, m
        Wheel-centre position.
    bound : float, m
        Approaches up to which the gap must be exact (``math.inf``: everywhere).
    prof : ProfileRecord
        Wheel profile.
    rough : RoughnessRecord
        Combined roughness of rail and wheel.
    """
    base, s, z, zx, work, rbuf, ints = ws
    xp = rec.xp
    ns = xp.shape[0]
    n_rough = rough.values.shape[0]
    s_is_base = ints[0] == 1
    if not (s_is_base and gap_is_round(phi, prof.kind, prof.half_angle, prof.scale, prof.radius,
                                       prof.extra_kind.shape[0], n_rough, xp[ns - 1])):
        s_is_base = window_gap(phi, x, xp, prof, rough, base, bound, rbuf, z, zx, s, s_is_base)
    ints[0] = 1 if s_is_base else 0
    j0, j1 = 0, ns
    if n_rough == 0:
        j1 = _below(base, bound)
        j0 = ns - j1
    ints[1] = j0
    ints[2] = j1


@njit(cache=True, inline="always")
def winkler_force(rec, ws, delta):
    """The bedding's force [N], slope [N/m] and springs in contact at ``delta`` [m].

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : tuple
        Its scratch, geometry set (:func:`winkler_geometry`).
    delta : float, m
        Approach.
    """
    s, ints = ws[1], ws[6]
    F, n = bedding_force(delta, s[ints[1]:ints[2]], rec.kdx)
    return F, rec.kdx * n, n


@njit(cache=True, inline="always")
def winkler_solve(rec, ws, delta_hist, c):
    """:func:`solve_contact` on the springs that can touch.

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : tuple
        Its scratch, geometry set (:func:`winkler_geometry`).
    delta_hist : float, m
        Approach the past forces leave.
    c : float, m/N
        Compliance of the current force.
    """
    s, work, ints = ws[1], ws[4], ws[6]
    return solve_contact(delta_hist, c, s[ints[1]:ints[2]], rec.kdx, work)


@njit(cache=True, inline="always")
def winkler_approach(rec, ws, P):
    """:func:`approach_for_force` on the springs that can touch.

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : tuple
        Its scratch, geometry set (:func:`winkler_geometry`).
    P : float, N
        Load to carry.
    """
    s, ints = ws[1], ws[6]
    return approach_for_force(P, s[ints[1]:ints[2]], rec.kdx)


@njit(cache=True, inline="always")
def winkler_record(rec, ws, n, delta, n_c, out, store_springs):
    """Contact length [m] (and the spring forces [N]) of step ``n``; True when a spring at
    either edge of the window is in contact.

    Parameters
    ----------
    rec : ContactRecord
        The bedding.
    ws : tuple
        Its scratch, geometry set (:func:`winkler_geometry`).
    n : int
        Step.
    delta : float, m
        Approach of the step.
    n_c : int
        Springs in contact.
    out : OutputRecord
        Output arrays, written at step ``n``.
    store_springs : bool
        Whether to write the spring forces (``out.springs``).
    """
    s = ws[1]
    xp = rec.xp
    kdx = rec.kdx
    ns = s.shape[0]
    out.contact_length[n] = n_c * (xp[1] - xp[0])
    if store_springs:
        for j in range(ns):
            d = delta - s[j]
            out.springs[n, j] = kdx * d if d > 0.0 else 0.0
    return n_c > 0 and (delta - s[0] > 0.0 or delta - s[ns - 1] > 0.0)


register_model(ContactRecord, workspace=winkler_workspace, geometry=winkler_geometry,
               force=winkler_force, solve=winkler_solve, approach=winkler_approach,
               record=winkler_record)
