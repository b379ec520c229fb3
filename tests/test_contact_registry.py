"""One class per contact model (wheelrail.contact.registry), and no branch on a model's name
elsewhere: outside the kernels, a model's name appears only in its enum
(wheelrail/model/contact.py) and in its own class's module."""

import re
from pathlib import Path

import numpy as np
import pytest

from wheelrail.contact.base import ContactLaw
from wheelrail.contact.registry import CONTACT_LAWS, contact_law, contact_series, reference_law
from wheelrail.contact.rules import kernel_record, static_approach, window_needed
from wheelrail.errors import ParameterError
from wheelrail.model.flats import Flat, FlatKind, FlatMapping
from wheelrail.model.parameters import Contact, ContactModel

PACKAGE = Path(__file__).resolve().parent.parent / "src" / "wheelrail"
ENUM_MODULE = PACKAGE / "model" / "contact.py"


def _files_naming(member) -> set:
    """Source files outside core/ that name ``member``: its value as a string literal or the
    enum attribute ContactModel.<NAME>."""
    pattern = re.compile(rf"""["']{re.escape(member.value)}["']|ContactModel\.{member.name}\b""")
    return {p for p in PACKAGE.rglob("*.py")
            if "core" not in p.relative_to(PACKAGE).parts[:1] and pattern.search(p.read_text())}


@pytest.mark.parametrize("member", list(ContactModel), ids=lambda m: m.value)
def test_a_model_is_named_in_its_enum_and_its_own_module_only(member):
    files = _files_naming(member)
    own = Path(__import__(type(CONTACT_LAWS[member]).__module__, fromlist=["_"]).__file__)
    assert files <= {ENUM_MODULE, own}, sorted(str(p.relative_to(PACKAGE)) for p in files)
    assert len(files) <= 2


def test_the_name_search_finds_a_branch():
    """The search above would see a branch on a name (it can fail)."""
    member = ContactModel.HALFSPACE
    pattern = re.compile(rf"""["']{re.escape(member.value)}["']|ContactModel\.{member.name}\b""")
    assert pattern.search('if model.value == "halfspace":')
    assert pattern.search("if model is ContactModel.HALFSPACE:")
    assert not pattern.search("if law.is_reference:")


def test_cli_choices_are_the_enum():
    from wheelrail.cli import build_parser

    run = build_parser()._subparsers._group_actions[0].choices["run"]
    contact = next(a for a in run._actions if "--contact" in a.option_strings)
    assert list(contact.choices) == [c.value for c in ContactModel]


@pytest.mark.parametrize("member", list(ContactModel), ids=lambda m: m.value)
def test_every_model_has_a_class_declaring_every_attribute(member):
    law = contact_law(member)
    assert isinstance(law, ContactLaw) and law.model is member
    for name in ContactLaw.DECLARED:
        owner = next(k for k in type(law).__mro__ if name in vars(k))
        assert owner is not ContactLaw, f"{type(law).__name__} does not declare {name}"
    assert FlatMapping.TIME_PRESERVING in law.mappings
    assert (FlatMapping.PAPER in law.mappings) == law.reduced_wheel
    assert law.fields <= set(Contact.__dataclass_fields__) - {"model"}
    assert law.series and all(s.key and s.label for s in law.series)
    assert law.describe() and law.summary_text()


def test_registry_lookup():
    assert list(CONTACT_LAWS) == list(ContactModel)
    assert contact_law("hertz-profile") is CONTACT_LAWS[ContactModel.HERTZ_PROFILE]
    assert contact_law(Contact(model="halfspace")) is reference_law()
    with pytest.raises(ParameterError):
        contact_law("bogus")
    keys = [s.key for s in contact_series()]
    assert len(keys) == len(set(keys))


def test_declarations_match_the_models():
    """What the classes declare is what the models do."""
    R, P = 0.45, 100e3
    flats = [Flat(kind=FlatKind.NEW, depth=1e-3)]
    for member, law in CONTACT_LAWS.items():
        ct = Contact(model=member)
        assert law.reduced_wheel == ct.reduced_wheel
        required, _ = window_needed(flats, R, ct)
        assert (required > 0) == law.needs_window
        rec = kernel_record(ct, R)
        assert (type(rec).__name__ == "ContactRecord") == law.has_springs
        d = static_approach(ct, R, P)
        assert np.isfinite(d) and d > 0
        # the generic static solve (the kernels' own) agrees with a model's own
        generic = ContactLaw.static_approach(law, ct, R, P)
        assert generic == pytest.approx(d, rel=1e-9)
    assert reference_law().result_variables == ("contact_area", "peak_pressure")


def test_the_plan_asks_the_model_for_its_steady_start_and_track_loads(monkeypatch):
    """A contact model that declares no steady start runs from static equilibrium (with the
    reason in the plan), one that declares no track loads refuses them before any work; the
    four models of today declare both."""

    from wheelrail import Model
    from wheelrail.plan.runplan import plan_run
    from wheelrail.plan.track_loads import track_load_spec
    from wheelrail.model.run import Start

    model = Model().replace(kind="rounded")
    assert all(law.steady_start and law.track_loads for law in CONTACT_LAWS.values())
    assert plan_run(model).start is Start.STEADY
    track_load_spec(True, model)

    law = CONTACT_LAWS[ContactModel.WINKLER]
    limited = type("LimitedWinkler", (type(law),), {"steady_start": False, "track_loads": False})
    monkeypatch.setitem(CONTACT_LAWS, ContactModel.WINKLER, limited())
    plan = plan_run(model)
    assert plan.start is Start.STATIC
    assert "winkler contact model has no periodic steady state" in plan.note
    with pytest.raises(ParameterError, match="track loads: the winkler contact model gives none"):
        track_load_spec(True, model)
