"""The interface of a contact model: what each model declares and the rules it shares.

Every :class:`~wheelrail.model.parameters.ContactModel` has one subclass of
:class:`ContactLaw` (:mod:`wheelrail.contact.winkler`, :mod:`wheelrail.contact.hertz`,
:mod:`wheelrail.contact.halfspace`), found through :func:`wheelrail.contact.registry.contact_law`.
A subclass declares what its model supports (the flat mappings, the spring forces, the
contact window, the result variables it adds), how it is labelled in plots and summaries,
and it builds its kernel record and its static approach; the rest of the package asks the
class instead of comparing the model's name.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import numpy as np

from ..core.contact_models import static_contact_approach
from ..core.records import ProfileRecord, RoughnessRecord
from ..model.flats import FlatKind, FlatMapping, flat_geometry
from ..model.parameters import Contact, ContactModel

__all__ = ["ContactLaw", "ContactSeries", "NO_ROUGHNESS", "round_profile_record",
           "roughness_record", "MATERIAL_FIELDS"]

#: the fields of :class:`~wheelrail.model.parameters.Contact` every model uses
MATERIAL_FIELDS = frozenset({"youngs_modulus", "poisson_ratio"})

#: the kernels' roughness record of a smooth wheel and rail
NO_ROUGHNESS = RoughnessRecord(values=np.zeros(0), x0=0.0, dx=1.0, max=0.0)


@dataclasses.dataclass(frozen=True)
class ContactSeries:
    """One series of the contact-models figure (:data:`wheelrail.figures.contact_models.CONTACT_SERIES`).

    Attributes
    ----------
    key : str
        The series' name, the ``contact`` coordinate of the study.
    mapping : FlatMapping
        The flat's mapping of the series.
    color : str
        Matplotlib colour of its lines.
    ls : str
        Matplotlib line style.
    label : str
        Legend label.
    """

    key: str
    mapping: FlatMapping
    color: str
    ls: str
    label: str

    @property
    def style(self) -> dict:
        """The line style as keyword arguments: ``color``, ``ls`` and ``label``."""
        return dict(color=self.color, ls=self.ls, label=self.label)


def roughness_record(roughness) -> RoughnessRecord:
    """The kernels' roughness record of ``(values, x0, dx)`` (:data:`NO_ROUGHNESS` for None).

    Parameters
    ----------
    roughness : tuple (values, x0, dx) or None
        Combined roughness table [m] at track positions x0 + i dx [m].
    """
    if roughness is None:
        return NO_ROUGHNESS
    values, x0, dx = roughness
    values = np.ascontiguousarray(values, dtype=float)
    return RoughnessRecord(values=values, x0=float(x0), dx=float(dx),
                           max=float(values.max()) if values.shape[0] else 0.0)


def round_profile_record(radius: float, wheel_radius: float) -> ProfileRecord:
    """The kernels' profile record of the round wheel of ``radius`` [m] that a contact model
    acts on (``wheel_radius`` [m]: the true wheel radius R, which sets the angle rate).

    Parameters
    ----------
    radius : float, m
        Radius of the contact model's wheel (:meth:`ContactLaw.contact_wheel_radius`).
    wheel_radius : float, m
        True wheel radius R.
    """
    e = np.zeros(0)
    return ProfileRecord(radius=float(radius), kind=0, depth=0.0, half_angle=0.0,
                         true_radius=float(wheel_radius), angle_rate=1.0 / float(wheel_radius),
                         scale=1.0, extra_kind=np.zeros(0, dtype=np.int64), extra_depth=e,
                         extra_half_angle=e, extra_angle=e, extra_scale=e,
                         contour=np.zeros((0, 4)))


class ContactLaw:
    """A contact model: what it supports, how it is labelled, its kernel record.

    Subclasses set the class attributes and override the methods where their model differs.

    Attributes
    ----------
    model : ContactModel
        The model the class stands for (``Contact.model``).
    reduced_wheel : bool
        Whether the model acts on the reduced wheel R* = R/2 (else on the true wheel R).
    mappings : tuple of FlatMapping
        The flat mappings the model takes (the paper's only on the reduced wheel).
    needs_window : bool
        Whether a new flat must fit in the contact window (:meth:`window_needed`).
    has_springs : bool
        Whether the model has springs whose forces a run can store (``spring_forces``).
    steady_start : bool
        Whether a run may start from the periodic steady state (``Run.start = "steady"``).
    track_loads : bool
        Whether a run can store the loads on the track (:mod:`wheelrail.track.loads`).
    is_reference : bool
        Whether the model is the reference the fast models were compared with.
    fields : frozenset of str
        The fields of :class:`~wheelrail.model.parameters.Contact` the model uses (the
        others have no effect on it).
    result_variables : tuple of str
        Variables the model adds to a result (beyond force, displacements, contact length).
    description : str
        The model in words (plots, summaries).
    series : tuple of ContactSeries
        Its series in the contact-models figure.
    """

    model: ClassVar[ContactModel]
    reduced_wheel: ClassVar[bool] = False
    mappings: ClassVar[tuple] = (FlatMapping.TIME_PRESERVING,)
    needs_window: ClassVar[bool] = True
    has_springs: ClassVar[bool] = False
    steady_start: ClassVar[bool] = True
    track_loads: ClassVar[bool] = True
    is_reference: ClassVar[bool] = False
    fields: ClassVar[frozenset] = MATERIAL_FIELDS
    result_variables: ClassVar[tuple] = ()
    description: ClassVar[str] = ""
    series: ClassVar[tuple] = ()

    #: the attributes every subclass declares (tests/test_contact_registry.py checks them)
    DECLARED: ClassVar[tuple] = ("model", "reduced_wheel", "mappings", "needs_window",
                                 "has_springs", "steady_start", "track_loads", "is_reference",
                                 "fields", "result_variables", "description", "series")

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"

    @property
    def name(self) -> str:
        """The model's name (``Contact.model``'s value)."""
        return self.model.value

    def describe(self, mapping=None) -> str:
        """The model (and, where it takes several, the flat's mapping) in words.

        Parameters
        ----------
        mapping : FlatMapping or str, optional
            The flat's mapping of the run.
        """
        return self.description

    def summary_text(self, mapping=None) -> str:
        """The model and the flat's mapping of a run summary, for a person.

        Parameters
        ----------
        mapping : FlatMapping or str, optional
            The flat's mapping of the run.
        """
        return f"{self.name} contact (on the true wheel: every flat passes in its true time)"

    def contact_wheel_radius(self, contact: Contact, wheel_radius: float) -> float:
        """Radius [m] of the wheel the model's profile is built on: R* = R/2 on the reduced
        wheel, else R.

        Parameters
        ----------
        contact : Contact
        wheel_radius : float, m
            True wheel radius R.
        """
        return wheel_radius / 2 if self.reduced_wheel else wheel_radius

    def window_half_length(self, contact: Contact) -> float:
        """The largest abs(x') [m] at which the model reads the wheel profile (the last
        position of the contact window).

        Parameters
        ----------
        contact : Contact
        """
        return float(contact.positions[-1])

    def new_flat_half_length(self, flats, wheel_radius: float):
        """Half-length [m] of the longest new flat among ``flats`` on the model's wheel (the
        reduced wheel R/2 or the true wheel), which the contact window must hold; None when
        no flat is new or the model needs no window
        (:func:`wheelrail.contact.rules.window_needed`).

        Parameters
        ----------
        flats : iterable of Flat
        wheel_radius : float, m
            True wheel radius R.
        """
        if not self.needs_window:
            return None
        return max((flat_geometry(fl, wheel_radius, reduced=self.reduced_wheel).length / 2
                    for fl in flats if fl.kind is FlatKind.NEW), default=None)

    def kernel_record(self, contact: Contact, wheel_radius: float):
        """The kernel record of the model (:mod:`wheelrail.core.contact_models`).

        Parameters
        ----------
        contact : Contact
        wheel_radius : float, m
            True wheel radius R.
        """
        raise NotImplementedError

    def static_approach(self, contact: Contact, wheel_radius: float, force: float, *,
                        roughness=None, x: float = 0.0) -> float:
        """Approach [m] at which the model carries ``force`` on the round wheel (the
        kernels' static solution; NaN when no approach carries it).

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
        rec = self.kernel_record(contact, wheel_radius)
        prof = round_profile_record(self.contact_wheel_radius(contact, wheel_radius),
                                    wheel_radius)
        return float(static_contact_approach(rec, prof, roughness_record(roughness), float(x),
                                             float(force)))

    def cost_seconds(self, contact: Contact, n_steps: int) -> float:
        """Estimated seconds [s] the model's contact adds to a run of ``n_steps`` steps
        (:func:`wheelrail.plan.resources.estimate`; 0 where the kernels' step cost covers it).

        Parameters
        ----------
        contact : Contact
        n_steps : int
        """
        return 0.0

    def resource_hint(self, contact: Contact):
        """What of the model makes a run expensive and how to make it cheaper, as
        ``(what, fix)`` (:func:`wheelrail.plan.resources.check_resources`), or None.

        Parameters
        ----------
        contact : Contact
        """
        return None
