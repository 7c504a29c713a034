"""The layout's rules, read from the source: no import cycle, and no layer importing one above it
(docs/architecture.md). Every import counts, also those inside functions."""
import ast
import functools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("electric", "models")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules():
    out = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            out[_module_name(path)] = path
    return out


def _from_stem(node, package):
    """The absolute name of an ``ImportFrom``'s ``from`` part; a relative one counts from ``package``, the
    package that holds the importing module (``..contact`` in ``models.exudyn_drive.builder`` is
    ``models.contact``)."""
    if not node.level:
        return node.module or ""
    base = package.split(".")
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _is_package(path):
    return path.name == "__init__.py"


def _resolve(target, known):
    # a name that is a module, else the package that holds it
    while target and target not in known:
        target = target.rpartition(".")[0]
    return target or None


def _target(stem, name, known, exports):
    """The project module that ``from stem import name`` depends on: the module ``stem.name``; for a name a
    package's ``__init__`` takes from one of its modules, that module (``from models.exudyn_drive import
    add_drive`` runs ``models.exudyn_drive.builder``: a cycle through a package's re-exports is a cycle);
    else the module or package ``stem``."""
    if f"{stem}.{name}" in known:
        return f"{stem}.{name}"
    hit = _resolve(stem, known)
    if hit == stem and _is_package(known[hit]):
        return _exports(hit, known, exports).get(name, hit)
    return hit


def _exports(package, known, exports):
    """{name: module} of the names the ``__init__`` of ``package`` imports from the project's modules."""
    if package not in exports:
        exports[package] = {}  # an __init__ importing from its own package finds nothing yet, and stops
        found = {}
        for node in ast.walk(ast.parse(known[package].read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom):
                stem = _from_stem(node, package)
                for alias in node.names:
                    module = _target(stem, alias.name, known, exports)
                    if module and module != package:
                        found[alias.asname or alias.name] = module
        exports[package] = found
    return exports[package]


def _imports(name, path, known, exports):
    """Project modules that ``name`` imports anywhere in its source."""
    package = name if _is_package(path) else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                hit = _resolve(alias.name, known)
                if hit:
                    found.add(hit)
        elif isinstance(node, ast.ImportFrom):
            stem = _from_stem(node, package)
            for alias in node.names:
                hit = _target(stem, alias.name, known, exports)
                if hit:
                    found.add(hit)
    found.discard(name)
    return found


@functools.lru_cache(maxsize=None)
def _graph():
    """{module: the project modules it imports}, built once per session (every parametrized test reads it)."""
    known = _modules()
    exports = {}
    return {name: _imports(name, path, known, exports) for name, path in known.items()}


def _layer(name):
    if name.startswith("electric"):
        return 0
    if name == "models.cli":
        return 3
    if name.startswith("models.analysis"):
        return 2
    return 1


def test_the_graph_sees_the_modules_it_should():
    graph = _graph()
    assert "models.analysis.stability" in graph and "electric.motor" in graph
    assert "models.steady_state" in graph["models.analysis.stability"]
    assert "electric.motor" in graph["models.compiled"]
    # a package's modules, their relative imports one level deeper (``..contact``) and their siblings
    builder = graph["models.exudyn_drive.builder"]
    assert {"models.initial", "models.exudyn_drive.contact", "models.exudyn_drive.motor"} <= builder
    assert "models.contact" in graph["models.exudyn_drive.contact"]


def test_a_name_imported_from_a_package_counts_as_its_module():
    """``from .exudyn_drive import add_drive`` depends on the module that defines it, so that a cycle
    through a package's re-exports is still a cycle; ``from electric import foc_step`` likewise (its home is
    ``electric.current_control``)."""
    graph = _graph()
    assert {"models.exudyn_drive.builder", "models.exudyn_drive.linearization"} <= graph["models.vehicle"]
    assert "models.exudyn_drive.sensors" in graph["models.exudyn_solver"]
    assert "electric.current_control" in graph["models.exudyn_drive.controller"]  # foc_step, via electric


def test_no_import_cycles():
    graph = _graph()
    # package __init__ files only gather their modules' public names; a module importing a sibling
    # through its package is the cycle that matters, so __init__ edges are left out of the search
    edges = {n: {m for m in deps if graph.get(m) is not None and not _is_init(m)} for n, deps in graph.items()
             if not _is_init(n)}
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, ()):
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
                cycles.append(sorted(comp))

    for v in edges:
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


def _is_init(name):
    return (ROOT / Path(*name.split(".")) / "__init__.py").exists()


@pytest.mark.parametrize("module", sorted(_modules()))
def test_no_module_imports_a_layer_above_it(module):
    """electric < models (the model) < models.analysis (studies) < models.cli (the command line)."""
    up = [m for m in _graph()[module] if _layer(m) > _layer(module)]
    assert not up, f"{module} imports {up}, a layer above it"


def test_nothing_imports_the_command_line():
    users = [n for n, deps in _graph().items() if "models.cli" in deps]
    assert not users, f"{users} import models.cli"


def test_every_package_is_installed():
    """A module that becomes a package (``models/exudyn_drive/``) must join pyproject's package list, or an
    installed wheel lacks it while the tests, run from the checkout, still pass."""
    import tomllib
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    listed = set(config["tool"]["setuptools"]["packages"])
    packages = {name for name, path in _modules().items() if _is_package(path)}
    assert packages <= listed, f"packages missing from pyproject.toml [tool.setuptools] packages: {packages - listed}"


def test_no_merge_conflict_markers_are_committed():
    """A merge once left its ``<<<<<<<``/``>>>>>>>`` markers in docs/foc.md; no tracked text file may carry them."""
    import subprocess
    root = Path(__file__).resolve().parents[1]
    files = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True, check=True).stdout.split()
    bad = []
    for name in files:
        if not name.endswith((".py", ".md", ".toml", ".txt", ".cfg", ".yml", ".yaml")):
            continue
        for n, line in enumerate((root / name).read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if line.startswith(("<<<<<<< ", ">>>>>>> ")) or line == "<<<<<<<":
                bad.append(f"{name}:{n}")
    assert not bad, f"merge-conflict markers at {bad}"
