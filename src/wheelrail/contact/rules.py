"""The contact models between wheel and rail, the Hertz approach, linearisation, and the one
rule for the contact window's length.

Four models (:class:`~wheelrail.model.parameters.ContactModel`, ``Contact.model``), each a kernel
record and its functions behind the one interface of :mod:`wheelrail.core.contact` (the
force as a monotone function of the approach on the current geometry), so that both time
steppings, the steady state and the static start take any of them:

* ``winkler`` (the paper's): the bedding of independent springs E / (2 (1 - nu^2)) per unit
  length on the reduced wheel R* = R/2 (:mod:`wheelrail.core.contact`); on a smooth wheel it
  carries the Hertz force F = C_H delta^1.5, C_H = (4/3) E / (2 (1 - nu^2)) sqrt(R);
* ``hertz``: one spring with that law excited by the wheel-centre trajectory of the rigid
  wheel (radius R) with its flats on a rigid rail (:mod:`wheelrail.core.hertz`);
* ``hertz-profile``: the same spring excited by the flat's depth at the nominal contact point;
* ``halfspace``: elastic half-spaces over a grid of square elements along and across the rail,
  with the real wheel profile (radius R) and the transverse radii of rail and wheel, the
  pressures solved exactly with contact possible anywhere (:mod:`wheelrail.core.halfspace`).
  The defaults (flat tread, rail head of 0.45 m) make the smooth-wheel contact a circle of
  radius a = sqrt(R delta), so that its force-approach curve is the same Hertz law.

:func:`kernel_record` builds a model's record from a Model; the Winkler helpers
(:func:`spring_forces`, :func:`normal_force`, :func:`round_gap`) unpack the dataclasses and
call the kernels with plain arrays.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..core.contact_models import static_contact_approach
from ..core.halfspace import HS_N, HalfspaceRecord, halfspace_geometry, halfspace_solve, \
    halfspace_workspace
from ..core.hertz import EXCITATION_PROFILE, EXCITATION_TRAJECTORY, HertzRecord
from ..core.influence import influence_table
from ..core.profile import round_profile
from ..core.records import ContactRecord, ProfileRecord, RoughnessRecord
from ..core.roughness import sample_roughness
from ..core.winkler import approach_for_force, bedding_force
from ..model.flats import Flat, FlatKind, flat_geometry
from ..model.parameters import Contact, ContactModel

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
    if str(flat_kind) == "none" or str(contact_model) == "halfspace":
        return None
    outside = []
    (v0, v1), (d0, d1) = COMPARED_SPEEDS, COMPARED_DEPTHS
    if not v0 - 1e-9 <= speed <= v1 + 1e-9:
        outside.append(f"the speed {speed * 3.6:.4g} km/h lies outside {v0 * 3.6:.0f}-"
                       f"{v1 * 3.6:.0f} km/h")
    if not d0 - 1e-12 <= depth <= d1 + 1e-12:
        outside.append(f"the flat depth {depth * 1e3:.4g} mm lies outside {d0 * 1e3:g}-"
                       f"{d1 * 1e3:g} mm")
    if not outside:
        return None
    return (f"{' and '.join(outside)}, where the contact model {contact_model!s} was compared "
            f"with the 3D elastic half-space (docs/validation.md): its accuracy here is not "
            f"measured (--contact halfspace is the reference)")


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
        The contact model (default: the Winkler bedding).

    Returns
    -------
    required : float, m
        0 when no flat is new.
    suggested : float, m
        0 when no flat is new.
    """
    model = ContactModel.WINKLER if contact is None else contact.model
    if model in (ContactModel.HERTZ, ContactModel.HERTZ_PROFILE):
        return 0.0, 0.0
    reduced = model is ContactModel.WINKLER
    half = max((flat_geometry(fl, wheel_radius, reduced=reduced).length / 2 for fl in flats
                if fl.kind is FlatKind.NEW), default=None)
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


def hertz_approach(contact: Contact, wheel_radius: float, force: float) -> float:
    """Hertz approach [m] under ``force`` that the bedding reproduces on a smooth wheel.

    delta = (F / ((4/3) k sqrt(R)))^(2/3) with k = E / (2 (1 - nu^2)) (docs/model.md), the inverse
    of Hertz's F = (4/3) E / (2 (1 - nu^2)) sqrt(R) delta^1.5.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R (the bedding acts on R* = R/2).
    force : float, N
    """
    return (force / (4.0 / 3.0 * contact.bedding_stiffness * math.sqrt(wheel_radius))) ** (2.0 / 3.0)


def spring_forces(contact: Contact, approach: float, gap) -> np.ndarray:
    """Force [N] in each spring for approach ``approach`` [m] and gap function ``gap`` [m].

    Springs in tension carry nothing.

    Parameters
    ----------
    contact : Contact
    approach : float, m
        Approach delta = xi_W - xi_R.
    gap : array_like (n_springs,), m
        Gap function z_W - r at the springs.
    """
    d = approach - np.asarray(gap, dtype=float)
    return contact.bedding_stiffness * contact.spring_spacing * np.where(d > 0, d, 0.0)


