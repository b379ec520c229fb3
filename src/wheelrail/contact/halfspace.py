"""The elastic half-space: non-Hertzian contact of two elastic half-spaces over a grid of
square elements along and across the rail, with the real wheel profile (radius R) and the
transverse radii of rail and wheel, the pressures solved exactly with contact possible
anywhere (:mod:`wheelrail.core.halfspace`).

The defaults (a flat tread, a rail head of 0.45 m) make the smooth-wheel contact a circle of
radius a = sqrt(R delta), so that its force-approach curve is the paper's Hertz law.  The
half-space is the reference the fast models were compared with (docs/validation.md); its
result adds the contact area and the peak pressure.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..memo import BoundedCache
from ..core.halfspace import HS_N, HalfspaceRecord, halfspace_geometry, halfspace_solve, \
    halfspace_workspace
from ..core.influence import influence_table
from ..model.flats import FlatMapping
from ..model.parameters import Contact, ContactModel
from .base import MATERIAL_FIELDS, NO_ROUGHNESS, ContactLaw, ContactSeries, round_profile_record

__all__ = ["HalfSpace", "transverse_gap", "halfspace_pressure", "HalfspacePressure",
           "SECONDS_PER_STEP_ELEMENT2"]

#: seconds [s] per time step and squared element of the potential contact area, the cost of
#: the exact solve (:func:`wheelrail.plan.resources.estimate`), measured on the development
#: machine (benchmarks/bench_single.py; a round wheel: 0.52 ms a step at 1 mm, 7.1 ms at
#: 0.5 mm; an impact costs up to twice as much for the few centimetres it lasts)
SECONDS_PER_STEP_ELEMENT2 = 2e-10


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


#: the half-space records of the last few grids and materials
_HALFSPACE_RECORDS = BoundedCache(8)


def _halfspace_record(contact: Contact) -> HalfspaceRecord:
    """The half-space record (its influence table computed once per grid and material)."""
    h = contact.element_size
    nx, ny = contact.halfspace_grid
    key = (nx, ny, h, contact.bedding_stiffness, contact.rail_transverse_radius,
           contact.wheel_transverse_radius)
    rec = _HALFSPACE_RECORDS.get(key)
    if rec is None:
        xp = (np.arange(nx) - nx // 2) * h
        yp = (np.arange(ny) - ny // 2) * h
        table = np.empty((nx, ny))
        influence_table(nx, ny, h, h, float(contact.bedding_stiffness), table)
        rec = HalfspaceRecord(xp=np.ascontiguousarray(xp), yp=np.ascontiguousarray(yp),
                              zy=np.ascontiguousarray(transverse_gap(contact, yp)),
                              influence=table, element_area=float(h * h))
        _HALFSPACE_RECORDS.put(key, rec)
    return rec


class HalfSpace(ContactLaw):
    """The elastic half-space over a grid of square elements, the reference model."""

    model = ContactModel.HALFSPACE
    reduced_wheel = False
    mappings = (FlatMapping.TIME_PRESERVING,)
    needs_window = True
    has_springs = False
    steady_start = True
    track_loads = True
    is_reference = True
    fields = MATERIAL_FIELDS | {"half_window", "element_size", "half_width",
                                "rail_transverse_radius", "wheel_transverse_radius"}
    result_variables = ("contact_area", "peak_pressure")
    description = "elastic half-space"
    series = (ContactSeries(model.value, FlatMapping.TIME_PRESERVING, "k", "-",
                            "elastic half-space (non-Hertzian)"),)

    def window_half_length(self, contact: Contact) -> float:
        """The largest |x'| [m] of the window's springs and the grid's element centres.

        Parameters
        ----------
        contact : Contact
        """
        a = float(contact.positions[-1])
        return max(a, (contact.halfspace_grid[0] // 2) * contact.element_size)

    def kernel_record(self, contact: Contact, wheel_radius: float) -> HalfspaceRecord:
        """The half-space's record: the grid, the transverse gap and the influence table
        (computed once per grid and material).

        Parameters
        ----------
        contact : Contact
        wheel_radius : float, m
            True wheel radius R (unused: the profile record carries it).
        """
        return _halfspace_record(contact)

    def cost_seconds(self, contact: Contact, n_steps: int) -> float:
        """Seconds [s] of the exact solve: :data:`SECONDS_PER_STEP_ELEMENT2` n_steps n^2 for
        the n elements of the potential contact area.

        Parameters
        ----------
        contact : Contact
        n_steps : int
        """
        n_hs = math.prod(contact.halfspace_grid)
        return SECONDS_PER_STEP_ELEMENT2 * n_steps * n_hs ** 2

    def resource_hint(self, contact: Contact):
        """The element size, which sets the cost, and its remedy.

        Parameters
        ----------
        contact : Contact
        """
        return (f"the half-space contact of {contact.element_size * 1e3:g} mm elements "
                f"(Contact.element_size)",
                "use larger half-space elements (Contact.element_size)")


#: the half-space model (its methods without the registry)
_HALFSPACE = HalfSpace()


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
        Its grid, material and transverse radii (taken as the half-space's whatever its
        ``model``).
    wheel_radius : float, m
        Rolling radius R.
    force : float, N
    """
    if contact.model is not HalfSpace.model:
        contact = dataclasses.replace(contact, model=HalfSpace.model)
    rec = _HALFSPACE.kernel_record(contact, wheel_radius)
    prof = round_profile_record(_HALFSPACE.contact_wheel_radius(contact, wheel_radius),
                                wheel_radius)
    delta = _HALFSPACE.static_approach(contact, wheel_radius, force)
    ws = halfspace_workspace(rec, prof)
    halfspace_geometry(rec, ws, 0.0, 0.0, math.inf, prof, NO_ROUGHNESS)
    F, d, n = halfspace_solve(rec, ws, float(delta), 0.0)
    nx, ny = len(rec.xp), len(rec.yp)
    p = np.zeros(nx * ny)
    m = int(ws.ints[HS_N])
    p[ws.elements[:m]] = ws.forces[:m] / rec.element_area
    return HalfspacePressure(x=rec.xp.copy(), y=rec.yp.copy(), pressure=p.reshape(nx, ny),
                             approach=float(d), force=float(F))
