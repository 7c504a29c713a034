"""The time series of short default vehicles (rigid bogies: no ``rod_stiffness``), reference and exudyn-rk4, as
the code before the traction rods made them (main at a70d4c9), for ``tests/test_vehicle_rods.py``'s bit-identity
test. Written with the old code, not the code under test:

    cd <a checkout of a70d4c9> && PYTHONPATH=$PWD .venv/bin/python <this file> <out.npz>

Uses only what that commit has (``vehicle_from_dict``, ``load_vehicle_config``, ``simulate_vehicle``)."""
import sys
import tomllib
from pathlib import Path

import numpy as np

#: (name, config text or None for runs/locomotive_bobo.toml, --set overrides): a line-fed rolling start with the
#: load transfer and the laws without relaxation (the kernel's tractive forces from the laws), and the FOC start
#: from standstill (traction control, relaxation, load transfer)
BOBO = """
[locomotive]
arrangement = "Bo'Bo'"
car_body_mass = 56e3
bogie_mass = 15e3
resistance_a = 3000.0
resistance_b = 60.0
resistance_c = 6.0
load_transfer = true
wheel_loads = "from-mass"
[track]
V = 5.0
adhesion = "dry"
[initial]
state = "rolling"
[simulation]
t_end = 0.05
output_dt = 1e-3
[[axle]]
index = 3
track.adhesion = "wet"
[[axle]]
index = 2
drivetrain.k2 = 3.0e7
wheelset.r = 0.455
"""
CASES = (("line", BOBO, ()), ("foc", None, ("simulation.t_end=0.05", "simulation.output_dt=1e-3")))
SOLVERS = ("reference", "exudyn-rk4")


def vehicle(text, overrides, root):
    from models.vehicle import load_vehicle_config, vehicle_from_dict
    if text is None:
        return load_vehicle_config(Path(root) / "runs" / "locomotive_bobo.toml", list(overrides))
    return vehicle_from_dict(tomllib.loads(text), list(overrides))


def main(out):
    from models.vehicle import simulate_vehicle
    arrays = {}
    for name, text, overrides in CASES:
        v = vehicle(text, overrides, ".")
        for solver in SOLVERS:
            ts = simulate_vehicle(v, solver).timeseries
            arrays[f"{name}/{solver}"] = ts.data
            arrays[f"{name}/{solver}/columns"] = np.array(ts.columns)
    np.savez_compressed(out, **arrays)


if __name__ == "__main__":
    main(sys.argv[1])
