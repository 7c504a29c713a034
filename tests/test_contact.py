"""The wheel–rail contact per wheel (issue 10): unequal wheels, creep relaxation, laws through zero
creep, adhesion patches and the vehicle mass, against hand calculations, closed forms, conservation
laws and the Exudyn model."""
import math

import numpy as np
import pytest
from finite_difference import sync_frame_jacobians

from models import ConfigError, DriveParameters, loads_config, simulate
from models.analysis import stability as st
from models.contact import regularized_mu, running_resistance
from models.energy import energy_balance, vehicle_balance
from models.initial import initial_state
from models.timeseries import STATES

MAGNETISED = dict(currents="steady-state", twist0=1e-5)


# -- the laws ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("adhesion", ["dry", "wet", "polach-dry"])
def test_regularized_law_is_linear_below_s_r_and_continuous_at_it(adhesion):
    p = loads_config("", [f'track.adhesion="{adhesion}"'])
    law = p.adhesion_law("l")
    s_r, V = 0.01, 5.0
    mu_r = law.mu(s_r, s_r * V)
    for s in (-0.009, -1e-5, 0.0, 1e-6, 0.005):
        assert regularized_mu(law.kind, s, s * V, law.coefficients, s_r, V) == pytest.approx(mu_r * s / s_r, abs=1e-15)
    # continuous at ±s_r, and the law itself outside
    for s in (s_r, -s_r, 0.02, -0.3):
        assert regularized_mu(law.kind, s, s * V, law.coefficients, s_r, V) == law.mu(s, s * V)
    eps = 1e-12
    assert regularized_mu(law.kind, s_r - eps, (s_r - eps) * V, law.coefficients, s_r, V) == pytest.approx(mu_r, rel=1e-9)


def test_running_resistance_is_davis_above_the_regularization_speed():
    a, b, c, v_min = 3000.0, 40.0, 5.0, 0.1
    for V in (0.5, 10.0, 40.0):
        assert running_resistance(V, a, b, c, v_min) == pytest.approx(a + b * V + c * V * V, rel=1e-14)
    assert running_resistance(-10.0, a, b, c, v_min) == pytest.approx(-(a + b * 10 + c * 100), rel=1e-14)
    assert running_resistance(0.0, a, b, c, v_min) == 0.0  # a vehicle at rest feels no push backwards


# -- per-wheel parameters ------------------------------------------------------------------------------
def test_per_wheel_values_override_the_common_ones():
    p = loads_config("", ["wheelset.r_r=0.455", "wheelset.Q_l=42e3", 'track.adhesion_r="wet"'])
    assert p.wheel_radius("l") == 0.46 and p.wheel_radius("r") == 0.455
    assert p.wheel_normal_force("l") == pytest.approx(42e3 + 750 * 9.81)
    assert p.wheel_normal_force("r") == pytest.approx(40e3 + 750 * 9.81)
    assert p.adhesion_law("r").name == "wet" and p.adhesion_law("l").name == "dry"
    assert not p.symmetric_wheels and DriveParameters().symmetric_wheels
    # s0 refers to the mean radius
    assert p.V == pytest.approx(0.5 * (0.46 + 0.455) * p.omega_wheel_nominal / 1.2)


@pytest.mark.parametrize("override, words", [
    ("track.relaxation_length=-0.001", "track.relaxation_length = -0.001"),
    ("track.creep_regularization=-1e-3", "track.creep_regularization = -0.001"),
    ("track.creep_regularization=2.0", "must be in [0, 1)"),
    ("wheelset.r_l=0", "wheelset.r_l = 0"),
    ("wheelset.r_l=-0.4", "wheelset.r_l = -0.4"),
    ('track.adhesion_l="dri"', "did you mean 'dry'"),
    ("vehicle.mass=-1", "vehicle.mass = -1"),
    ("vehicle.resistance_a=-100", "vehicle.resistance_a = -100"),
    ("track.patches=[{start=1.0, adhesion=\"wet\"}]", "'length' is missing"),
    ("track.patches=[{start=1.0, length=5.0, adhesion=\"wet\", wheels=\"middle\"}]", "allowed: both, left, right"),
    ("track.V=0", "needs a vehicle mass"),
])
def test_bad_contact_input_is_refused_with_the_key_and_value(override, words):
    with pytest.raises(ConfigError) as exc:
        loads_config("", [override])
    assert words in str(exc.value)


