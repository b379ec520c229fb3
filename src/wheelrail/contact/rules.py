"""The rules of the contact window, the reach of the compared models, and the contact
models' functions by ``Contact``.

Four models (:class:`~wheelrail.model.parameters.ContactModel`, ``Contact.model``), each a
class of its own (:mod:`wheelrail.contact.winkler`, :mod:`wheelrail.contact.hertz`,
:mod:`wheelrail.contact.halfspace`, found by :func:`wheelrail.contact.registry.contact_law`)
with a kernel record behind the one interface of :mod:`wheelrail.core.contact` (the force as
a monotone function of the approach on the current geometry), so that both time steppings,
the steady state and the static start take any of them.

The one rule for the contact window's length (:func:`window_needed`, :func:`widen_window`,
:func:`auto_window`) asks each model on which wheel its flat lies and whether it needs a
window at all.  :func:`kernel_record`, :func:`static_approach`, :func:`contact_wheel_radius`
and :func:`window_half_length` hand ``contact`` to its model; the Hertz law
(:func:`hertz_approach`, :func:`hertz_constant`, :func:`linear_contact_stiffness`), the
bedding's helpers (:func:`spring_forces`, :func:`normal_force`, :func:`round_gap`) and the
half-space's (:func:`transverse_gap`, :func:`halfspace_pressure`) are the models' modules'
own, named here as well.
"""

from __future__ import annotations

import dataclasses
import math

from ..model.units import KMH_PER_M_S
from ..model.flats import Flat, FlatKind
from ..model.parameters import Contact
from .halfspace import HalfspacePressure, halfspace_pressure, transverse_gap
from .hertz import hertz_approach, hertz_constant, linear_contact_stiffness
from .registry import contact_law, reference_law
from .winkler import normal_force, round_gap, spring_forces

__all__ = ["hertz_approach", "hertz_constant", "spring_forces", "normal_force", "static_approach",
           "linear_contact_stiffness", "round_gap", "WINDOW_CLEARANCE", "WINDOW_MARGIN",
           "suggested_half_window", "window_needed", "widen_window", "auto_window",
           "DEFAULT_HALF_WINDOW", "kernel_record",
           "contact_wheel_radius", "window_half_length", "reach_note", "COMPARED_SPEEDS",
           "COMPARED_DEPTHS", "transverse_gap", "halfspace_pressure", "HalfspacePressure"]

#: speeds [m/s] and flat depths [m] over which the fast contact models were compared with the
#: elastic half-space (docs/validation.md: the Figure 6 grid, 20-200 km/h at 0.9 mm, and the
#: depths 0.3-1.5 mm at 100 km/h); outside them a run says that its accuracy is not measured
COMPARED_SPEEDS = (20.0 / 3.6, 200.0 / 3.6)
COMPARED_DEPTHS = (0.3e-3, 1.5e-3)


def reach_note(contact_model, flat_kind, speed, depth):
    """One line for a run with a flat outside the speeds or depths where the fast contact
    models were compared with the half-space (:data:`COMPARED_SPEEDS`,
    :data:`COMPARED_DEPTHS`), else None (also for a round wheel and for the half-space,
    which is the reference).

    Parameters
    ----------
    contact_model : str
        ``Contact.model``.
    flat_kind : str
        ``Flat.kind`` of the main flat.
    speed : float, m/s
    depth : float, m
        The main flat's depth.
    """
    if str(flat_kind) == FlatKind.NONE.value or contact_law(contact_model).is_reference:
        return None
    outside = []
    (v0, v1), (d0, d1) = COMPARED_SPEEDS, COMPARED_DEPTHS
    if not v0 - 1e-9 <= speed <= v1 + 1e-9:
        outside.append(f"the speed {speed * KMH_PER_M_S:.4g} km/h lies outside {v0 * KMH_PER_M_S:.0f}-"
                       f"{v1 * KMH_PER_M_S:.0f} km/h")
    if not d0 - 1e-12 <= depth <= d1 + 1e-12:
        outside.append(f"the flat depth {depth * 1e3:.4g} mm lies outside {d0 * 1e3:g}-"
                       f"{d1 * 1e3:g} mm")
    if not outside:
        return None
    return (f"{' and '.join(outside)}, where the contact model {contact_model!s} was compared "
            f"with the 3D elastic half-space (docs/validation.md): its accuracy here is not "
            f"measured (--contact {reference_law().name} is the reference)")


