"""The modules of wheelrail talk through public names only.

A module may use its own private names (``_name``) but never another module's: neither
``from .store import _Sidecar`` nor ``store._Sidecar`` after ``from . import store``.  The
check walks the syntax tree of every module under ``src/wheelrail`` (imports inside functions
count too).  An exception would be listed in :data:`KNOWN`, with its reason (each must still
exist, so that the list only shrinks); there is none.
"""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parent.parent / "src"
PACKAGE = SRC / "wheelrail"

#: private names used across modules, (module, "from-module.name"), allowed for a reason
KNOWN: set = set()


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _module_name(path: Path, src: Path) -> str:
    parts = list(path.relative_to(src).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def private_uses(name: str, source: str, is_package: bool, modules) -> set:
    """The private names of other wheelrail modules that module ``name`` uses:
    ``{"wheelrail.x.y._name", ...}``, from ``from ... import _name`` and from
    ``alias._name`` where ``alias`` is a wheelrail module it imported."""
    tree = ast.parse(source)
    package = name if is_package else name.rpartition(".")[0]
    aliases = {}                      # local name -> wheelrail module
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "wheelrail" or mod == name:
                continue
            for alias in node.names:
                sub = f"{mod}.{alias.name}"
                if sub in modules:            # a submodule: its attributes are checked below
                    aliases[alias.asname or alias.name] = sub
                elif _private(alias.name):
                    found.add(sub)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "wheelrail":
                    if alias.asname:
                        aliases[alias.asname] = alias.name
                    else:
                        aliases["wheelrail"] = "wheelrail"
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Attribute) and _private(node.attr)):
            continue
        chain, value = [node.attr], node.value
        while isinstance(value, ast.Attribute):
            chain.append(value.attr)
            value = value.value
        if isinstance(value, ast.Name) and value.id in aliases:
            owner = ".".join([aliases[value.id], *reversed(chain[1:])])
            if owner != name:
                found.add(f"{owner}.{node.attr}")
    return found


def _all_uses(src: Path = SRC) -> set:
    paths = sorted((src / "wheelrail").rglob("*.py"))
    modules = {_module_name(p, src) for p in paths}
    uses = set()
    for p in paths:
        name = _module_name(p, src)
        for used in private_uses(name, p.read_text(), p.name == "__init__.py", modules):
            uses.add((name, used))
    return uses


def test_no_module_uses_a_private_name_of_another():
    uses = _all_uses()
    bad = sorted(f"{m} uses {u}" for m, u in uses - KNOWN)
    assert not bad, "private names used across modules:\n" + "\n".join(bad)


def test_the_studies_have_no_exception():
    assert not [k for k in KNOWN if k[0].startswith("wheelrail.studies")]


def test_every_known_exception_still_exists():
    """A listed use that is gone leaves the list (so it cannot hide a new one)."""
    assert KNOWN <= _all_uses(), sorted(KNOWN - _all_uses())


def test_the_check_sees_both_forms():
    modules = {"wheelrail.studies.sweep", "wheelrail.studies.store", "wheelrail.studies"}
    code = ("from .store import _Sidecar, Store\n"
            "from . import store\n"
            "import wheelrail.studies.store as st\n"
            "def f():\n"
            "    from wheelrail.studies.store import _load\n"
            "    return store._Recorder, st._lock, store.Store, _own\n"
            "def _own():\n"
            "    pass\n")
    got = private_uses("wheelrail.studies.sweep", code, False, modules)
    assert got == {"wheelrail.studies.store._Sidecar", "wheelrail.studies.store._load",
                   "wheelrail.studies.store._Recorder", "wheelrail.studies.store._lock"}


def test_the_check_fails_on_a_tree_with_a_private_import(tmp_path):
    pkg = tmp_path / "wheelrail" / "studies"
    pkg.mkdir(parents=True)
    (tmp_path / "wheelrail" / "__init__.py").write_text("")
    (pkg / "__init__.py").write_text("from .sweep import sweep\n")
    (pkg / "store.py").write_text("def _scan():\n    pass\n")
    (pkg / "sweep.py").write_text("from .store import _scan\n\ndef sweep():\n    _scan()\n")
    assert _all_uses(tmp_path) == {("wheelrail.studies.sweep", "wheelrail.studies.store._scan")}
