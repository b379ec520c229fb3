"""The package's layout: folders that are the pipeline, small modules, short functions.

The root of the package holds only its face and what every layer needs (at most
:data:`MAX_ROOT_MODULES` modules); every other module lives in the folder of its stage
(``tests/test_architecture.py`` orders the folders).  No module is longer than
:data:`MAX_MODULE_LINES` lines and no function, kernels included, than
:data:`MAX_FUNCTION_LINES`: a longer one is split where its steps are.
"""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "src" / "wheelrail"

MAX_ROOT_MODULES = 8
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 150

#: the folders of the pipeline, in the order the data flows
STAGES = ("model", "wheel", "track", "contact", "plan", "assembly", "core", "solvers",
          "results", "studies", "figures", "cli")


def _modules():
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _functions(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node.name, node.end_lineno - node.lineno + 1


def test_few_modules_at_the_package_root():
    root = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(root) <= MAX_ROOT_MODULES, root


def test_every_stage_is_a_folder():
    folders = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert set(STAGES) <= folders, set(STAGES) - folders


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_module_is_short(path):
    n = len(path.read_text().splitlines())
    assert n <= MAX_MODULE_LINES, f"{path.relative_to(PACKAGE)} has {n} lines"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_functions_are_short(path):
    long = [f"{name} ({n} lines)" for name, n in _functions(path) if n > MAX_FUNCTION_LINES]
    assert not long, f"{path.relative_to(PACKAGE)}: " + ", ".join(long)


def test_the_size_checks_see_a_long_function(tmp_path):
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_FUNCTION_LINES + 1))
    (tmp_path / "m.py").write_text(f"def f():\n{body}\n")
    assert dict(_functions(tmp_path / "m.py"))["f"] == MAX_FUNCTION_LINES + 2
