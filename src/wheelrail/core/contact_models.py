"""The contact models the time-stepping kernels know.

Importing this module registers every model with the interface of
:mod:`wheelrail.core.contact` (each model module registers itself): the Winkler bedding
(:mod:`wheelrail.core.winkler`), the Hertz spring (:mod:`wheelrail.core.hertz`) and the
elastic half-space (:mod:`wheelrail.core.halfspace`).  A new model is one more module and
one more line here.
"""

from . import winkler, halfspace, hertz  # noqa: F401  (registers the models, in this order)
from .contact import (contact_approach, contact_force, contact_geometry, contact_record,
                      contact_solve, contact_workspace, registered_models,
                      static_contact_approach)

__all__ = ["contact_workspace", "contact_geometry", "contact_force", "contact_solve",
           "contact_approach", "contact_record", "static_contact_approach", "registered_models"]
