"""The kernels of the factory (``models.kernels.kernel``, one per law and feature combination) against the
plain table-dispatch oracle (tests/oracle_kernels.py, the kernels the package ran before the factory):
bit-identical states and rows."""
import numpy as np
import pytest

from models import loads_config
from models.kernels import N_OUT, N_STATES, combination, drive_plant, kernel
from models.reference import foc_control, initial_state
from oracle_kernels import foc_oracle_args, oracle_args, rk4_run, rk4_run_foc

START = ['initial.currents="steady-state"', "initial.twist0=1e-4", "simulation.t_end=0.05"]
CASES = {
    "dry": [],
    "polach-dry left, wet right, unequal wheels": ['track.adhesion="polach-dry"', 'track.adhesion_r="wet"',
                                                  "wheelset.r_r=0.455"],
    "relaxation, regularization, vehicle": ["track.relaxation_length=0.005", "track.creep_regularization=0.0025",
                                            "vehicle.mass=20e3", "vehicle.resistance_a=4000",
                                            "vehicle.resistance_c=6"],
    "patch": ['track.patches=[{start=0.5, length=0.5, adhesion="polach-wet"}]'],
    "foc": ['supply.kind="foc"', "supply.T_s=5e-4", "vehicle.mass=20e3"],
    "foc with pwm, no clutch damping, stiff left axle half": ['supply.kind="foc"', "supply.T_s=5e-4",
                                                              "supply.pwm=true", "supply.f_sw=500", "drivetrain.c1=0",
                                                              "drivetrain.k2=2e7"],
}


def _run(kernel, params, width, args, n_steps=2000, stride=5):
    y = np.zeros(N_STATES + 1)
    y[:N_STATES] = initial_state(params)
    out = np.zeros((n_steps // stride, width))
    status = kernel(y, 0.0, params.simulation.h, 0, n_steps, stride, out, 0, *args)
    return status, y, out


@pytest.mark.parametrize("case", CASES)
def test_the_factory_kernel_is_bit_identical_to_the_table_oracle(case):
    p = loads_config("", START + CASES[case])
    plant = drive_plant(p)
    combo = combination(p, plant.ct)
    width = N_OUT if p.foc else N_STATES
    if p.foc:
        oracle = _run(rk4_run_foc, p, width, oracle_args(p) + foc_oracle_args(foc_control(p)))
        made = _run(kernel(combo), p, width, (plant, foc_control(p)))
    else:
        oracle = _run(rk4_run, p, width, oracle_args(p))
        made = _run(kernel(combo), p, width, (plant, None))
    assert oracle[0] == made[0] and oracle[0][0] == 0
    assert np.array_equal(oracle[1], made[1])
    assert np.array_equal(oracle[2], made[2])
    if case == "patch":
        assert combo.patches and oracle[1][14] > 0.5  # the run reaches the patch
    if p.foc:
        assert combo.foc


def test_each_combination_is_compiled_once():
    p = loads_config("", START)
    combo = combination(p)
    assert kernel(combo) is kernel(combo)
    assert combo == (0, 0, False, False, False, False, False)  # the last: no compliant gear mesh


def test_the_named_drivetrain_constants_are_the_entries_of_the_hand_built_matrices():
    from models.drivetrain import drivetrain_constants, matrices
    for extra in ([], ["drivetrain.c1=0", "drivetrain.k2=2e7", "drivetrain.chi=0.2"]):
        p = loads_config("", START + extra)
        I, K, C = matrices(p)
        d = drivetrain_constants(p)
        assert (d.inv_I_rotor, d.inv_I_pinion, d.inv_I_wheel_l, d.inv_I_wheel_r) == tuple(1.0 / np.diag(I))
        assert (d.k1, -d.k1, d.k_pinion, -d.chi_k2, -d.chi_k3, d.k2, d.k3) == (
            K[0, 0], K[0, 1], K[1, 1], K[1, 2], K[1, 3], K[2, 2], K[3, 3])
        assert (d.c1, -d.c1, d.c_pinion, -d.chi_c2, -d.chi_c3, d.c2, d.c3) == (
            C[0, 0], C[0, 1], C[1, 1], C[1, 2], C[1, 3], C[2, 2], C[3, 3])
        assert (K[1, 0], K[2, 1], K[3, 1]) == (K[0, 1], K[1, 2], K[1, 3])  # symmetric
        assert (C[1, 0], C[2, 1], C[3, 1]) == (C[0, 1], C[1, 2], C[1, 3])
        # the wheels couple only through the pinion: the entries the named form leaves out are zero
        for i, j in ((0, 2), (0, 3), (2, 0), (2, 3), (3, 0), (3, 2)):
            assert K[i, j] == 0.0 and C[i, j] == 0.0