# -- the initial state ------------------------------------------------------------------------------
def test_relaxed_creep_torques_start_in_equilibrium_with_the_initial_creep():
    p = loads_config("", ["track.relaxation_length=0.005", "wheelset.r_r=0.455"])
    y = initial_state(p)
    for side, j, col in (("l", 6, 12), ("r", 7, 13)):
        r, N, V = p.wheel_radius(side), p.wheel_normal_force(side), p.V
        s = (r * y[j] - V) / V
        assert y[col] == pytest.approx(r * N * p.adhesion_law(side).mu(s, s * V), rel=1e-14)


def test_rolling_start_has_no_creep_and_standstill_is_all_at_rest():
    p = loads_config("", ['initial.state="rolling"', "track.V=3.0", "vehicle.mass=20e3", "wheelset.r_r=0.45",
                          'track.adhesion="polach-dry"'])
    y = initial_state(p)
    assert p.wheel_radius("l") * y[6] == pytest.approx(3.0) and p.wheel_radius("r") * y[7] == pytest.approx(3.0)
    assert abs(y[12]) < 1e-9 and abs(y[13]) < 1e-9  # Polach's law passes through zero
    # the dry law of Eq. (4) jumps to 0.3 at s = 0⁺: the creep torque starts at r·0.3·N, as printed
    dry = loads_config("", ['initial.state="rolling"', "track.V=3.0", "vehicle.mass=20e3"])
    assert initial_state(dry)[12] == pytest.approx(0.46 * 0.3 * dry.wheel_normal_force("l"), rel=1e-12)
    q = loads_config("", ['initial.state="rolling"', "track.V=0", "vehicle.mass=20e3"])
    assert all(v == 0.0 for v in initial_state(q)[4:8])


# -- Exudyn against the reference with every feature ----------------------------------------------
FEATURES = {
    "unequal wheels": ["wheelset.r_r=0.455", "wheelset.Q_l=43e3", "drivetrain.I_kr=81.9", 'track.adhesion_r="polach-dry"'],
    "relaxation": ["track.relaxation_length=0.005"],
    "regularization": ["track.creep_regularization=0.01", "track.s0=0.004"],
    "vehicle": ["vehicle.mass=20e3", "vehicle.resistance_a=4000", "vehicle.resistance_b=50", "vehicle.resistance_c=6"],
    "patch": ['track.patches=[{start=0.3, length=0.5, adhesion="wet", wheels="left"}]'],
    "combined": ["wheelset.r_r=0.455", "drivetrain.I_kr=81.9", 'track.adhesion_r="polach-dry"',
                 "track.relaxation_length=0.005", "track.creep_regularization=0.002", "vehicle.mass=20e3",
                 "vehicle.resistance_a=4000", "vehicle.resistance_c=6",
                 'track.patches=[{start=0.6, length=0.4, adhesion="wet"}]'],
}


@pytest.mark.parametrize("feature", list(FEATURES))
def test_exudyn_equals_reference_with_contact_features(feature):
    p = loads_config("", FEATURES[feature] + ["simulation.t_end=0.25", "simulation.output_dt=5e-4",
                                              'initial.currents="steady-state"', "initial.twist0=1e-4"])
    ref = simulate(p, "reference", progress=False).timeseries
    exu = simulate(p, "exudyn-rk4", progress=False).timeseries
    assert len(ref) == len(exu)
    for col in STATES + ("T_creep_l", "T_creep_r", "slip_l", "slip_r", "T_motor"):
        a, b = ref[col], exu[col]
        scale = max(np.max(np.abs(a)), 1e-9)
        assert np.max(np.abs(a - b)) <= 1e-6 * scale, (col, np.max(np.abs(a - b)) / scale)


