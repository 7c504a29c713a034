"""The creep-force lag that follows the law's slope (issue 21, item 3: ``track.relaxation = "slope"``):

    (L(s)/V̄)·dT/dt + T = r·μ(s, w)·N,   L(s) = L0·max(μ'(s)/μ'_0, φ),   μ' = ∂μ/∂s + V̄·∂μ/∂w

(Kalker's linear theory: the relaxation length is the creep coefficient over the contact's stiffness,
docs/contact.md). Checked against finite differences of the law, closed forms in the linear range, the
constant-L lag where the two must coincide, and the Exudyn model."""
import math

import numpy as np
import pytest
from finite_difference import sync_frame_jacobians

from models import ConfigError, adhesion, loads_config, simulate
from models.analysis import stability as st
from models.contact import contact_tables, origin_slope, regularized_mu, regularized_slope, slope_relaxation_length
from models.timeseries import STATES

SLOPE = ['track.relaxation="slope"']
SHORT = ["simulation.t_end=0.25", "simulation.output_dt=5e-4", 'initial.currents="steady-state"',
         "initial.twist0=1e-4"]
COLUMNS = STATES + ("T_creep_l", "T_creep_r", "slip_l", "slip_r", "T_motor")


# -- the length itself --------------------------------------------------------------------------------
@pytest.mark.parametrize("adhesion_set, s_reg", [("dry", 0.0025), ("polach-dry", 0.0), ("polach-wet", 0.002)])
def test_slope_is_the_creep_derivative_of_the_contact_law_at_the_vehicle_speed(adhesion_set, s_reg):
    """μ' against a central difference of the (regularized) law along the creep at a fixed V: w = s·V̄."""
    law = adhesion.make_law(adhesion_set, 47.4e3)
    V = 5.78
    for s in (0.0005, 0.01, 0.05, 0.2, 0.6):
        h = 1e-7
        fd = (regularized_mu(law.kind, s + h, (s + h) * V, law.coefficients, s_reg, V)
              - regularized_mu(law.kind, s - h, (s - h) * V, law.coefficients, s_reg, V)) / (2 * h)
        got = regularized_slope(law.kind, s, s * V, law.coefficients, s_reg, V)
        assert got == pytest.approx(fd, rel=1e-6, abs=1e-6), s


def test_length_is_L0_at_zero_creep_and_the_floor_where_the_law_saturates():
    law = adhesion.make_law("polach-dry", 47.4e3)
    L0, floor, V = 0.005, 0.05, 5.78
    mu0 = origin_slope(law, 0.0)
    # Polach's initial slope, (2/π)·(k_A + k_S)·(2/3)·C·π·a²·b/Q (Polach 2005, small-ε limit), by hand
    C = 0.375 * 8.0e10 / 0.006 * 4.12
    assert mu0 == pytest.approx((2 / math.pi) * (1.0 + 0.4) * (2 / 3) * C * math.pi * 0.006 ** 2 * 0.005 / 47.4e3,
                                rel=1e-12)

    def L(s):
        return slope_relaxation_length(regularized_slope(law.kind, s, s * V, law.coefficients, 0.0, V), L0, mu0,
                                       floor)
    assert L(1e-9) == pytest.approx(L0, rel=1e-6)
    assert L(1e-3) < L0  # the slope falls from the origin on
    # beyond the peak the slope is negative: the floor; far out it is ~0 (saturated): the floor
    for s in (0.05, 0.2, 1.0, 5.0):
        assert L(s) == floor * L0
    # Kalker's form: L·k_c = ∂F/∂s with one contact stiffness k_c = N·μ'_0/L0, wherever above the floor
    for s in (1e-4, 1e-3, 3e-3):
        slope = regularized_slope(law.kind, s, s * V, law.coefficients, 0.0, V)
        assert slope / mu0 > floor
        assert L(s) * (47.4e3 * mu0 / L0) == pytest.approx(47.4e3 * slope, rel=1e-12)


def test_bad_relaxation_options_are_refused_with_the_key_and_value():
    with pytest.raises(ConfigError, match="relaxation"):
        loads_config("", ['track.relaxation="slopes"'])
    for bad in ("0", "1.5", "-0.1"):
        with pytest.raises(ConfigError, match="relaxation_floor"):
            loads_config("", [f"track.relaxation_floor={bad}"])


