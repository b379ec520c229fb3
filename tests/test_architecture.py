"""The package's layering: data flows one way, parameters -> assembly -> kernel -> results.

Every module of wheelrail belongs to one layer of :data:`LAYERS` (lowest first).  A module may
import from its own layer and the layers below, never from a layer above, and the import
graph has no cycle.  Imports inside functions count as much as those at the top of a module
(a lazy import is for a heavy optional library, never to dodge a cycle); the one documented
exception is the result accessor's ``.plot``, which delegates to the plotting layer.
"""

import ast
import pickle
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src"
PACKAGE = SRC / "wheelrail"

#: (layer, module prefixes), lowest first
LAYERS = [
    ("foundation", ["wheelrail.errors", "wheelrail.kernel_cache", "wheelrail.memo",
                    "wheelrail._version"]),
    ("kernels", ["wheelrail.core"]),
    ("model", ["wheelrail.model"]),
    ("subsystems", ["wheelrail.wheel", "wheelrail.track", "wheelrail.contact"]),
    ("run plan", ["wheelrail.plan"]),
    ("assembly", ["wheelrail.assembly"]),
    ("results", ["wheelrail.results"]),
    ("solvers", ["wheelrail.solvers"]),
    ("studies", ["wheelrail.studies"]),
    ("figures", ["wheelrail.figures"]),
    ("package", ["wheelrail"]),          # the public API, which the command line uses
    ("cli", ["wheelrail.cli", "wheelrail.__main__"]),
]