def test_symbolic_and_python_contact_functions_agree():
    from models import exudyn_solver
    p = loads_config("", FEATURES["combined"] + ["simulation.t_end=0.1", 'initial.currents="steady-state"'])
    a = exudyn_solver.simulate(p, progress=False, creep_function="symbolic").timeseries
    b = exudyn_solver.simulate(p, progress=False, creep_function="python").timeseries
    d = a.without("T_ref")  # all but T_ref, which the line supply does not have (NaN)
    assert np.max(np.abs(d - b.without("T_ref"))) <= 1e-9 * np.max(np.abs(d))
    assert np.all(np.isnan(a["T_ref"])) and np.all(np.isnan(b["T_ref"]))


def test_a_wet_patch_acts_only_while_the_wheel_is_on_it():
    """V = 5.78 m/s, a wet patch under the left wheel from 1 m to 2 m: the left creep torque follows the
    wet law exactly between t = 1/V and 2/V, the dry law elsewhere."""
    p = loads_config("", ['track.patches=[{start=1.0, length=1.0, adhesion="wet", wheels="left"}]',
                          "simulation.t_end=0.5", 'initial.currents="steady-state"'])
    ts = simulate(p, "reference", progress=False).timeseries
    V, r, N = p.V, p.wheel_radius("l"), p.wheel_normal_force("l")
    on = (ts["x_vehicle"] >= 1.0) & (ts["x_vehicle"] < 2.0)
    assert on.sum() > 50 and (~on).sum() > 50
    wet, dry = loads_config("", ['track.adhesion="wet"']).adhesion_law(), p.adhesion_law()
    for i in np.nonzero(on)[0][::20]:
        s = ts["slip_l"][i]
        assert ts["T_creep_l"][i] == pytest.approx(r * N * wet.mu(s, s * V), rel=1e-12)
    for i in np.nonzero(~on)[0][::40]:
        s = ts["slip_l"][i]
        assert ts["T_creep_l"][i] == pytest.approx(r * N * dry.mu(s, s * V), rel=1e-12)
        s = ts["slip_r"][i]
        assert ts["T_creep_r"][i] == pytest.approx(r * N * dry.mu(s, s * V), rel=1e-12)
    assert np.allclose(ts["x_vehicle"], V * ts.t, rtol=1e-12)


# -- conservation laws -------------------------------------------------------------------------------
@pytest.mark.parametrize("feature", ["relaxation", "vehicle", "combined"])
def test_energy_balance_closes_with_relaxation_and_vehicle(feature):
    p = loads_config("", FEATURES[feature] + ["simulation.t_end=0.4", "simulation.output_dt=1e-4",
                                              'initial.currents="steady-state"'])
    result = simulate(p, "reference", progress=False)
    terms = energy_balance(result.timeseries, p)
    assert abs(terms["relative_residual"]) < 2e-4, terms
    assert result.E_el == pytest.approx(terms["electric_input"], rel=1e-4)
    # the contact dissipates on the falling branch too: T_i and the slip velocity have the same sign
    assert terms["contact_dissipation"] > 0


@pytest.mark.parametrize("solver", ["reference", "exudyn-rk4"])
def test_vehicle_momentum_and_energy_balance(solver):
    p = loads_config("", FEATURES["vehicle"] + ["track.relaxation_length=0.003", "simulation.t_end=0.6",
                                                "simulation.output_dt=1e-4", 'initial.currents="steady-state"'])
    ts = simulate(p, solver, progress=False).timeseries
    b = vehicle_balance(ts, p)
    assert ts["V"][-1] > ts["V"][0]  # the traction exceeds the resistance: the vehicle accelerates
    assert abs(b["momentum_relative_residual"]) < 1e-5, b
    assert abs(b["energy_relative_residual"]) < 1e-5, b