def test_a_floor_rk4_cannot_step_is_refused_before_the_run():
    """L0 = 2 mm, φ = 0.05 at V = 5.78 m/s: V/(φ·L0) = 57800 1/s, h·rate = 5.78 > 2.785 (RK4's real-axis
    limit): refused naming the key, with the smallest floor allowed (h·V/(2.785·L0) = 0.1038). The
    package's step check from the operating point's eigenvalues (docs/hardening.md) refuses it too; the
    contact's own check also covers a run-up from standstill, whose operating point is slow."""
    p = loads_config("", ["track.relaxation_length=0.002"] + SLOPE)
    with pytest.raises(ConfigError, match=r"track.relaxation_floor = 0.05.*relaxation_floor >= 0.104"):
        contact_tables(p)
    with pytest.raises(ConfigError, match="simulation.h"):
        simulate(p, "reference", progress=False)
    standstill = loads_config("", ["track.V=0", "vehicle.mass=20e3", "track.relaxation_length=0.002",
                                   "control.speed_control=true", "control.v_ref=6"] + SLOPE)
    with pytest.raises(ConfigError, match=r"at V = 6 m/s"):
        contact_tables(standstill)
    contact_tables(p.replace(track={"relaxation_floor": 0.12}))  # steppable
    contact_tables(p.replace(simulation={"solver": "exudyn-implicit"}))  # no such limit


def test_constant_is_the_default_and_tables_carry_the_slope_form_only_when_asked():
    p = loads_config("", ["track.relaxation_length=0.005"])
    assert p.track.relaxation == "constant"
    assert contact_tables(p).relax_slope == 0.0
    assert contact_tables(p.replace(track={"relaxation": "slope"})).relax_slope == 1.0


# -- the linear range: the slope form is the first-order lag of L0 ---------------------------------
LINEAR = ["track.relaxation_length=0.005", "track.creep_regularization=0.01", "track.s0=0.002"]


def test_in_the_linear_range_the_slope_form_is_the_constant_lag():
    """On Eq. (4)'s regularized part μ = μ(s_r)·s/s_r the slope is μ'_0 exactly, so L = L0: the two modes
    must give the same run to round-off (the creep stays below s_r = 0.01 here: checked)."""
    p = loads_config("", LINEAR + SHORT)
    a = simulate(p, "reference", progress=False).timeseries
    b = simulate(p.replace(track={"relaxation": "slope"}), "reference", progress=False).timeseries
    assert np.max(np.abs(a["slip_l"])) < 0.01 and np.max(np.abs(a["slip_r"])) < 0.01
    for col in COLUMNS:
        scale = max(np.max(np.abs(a[col])), 1e-9)
        assert np.max(np.abs(a[col] - b[col])) <= 1e-12 * scale, col


def _cubic_root(p, dmu, L):
    """The axle mode of equal wheels with the lag of length L: the root of (I·λ² + c2·λ + k2)·(τλ + 1) +
    c_creep·λ = 0 with positive imaginary part, τ = L/V, c_creep = r²·N·μ'/V."""
    d = p.drivetrain
    c_creep, tau = p.wheel_radius("l") ** 2 * p.wheel_normal_force("l") * dmu / p.V, L / p.V
    roots = np.roots([d.I_kl * tau, d.I_kl + d.c2 * tau, d.c2 + d.k2 * tau + c_creep, d.k2])
    return roots[np.argmax(roots.imag)]


def test_in_the_linear_range_the_axle_mode_is_the_closed_form_cubic():
    """(I·λ² + c2·λ + k2)·(τλ + 1) + c_creep·λ = 0, τ = L0/V (tests/test_contact.py's closed form), with the
    slope form at a creep on the regularized part."""
    p = loads_config("", LINEAR + SLOPE)
    axle = st.axle_mode(st.modes(p, st.operating_point(p)))
    lam = _cubic_root(p, p.adhesion_law().mu(0.01, 0.0) / 0.01, 0.005)
    assert axle.growth_rate == pytest.approx(lam.real, rel=1e-5)
    assert axle.frequency_Hz == pytest.approx(lam.imag / (2 * math.pi), rel=1e-8)


