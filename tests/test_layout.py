"""The house rules of docs/architecture.md, checked on the code itself."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PKG = SRC / "enginemount"


def module_name(path: Path) -> str:
    rel = path.relative_to(SRC).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {module_name(p): p for p in PKG.rglob("*.py")}


def imports_of(path: Path) -> set[str]:
    """Every enginemount module a file imports, at module level or inside functions."""
    tree = ast.parse(path.read_text())
    me = module_name(path)
    pkg = me if path.name == "__init__.py" else me.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            names = [mod] + [f"{mod}.{a.name}" for a in node.names]
        else:
            continue
        for n in names:
            while n and n not in MODULES:
                n = n.rpartition(".")[0]
            if n and n != me and n.startswith("enginemount"):
                out.add(n)
    # a package's __init__ is imported with any of its modules: not a dependency edge
    return {n for n in out if not me.startswith(n + ".")}


GRAPH = {m: imports_of(p) for m, p in MODULES.items()}


def test_no_import_cycle():
    state, stack = {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for n in sorted(GRAPH[m]):
            if state.get(n) == "open":
                cycle = stack[stack.index(n):] + [n]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = "done"

    for m in sorted(GRAPH):
        if m not in state:
            visit(m)


#: Stage -> the stages it may import (besides itself, the floor modules errors and
#: quantities, and the package root).
#: ``report`` imports no other stage (results are duck-typed), so a result's ``plot()``
#: may hand off to it.
ALLOWED = {
    "native": set(),
    "plant": set(),
    "periodic": {"native"},
    "models": {"plant", "periodic"},
    "monodromy": {"periodic", "native", "report"},
    "response": {"periodic", "monodromy", "plant", "models", "report"},
    "execution": {"monodromy", "periodic", "plant"},
    "stability": {"execution", "models", "monodromy", "periodic", "report"},
    "design": {"response", "monodromy", "periodic", "plant", "models", "execution", "stability",
               "problem"},
    "uncertainty": {"execution", "design", "response", "monodromy", "periodic", "plant",
                    "models", "stability"},
    "problem": {"plant", "models", "monodromy"},
    "report": set(),
    "preparation": {"problem", "plant", "models", "periodic", "response"},
    "analyses": {"problem", "plant", "models", "periodic", "monodromy", "native", "response",
                 "design", "report", "execution", "stability", "preparation",
                 "uncertainty"},
}


def stage(m: str) -> str:
    parts = m.split(".")
    return parts[1] if len(parts) > 1 else ""


@pytest.mark.parametrize("m", sorted(m for m in MODULES if stage(m) in ALLOWED))
def test_no_module_imports_a_stage_above_it(m):
    own = stage(m)
    bad = [n for n in GRAPH[m]
           if stage(n) not in ALLOWED[own] | {own, "errors", "quantities", ""}]
    assert not bad, f"{m} imports {bad}"


def test_problem_imports_only_registries_of_the_numerics():
    for m in MODULES:
        if stage(m) == "problem":
            for n in GRAPH[m]:
                if stage(n) in ("models", "monodromy"):
                    assert n in ("enginemount.models", "enginemount.monodromy.integrators"), \
                        f"{m} imports {n}"


def test_design_imports_only_the_units_of_problem():
    """design/ reads a spec by its attributes; its checks' messages name the file's units
    (problem/units.py, which imports nothing of ours but errors)."""
    for m in MODULES:
        if stage(m) == "design":
            for n in GRAPH[m]:
                if stage(n) == "problem":
                    assert n == "enginemount.problem.units", f"{m} imports {n}"


def test_modules_are_small():
    big = {m: len(p.read_text().splitlines()) for m, p in MODULES.items()}
    assert max(big.values()) <= 400, sorted(big.items(), key=lambda kv: -kv[1])[:3]


CONTEXT = {"self", "cls", "ctx", "context", "run"}


def _functions(tree, prefix):
    """``(qualified name, node)`` of every function in ``tree``."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield f"{prefix}.{node.name}", node
            yield from _functions(node, f"{prefix}.{node.name}")
        elif isinstance(node, ast.ClassDef):
            yield from _functions(node, f"{prefix}.{node.name}")


def test_functions_are_short_and_narrow():
    """docs/architecture.md: no function longer than 80 lines, none with more than 8
    parameters besides a context object (and ``self``)."""
    long, wide = [], []
    for m, p in MODULES.items():
        for name, f in _functions(ast.parse(p.read_text()), m):
            a = f.args
            params = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
            if f.end_lineno - f.lineno + 1 > 80:
                long.append(name)
            if len([x for x in params if x not in CONTEXT]) > 8:
                wide.append(name)
    assert not long and not wide, (long, wide)


def test_the_schema_imports_no_numerics():
    code = ("import sys; import enginemount.problem.schema, enginemount.problem.analysis; "
            "heavy = [m for m in ('casadi', 'scipy', 'matplotlib', 'pint') if m in sys.modules];"
            "print(heavy)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       env={"PYTHONPATH": str(SRC), "PATH": ""})
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


def test_at_least_five_stage_folders():
    folders = [p for p in PKG.iterdir() if p.is_dir() and (p / "__init__.py").exists()]
    assert len(folders) >= 5


def test_no_module_imports_a_private_name_of_another():
    """docs/architecture.md: public names only across modules."""
    bad = []
    for m, p in MODULES.items():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("enginemount"):
                bad += [f"{m} <- {node.module}.{a.name}" for a in node.names
                        if a.name.startswith("_") and not a.name.startswith("__")]
    assert not bad, bad
