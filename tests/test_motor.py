"""The induction motor of Eqs. (5)–(6) against the equivalent-circuit solution."""
import math

import pytest

from electric import InductionMotor


def _settle(motor, omega, t_end=0.3, h=1e-4):
    """Integrate the motor's currents at fixed rotor speed with RK4 from zero currents."""
    i = (0.0, 0.0, 0.0, 0.0)
    t = 0.0
    n = int(round(t_end / h))
    for step in range(n):
        t = step * h
        k1 = motor.derivatives(t, i, omega)
        k2 = motor.derivatives(t + h / 2, tuple(a + h / 2 * b for a, b in zip(i, k1)), omega)
        k3 = motor.derivatives(t + h / 2, tuple(a + h / 2 * b for a, b in zip(i, k2)), omega)
        k4 = motor.derivatives(t + h, tuple(a + h * b for a, b in zip(i, k3)), omega)
        i = tuple(a + h / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(i, k1, k2, k3, k4))
    return n * h, i


@pytest.mark.parametrize("slip", [0.002, 0.01, 0.05])
def test_motor_at_fixed_speed_settles_to_equivalent_circuit_torque(slip):
    motor = InductionMotor()
    omega = motor.omega_sync * (1.0 - slip)
    t, currents = _settle(motor, omega)
    T_dyn = motor.torque(currents)
    T_ss = motor.steady_state_torque(omega)
    assert T_dyn == pytest.approx(T_ss, rel=1e-3)
    # and the currents themselves are the rotating steady-state phasors at that time
    for a, b in zip(currents, motor.steady_state_currents(omega, t)):
        assert a == pytest.approx(b, abs=1e-3 * abs(motor.steady_state_phasors(omega)[0]))


def _t_circuit_torque(motor, slip):
    """Textbook T-equivalent circuit, per power-invariant phase: main inductance l_m = 3/2·Lm,
    leakages Ls − Lm and Lr − Lm (MODEL-NOTES 3); T = P_airgap/(ω_e/p) = |I_r|²·Rr/s/(ω_e/p)."""
    we = 2 * math.pi * motor.f_supply
    lm, ls, lr = 1.5 * motor.Lm, motor.Ls - motor.Lm, motor.Lr - motor.Lm
    z_rotor = motor.Rr / slip + 1j * we * lr
    z_main = 1j * we * lm
    z = motor.Rs + 1j * we * ls + z_main * z_rotor / (z_main + z_rotor)
    I_s = math.sqrt(1.5) * motor.U / z
    I_r = I_s * z_main / (z_main + z_rotor)
    return abs(I_r) ** 2 * motor.Rr / slip / (we / motor.pole_pairs)


@pytest.mark.parametrize("slip", [0.002, 0.01, 0.05, 0.2, -0.01])
def test_steady_state_torque_equals_textbook_equivalent_circuit(slip):
    motor = InductionMotor()
    omega = motor.omega_sync * (1.0 - slip)
    assert motor.steady_state_torque(omega) == pytest.approx(_t_circuit_torque(motor, slip), rel=1e-7)


def test_paper_motor_is_stiff_as_model_notes_say():
    """≈ 1.7 kNm per 0.2 % slip; breakdown ≈ 66 kNm near 20 % slip; motoring below synchronous speed."""
    motor = InductionMotor()
    assert motor.steady_state_torque(motor.omega_sync * 0.998) == pytest.approx(1.7e3, rel=0.03)
    slips = [i / 1000 for i in range(1, 600)]
    torques = [motor.steady_state_torque(motor.omega_sync * (1 - s)) for s in slips]
    assert max(torques) == pytest.approx(66e3, rel=0.02)
    assert slips[torques.index(max(torques))] == pytest.approx(0.2, abs=0.03)
    assert motor.steady_state_torque(motor.omega_sync * 1.01) < 0  # generating above synchronous speed
    assert motor.leakage_factor == pytest.approx(0.030, abs=5e-4)


def test_power_balance_identity_of_park_equations():
    """iᵀ(u − L di/dt) = Rs|i_s|² + Rr|i_r|² + ω·M_s: the speed terms of R(ω) do exactly the torque's work."""
    motor = InductionMotor()
    currents = (120.0, -80.0, -60.0, 95.0)
    omega, t = 90.0, 0.0123
    didt = motor.derivatives(t, currents, omega)
    L = motor.inductance_matrix()
    L_didt = [sum(L[r][c] * didt[c] for c in range(4)) for r in range(4)]
    ua = math.sqrt(1.5) * motor.U * math.cos(2 * math.pi * motor.f_supply * t)
    ub = math.sqrt(1.5) * motor.U * math.sin(2 * math.pi * motor.f_supply * t)
    u = (ua, ub, 0.0, 0.0)
    lhs = sum(i * (ui - ld) for i, ui, ld in zip(currents, u, L_didt))
    ia, ib, ird, irq = currents
    rhs = motor.Rs * (ia ** 2 + ib ** 2) + motor.Rr * (ird ** 2 + irq ** 2) + omega * motor.torque(currents)
    assert lhs == pytest.approx(rhs, rel=1e-12)
    assert motor.power(t, currents) == pytest.approx(ua * ia + ub * ib, rel=1e-15)


def test_torque_formula_is_eq6():
    motor = InductionMotor()
    ia, ib, ird, irq = 10.0, 20.0, -30.0, 40.0
    assert motor.torque((ia, ib, ird, irq)) == pytest.approx(3 * 4 * 0.0412 * (ib * ird - ia * irq) / 2, rel=1e-14)


@pytest.mark.parametrize("kwargs, words", [
    (dict(Ls=0.03), "not positive definite"),
    (dict(Rs=0.0), "motor.Rs"),
    (dict(Lm=-0.01), "motor.Lm"),
    (dict(pole_pairs=0), "motor.pole_pairs"),
    (dict(U=float("nan")), "motor.U"),
])
def test_motor_refuses_bad_parameters(kwargs, words):
    with pytest.raises(ValueError, match=words):
        InductionMotor(**kwargs)


def test_a_non_integer_pole_pair_count_is_refused_with_its_bound():
    # an integer field is bounded like a number: the message says both what type and what range
    for bad in (2.5, True, "4", None):
        with pytest.raises(ValueError, match=r"motor\.pole_pairs.*must be an integer.*>= 1"):
            InductionMotor(pole_pairs=bad)
    with pytest.raises(ValueError, match=r"motor\.pole_pairs = -2: must be an integer >= 1"):
        InductionMotor(pole_pairs=-2)


def test_the_motor_takes_python_numbers_only():
    # its values go to the numba constants as they are: a float32 would compile a float32 kernel
    np = pytest.importorskip("numpy")
    with pytest.raises(TypeError, match=r"motor\.Lm = np\.float32\(0\.04"):
        InductionMotor(Lm=np.float32(0.0412))
    assert InductionMotor(Lm=np.float64(0.0412)).k == InductionMotor(Lm=0.0412).k


def test_the_motor_table_gives_every_parameter_its_unit_and_source():
    doc = InductionMotor.__doc__
    for name, unit in (("Rs", "Ω"), ("Rr", "Ω"), ("Lm", "H"), ("Ls", "H"), ("Lr", "H"), ("pole_pairs", "–"),
                       ("U", "V"), ("f_supply", "Hz")):
        row = next(line for line in doc.splitlines() if line.startswith(name + " "))
        assert row.split()[1] == unit and "paper Sec. 2" in row