def test_on_the_falling_branch_the_axle_mode_is_the_cubic_with_the_floor():
    """At s0 = 0.2 on the dry Eq. (4) curve the slope is negative: L = φ·L0, and the axle mode is the cubic
    with τ = φ·L0/V (the creep's slope from a central difference of the law)."""
    p = loads_config("", ["track.relaxation_length=0.005"] + SLOPE)
    op = st.operating_point(p)
    axle = st.axle_mode(st.modes(p, op))
    law, h = p.adhesion_law(), 1e-7
    dmu = (law.mu(op.creep_l + h, 0.0) - law.mu(op.creep_l - h, 0.0)) / (2 * h)
    assert dmu < 0
    lam = _cubic_root(p, dmu, p.track.relaxation_floor * 0.005)
    assert axle.growth_rate == pytest.approx(lam.real, rel=1e-5)


@pytest.mark.parametrize("extra", [["track.relaxation_length=0.005", 'track.adhesion="polach-dry"', "track.s0=0.05"],
                                   ["track.relaxation_length=0.004", "vehicle.mass=20e3", "wheelset.r_r=0.455",
                                    "track.creep_regularization=0.3", "track.s0=0.1"]],
                         ids=["polach", "all"])
def test_jacobian_with_the_slope_form_matches_finite_differences(extra):
    op, J, Jn = sync_frame_jacobians(loads_config("", extra + SLOPE))
    assert np.max(np.abs(J - Jn)) < 1e-6 * np.max(np.abs(J))


# -- the reference and Exudyn -----------------------------------------------------------------------
FEATURES = {
    "polach falling branch": ["track.relaxation_length=0.005", 'track.adhesion="polach-dry"'],
    "combined": ["wheelset.r_r=0.455", 'track.adhesion_r="polach-dry"', "track.relaxation_length=0.005",
                 "track.creep_regularization=0.002", "vehicle.mass=20e3", "vehicle.resistance_a=4000",
                 'track.patches=[{start=0.6, length=0.4, adhesion="polach-wet"}]'],
}


def _agree(p, tol):
    ref = simulate(p, "reference", progress=False).timeseries
    exu = simulate(p, "exudyn-rk4", progress=False).timeseries
    assert len(ref) == len(exu)
    for col in COLUMNS:
        a, b = ref[col], exu[col]
        scale = max(np.max(np.abs(a)), 1e-9)
        assert np.max(np.abs(a - b)) <= tol * scale, (col, np.max(np.abs(a - b)) / scale)
    return ref


@pytest.mark.parametrize("feature", list(FEATURES))
def test_exudyn_equals_reference_with_the_slope_form(feature):
    ref = _agree(loads_config("", FEATURES[feature] + SLOPE + SHORT), 1e-6)
    assert np.max(ref["slip_l"]) > 0.1  # the run reaches the saturated branch, where the floor acts


def test_symbolic_and_python_contact_functions_agree_with_the_slope_form():
    from models import exudyn_solver
    p = loads_config("", FEATURES["combined"] + SLOPE + ["simulation.t_end=0.1", 'initial.currents="steady-state"'])
    a = exudyn_solver.simulate(p, progress=False, creep_function="symbolic").timeseries.without("T_ref")
    b = exudyn_solver.simulate(p, progress=False, creep_function="python").timeseries.without("T_ref")
    assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(a))


def test_a_registered_law_without_a_symbolic_slope_runs_the_slope_form():
    """The test law of tests/test_law_registry.py has ``scalar_dmu`` but no ``symbolic_dmu``: Exudyn's
    contact differentiates its symbolic μ (``AdhesionLaw.symbolic_slope``), the reference its scalar_dmu."""
    from test_law_registry import AtanLaw
    assert AtanLaw.symbolic_dmu is None
    adhesion.register(AtanLaw)
    try:
        p = loads_config("", ['track.adhesion="atan-dry"', "track.relaxation_length=0.005", "track.s0=0.05"]
                         + SLOPE + SHORT)
        _agree(p, 1e-6)
    finally:
        adhesion.unregister(AtanLaw)


