"""The kernels' disk cache follows every source file they are compiled from (models/numba_cache.py).

numba on its own stamps a cached function with its defining file only: an edit to a law in models/laws/
left models/compiled.py's cached ``mu`` running the old law. The second test edits a copy of the package and
fails on that behaviour."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from models import numba_cache

ROOT = Path(__file__).resolve().parents[1]


def _rel(files):
    return {str(f.relative_to(numba_cache.ROOT)) for f in files}


# the inverter-fed supply's rooms that compiled code is built from (electric.jitable registers their steps)
FOC_ROOMS = ("electric/jitable.py", "electric/current_control.py", "electric/traction_control.py",
             "electric/antislip.py", "electric/inverter.py", "electric/supply.py", "electric/sampled.py")


def test_the_kernels_sources_are_the_files_their_compiled_code_comes_from():
    files = _rel(numba_cache.source_files((ROOT / "models" / "kernels.py").resolve()))
    # what the RK4 kernels compile, read from their code by hand: the laws, the contact, the motor, the FOC,
    # the compiled wrappers, the state limits of the divergence check
    needed = {"models/kernels.py", "models/compiled.py", "models/adhesion.py", "models/laws/eq4.py",
              "models/laws/polach.py", "models/contact.py", "models/results.py", "electric/motor.py", *FOC_ROOMS}
    assert needed <= files
    # the studies and the command line feed no compiled code: editing them must not recompile the kernels
    assert not {"models/cli.py", "models/reference.py", "models/analysis/sweep.py"} & files
    compiled = _rel(numba_cache.source_files((ROOT / "models" / "compiled.py").resolve()))
    assert compiled == {"models/compiled.py", "models/numba_cache.py", "models/adhesion.py", "models/laws/base.py",
                        "models/laws/eq4.py", "models/laws/polach.py", "models/contact.py", "electric/motor.py",
                        *FOC_ROOMS}


def test_the_import_lines_are_read_as_python_reads_them(tmp_path, monkeypatch):
    pkg = tmp_path / "models"
    (pkg / "sub").mkdir(parents=True)
    for name in ("__init__.py", "a.py", "b.py", "c.py", "d.py", "sub/__init__.py", "sub/e.py"):
        (pkg / name).write_text("")
    (pkg / "a.py").write_text("from . import b\nfrom .sub import e\nimport models.c as cc\n"
                              "from . import (c,\n    d)\n"
                              "def f():\n    from . import d\n")
    monkeypatch.setattr(numba_cache, "ROOT", tmp_path)
    got = numba_cache.imported_modules(pkg / "a.py")
    # `from . import b` is b, not the package; a parenthesized list over two lines counts whole
    assert got == {"models.b", "models.sub.e", "models.c", "models.d"}
    (pkg / "a.py").write_text("from . import b\ndef f():\n    from . import d\n")
    assert numba_cache.imported_modules(pkg / "a.py") == {"models.b"}  # a function-local import does not count


def _run(copy, code, env):
    out = subprocess.run([sys.executable, "-c", code], cwd=copy, env=env, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout


def _package_copy(tmp_path):
    """A copy of the package without its caches, and an environment whose Python imports it (numba's own
    settings dropped)."""
    copy = tmp_path / "pkg"
    for pkg in ("models", "electric"):
        shutil.copytree(ROOT / pkg, copy / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["PYTHONPATH"] = str(copy)
    return copy, env


def _value(stdout):
    return float(next(line for line in stdout.splitlines() if line.startswith("mu = "))[5:])


def test_editing_a_law_recompiles_the_function_that_inlines_it(tmp_path):
    copy, env = _package_copy(tmp_path)
    code = (f"import models\nassert models.__file__.startswith({str(copy)!r}), models.__file__\n"
            "from models.compiled import mu\n"
            "print('mu =', repr(mu(0, 0.05, 0.0, (0.0, 1.0, 0.0, 1.0, 0.0, 0.0))))\n")
    first = _value(_run(copy, code, env))
    # Eq. (4) by hand at s = 0.05 with c = (a, b/c, d, e, f) = (0, 1, 0, 1, 0) (a sixth, unused): 0.3·(e^-s + tanh(s)/2 + 1)
    import math
    assert abs(first - 0.3 * (math.exp(-0.05) + 0.5 * math.tanh(0.05) + 1.0)) < 1e-15
    env_debug = dict(env, NUMBA_DEBUG_CACHE="1")
    again = _run(copy, code, env_debug)
    assert "data loaded" in again  # unchanged sources: the cached machine code is used
    adhesion = copy / "models" / "laws" / "eq4.py"
    text = adhesion.read_text()
    assert text.count("mu = 0.3 * (c[0]") == 1
    adhesion.write_text(text.replace("mu = 0.3 * (c[0]", "mu = 0.6 * (c[0]"))
    edited = _run(copy, code, env_debug)
    assert "data loaded" not in edited
    assert abs(_value(edited) - 2.0 * first) < 1e-15


def test_changing_the_jit_options_where_a_function_is_wrapped_recompiles_it(tmp_path):
    """compiled.py wraps running_resistance of contact.py: its stamp must cover compiled.py too."""
    copy, env = _package_copy(tmp_path)
    # v_min = 0: V / v_min divides by zero, which numba's default (Python) error model raises
    code = ("from models.compiled import resistance\n"
            "try:\n    print('mu =', resistance(1.0, 1.0, 1.0, 1.0, 0.0))\n"
            "except ZeroDivisionError:\n    print('mu = nan')\n")
    assert _run(copy, code, env).strip().endswith("nan")
    compiled = copy / "models" / "compiled.py"
    text = compiled.read_text()
    line = "resistance = njit(cache=True)(running_resistance)"
    assert text.count(line) == 1
    compiled.write_text(text.replace(line, 'resistance = njit(cache=True, error_model="numpy")(running_resistance)'))
    # the numpy error model: V / 0 = inf, saturated to 1: a + b·V + c·V·|V| = 3
    assert _value(_run(copy, code, env)) == 3.0


def _ast_imports(path):
    """The package modules ``path`` imports at module level, read by Python's parser (the reference for the
    regular expression of numba_cache), including imports in top-level if/try/with blocks."""
    import ast
    name = numba_cache._module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()

    def visit(body):
        for node in body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                continue
            if isinstance(node, ast.Import):
                for alias in node.names:
                    found.add(alias.name)
            elif isinstance(node, ast.ImportFrom):
                stem = node.module or ""
                if node.level:
                    base = package.split(".")[:len(package.split(".")) - (node.level - 1)]
                    stem = ".".join(base + ([node.module] if node.module else []))
                subs = [f"{stem}.{a.name}" for a in node.names]
                modules = [m for m in subs if numba_cache._module_file(m) is not None]
                found.update(modules if len(modules) == len(subs) else [stem] + modules)
            for field in ("body", "orelse", "finalbody", "handlers"):
                inner = getattr(node, field, None)
                if isinstance(inner, list):
                    visit(inner)

    visit(ast.parse(path.read_text(encoding="utf-8")).body)
    out = set()
    for candidate in found:
        while candidate and numba_cache._module_file(candidate) is None:
            candidate = candidate.rpartition(".")[0]
        if candidate:
            out.add(candidate)
    out.discard(name)
    return out


def test_the_import_reading_agrees_with_pythons_parser_on_every_package_file():
    files = [p for pkg in ("models", "electric") for p in sorted((ROOT / pkg).rglob("*.py"))]
    assert len(files) > 30
    for path in files:
        path = path.resolve()
        assert numba_cache.imported_modules(path) == _ast_imports(path), path