def test_start_from_standstill_is_finite_and_the_vehicle_moves_off():
    """V = 0 at t = 0, everything at rest, Polach's law (continuous) and the small-speed denominator: the
    motor switched on to the line pulls the vehicle away; no NaN, the creep stays finite."""
    p = loads_config("", ["track.V=0", "vehicle.mass=20e3", "vehicle.resistance_a=2000", 'track.adhesion="polach-dry"',
                          'initial.state="rolling"', "simulation.t_end=0.5"])
    ts = simulate(p, "reference", progress=False).timeseries
    assert np.all(np.isfinite(ts.without("T_ref")))
    assert ts["V"][0] == 0.0 and ts["V"][-1] > 0.05 and np.all(ts["V"] >= -1e-9)
    b = vehicle_balance(ts, p)
    assert abs(b["momentum_relative_residual"]) < 1e-3
    exu = simulate(p, "exudyn-rk4", progress=False).timeseries
    assert np.max(np.abs(exu["V"] - ts["V"])) < 1e-6 * np.max(ts["V"])


# -- stability with the new states --------------------------------------------------------------------
@pytest.mark.parametrize("extra", [["track.relaxation_length=0.005"],
                                   ["vehicle.mass=20e3", "vehicle.resistance_a=4000", "vehicle.resistance_c=6"],
                                   FEATURES["unequal wheels"],
                                   ["track.relaxation_length=0.004", "vehicle.mass=20e3", "wheelset.r_r=0.455",
                                    "track.creep_regularization=0.3", "track.s0=0.1"]],
                         ids=["relaxation", "vehicle", "unequal", "all"])
def test_jacobian_with_contact_states_matches_finite_differences(extra):
    p = loads_config("", extra)
    op, J, Jn = sync_frame_jacobians(p)
    assert np.max(np.abs(J - Jn)) < 1e-6 * np.max(np.abs(J))


@pytest.mark.parametrize("L", [0.002, 0.005, 0.01])
def test_axle_mode_with_relaxation_equals_closed_form(L):
    """Equal wheels, the antisymmetric subspace: I·θ̈ + c2·θ̇ + k2·θ + T = 0 with (L/V)·Ṫ + T = c_creep·θ̇, so
    the axle mode is a root of (I·λ² + c2·λ + k2)·(τ·λ + 1) + c_creep·λ = 0, τ = L/V."""
    p = loads_config("", [f"track.relaxation_length={L}"])
    op = st.operating_point(p)
    axle = st.axle_mode(st.modes(p, op))
    d, V = p.drivetrain, p.V
    law = p.adhesion_law()
    h = 1e-7
    dmu = (law.mu(op.creep_l + h, 0.0) - law.mu(op.creep_l - h, 0.0)) / (2 * h)
    c_creep = p.wheel_radius("l") ** 2 * p.wheel_normal_force("l") * dmu / V
    tau = L / V
    roots = np.roots([d.I_kl * tau, d.I_kl + d.c2 * tau, d.c2 + d.k2 * tau + c_creep, d.k2])
    lam = roots[np.argmax(roots.imag)]
    assert axle.growth_rate == pytest.approx(lam.real, rel=1e-5)
    assert axle.frequency_Hz == pytest.approx(lam.imag / (2 * math.pi), rel=1e-8)
    # relaxation lowers the growth rate: the lag takes the creep's negative damping out of phase
    assert axle.growth_rate < st.axle_mode(st.modes(DriveParameters())).growth_rate


def test_simulated_growth_with_relaxation_matches_eigenvalue():
    from tests.test_stability import _envelope_fit
    p = loads_config("", ["track.relaxation_length=0.005", 'initial.state="operating-point"', "initial.twist0=1e-6",
                          "simulation.t_end=1.5", "simulation.output_dt=1e-4"])
    axle = st.axle_mode(st.modes(p))
    ts = simulate(p, "reference", progress=False).timeseries
    growth, freq = _envelope_fit(ts)
    assert growth == pytest.approx(axle.growth_rate, rel=0.05)
    assert freq == pytest.approx(axle.frequency_Hz, rel=0.01)