def normal_force(contact: Contact, approach: float, gap) -> float:
    """Normal force F_n [N] of the bedding (eq. 19).

    Parameters
    ----------
    contact : Contact
    approach : float, m
    gap : array_like (n_springs,), m
        Gap function z_W - r at the springs.
    """
    kdx = contact.bedding_stiffness * contact.spring_spacing
    return float(bedding_force(float(approach), np.ascontiguousarray(gap, dtype=float), kdx)[0])


def round_gap(contact: Contact, wheel_radius: float) -> np.ndarray:
    """Gap function [m] of the smooth reduced wheel R* = R/2 over the contact window.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R (the bedding acts on R* = R/2).
    """
    out = np.empty(contact.n_springs)
    round_profile(contact.positions, wheel_radius / 2, out)
    return out


def static_approach(contact: Contact, wheel_radius: float, force: float, *, roughness=None,
                    x: float = 0.0) -> float:
    """Approach [m] at which the contact model carries ``force`` on the round wheel.

    The discrete bedding on the reduced wheel, the Hertz law, or the half-space's exact
    solution on its grid; with ``roughness``, on the round wheel's gap less the roughness
    under the contact at the wheel-centre position ``x``.  NaN when no approach carries it
    (non-finite or absurd roughness).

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
    if contact.model is ContactModel.WINKLER:
        kdx = contact.bedding_stiffness * contact.spring_spacing
        gap = round_gap(contact, wheel_radius)
        if roughness is not None:
            values, x0, dx = roughness
            r = np.empty(len(gap))
            sample_roughness(np.ascontiguousarray(values, dtype=float), float(x0), float(dx),
                             float(x), np.ascontiguousarray(contact.positions), r)
            gap = gap - r
        return float(approach_for_force(float(force), gap, kdx))
    rough = _NO_ROUGHNESS
    if roughness is not None:
        values, x0, dx = roughness
        values = np.ascontiguousarray(values, dtype=float)
        rough = RoughnessRecord(values=values, x0=float(x0), dx=float(dx),
                                max=float(values.max()) if values.shape[0] else 0.0)
    rec = kernel_record(contact, wheel_radius)
    return float(static_contact_approach(rec, _round_profile(contact, wheel_radius), rough,
                                         float(x), float(force)))


_NO_ROUGHNESS = RoughnessRecord(values=np.zeros(0), x0=0.0, dx=1.0, max=0.0)


def _round_profile(contact: Contact, wheel_radius: float) -> ProfileRecord:
    """The kernels' profile record of the round wheel the contact model acts on."""
    e = np.zeros(0)
    return ProfileRecord(radius=float(contact_wheel_radius(contact, wheel_radius)), kind=0,
                         depth=0.0, half_angle=0.0, true_radius=float(wheel_radius),
                         angle_rate=1.0 / float(wheel_radius), scale=1.0,
                         extra_kind=np.zeros(0, dtype=np.int64), extra_depth=e,
                         extra_half_angle=e, extra_angle=e, extra_scale=e,
                         contour=np.zeros((0, 4)))


