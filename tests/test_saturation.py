"""Main-flux saturation of the motor (electric.saturation, [motor] saturation = "curve"; issue 22 item 5)."""
import cmath
import math

import numpy as np
import pytest

from electric.motor import InductionMotor, park_didt, park_torque
from electric.saturation import main_flux
from models import DriveParameters, simulate
from models.parameters import ConfigError, loads_config

BASE = InductionMotor()
M = 1.5 * BASE.Lm                      # the linear αβ main inductance
L_SIGMA_S = BASE.Ls - BASE.Lm          # αβ leakages
L_SIGMA_R = BASE.Lr - BASE.Lm
U_AMP = math.sqrt(1.5) * BASE.U
W_E = 2 * math.pi * BASE.f_supply
I0 = U_AMP / abs(BASE.Rs + 1j * W_E * (L_SIGMA_S + M))  # linear no-load magnetising current, by hand

#: a saturating test curve: linear to I0, then bending (a Frohlich-type excess, as runs/saturation.toml)
FRACTIONS = (0.5, 1.0, 1.1, 1.25, 1.5, 2.0, 3.0, 4.0)


def _frohlich(x, knee=1.0, i_c=0.3, l_inf=0.1):
    if x <= knee:
        return M * I0 * x
    e = x - knee
    return M * I0 * (knee + l_inf * e + (1 - l_inf) * e / (1 + e / i_c))


SAT_CURVE = dict(saturation="curve", i_m_curve=[I0 * f for f in FRACTIONS],
                 psi_m_curve=[_frohlich(f) for f in FRACTIONS])
LINEAR_CURVE = dict(saturation="curve", i_m_curve=[I0 * f for f in FRACTIONS],
                    psi_m_curve=[M * I0 * f for f in FRACTIONS])
SHORT = dict(simulation=dict(t_end=0.25, output_dt=5e-4))


def _max_rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


# -- the linear curve is today's motor --------------------------------------------------------------------
def test_linear_curve_right_hand_side_equals_linear_motor():
    lin, sat = BASE.k, InductionMotor(**LINEAR_CURVE).k
    rng = np.random.default_rng(7)
    for _ in range(200):
        i = rng.normal(0.0, 2000.0, 4)
        u = rng.normal(0.0, 3000.0, 2)
        w = rng.uniform(-50.0, 120.0)
        a = np.array(park_didt(u[0], u[1], *i, w, lin))
        b = np.array(park_didt(u[0], u[1], *i, w, sat))
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(a))
        assert park_torque(*i, sat) == pytest.approx(park_torque(*i, lin), rel=1e-9)


def test_linear_curve_run_equals_linear_motor_to_1e9():
    """The direct-on-line start (the paper's initial state), reference RK4: every state column."""
    base = DriveParameters().replace(**SHORT)
    r0 = simulate(base, "reference", progress=False).timeseries
    r1 = simulate(base.replace(motor=LINEAR_CURVE), "reference", progress=False).timeseries
    for col in ("i_s_alpha", "i_s_beta", "i_r_d", "i_r_q", "omega_motor", "omega_wheel_l", "twist", "T_motor"):
        assert _max_rel(r1[col], r0[col]) <= 1e-9, col


# -- the curve ------------------------------------------------------------------------------------------
def test_curve_is_monotone_c1_and_its_inductances_are_its_slope_and_secant():
    k = InductionMotor(**SAT_CURVE).k
    i = np.linspace(1e-3, 6 * I0, 4001)
    f, L_m, L_d = np.array([main_flux(x, k.sat_n, k.sat_i, k.sat_psi, k.sat_d) for x in i]).T
    assert np.all(np.diff(f) > 0)                                    # monotone
    assert np.allclose(L_m * i, f, rtol=1e-12)                       # secant
    delta = 1e-4  # [A]: the slope by central differences
    fd = np.array([(main_flux(x + delta, k.sat_n, k.sat_i, k.sat_psi, k.sat_d)[0]
                    - main_flux(x - delta, k.sat_n, k.sat_i, k.sat_psi, k.sat_d)[0]) / (2 * delta) for x in i])
    assert np.max(np.abs(fd - L_d)) < 1e-6 * M
    for x_node in SAT_CURVE["i_m_curve"][:-1]:             # continuous at the nodes (a C¹ curve)
        below, above = (main_flux(x_node + e, k.sat_n, k.sat_i, k.sat_psi, k.sat_d)[2] for e in (-1e-9, 1e-9))
        assert abs(above - below) < 1e-6 * M
    for x_node, y_node in zip(SAT_CURVE["i_m_curve"], SAT_CURVE["psi_m_curve"]):
        assert main_flux(x_node, k.sat_n, k.sat_i, k.sat_psi, k.sat_d)[0] == pytest.approx(y_node, rel=1e-12)
    assert main_flux(0.0, k.sat_n, k.sat_i, k.sat_psi, k.sat_d)[1] == M  # through the linear inductance


