"""The contact models by name: one :class:`~wheelrail.contact.base.ContactLaw` per
:class:`~wheelrail.model.parameters.ContactModel`.

:func:`contact_law` is how the package asks a model what it supports (its mappings, window,
springs, result variables, labels, cost) instead of comparing its name.
"""

from __future__ import annotations

from ..errors import ParameterError
from ..model.parameters import Contact, ContactModel
from .base import ContactLaw
from .halfspace import HalfSpace
from .hertz import HertzProfileSpring, HertzSpring
from .winkler import WinklerBedding

__all__ = ["CONTACT_LAWS", "contact_law", "reference_law", "contact_series"]

#: the contact model of each ContactModel, in the enum's order
CONTACT_LAWS: dict = {law.model: law for law in (WinklerBedding(), HertzSpring(),
                                                 HertzProfileSpring(), HalfSpace())}


def contact_law(model) -> ContactLaw:
    """The contact model of ``model``.

    Parameters
    ----------
    model : Contact, ContactModel or str
        A contact, its model or the model's name (``Contact.model``'s value).

    Raises
    ------
    ParameterError
        For a name that is no contact model.
    """
    if isinstance(model, Contact):
        model = model.model
    try:
        return CONTACT_LAWS[ContactModel(model)]
    except ValueError:
        raise ParameterError(f"contact model {model!r}: not one of "
                             f"{[m.value for m in ContactModel]}", field="Contact.model") from None


def reference_law() -> ContactLaw:
    """The reference model the fast models were compared with (docs/validation.md)."""
    return next(law for law in CONTACT_LAWS.values() if law.is_reference)


def contact_series() -> tuple:
    """The series of the contact-models figure of every model, in the registry's order
    (:class:`~wheelrail.contact.base.ContactSeries`)."""
    return tuple(s for law in CONTACT_LAWS.values() for s in law.series)
