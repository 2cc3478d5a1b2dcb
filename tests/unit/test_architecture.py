"""The package's shape, checked from its source with ``ast`` (issue 9; DESIGN.md "layout").

* no import circle, counting imports inside functions (a lazy import must not hide a circle)
  but not ``if TYPE_CHECKING:`` blocks (they never run);
* no arrow from one model package into another model's *method* module (a method module is
  one that a :class:`~claspopt.spec.ModelSpec` names in ``methods``), and no method module
  importing another method module;
* nothing outside ``claspopt.reporting`` and ``claspopt.cli`` imports them (no upward import);
* no function longer than :data:`MAX_FUNCTION` lines (docstring excluded) and no module longer
  than :data:`MAX_MODULE` lines.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from claspopt.models import MODELS

ROOT = Path(__file__).resolve().parents[2] / "claspopt"
MAX_FUNCTION = 80
MAX_MODULE = 400
#: the model packages (each one room: it may import numerics/, the leaf modules and another
#: model's physics modules, never another model's method modules)
MODEL_PACKAGES = ("claspopt.clasp", "claspopt.capstan", "claspopt.rod", "claspopt.elastic",
                  "claspopt.elastic_capstan", "claspopt.sliding_clasp")


def _modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = ("claspopt", *path.relative_to(ROOT).with_suffix("").parts)
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


MODULES = _modules()


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _imports(name: str, path: Path) -> set[str]:
    """The claspopt modules that ``name`` imports (resolved, submodules where they exist)."""
    tree = ast.parse(path.read_text())
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for a in node.names:
                sub = f"{target}.{a.name}"
                found.add(sub if sub in MODULES else target)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return {m for m in found if m in MODULES and m != name}


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}
METHOD_MODULES = {target.split(":")[0]: spec.name for spec in MODELS.values()
                  for target in spec.methods.values()}


def _package_of(module: str) -> str | None:
    return next((p for p in MODEL_PACKAGES if module == p or module.startswith(p + ".")), None)


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return out


def test_the_analysis_sees_the_imports_it_must():
    """The checks below are only as good as the graph: spot-check known edges."""
    assert "claspopt.models" in GRAPH["claspopt.scene"]
    assert "claspopt.spec" in GRAPH["claspopt.clasp.spec"]
    assert "claspopt.numerics.ipopt" in GRAPH["claspopt.capstan.ocp"]
    assert METHOD_MODULES["claspopt.capstan.ocp"] == "capstan"
    assert _cycles({"a": {"b"}, "b": {"a"}, "c": set()}) == [["a", "b"]]


def test_no_import_circle():
    assert _cycles(GRAPH) == []


def test_no_model_imports_another_models_method_module():
    bad = []
    for src, targets in GRAPH.items():
        pkg = _package_of(src)
        for t in targets:
            if t in METHOD_MODULES and pkg is not None and _package_of(t) != pkg:
                bad.append(f"{src} -> {t}")
            if t in METHOD_MODULES and src in METHOD_MODULES:
                bad.append(f"method {src} -> method {t}")
    assert bad == []


def test_nothing_imports_upward_into_reporting_or_cli():
    upper = ("claspopt.reporting", "claspopt.cli")
    bad = [f"{src} -> {t}" for src, targets in GRAPH.items() for t in targets
           if t.startswith(upper) and not src.startswith(upper) and src != "claspopt.__main__"]
    assert bad == []


def _function_lengths(path: Path) -> list[tuple[str, int]]:
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
                    and isinstance(body[0].value.value, str)):
                body = body[1:] or body
            out.append((node.name, body[-1].end_lineno - body[0].lineno + 1))
    return out


@pytest.mark.parametrize("name", sorted(MODULES))
def test_module_and_function_sizes(name):
    path = MODULES[name]
    n_lines = len(path.read_text().splitlines())
    assert n_lines <= MAX_MODULE, f"{path.relative_to(ROOT)}: {n_lines} lines"
    long = [(f, n) for f, n in _function_lengths(path) if n > MAX_FUNCTION]
    assert long == [], f"{path.relative_to(ROOT)}: functions over {MAX_FUNCTION} lines"