def test_no_load_steady_state_by_hand():
    """At synchronous speed the rotor carries no current and |i_m| = |I_s| solves
    |u| = |I_s|·|Rs + jω_e(L_σs + L_m(|I_s|))|. A two-point curve puts the rated point on its straight
    continuation beyond the last point, ψ = y2 + s·(i − x2): the equation is then a quadratic in |I_s|."""
    x1, x2 = 0.6 * I0, 0.8 * I0
    y1, y2 = M * x1, M * x1 + 0.4 * M * (x2 - x1)
    s = (y2 - y1) / (x2 - x1)            # the last segment's slope, the continuation's
    motor = InductionMotor(saturation="curve", i_m_curve=[x1, x2], psi_m_curve=[y1, y2])
    # ω²·((L_σs + s)·i + (y2 − s·x2))² + Rs²·i² = |u|²
    a_, b_ = L_SIGMA_S + s, y2 - s * x2
    qa = W_E ** 2 * a_ ** 2 + BASE.Rs ** 2
    qb = 2 * W_E ** 2 * a_ * b_
    qc = W_E ** 2 * b_ ** 2 - U_AMP ** 2
    i_hand = (-qb + math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    assert i_hand > x2 and i_hand > 1.02 * I0   # beyond the curve's points, and saturated
    I_s, I_r = motor.steady_state_phasors(motor.omega_sync)
    assert abs(I_r) < 1e-9 * abs(I_s)
    assert abs(I_s) == pytest.approx(i_hand, rel=1e-9)
    L_m = (y2 + s * (i_hand - x2)) / i_hand
    I_hand = U_AMP / (BASE.Rs + 1j * W_E * (L_SIGMA_S + L_m))
    assert abs(I_s - I_hand) < 1e-9 * abs(I_hand)
    # and the dynamic equations hold it: in steady state di/dt = jω_e·i (every vector turns at ω_e)
    t = 0.3
    rot = cmath.exp(1j * W_E * t)
    i_s, i_r = I_s * rot, I_r * rot
    u = U_AMP * rot
    d = park_didt(u.real, u.imag, i_s.real, i_s.imag, i_r.real, i_r.imag, motor.omega_sync, motor.k)
    di_s = 1j * W_E * i_s
    assert abs(complex(d[0], d[1]) - di_s) < 1e-9 * abs(di_s)
    assert abs(complex(d[2], d[3])) < 1e-9 * abs(di_s)


# -- the run: Exudyn's two motor forms against the reference, the energy balance -----------------------
@pytest.fixture(scope="module")
def saturated_runs():
    from models import exudyn_solver
    p = DriveParameters().replace(motor=SAT_CURVE, **SHORT)
    return {"reference": simulate(p, "reference", progress=False),
            "charges": simulate(p, "exudyn-rk4", progress=False),
            "ode1": exudyn_solver.simulate(p, "exudyn-rk4", progress=False, motor="ode1")}


def test_start_passes_the_knee(saturated_runs):
    """The direct-on-line start drives |i_m| past the knee at I0 (only by a few per cent: the start's
    current is leakage current, i_s ≈ −i_r; docs/saturation.md)."""
    ts = saturated_runs["reference"].timeseries
    i_m = np.hypot(ts["i_s_alpha"] + ts["i_r_d"], ts["i_s_beta"] + ts["i_r_q"])
    assert i_m.max() > 1.01 * I0


@pytest.mark.parametrize("form", ["charges", "ode1"])
def test_exudyn_saturated_motor_equals_reference(saturated_runs, form):
    ref, got = saturated_runs["reference"].timeseries, saturated_runs[form].timeseries
    assert len(ref) == len(got)
    for col in ("omega_motor", "T_motor", "i_s_alpha", "i_r_q", "p_el", "twist"):
        assert _max_rel(got[col], ref[col]) < 1e-6, col


STRONG_CURVE = dict(saturation="curve", i_m_curve=[0.3 * I0, 0.6 * I0, 1.5 * I0],
                    psi_m_curve=[0.3 * M * I0, 0.55 * M * I0, 0.9 * M * I0])


def test_saturated_energy_balance():
    """A curve saturated at the operating point (|i_m| ≈ 1.7·I0, L_m ≈ 0.6·M): the electric input equals
    the losses, the creep work and the change of the mechanical and the curve's field energy (models.energy),
    as tightly as the linear motor's (1.3e-6 measured); a torque with 3/2·Lm would miss by far more."""
    from models.energy import energy_balance
    p = DriveParameters().replace(motor=STRONG_CURVE, simulation=dict(t_end=0.1, output_dt=1e-4),
                                  initial=dict(currents="steady-state"))
    ts = simulate(p, "reference", progress=False).timeseries
    assert np.hypot(ts["i_s_alpha"] + ts["i_r_d"], ts["i_s_beta"] + ts["i_r_q"]).min() > 1.5 * I0
    terms = energy_balance(ts, p)
    assert abs(terms["relative_residual"]) < 1e-5


# -- the linearization -----------------------------------------------------------------------------------
def test_linear_curve_jacobian_equals_analytic():
    from models.steady_state import SyncFrameModel, operating_point
    p0 = DriveParameters()
    p1 = p0.replace(motor=LINEAR_CURVE)
    op = operating_point(p0, scan=False)
    J0 = SyncFrameModel(p0).jacobian(op.x)
    J1 = SyncFrameModel(p1).jacobian(op.x)
    assert np.max(np.abs(J1 - J0)) < 1e-6 * np.max(np.abs(J0))


def test_saturated_operating_point_is_an_equilibrium():
    from models.steady_state import SyncFrameModel, operating_point
    p = DriveParameters().replace(motor=dict(SAT_CURVE, i_m_curve=[0.5 * I0, 0.7 * I0, 1.5 * I0],
                                             psi_m_curve=[0.5 * M * I0, 0.65 * M * I0, 0.9 * M * I0]))
    op = operating_point(p, scan=False)
    f = SyncFrameModel(p).rhs(op.x)
    I = op.x[7:11]
    assert np.hypot(I[0] + I[2], I[1] + I[3]) > 0.7 * I0     # on the bent part of the curve
    assert np.max(np.abs(f[7:11])) < 1e-8 * np.max(np.abs(I)) * W_E


# -- bad input, refused before the run with the value and what is allowed --------------------------------
@pytest.mark.parametrize("motor, words", [
    (dict(saturation="curve", i_m_curve=[50.0, 40.0], psi_m_curve=[50 * M, 60 * M]),
     ("i_m_curve[1] = 40.0", "rise strictly", "monotonic")),
    (dict(saturation="curve", i_m_curve=[50.0, 100.0], psi_m_curve=[50 * M, 40 * M]),
     ("psi_m_curve[1]", "monotonic")),
    (dict(saturation="curve", i_m_curve=[50.0, 100.0], psi_m_curve=[50 * 0.9 * M, 95 * M]),
     ("linear main inductance", "0.0618", "low current")),
    (dict(saturation="curve", i_m_curve=[50.0], psi_m_curve=[]), ("1 currents but 0 fluxes",)),
    (dict(saturation="curve"), ("0 points", "1 to 11")),
    (dict(i_m_curve=[50.0], psi_m_curve=[50 * M]), ("saturation = \"linear\"",)),
    (dict(saturation="curve", i_m_curve=["a"], psi_m_curve=[1.0]), ("list of numbers",)),
])
def test_bad_curve_refused_with_value_and_what_is_allowed(motor, words):
    lines = ["[motor]"] + [f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"' for k, v in motor.items()]
    with pytest.raises(ConfigError) as err:
        loads_config("\n".join(lines).replace("'", '"'))
    for w in words:
        assert w in str(err.value), (w, str(err.value))


def test_saturation_choice_refused_by_name():
    with pytest.raises(ConfigError, match="linear"):
        loads_config('[motor]\nsaturation = "curved"')


def test_foc_plant_saturates_in_reference_and_exudyn_alike():
    """Under FOC the plant saturates (the controller's model stays linear): the reference FOC kernel and Exudyn's
    charges form with the controller's held voltage agree to 1e-6."""
    from pathlib import Path
    from models import load_config
    root = Path(__file__).resolve().parents[1]
    p = load_config(root / "runs" / "foc.toml", ["simulation.t_end=0.05"]).replace(motor=STRONG_CURVE)
    ref = simulate(p, "reference", progress=False).timeseries
    got = simulate(p, "exudyn-rk4", progress=False).timeseries
    i_m = np.hypot(ref["i_s_alpha"] + ref["i_r_d"], ref["i_s_beta"] + ref["i_r_q"])
    assert i_m.max() > 0.6 * I0  # on the bent part of the strong curve
    for col in ("omega_motor", "T_motor", "i_s_alpha", "i_r_q"):
        assert _max_rel(got[col], ref[col]) < 1e-6, col
