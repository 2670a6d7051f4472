"""The architecture of DESIGN.md, read off the import statements of the package (AST, not grep).

Every ``import`` and ``from … import`` anywhere in a module counts, including the ones inside functions:
a lazy import is still a dependency.  Importing ``a.b.c`` from outside ``a`` also runs ``a/__init__`` and
``a/b/__init__``, so those packages are dependencies too (the hidden loop through ``mu/__init__`` of the
last structure was one).
"""

import ast
from pathlib import Path

import pytest

import lmirobust

PACKAGE = Path(lmirobust.__file__).resolve().parent
#: The modules that may import the case studies (the console script and the demo run them).
MAY_IMPORT_CASESTUDIES = ("lmirobust.cli", "lmirobust.demo")
#: Base types: below everything (the two routes and every front door import them).
BASE = ("lmirobust.systems", "lmirobust.results", "lmirobust.exceptions", "lmirobust.blocks")
#: Internals the routes may use besides the base types.
INTERNALS = ("lmirobust._validation", "lmirobust._assumptions", "lmirobust._frequency", "lmirobust._progress",
             "lmirobust._parallel", "lmirobust._balance", "lmirobust._coordinates", "lmirobust._realization",
             "lmirobust.gramians",
             "lmirobust.sampled_data", "lmirobust.delays")


def _modules() -> dict:
    found = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        found[".".join(parts[:-1] if is_package else parts)] = (path, is_package)
    return found


MODULES = _modules()


def _targets(module: str, is_package: bool, node) -> list:
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    base = node.module or ""
    if node.level:
        parts = module.split(".") if is_package else module.split(".")[:-1]
        parts = parts[: len(parts) - (node.level - 1)]
        base = ".".join(parts + ([node.module] if node.module else []))
    return [f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base for alias in node.names]


def _imports(module: str) -> set:
    """The lmirobust modules and packages that importing ``module`` runs (directly)."""
    path, is_package = MODULES[module]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        for target in _targets(module, is_package, node):
            parts = target.split(".")
            for k in range(2, len(parts) + 1):
                prefix = ".".join(parts[:k])
                inside = (module + ".").startswith(prefix + ".")        # a parent package is already running
                if prefix in MODULES and prefix != module and not (inside and prefix != target):
                    out.add(prefix)
    return out


GRAPH = {module: _imports(module) for module in MODULES}


def _cycles(graph: dict) -> list:
    """Strongly connected components of more than one module (Tarjan, iterative)."""
    index, low, stack, on_stack, found, counter = {}, {}, [], set(), [], [0]
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        top = stack.pop()
                        on_stack.discard(top)
                        component.append(top)
                        if top == node:
                            break
                    if len(component) > 1:
                        found.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = counter[0]
                counter[0] += 1
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(graph.get(child, ())))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return found


def _in(module: str, *packages: str) -> bool:
    return any(module == p or module.startswith(p + ".") for p in packages)


def test_the_scan_sees_the_imports_it_must():
    assert "lmirobust.riccati.norms" in GRAPH["lmirobust.analysis"]
    assert "lmirobust.casestudies.ifac1993" in GRAPH["lmirobust.cli"]            # a lazy import inside a function
    assert "lmirobust.mu" in GRAPH["lmirobust.uncertain.robust"]                 # mu/__init__ runs for mu.mixed
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_the_package_has_no_import_cycle():
    assert _cycles(GRAPH) == []


def test_the_library_never_imports_a_case_study():
    offenders = {module: sorted(t for t in targets if _in(t, "lmirobust.casestudies"))
                 for module, targets in GRAPH.items()
                 if not _in(module, "lmirobust.casestudies", *MAY_IMPORT_CASESTUDIES)}
    assert {m: t for m, t in offenders.items() if t} == {}


@pytest.mark.parametrize("route, other", [("lmirobust.lmi", "lmirobust.riccati"),
                                          ("lmirobust.riccati", "lmirobust.lmi")])
def test_each_route_imports_only_itself_the_base_types_and_internals(route, other):
    allowed = (route, *BASE, *INTERNALS)
    for module, targets in GRAPH.items():
        if _in(module, route):
            assert sorted(t for t in targets if not _in(t, *allowed)) == [], module


def test_base_types_import_nothing_above_them():
    for module in BASE:
        above = sorted(t for t in GRAPH[module] if not _in(t, *BASE, *INTERNALS, "lmirobust.plotting"))
        assert above == [], module


def test_import_and_help_load_neither_control_nor_cvxpy():
    """Public names are imported on first use (lmirobust._lazy): ``import lmirobust`` and the console script's
    ``--help`` load none of the heavy dependencies; the first use of a name loads what it needs."""
    import subprocess
    import sys

    code = ("import sys, contextlib, io, lmirobust\n"
            "from lmirobust.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        main(['--help'])\n    except SystemExit:\n        pass\n"
            "heavy = sorted(m for m in ('control', 'cvxpy', 'scipy', 'matplotlib') if m in sys.modules)\n"
            "print(','.join(heavy) or '-')\n"
            "lmirobust.hinf_norm\n"
            "import types\n"
            "print('control' in sys.modules, *(isinstance(f, types.FunctionType) for f in (lmirobust.verify, lmirobust.ncf)))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["-", "True", "True", "True"]      # verify and ncf: the functions, not the modules
