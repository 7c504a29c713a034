"""The kernels' disk cache follows every source file they are compiled from (models/numba_cache.py).

numba on its own stamps a cached function with its defining file only: an edit to a law in models/adhesion.py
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


def test_the_kernels_sources_are_the_files_their_compiled_code_comes_from():
    files = _rel(numba_cache.source_files((ROOT / "models" / "kernels.py").resolve()))
    # what the RK4 kernels compile, read from their code by hand: the laws, the contact, the motor, the FOC,
    # the compiled wrappers, the state limits of the divergence check
    needed = {"models/kernels.py", "models/compiled.py", "models/adhesion.py", "models/contact.py",
              "models/results.py", "electric/motor.py", "electric/foc.py"}
    assert needed <= files
    # the studies and the command line feed no compiled code: editing them must not recompile the kernels
    assert not {"models/cli.py", "models/reference.py", "models/analysis/sweep.py"} & files
    compiled = _rel(numba_cache.source_files((ROOT / "models" / "compiled.py").resolve()))
    assert compiled == {"models/compiled.py", "models/numba_cache.py", "models/adhesion.py", "models/contact.py",
                        "electric/motor.py", "electric/foc.py"}


def test_the_import_lines_are_read_as_python_reads_them(tmp_path, monkeypatch):
    pkg = tmp_path / "models"
    (pkg / "sub").mkdir(parents=True)
    for name in ("__init__.py", "a.py", "b.py", "c.py", "d.py", "sub/__init__.py", "sub/e.py"):
        (pkg / name).write_text("")
    (pkg / "a.py").write_text("from . import b\nfrom .sub import e\nimport models.c as cc\n"
                              "def f():\n    from . import d\n")
    monkeypatch.setattr(numba_cache, "ROOT", tmp_path)
    got = numba_cache.imported_modules(pkg / "a.py")
    # the function-local import of d does not count; `from . import b` is b, not the package
    assert got == {"models.b", "models.sub.e", "models.c"}


def _run(copy, code, env):
    out = subprocess.run([sys.executable, "-c", code], cwd=copy, env=env, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    return out.stdout


def _value(stdout):
    return float(next(line for line in stdout.splitlines() if line.startswith("mu = "))[5:])


def test_editing_a_law_recompiles_the_function_that_inlines_it(tmp_path):
    copy = tmp_path / "pkg"
    for pkg in ("models", "electric"):
        shutil.copytree(ROOT / pkg, copy / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["PYTHONPATH"] = str(copy)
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
    adhesion = copy / "models" / "adhesion.py"
    text = adhesion.read_text()
    assert text.count("    mu = 0.3 * (") == 1
    adhesion.write_text(text.replace("    mu = 0.3 * (", "    mu = 0.6 * ("))
    edited = _run(copy, code, env_debug)
    assert "data loaded" not in edited
    assert abs(_value(edited) - 2.0 * first) < 1e-15