#: upward imports that are part of the design, with the reason
ALLOWED_UPWARD: dict = {}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict:
    return {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _is_module(name: str, modules) -> bool:
    return name in modules


def _imports(name: str, path: Path, modules) -> set:
    """wheelrail modules that module ``name`` imports, anywhere in its body."""
    tree = ast.parse(path.read_text(), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "wheelrail":
                    found.add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "wheelrail":
                continue
            for alias in node.names:
                sub = f"{mod}.{alias.name}"
                found.add(sub if _is_module(sub, modules) else mod)
    found.discard(name)
    return {m for m in found if m in modules}


def _layer(name: str) -> int:
    best, level = -1, None
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (name == p or name.startswith(p + ".")) and len(p) > best:
                best, level = len(p), i
    if level is None:
        raise AssertionError(f"module {name} belongs to no layer: add it to LAYERS")
    return level


@pytest.fixture(scope="module")
def graph():
    modules = _modules()
    return {name: _imports(name, path, modules) for name, path in modules.items()}


def test_every_module_has_a_layer(graph):
    for name in graph:
        _layer(name)


def test_no_module_imports_from_a_layer_above(graph):
    bad = []
    for name, deps in graph.items():
        for dep in deps:
            if _layer(dep) > _layer(name) and (name, dep) not in ALLOWED_UPWARD:
                bad.append(f"{name} ({LAYERS[_layer(name)][0]}) imports {dep} "
                           f"({LAYERS[_layer(dep)][0]})")
    assert not bad, "imports from a layer above:\n" + "\n".join(sorted(bad))


def _cycles(graph) -> list:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, on_stack, stack, out = {}, {}, set(), [], []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle(graph):
    # a package's __init__ re-exporting its submodules is not a cycle of the design
    edges = {n: {d for d in deps if not n.startswith(d + ".")} for n, deps in graph.items()}
    assert _cycles(edges) == []


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_the_layer_check_sees_an_upward_import(tmp_path):
    modules = {"wheelrail.model.flats": tmp_path / "flats.py",
               "wheelrail.solvers.fast": tmp_path / "s.py"}
    (tmp_path / "flats.py").write_text("def f():\n    from ..solvers.fast import simulate\n")
    deps = _imports("wheelrail.model.flats", tmp_path / "flats.py", modules)
    assert deps == {"wheelrail.solvers.fast"}
    assert _layer("wheelrail.solvers.fast") > _layer("wheelrail.model.flats")


def test_kernels_import_only_numpy_numba_and_each_other():
    """numba kernels take plain arrays: no dataclass, xarray or matplotlib imports there."""
    allowed = {"__future__", "math", "time", "numpy", "numba", "collections"}
    for path in sorted((PACKAGE / "core").glob("*.py")):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                roots = {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                roots = set() if node.level else {(node.module or "").split(".")[0]}
            else:
                continue
            assert roots <= allowed, f"{path.name} imports {roots - allowed}"


def test_every_module_declares_all():
    for name, path in _modules().items():
        if name.endswith("__main__"):
            continue
        tree = ast.parse(path.read_text())
        names = {t.id for node in tree.body if isinstance(node, (ast.Assign, ast.AnnAssign))
                 for t in (node.targets if isinstance(node, ast.Assign) else [node.target])
                 if isinstance(t, ast.Name)}
        assert "__all__" in names, f"{name} has no __all__"


def test_the_command_line_starts_without_heavy_imports():
    """``wheelrail --version`` and ``--help`` load neither numba, xarray, scipy, matplotlib
    nor Dask (the package's API is imported on first use); their start-up time is measured
    by ``benchmarks/bench_startup.py`` (a wall-clock limit does not belong in a unit test on
    a shared machine)."""
    import subprocess
    import sys

    code = ("import sys, wheelrail.cli\n"
            "wheelrail.cli.build_parser()\n"
            "heavy = [m for m in ('numba', 'xarray', 'scipy', 'matplotlib', 'dask', 'distributed')"
            " if m in sys.modules]\n"
            "print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]"
    version = subprocess.run([sys.executable, "-m", "wheelrail", "--version"],
                             capture_output=True, text=True, check=True).stdout
    assert version.startswith("wheelrail ")


def test_the_lazy_public_api_resolves_every_name():
    """Every public name resolves to the object of the module the table names."""
    import importlib

    import wheelrail

    for name in wheelrail.__all__:
        module = wheelrail._LAZY.get(name)
        if module is not None:
            assert getattr(wheelrail, name) is getattr(
                importlib.import_module(f"wheelrail.{module}"), name)
    assert set(wheelrail._LAZY) <= set(wheelrail.__all__)


def test_no_public_name_is_shadowed_by_a_submodule():
    """Importing a submodule sets it as an attribute of its package: a submodule named like
    a lazily imported public name (``wheelrail/verify.py`` and ``wheelrail.verify()``)
    would replace the function by the module once anything imported the module."""
    import wheelrail

    modules = {p.stem for p in PACKAGE.glob("*.py")} | {p.name for p in PACKAGE.iterdir() if p.is_dir()}
    assert not (set(wheelrail._LAZY) & modules)


def test_cached_kernels_are_removed_when_a_kernel_source_changes(tmp_path):
    """numba checks only a kernel's own file; kernel_cache.refresh removes the cached
    compilations when any kernel module changed (a contact model the stepping inlines)."""
    from wheelrail import kernel_cache

    core = tmp_path / "core"
    cache = core / "__pycache__"
    core.mkdir()
    (core / "stepping.py").write_text("x = 1\n")
    (core / "hertz.py").write_text("y = 1\n")
    assert kernel_cache.refresh(core) is False          # nothing cached yet: stamp written
    for name, data in (("stepping.run_fast-1.py311.nbi", pickle.dumps(1) + pickle.dumps("i")),
                       ("stepping.run_fast-1.py311.1.nbc", pickle.dumps("compiled"))):
        (cache / name).write_bytes(data)          # whole pickles (a damaged file is removed)
    (cache / "stepping.cpython-311.pyc").write_text("bytecode")
    assert kernel_cache.refresh(core) is False           # same sources: kept
    assert len(list(cache.glob("*.nb*"))) == 2
    (core / "hertz.py").write_text("y = 2\n")             # a model edited, stepping not
    assert kernel_cache.refresh(core) is True
    assert not list(cache.glob("*.nb*"))
    assert (cache / "stepping.cpython-311.pyc").exists()  # Python's own cache stays
    assert kernel_cache.refresh(core) is False