#: the default contact model (:attr:`wheelrail.model.parameters.Contact.model`)
_DEFAULT_MODEL = Contact.__dataclass_fields__["model"].default

#: clearance [m] that a new flat's corner must keep from the end of the contact window
WINDOW_CLEARANCE = 2e-3
#: margin [m] beyond a new flat's corner of a suggested (or automatically sized) window
WINDOW_MARGIN = 0.01


def suggested_half_window(half_length: float) -> float:
    """Window half-length [m] suggested for a flat that spans ``half_length`` [m] either side
    of its centre on the reduced wheel: half_length + WINDOW_MARGIN, rounded up to whole mm.

    Parameters
    ----------
    half_length : float, m
    """
    return math.ceil((half_length + WINDOW_MARGIN) * 1e3 - 1e-9) / 1e3


def window_needed(flats, wheel_radius: float, contact: Contact | None = None):
    """Half-lengths [m] of the contact window that the flats need: the least and a suggestion.

    The sharp corners of a new flat carry the contact while they pass, so both must lie
    inside [-a', a'] with some clearance when the flat's centre is at the bottom:
    a' >= l0*/2 + WINDOW_CLEARANCE (l0* the flat's length on the wheel of the contact model:
    the reduced wheel R/2 of the bedding, the true wheel of the half-space).  The
    suggestion is l0*/2 + WINDOW_MARGIN rounded up to whole mm.  Rounded flats end
    tangentially and need nothing (the kernels still stop a run whose contact zone reaches
    the window's edge); the Hertz springs have no window and need nothing either.

    Parameters
    ----------
    flats : iterable of Flat
    wheel_radius : float, m
        True wheel radius R.
    contact : Contact, optional
        The contact model (default: ``Contact()``'s, the Winkler bedding).

    Returns
    -------
    required : float, m
        0 when no flat is new.
    suggested : float, m
        0 when no flat is new.
    """
    law = contact_law(_DEFAULT_MODEL if contact is None else contact)
    half = law.new_flat_half_length(flats, wheel_radius)
    if half is None:
        return 0.0, 0.0
    return half + WINDOW_CLEARANCE, suggested_half_window(half)


def widen_window(contact: Contact, depths, wheel_radius: float, *,
                 only_if_too_short: bool = False) -> Contact:
    """``contact`` with its window widened (never narrowed) for new flats of ``depths`` [m].

    The half-length becomes the suggestion of :func:`window_needed` for the deepest new flat
    when that is longer than the current one.  Springs that never touch do not change
    the results.

    Parameters
    ----------
    contact : Contact
    depths : iterable of float, m
        Flat depths; the deepest sets the window (:func:`window_needed`).
    wheel_radius : float, m
        True wheel radius R.
    only_if_too_short : bool
        Widen only a window shorter than the flat requires (the ``required`` length of
        :func:`window_needed`, which :func:`wheelrail.plan.checks.check_window` enforces), so
        that a window that holds the flat already, and the runs made with it, stay as they
        are (the command line's automatic window).  False: widen whenever the suggestion
        is longer (Figure 9's study).
    """
    flats = [Flat(kind=FlatKind.NEW, depth=d) for d in depths if d > 0]
    required, suggested = window_needed(flats, wheel_radius, contact)
    if only_if_too_short and required <= contact.half_window:
        return contact
    if suggested > contact.half_window:
        return dataclasses.replace(contact, half_window=suggested)
    return contact