# -- what the floor changes ---------------------------------------------------------------------------
def test_the_axle_mode_barely_depends_on_the_floor():
    """On the falling branch L = φ·L0; φ from 0.025 to 0.1 moves the base case's axle-mode growth rate by
    less than 1 % and its frequency by less than 0.05 Hz (the floor's lag, ωτ ≤ 0.08, is far from the mode),
    the tolerance docs/contact.md states; as φ → 0 the mode tends to the instantaneous law's."""
    rates, freqs = [], []
    for floor in (0.025, 0.05, 0.1):
        p = loads_config("", ["track.relaxation_length=0.005", f"track.relaxation_floor={floor}"] + SLOPE)
        axle = st.axle_mode(st.modes(p))
        rates.append(axle.growth_rate)
        freqs.append(axle.frequency_Hz)
    assert max(rates) - min(rates) < 0.01 * abs(rates[1])
    assert max(freqs) - min(freqs) < 0.05
    instantaneous = st.axle_mode(st.modes(loads_config("", [])))
    assert abs(instantaneous.growth_rate - rates[0]) < abs(instantaneous.growth_rate - rates[2])
    assert instantaneous.growth_rate == pytest.approx(rates[0], rel=1e-3)
    # the constant L of 5 mm, against which the slope form is compared: it lowers the rate by 40 %
    constant = st.axle_mode(st.modes(loads_config("", ["track.relaxation_length=0.005"])))
    assert constant.growth_rate < 0.6 * rates[1]


def test_a_vehicle_of_four_drives_runs_the_slope_form_as_the_reference_does():
    """The vehicle kernel (models.vehicle_reference) and Exudyn's vehicle with the slope-following lag, load
    transfer and a wet axle (tests/test_vehicle.py's Bo'Bo')."""
    from test_vehicle import _max_rel, bobo
    from models.vehicle import simulate_vehicle
    v = bobo("true", "polach-dry", "polach-wet", 0.005, extra=['track.relaxation="slope"'])
    assert all(p.track.relaxation == "slope" for p in v.axles)
    r, e = simulate_vehicle(v, "reference"), simulate_vehicle(v, "exudyn-rk4")
    assert r.timeseries.columns == e.timeseries.columns
    assert _max_rel(e.timeseries.data, r.timeseries.data, r.timeseries.columns) < 1e-6
    # and it is not the constant lag's run
    c = simulate_vehicle(bobo("true", "polach-dry", "polach-wet", 0.005), "reference")
    assert _max_rel(c.timeseries.data, r.timeseries.data, r.timeseries.columns) > 1e-3


def test_a_vehicle_that_outruns_the_steppable_lag_is_warned_of_with_the_time():
    """Without a speed controller the speed is not known before the run: the run warns from the first time
    V exceeds RK4's limit 2.785·φ·L0/h (hand calculation: 2.785 × 0.05 × 5 mm / 0.1 ms = 6.9625 m/s)."""
    import warnings

    from models import load_config
    from models.checks import DriveWarning
    from models.contact import lag_unsteppable_from
    from models.simulate import simulate
    p = load_config("runs/readhesion_wet_patch.toml", [
        "track.V=6.8", 'track.relaxation="slope"', "track.patches=[]", "vehicle.mass=2000.0",
        "simulation.t_end=0.3", "simulation.h=1e-4"])
    t_first, V_limit = lag_unsteppable_from(p, np.array([0.0, 1.0, 2.0]), np.array([6.96, 6.9626, 7.0]))
    assert t_first == 1.0 and V_limit == pytest.approx(6.9625, rel=1e-12)
    assert lag_unsteppable_from(p.replace(track={"relaxation": "constant"}), np.array([0.0]), np.array([9.0])) is None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = simulate(p, progress=False)
    t_from = r.extra["lag_unsteppable_from_s"]
    V = r.timeseries["V"]
    first = int(np.argmax(V > 6.9625))
    assert V[-1] > 6.9625 and t_from == pytest.approx(r.timeseries["t"][first])
    assert any(issubclass(w.category, DriveWarning) and f"from t = {t_from:.4g} s" in str(w.message) for w in caught)