def window_half_length(contact: Contact) -> float:
    """The largest |x'| [m] at which the contact model reads the wheel profile: the last
    spring of the bedding, the last element centre of the half-space (the Hertz springs read
    the whole wheel; they get the bedding's window, within which the flat's passage is
    stepped).

    Parameters
    ----------
    contact : Contact
    """
    a = float(contact.positions[-1])
    if contact.model is ContactModel.HALFSPACE:
        a = max(a, (contact.halfspace_grid[0] // 2) * contact.element_size)
    return a


def contact_wheel_radius(contact: Contact, wheel_radius: float) -> float:
    """Radius [m] of the wheel the contact model's profile is built on: R* = R/2 for the
    bedding, R for the others.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R.
    """
    return wheel_radius / 2 if contact.reduced_wheel else wheel_radius


def hertz_constant(contact: Contact, wheel_radius: float) -> float:
    """Hertz constant C_H = (4/3) E / (2 (1 - nu^2)) sqrt(R) [N/m^1.5] of the smooth wheel.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R.
    """
    return 4.0 / 3.0 * contact.bedding_stiffness * math.sqrt(wheel_radius)


def transverse_gap(contact: Contact, y) -> np.ndarray:
    """Transverse gap [m] of rail head and wheel tread at the positions ``y`` [m] across the
    rail: R - sqrt(R^2 - y^2) of each transverse radius (nothing for a flat one, R = 0).

    Parameters
    ----------
    contact : Contact
    y : array_like, m
    """
    y = np.asarray(y, dtype=float)
    out = np.zeros_like(y)
    for R in (contact.rail_transverse_radius, contact.wheel_transverse_radius):
        if R > 0:
            out += y * y / (R + np.sqrt(R * R - y * y))      # R - sqrt(R^2 - y^2), no cancellation
    return out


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
    model = contact.model
    if model is ContactModel.WINKLER:
        return ContactRecord(xp=np.ascontiguousarray(contact.positions, dtype=float),
                             kdx=float(contact.bedding_stiffness * contact.spring_spacing))
    if model in (ContactModel.HERTZ, ContactModel.HERTZ_PROFILE):
        mode = EXCITATION_TRAJECTORY if model is ContactModel.HERTZ else EXCITATION_PROFILE
        return HertzRecord(xp=np.zeros(1), constant=float(hertz_constant(contact, wheel_radius)),
                           radius=float(wheel_radius), excitation=int(mode))
    return _halfspace_record(contact)


_HALFSPACE_MEMO: dict = {}


def _halfspace_record(contact: Contact) -> HalfspaceRecord:
    """The half-space record (its influence table computed once per grid and material)."""
    h = contact.element_size
    nx, ny = contact.halfspace_grid
    key = (nx, ny, h, contact.bedding_stiffness, contact.rail_transverse_radius,
           contact.wheel_transverse_radius)
    rec = _HALFSPACE_MEMO.get(key)
    if rec is None:
        xp = (np.arange(nx) - nx // 2) * h
        yp = (np.arange(ny) - ny // 2) * h
        table = np.empty((nx, ny))
        influence_table(nx, ny, h, h, float(contact.bedding_stiffness), table)
        rec = HalfspaceRecord(xp=np.ascontiguousarray(xp), yp=np.ascontiguousarray(yp),
                              zy=np.ascontiguousarray(transverse_gap(contact, yp)),
                              influence=table, element_area=float(h * h))
        if len(_HALFSPACE_MEMO) >= 8:
            _HALFSPACE_MEMO.pop(next(iter(_HALFSPACE_MEMO)))
        _HALFSPACE_MEMO[key] = rec
    return rec


@dataclasses.dataclass(frozen=True)
class HalfspacePressure:
    """The half-space's static contact of the smooth wheel under a load.

    Attributes
    ----------
    x : ndarray (n_x,), m
        Element centres along the rail.
    y : ndarray (n_y,), m
        Element centres across the rail.
    pressure : ndarray (n_x, n_y), Pa
        Pressure of each element.
    approach : float, m
        Approach of wheel and rail under the load.
    force : float, N
        The load.
    """

    x: np.ndarray
    y: np.ndarray
    pressure: np.ndarray
    approach: float
    force: float

    def semi_axes(self) -> tuple:
        """Semi-axes (a along, b across the rail) [m] from the second moments of the
        pressure: for Hertz's p0 sqrt(1 - x^2/a^2 - y^2/b^2), a^2 = 5 sum x^2 p / sum p."""
        p = self.pressure
        total = p.sum()
        a = math.sqrt(5.0 * float((self.x[:, None] ** 2 * p).sum()) / total)
        b = math.sqrt(5.0 * float((self.y[None, :] ** 2 * p).sum()) / total)
        return a, b

    @property
    def area(self) -> float:
        """Contact area [m2]: the elements in contact."""
        h = self.x[1] - self.x[0]
        return float(np.count_nonzero(self.pressure > 0) * h * h)


def halfspace_pressure(contact: Contact, wheel_radius: float, force: float) -> HalfspacePressure:
    """The pressures [Pa] of the half-space model on the smooth wheel under ``force`` [N].

    Parameters
    ----------
    contact : Contact
        With ``model = "halfspace"`` (its grid, material and transverse radii).
    wheel_radius : float, m
        Rolling radius R.
    force : float, N
    """
    if contact.model is not ContactModel.HALFSPACE:
        contact = dataclasses.replace(contact, model=ContactModel.HALFSPACE)
    rec = kernel_record(contact, wheel_radius)
    prof = _round_profile(contact, wheel_radius)
    delta = static_approach(contact, wheel_radius, force)
    ws = halfspace_workspace(rec, prof)
    halfspace_geometry(rec, ws, 0.0, 0.0, math.inf, prof, _NO_ROUGHNESS)
    F, d, n = halfspace_solve(rec, ws, float(delta), 0.0)
    nx, ny = len(rec.xp), len(rec.yp)
    p = np.zeros(nx * ny)
    m = int(ws.ints[HS_N])
    p[ws.elements[:m]] = ws.forces[:m] / rec.element_area
    return HalfspacePressure(x=rec.xp.copy(), y=rec.yp.copy(), pressure=p.reshape(nx, ny),
                             approach=float(d), force=float(F))


def linear_contact_stiffness(contact: Contact, wheel_radius: float, force: float) -> float:
    """Linearised Hertz contact stiffness dF/d delta = 1.5 F / delta [N/m] at ``force``.

    Parameters
    ----------
    contact : Contact
    wheel_radius : float, m
        True wheel radius R (the bedding acts on R* = R/2).
    force : float, N
    """
    return 1.5 * force / hertz_approach(contact, wheel_radius, force)