#: the default contact window a' [m] (:attr:`wheelrail.model.parameters.Contact.half_window`): a
#: window left at it is sized automatically for a deeper new flat (:func:`auto_window`)
DEFAULT_HALF_WINDOW = Contact.__dataclass_fields__["half_window"].default


def auto_window(model, depths=()):
    """``model`` with its contact window widened for its deepest new flat where the window is
    too short, and the note that says so (None when nothing changed).

    The policy of the library and the command line alike: a window left at its default
    (:data:`DEFAULT_HALF_WINDOW`, 25 mm) is widened to the suggestion of
    :func:`window_needed` when a new flat needs more (:func:`widen_window` with
    ``only_if_too_short``), so that a window that holds the flat already, and the runs made
    with it, stay as they are; a window chosen otherwise is the user's, and one too short
    stays an error (:func:`wheelrail.plan.checks.check_window`).

    Parameters
    ----------
    model : wheelrail.model.parameters.Model
    depths : sequence of float, m
        Depths of further new flats the window must hold (a study's grid).

    Returns
    -------
    model : wheelrail.model.parameters.Model
    note : str or None
        ``contact window widened to a' = 34 mm (from 25 mm) for the new flat 1.2 mm deep``.
    """
    from ..errors import WheelrailError

    if model.contact.half_window != DEFAULT_HALF_WINDOW:
        return model, None
    flats = [model.flat] + [ef.flat for ef in model.irregularities.extra_flats]
    found = [fl.depth for fl in flats if fl.kind is FlatKind.NEW] + list(depths)
    if not found:
        return model, None
    try:
        contact = widen_window(model.contact, found, model.wheel.radius, only_if_too_short=True)
        if contact == model.contact:
            return model, None
        wider = model.replace(contact=contact)
    except WheelrailError:
        return model, None            # no valid wider window: check_window says what is wrong
    return wider, (f"contact window widened to a' = {contact.half_window * 1e3:g} mm (from "
                   f"{model.contact.half_window * 1e3:g} mm) for the new flat "
                   f"{max(found) * 1e3:g} mm deep")


def static_approach(contact: Contact, wheel_radius: float, force: float, *, roughness=None,
                    x: float = 0.0) -> float:
    """Approach [m] at which the contact model carries ``force`` on the round wheel.

    The discrete bedding on the reduced wheel, the Hertz law, or the half-space's exact
    solution on its grid (:meth:`wheelrail.contact.base.ContactLaw.static_approach`); with
    ``roughness``, on the round wheel's gap less the roughness under the contact at the
    wheel-centre position ``x``.  NaN when no approach carries it (non-finite or absurd
    roughness).

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R.
    force : float, N
    roughness : tuple (values, x0, dx), optional
        Combined roughness table [m] at track positions x0 + i dx [m].
    x : float, m
        Wheel-centre position (with ``roughness``).
    """
    return contact_law(contact).static_approach(contact, wheel_radius, force,
                                                roughness=roughness, x=x)


def window_half_length(contact: Contact) -> float:
    """The largest |x'| [m] at which the contact model reads the wheel profile: the last
    spring of the bedding, the last element centre of the half-space (the Hertz springs read
    the whole wheel; they get the bedding's window, within which the flat's passage is
    stepped).

    Parameters
    ----------
    contact : Contact
    """
    return contact_law(contact).window_half_length(contact)


def contact_wheel_radius(contact: Contact, wheel_radius: float) -> float:
    """Radius [m] of the wheel the contact model's profile is built on: R* = R/2 for the
    bedding, R for the others.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R.
    """
    return contact_law(contact).contact_wheel_radius(contact, wheel_radius)


def kernel_record(contact: Contact, wheel_radius: float):
    """The kernel record of ``contact``'s model (:mod:`wheelrail.core.contact_models`).

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R.

    Returns
    -------
    ContactRecord, HertzRecord or HalfspaceRecord
    """
    return contact_law(contact).kernel_record(contact, wheel_radius)
