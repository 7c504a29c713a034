"""The disk cache of the package's compiled functions follows every source file they are compiled from
(models/numba_cache.py).

numba on its own stamps a cached function with its defining file only: an edit to a law in models/laws/
left a cached function that inlines it running the old law. The behaviour tests edit a copy of the package
and fail on that."""
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

from models import numba_cache

ROOT = Path(__file__).resolve().parents[1]


# the inverter-fed supply's rooms that compiled code is built from (electric.jitable registers their steps)
FOC_ROOMS = ("electric/jitable.py", "electric/current_control.py", "electric/traction_control.py",
             "electric/antislip.py", "electric/inverter.py", "electric/supply.py", "electric/sampled.py")


def test_the_stamp_covers_the_files_compiled_code_comes_from_and_not_the_studies():
    files = {p.relative_to(numba_cache.ROOT).as_posix() for p in numba_cache.source_files()}
    # what the kernels compile, read from their code by hand: the laws, the contact, the motor, the FOC, the
    # compiled wrappers, the drivetrain, the state limits of the divergence check
    needed = {"models/kernels.py", "models/compiled.py", "models/adhesion.py", "models/laws/eq4.py",
              "models/laws/polach.py", "models/contact.py", "models/drivetrain.py", "models/results.py",
              "electric/motor.py", *FOC_ROOMS}
    assert needed <= files
    # the studies and the command line feed no compiled code: editing them must not recompile the kernels
    assert not {f for f in files if f.startswith("models/analysis/")} | ({"models/cli.py"} & files)


def _run(copy, code, env):
    out = subprocess.run([sys.executable, "-c", code], cwd=copy, env=env, capture_output=True, text=True,
                         timeout=600)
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


def test_editing_a_law_recompiles_the_cached_function_that_inlines_it(tmp_path):
    """``creep_torque_vector`` (cached, called on every run's time series) inlines Eq. (4) of laws/eq4.py."""
    copy, env = _package_copy(tmp_path)
    # one wheel of the base case at creep s = 0.05: V = 10 m/s, r·ω = 10.5 m/s; T = r·N·μ(s)
    code = (f"import models\nassert models.__file__.startswith({str(copy)!r}), models.__file__\n"
            "import numpy as np\nfrom models import DriveParameters\nfrom models.contact import contact_tables\n"
            "from models.compiled import creep_torque_vector\n"
            "ct = contact_tables(DriveParameters())\n"
            "T = creep_torque_vector(0, np.array([10.5 / ct.r_l]), np.array([10.0]), np.array([0.0]), ct)[0]\n"
            "print('mu =', repr(float(T / (ct.r_l * ct.N_l))))\n")
    first = _value(_run(copy, code, env))
    # Eq. (4) by hand at s = 0.05 with the dry law's coefficients
    from models import DriveParameters
    c = DriveParameters().adhesion_law("l").coefficients
    s = (10.5 - 10.0) / 10.0
    by_hand = 0.3 * (c[0] + math.exp(-s) + 0.5 * math.tanh(c[1] * s) + c[2] * math.atan(c[3] * s) + math.exp(c[4] * s))
    assert abs(first - by_hand) < 1e-12
    env_debug = dict(env, NUMBA_DEBUG_CACHE="1")
    again = _run(copy, code, env_debug)
    assert "data loaded" in again  # unchanged sources: the cached machine code is used
    law = copy / "models" / "laws" / "eq4.py"
    text = law.read_text()
    assert text.count("mu = 0.3 * (c[0]") == 1
    law.write_text(text.replace("mu = 0.3 * (c[0]", "mu = 0.6 * (c[0]"))
    edited = _run(copy, code, env_debug)
    assert "data saved" in edited  # compiled anew
    assert abs(_value(edited) - 2.0 * first) < 1e-12
    assert "data loaded" in _run(copy, code, env_debug)  # and cached again


def test_changing_the_jit_options_where_a_function_is_wrapped_takes_effect(tmp_path):
    """compiled.py wraps running_resistance of contact.py: a change of its jit options there takes effect."""
    copy, env = _package_copy(tmp_path)
    # v_min = 0: V / v_min divides by zero, which numba's default (Python) error model raises
    code = ("from models.compiled import resistance\n"
            "try:\n    print('mu =', resistance(1.0, 1.0, 1.0, 1.0, 0.0))\n"
            "except ZeroDivisionError:\n    print('mu = nan')\n")
    assert _run(copy, code, env).strip().endswith("nan")
    compiled = copy / "models" / "compiled.py"
    text = compiled.read_text()
    line = "resistance = njit(running_resistance)"
    assert text.count(line) == 1
    compiled.write_text(text.replace(line, 'resistance = njit(error_model="numpy")(running_resistance)'))
    # the numpy error model: V / 0 = inf, saturated to 1: a + b·V + c·V·|V| = 3
    assert _value(_run(copy, code, env)) == 3.0
