"""The contact between wheel and rail: one class per contact model (:mod:`.winkler`,
:mod:`.hertz`, :mod:`.halfspace`, on the interface of :mod:`.base`, found by
:func:`.registry.contact_law`) and the rules of the contact window (:mod:`.rules`)."""

__all__: list[str] = []
