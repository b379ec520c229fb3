"""Every public function, numba kernel and method of a public class documents every argument,
with units; every module declares __all__.

Numpy-style sections are parsed: an entry is a line ``name : type[, unit][, optional]`` (or a
line of names without a type, ``a, b, c``, documented together) at the section's indentation.
"""

import importlib
import inspect
import pkgutil
import re

import pytest

import wheelrail

MODULES = ["wheelrail"] + sorted(m.name for m in pkgutil.walk_packages(wheelrail.__path__, "wheelrail."))


@pytest.mark.parametrize("name", MODULES)
def test_module_has_all(name):
    mod = importlib.import_module(name)
    assert hasattr(mod, "__all__"), f"{name} has no __all__"
    for item in mod.__all__:
        assert hasattr(mod, item), f"{name}.__all__ names missing {item}"


def _methods(cls):
    """The public methods defined in the body of ``cls``: plain, static and class methods."""
    for mname, m in vars(cls).items():
        if mname.startswith("_"):
            continue
        if isinstance(m, (staticmethod, classmethod)):
            m = m.__func__
        if inspect.isfunction(m):
            yield mname, m


def _public_callables():
    """Public functions, classes, numba kernels (their ``py_func``) and methods of public classes."""
    seen = set()
    for name in MODULES:
        mod = importlib.import_module(name)
        for item in getattr(mod, "__all__", []):
            obj = getattr(mod, item)
            found = []
            if hasattr(obj, "py_func"):
                # a numba kernel (dispatcher): its Python function carries the docstring
                found.append((f"{name}.{item}", obj.py_func))
            elif inspect.isfunction(obj):
                found.append((f"{name}.{item}", obj))
            elif inspect.isclass(obj):
                found.append((f"{name}.{item}", obj))
                # methods with the same rules; dataclass fields are checked in test_parameters
                found.extend((f"{name}.{item}.{mname}", m) for mname, m in _methods(obj))
            for qualname, o in found:
                if id(o) not in seen:
                    seen.add(id(o))
                    yield qualname, o


PUBLIC = list(_public_callables())


def sections(doc):
    """The numpy sections of a docstring: {title: [lines]}."""
    lines = doc.splitlines()
    out, cur = {}, None
    for i, line in enumerate(lines):
        if (line.strip() and not line.startswith(" ") and i + 1 < len(lines)
                and re.fullmatch(r"-{3,}", lines[i + 1].strip())):
            cur = line.strip()
            out[cur] = []
        elif cur is not None and not re.fullmatch(r"-{3,}", line.strip()):
            out[cur].append(line)
    return out


def entries(lines):
    """{name: type-and-unit text} of the entries of a section."""
    out = {}
    for line in lines:
        if not line.strip() or line.startswith(" "):
            continue
        names, _, typ = line.partition(" : ")
        for n in names.split(","):
            n = n.strip().lstrip("*")
            if re.fullmatch(r"[A-Za-z_]\w*", n):
                out[n] = typ.strip()
    return out


def _arguments(obj):
    return [p.name for p in inspect.signature(obj).parameters.values()
            if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


@pytest.mark.parametrize("qualname, obj", PUBLIC, ids=[q for q, _ in PUBLIC])
def test_arguments_are_documented(qualname, obj):
    doc = inspect.getdoc(obj) or ""
    assert doc, f"{qualname} has no docstring"
    if inspect.isclass(obj):
        return          # dataclass fields are checked in test_parameters
    params = entries(sections(doc).get("Parameters", []))
    for name in _arguments(obj):
        if params:
            # a Parameters section must have an entry for every argument
            assert name in params, f"{qualname}: argument {name!r} has no entry in Parameters"
        else:
            # functions documented in prose (short helpers): mentioned
            assert name in doc, f"{qualname}: argument {name!r} not documented"


# one SI unit factor, an optional exponent ("m2", "s^-1"); units are factors joined by " ",
# "/" or "*", e.g. "N s/m", "m/(N s)", "kg m2"; "-" is dimensionless; "units ..." is generic
_FACTOR = r"\(?(?:kg|m|s|N|Pa|Hz|rad|J|W|dB|bytes)(?:\^?-?\d+)?\)?"
UNIT = re.compile(rf"^(?:-|1/{_FACTOR}|{_FACTOR}(?:\s*[ /*]\s*{_FACTOR})*|units\b.*)$")

# float arguments whose unit is the caller's: the bounds and default of a declared field take
# the unit given in the same call (validation.param's ``unit``)
GENERIC_UNIT = {("wheelrail.model.validation.param", n) for n in ("default", "lo", "hi")}


def test_unit_grammar():
    for good in ("m", "N s/m", "N m2", "kg/m", "m/(N s)", "1/s", "-", "Hz", "units of x", "rad"):
        assert UNIT.match(good), good
    for bad in ("meters", "", "optional", "float", "m per s"):
        assert not UNIT.match(bad), bad


@pytest.mark.parametrize("qualname, obj", PUBLIC, ids=[q for q, _ in PUBLIC])
def test_float_arguments_carry_a_unit(qualname, obj):
    """Every ``name : float, UNIT`` entry of a Parameters or Attributes section has a unit."""
    secs = sections(inspect.getdoc(obj) or "")
    for title in ("Parameters", "Attributes"):
        for name, typ in entries(secs.get(title, [])).items():
            if not re.match(r"float\b", typ) or (qualname, name) in GENERIC_UNIT:
                continue
            fields = [f.strip() for f in typ.split(",")[1:] if f.strip() != "optional"]
            assert fields and UNIT.match(fields[0]), (
                f"{qualname}: {title} entry {name!r} of type {typ!r} has no unit")
