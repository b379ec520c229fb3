"""Numba kernels: the contact models' one interface.

The interface
-------------
Every contact model plugs into both time-stepping kernels (:mod:`wheelrail.core.stepping`,
:mod:`wheelrail.core.direct`) the same way.  A model is a kernel record, a namedtuple of
plain floats and arrays whose *type* selects the model when numba compiles a kernel, and
six functions registered for that type with :func:`register_model`:

``workspace(rec, prof) -> ws``
    the model's scratch for one kernel call, a namedtuple of arrays the model reads by
    name (its workspace record), ``prof`` the wheel profile;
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
``record(rec, ws, n, delta, n_c, out, store_springs, col) -> edge``
    the outputs of step n into column ``col`` (the wheel) of the OutputRecord ``out`` (contact length; the spring forces
    of the bedding; the contact area and peak pressure of the half-space); True when the
    contact reached the edge of the model's area (the window is too short).

The kernels call :func:`contact_workspace`, :func:`contact_geometry`, :func:`contact_solve`
(or :func:`contact_force` at a given approach), :func:`contact_record` and
:func:`contact_approach`; numba resolves them for the record's type at compile time
(``numba.extending.overload``), so the time stepping compiles once per model and runs
without any dispatch.  Without numba (``NUMBA_DISABLE_JIT=1``) the same functions dispatch
in Python.  Adding a model means adding one kernel module that defines its record and
registers its functions, and naming it in :mod:`wheelrail.core.contact_models` (the
Winkler bedding: :mod:`wheelrail.core.winkler`).  (numba's
disk cache of a kernel checks only the kernel's own source file; :mod:`wheelrail.kernel_cache`
removes the cached kernels whenever any kernel module changed.)
"""

import math

from numba import njit
from numba.extending import overload

__all__ = ["register_model", "registered_models", "contact_workspace", "contact_geometry",
           "contact_force", "contact_solve", "contact_approach", "contact_record",
           "solve_monotone", "static_contact_approach"]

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
    ws : namedtuple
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
    ws : namedtuple
    delta : float, m
    """
    return _python("force", rec)(rec, ws, delta)


def contact_solve(rec, ws, delta_hist, c):
    """Solve delta = delta_hist - c F(delta): returns force [N], approach [m], elements.

    Parameters
    ----------
    rec : contact record
    ws : namedtuple
    delta_hist : float, m
    c : float, m/N
    """
    return _python("solve", rec)(rec, ws, delta_hist, c)


def contact_approach(rec, ws, P):
    """Approach [m] at which the model carries the load ``P`` [N] on the current geometry.

    Parameters
    ----------
    rec : contact record
    ws : namedtuple
    P : float, N
    """
    return _python("approach", rec)(rec, ws, P)


def contact_record(rec, ws, n, delta, n_c, out, store_springs, col):
    """Write the outputs of step ``n``; True when the contact reached the area's edge.

    Parameters
    ----------
    rec : contact record
    ws : namedtuple
    n : int
    delta : float, m
    n_c : int
    out : OutputRecord
    store_springs : bool
    col : int
        The wheel's column of the per-wheel outputs.
    """
    return _python("record", rec)(rec, ws, n, delta, n_c, out, store_springs, col)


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
def _ov_record(rec, ws, n, delta, n_c, out, store_springs, col):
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
    ws : namedtuple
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
