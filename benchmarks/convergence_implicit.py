"""Step-size convergence of exudyn-implicit (trapezoidal, true gear constraint) against the reference RK4.

The cross-check case of tests/test_exudyn.py: dry rail, s0 = 0.2, magnetised start
(initial.currents = "steady-state"), twist0 = 1e-5 rad, 1 s: the axle mode grows through its linear
phase and the creep never reaches the jump of the dry law at s = 0.

    python benchmarks/convergence_implicit.py
"""
import numpy as np

from models import DriveParameters, simulate
from models.timeseries import twist_amplitude

CASE = dict(simulation=dict(t_end=1.0, output_dt=2e-4), initial=dict(currents="steady-state", twist0=1e-5))


def errors(result, ref):
    a, b = result.timeseries, ref.timeseries
    e_speed = np.max(np.abs(a["omega_motor"] - b["omega_motor"])) / np.max(np.abs(b["omega_motor"]))
    e_twist = abs(twist_amplitude(a) - twist_amplitude(b)) / twist_amplitude(b)
    e_current = np.max(np.abs(a["i_s_alpha"] - b["i_s_alpha"])) / np.max(np.abs(b["i_s_alpha"]))
    return e_speed, e_twist, e_current


def main():
    base = DriveParameters().replace(**CASE)
    ref = simulate(base.replace(simulation=dict(h=2.5e-5)), "reference", progress=False)
    print("reference: RK4 at h = 2.5e-5 s; errors are max |Δ| / max |ref| over the run, twist amplitude "
          "over the last 20 %")
    print(f"{'solver':16s} {'h [s]':>8s} {'omega_motor':>12s} {'twist ampl.':>12s} {'i_s_alpha':>12s}")
    for solver, steps in (("reference", (1e-4,)), ("exudyn-rk4", (1e-4,)),
                          ("exudyn-implicit", (2e-4, 1e-4, 5e-5, 2.5e-5))):
        for h in steps:
            r = simulate(base.replace(simulation=dict(h=h)), solver, progress=False)
            e = errors(r, ref)
            print(f"{solver:16s} {h:8.1e} {e[0]:12.3e} {e[1]:12.3e} {e[2]:12.3e}")


if __name__ == "__main__":
    main()