# -- the regularized law: no chatter, and the implicit solver passes zero creep ------------------------
def _steepest_creep_response(ts, params):
    """max over consecutive samples of |ΔT_creep| / (r·N·|Δs|): the largest slope dμ/ds the run's creep
    torque showed. A law with a jump shows an unbounded value where the creep crosses zero."""
    r, N = params.wheel_radius("l"), params.wheel_normal_force("l")
    dT = np.abs(np.diff(ts["T_creep_l"]))
    ds = np.abs(np.diff(ts["slip_l"]))
    keep = ds > 0
    return float(np.max(dT[keep] / (r * N * ds[keep])))


@pytest.mark.parametrize("s_r", [0.0025, 0.01])
def test_regularized_law_has_no_jump_in_a_limit_cycle_through_zero_creep(s_r):
    """The saturated dry limit cycle reaches zero creep. With the law as printed the creep torque jumps by
    2·0.3·r·N there, within one step; regularized, its steepest response is the law's steepest slope,
    μ(s_r)/s_r in the linear part (found here on a grid of the law itself, not from the run)."""
    base = ["simulation.t_end=2.0", "simulation.output_dt=1e-4", 'initial.currents="steady-state"']
    p_jump = loads_config("", base)
    p_reg = loads_config("", base + [f"track.creep_regularization={s_r}"])
    jump = simulate(p_jump, "reference", progress=False).timeseries
    smooth = simulate(p_reg, "reference", progress=False).timeseries
    tail = slice(len(jump) // 2, None)
    assert jump["slip_l"][tail].min() < 0.0 < jump["slip_l"][tail].max()  # the cycle crosses zero creep
    law = p_reg.adhesion_law("l")
    grid = np.linspace(-0.6, 0.6, 240001)
    mu = np.array([regularized_mu(law.kind, s, s * p_reg.V, law.coefficients, s_r, p_reg.V) for s in grid])
    steepest_law = float(np.max(np.abs(np.diff(mu) / np.diff(grid))))
    from models.timeseries import TimeSeries
    reg = _steepest_creep_response(TimeSeries(smooth.data[tail]), p_reg)
    raw = _steepest_creep_response(TimeSeries(jump.data[tail]), p_jump)
    assert reg <= 1.001 * steepest_law
    # the printed law's smooth branches are never steeper than their slope at 0⁺ (12.97): the run's
    # response far above it is the jump, passed within one step
    pos = grid[grid > 0]
    raw_law = np.array([law.mu(s, s * p_jump.V) for s in pos])
    steepest_branch = float(np.max(np.abs(np.diff(raw_law) / np.diff(pos))))
    assert raw > 5 * steepest_branch
    assert np.max(np.abs(np.diff(jump["T_creep_l"][tail]))) > 0.9 * 2 * 0.3 * 0.46 * p_jump.wheel_normal_force("l")


def test_implicit_solver_runs_the_limit_cycle_with_a_regularized_law():
    """runs/limit_cycle.toml for 10 s with s_r = 0.005: exudyn-implicit passes zero creep and agrees with
    exudyn-rk4 in the saturated twist amplitude (1 %) and frequency (0.1 %)."""
    from pathlib import Path
    from models import load_config
    from models.timeseries import dominant_frequency, twist_amplitude
    cfg = Path(__file__).resolve().parents[1] / "runs" / "limit_cycle.toml"
    p = load_config(cfg, ["simulation.t_end=10.0", "track.creep_regularization=0.005", "simulation.output_dt=2e-4"])
    rk4 = simulate(p, "exudyn-rk4", progress=False).timeseries
    imp = simulate(p, "exudyn-implicit", progress=False).timeseries
    assert twist_amplitude(imp) == pytest.approx(twist_amplitude(rk4), rel=0.01)
    assert dominant_frequency(imp, fraction=0.5) == pytest.approx(dominant_frequency(rk4, fraction=0.5), rel=1e-3)
