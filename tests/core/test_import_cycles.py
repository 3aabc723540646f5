"""No import cycles in the package: the static import graph of every module has no strongly
connected component of more than one module (nor a module importing itself).

The graph is read from the source with ``ast``, not by importing, so it sees every import
statement wherever it stands: at the top, inside a function (a lazy import is still a dependency,
and a cycle through one is a cycle in the design even when Python never trips on it) and under
``if TYPE_CHECKING:``. Relative imports are resolved against the module's package.

How names map to modules (the choices the test makes):

- ``import a.b.c`` and ``from a.b.c import name`` are edges to ``a.b.c`` only. Python runs the
  ``__init__`` of ``a`` and ``a.b`` on the way, but that is how modules are found, not a
  dependency the importing code states; counting it would put every package whose ``__init__``
  collects its children (``operators/__init__.py``'s ``classes``) in a cycle with each child.
- ``from a.b import c`` is an edge to ``a.b.c`` when ``c`` is a module or package there, and to
  ``a.b`` (its ``__init__``) when ``c`` is a name the ``__init__`` defines (``from . import
  ExportError`` in a bridge module depends on ``bridge/__init__.py``).
- A package ``__init__`` is a module like the others: its own import statements are its edges.
  The root package's lazy table (``_EXPORTS`` in ``__init__.py``, resolved by ``lazy.py`` with
  ``importlib`` on first use) is a mapping of strings, not an import, and is not counted: it
  names where the public API lives, and those modules never import the root to find it.

Only modules of this package count (the standard library and third-party packages cannot import
back). ``tests``, ``tools``, ``build`` and the virtual environment are not part of the package.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = "greenflux"
NOT_PACKAGE = {"tests", "tools", "build", ".venv", "out"}  # and hidden folders


def package_modules(root: Path = ROOT) -> dict[str, Path]:
    """``{dotted module name: file}`` of every ``.py`` of the package (``__init__.py`` gives the
    package's own name)."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root).parts
        if parts[0] in NOT_PACKAGE or any(p.startswith(".") for p in parts):
            continue
        names = [PACKAGE, *parts[:-1]] + ([] if path.name == "__init__.py" else [path.stem])
        modules[".".join(names)] = path
    return modules


def _is_package(name: str, modules: dict[str, Path]) -> bool:
    return modules[name].name == "__init__.py"


def _resolve(module: str, level: int, target: str | None, modules: dict[str, Path]) -> str:
    """The absolute name of a (possibly relative) import made in ``module``."""
    if level == 0:
        return target or ""
    package = module if _is_package(module, modules) else module.rpartition(".")[0]
    for _ in range(level - 1):
        package = package.rpartition(".")[0]
    return f"{package}.{target}" if target else package


def _owner(name: str, modules: dict[str, Path]) -> str | None:
    """The package module ``name`` is, or the nearest enclosing one (an attribute of it)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def imports_of(module: str, modules: dict[str, Path]) -> set[str]:
    """The package modules ``module`` imports, anywhere in its source."""
    tree = ast.parse(modules[module].read_text(encoding="utf-8"), filename=str(modules[module]))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _resolve(module, node.level, node.module, modules)
            # `from pkg import x`: the submodule pkg.x where there is one, else pkg itself
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
        else:
            continue
        for target in targets:
            owner = _owner(target, modules) if target.split(".")[0] == PACKAGE else None
            if owner is not None:
                found.add(owner)
    return found


def import_graph(root: Path = ROOT) -> dict[str, set[str]]:
    modules = package_modules(root)
    return {name: imports_of(name, modules) for name in modules}


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module, and modules importing themselves
    (Tarjan's algorithm, iterative), each sorted, largest first."""
    index, low, on_stack, stack, cycles, counter = {}, {}, set(), [], [], [0]

    def visit(start):
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = counter[0]
        counter[0] += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            for child in children:
                if child not in index:
                    index[child] = low[child] = counter[0]
                    counter[0] += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                    break
                if child in on_stack:
                    low[node] = min(low[node], index[child])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1 or node in graph[node]:
                        cycles.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return sorted(cycles, key=lambda c: (-len(c), c))


def _describe(cycle, graph) -> str:
    members = set(cycle)
    edges = [f"    {a} -> {b}" for a in cycle for b in sorted(graph[a] & members)]
    return f"  {len(cycle)} modules: {', '.join(cycle)}\n" + "\n".join(edges)


def test_the_package_has_no_import_cycles():
    graph = import_graph()
    cycles = import_cycles(graph)
    assert not cycles, "import cycles (strongly connected components of the static import graph):\n" + \
        "\n".join(_describe(c, graph) for c in cycles)


def test_the_graph_sees_lazy_relative_and_package_imports(tmp_path):
    """The finder itself: a cycle through a lazy import inside a function, a relative ``from ..``
    import and a name from a package ``__init__`` is found; the lazy table's strings are not
    imports, and a submodule does not depend on its parent package by being in it."""
    files = {
        "__init__.py": '_EXPORTS = {".a.one": ("f",)}\n',
        "a/__init__.py": "from . import one\n",
        "a/one.py": "def f():\n    from ..b.two import g\n    return g\n",
        "b/__init__.py": "NAME = 1\n",
        "b/two.py": "from . import NAME\nimport greenflux.a.one\n",
        "c.py": "from .a import one\nimport numpy\n",
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text, encoding="utf-8")
    graph = import_graph(tmp_path)
    assert graph["greenflux"] == set() and graph["greenflux.c"] == {"greenflux.a.one"}
    assert graph["greenflux.b.two"] == {"greenflux.b", "greenflux.a.one"}
    assert import_cycles(graph) == [["greenflux.a.one", "greenflux.b.two"]]
