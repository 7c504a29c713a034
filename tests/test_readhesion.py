"""Peak-seeking re-adhesion (issue 21, item 1; ``electric.readhesion``): its load-torque observer against the
model's true creep torque, the peak it finds against an independent scan of laws it was not tuned on, the
issue's wet-patch criteria, the refusals, reference against Exudyn, and the threshold scheme unchanged."""
import math
from pathlib import Path

import numpy as np
import pytest

from electric import readhesion as ra
from electric.traction_control import TS_RA, TractionControl, TractionController, traction_constants
from models import ConfigError, load_config, loads_config, simulate
from models.adhesion import make_law
from models.timeseries import STATES

RUNS = Path(__file__).resolve().parents[1] / "runs"
FOC = ['supply.kind="foc"', "supply.T_s=5e-4"]


# ------------------------------------------------------------------------------------------------
# Independent pieces: Polach's law written out here (Polach, Wear 258 (2005), Eqs. 8, 9, 13, 14) and a rigid
# drivetrain driven by the controller
# ------------------------------------------------------------------------------------------------
def polach_mu(s, V, mu0, A, B, kA, kS, Q, a=0.006, b=0.005, G=8.0e10, c11=4.12):
    """F/Q of Polach's law for s >= 0 at vehicle speed V (slip velocity w = s·V)."""
    mu_w = mu0 * ((1 - A) * math.exp(-B * s * V) + A)
    C = 3.0 / 8.0 * G / a * c11
    eps = 2.0 / 3.0 * C * math.pi * a * a * b / (Q * mu_w) * s
    return 2 * mu_w / math.pi * (kA * eps / (1 + (kA * eps) ** 2) + math.atan(kS * eps))


def scan_peak(mu, s_max=0.5, n=20001):
    """(s, μ) of the largest μ(s) on a grid of (0, s_max]."""
    s = np.linspace(s_max / n, s_max, n)
    m = np.array([mu(x) for x in s])
    return s[np.argmax(m)], m.max()


Q_WHEEL = 40.0e3 + 750.0 * 9.81  # the paper's wheel: Q + m/2·g
CHI, R = 0.16, 0.46


def rigid_drive(mu, V, T_demand=6000.0, t_end=6.0, tau_i=0.0025, **fields):
    """A rigid drivetrain at a held vehicle speed V under the controller: J_m·dω_m/dt = T_m − χ·r·2·Q·μ(s),
    the motor torque T_ref through a first-order lag ``tau_i`` (the current loop). Returns the time, the creep,
    μ and the search's centre per sample."""
    c = TractionControl(T_demand=T_demand, T_max=30000.0, ramp_rate=1e6, readhesion="peak", wheel_radius=R,
                        **fields)
    T_s, n_sub = 5e-4, 10
    ctl = TractionController(c, T_s)
    ctl.reset(T_demand)
    J, h = c.observer_inertia, T_s / n_sub
    w, T_m, s, m = 1.005 * V / (R * CHI), 0.0, 0.0, 0.0
    rows = []
    for k in range(int(round(t_end / T_s))):
        T_ref = ctl.sample(CHI * w, V, w)
        for _ in range(n_sub):
            s = (R * CHI * w - V) / V
            m = mu(s) if s >= 0 else -mu(-s)
            T_m += h * (T_ref - T_m) / tau_i
            w += h * (T_m - CHI * R * 2 * Q_WHEEL * m) / J
        rows.append((k * T_s, s, m, ctl.state[TS_RA + ra.RA_CENTRE]))
    return np.array(rows)


POLACH_SETS = {  # none of them the wet set the defaults were chosen on
    "Polach dry (2005)": dict(mu0=0.55, A=0.40, B=0.60, kA=1.00, kS=0.40),
    "low friction": dict(mu0=0.20, A=0.30, B=0.40, kA=0.15, kS=0.08),
    "wet, slower fall": dict(mu0=0.40, A=0.50, B=0.30, kA=0.60, kS=0.20),
}


POLACH_WET = dict(mu0=0.30, A=0.40, B=0.20, kA=0.30, kS=0.10)  # Polach (2005), Table 2: the wet patch's


def eq4_wet(s):
    """The paper's Eq. (4), wet set of Table 1 (MODEL-NOTES 7), for s >= 0."""
    return 0.3 * (-2.0 + math.exp(-s) + math.tanh(25.0 * s) / 2 + 1.25 * math.atan(1.0 * s) + math.exp(-0.5 * s))


def eq4_dry(s):
    """Eq. (4), dry set."""
    return 0.3 * (-1.0 + math.exp(-s) + math.tanh(100.0 * s) / 2 + 1.75 * math.atan(0.7 * s) + math.exp(-7.0 * s))


LAWS = [(f"{name}, V={V:g}", (lambda s, V=V, c=c: polach_mu(s, V, Q=Q_WHEEL, **c)), V)
        for name, c in POLACH_SETS.items() for V in (2.0, 6.0)] + \
       [("Eq. (4) wet, V=4", eq4_wet, 4.0), ("Eq. (4) dry, V=4", eq4_dry, 4.0)]


@pytest.mark.parametrize("name, mu, V", LAWS, ids=[x[0] for x in LAWS])
def test_the_search_finds_the_peak_of_laws_it_was_not_tuned_on(name, mu, V):
    """Held speed, demand far above the peak: over the last second the wheel uses >= 97 % of the peak μ, and the
    mean creep lies within ±40 % of the peak's creep (the law's own scan: the curves are flat near the top, so
    the creep is the looser of the two)."""
    s_pk, mu_pk = scan_peak(mu)
    a = rigid_drive(mu, V)
    last = a[a[:, 0] > a[-1, 0] - 1.0]
    assert last[:, 2].mean() >= 0.97 * mu_pk, (last[:, 2].mean(), mu_pk)
    assert 0.6 * s_pk <= last[:, 1].mean() <= 1.4 * s_pk, (last[:, 1].mean(), s_pk)


def test_the_search_follows_a_peak_that_moves():
    """From a law peaking at s ≈ 0.11 to one at s ≈ 0.02 (Eq. (4) wet, then dry) the centre follows."""
    switch = {"t": 0.0}

    def mu(s):
        return eq4_wet(s) if switch["t"] < 3.0 else eq4_dry(s)
    c = TractionControl(T_demand=6000.0, ramp_rate=1e6, readhesion="peak", wheel_radius=R)
    ctl = TractionController(c, 5e-4)
    ctl.reset(6000.0)
    # the same rigid drive as rigid_drive, with the law switched at 3 s
    V, w, T_m, h, centre = 4.0, 1.005 * 4.0 / (R * CHI), 0.0, 5e-5, []
    for k in range(12000):
        switch["t"] = k * 5e-4
        T_ref = ctl.sample(CHI * w, V, w)
        for _ in range(10):
            s = (R * CHI * w - V) / V
            T_m += h * (T_ref - T_m) / 0.0025
            w += h * (T_m - CHI * R * 2 * Q_WHEEL * (mu(s) if s >= 0 else -mu(-s))) / c.observer_inertia
        centre.append(ctl.state[TS_RA + ra.RA_CENTRE])
    s_wet, _ = scan_peak(eq4_wet)
    s_dry, _ = scan_peak(eq4_dry)
    assert abs(centre[5999] - s_wet) < 0.4 * s_wet, (centre[5999], s_wet)
    assert abs(centre[-1] - s_dry) < 0.4 * s_dry, (centre[-1], s_dry)


# ------------------------------------------------------------------------------------------------
# The drive model
# ------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def wet_patch_peak():
    """runs/readhesion_wet_patch.toml with the peak-seeking scheme (reference model), samples every T_s."""
    p = load_config(RUNS / "readhesion_wet_patch.toml", ['control.readhesion="peak"', "simulation.output_dt=5e-4"])
    return p, simulate(p, "reference", progress=False).timeseries


def test_wet_patch_adhesion_use_and_creep_bound(wet_patch_peak):
    """The issue's criteria on the wet patch: after its first 0.5 s, the mean adhesion used >= 90 % of the mean
    peak μ of Polach's wet law (scanned here at each sample's speed); the creep never above twice the peak's."""
    p, ts = wet_patch_peak
    t, x, V = (np.asarray(ts[c]) for c in ("t", "x_vehicle", "V"))
    on = (x >= 4.0) & (x < 24.0)
    keep = on & (t >= t[on][0] + 0.5)
    rows = np.flatnonzero(keep)[::100]
    peaks = np.array([scan_peak(lambda s, v=V[i]: polach_mu(s, v, Q=Q_WHEEL, **POLACH_WET), n=4001) for i in rows])
    used = (np.asarray(ts["T_creep_l"]) + np.asarray(ts["T_creep_r"])) / (R * 2 * Q_WHEEL)
    assert used[rows].mean() >= 0.9 * peaks[:, 1].mean(), (used[rows].mean(), peaks[:, 1].mean())
    assert np.all(np.asarray(ts["slip_l"])[on] <= 2 * peaks[:, 0].min()), POLACH_WET


def test_the_observer_estimates_the_true_creep_torque(wet_patch_peak):
    """The observer run on what the drive measures (rotor speed, T_ref) against the model's creep torques
    χ·(T_creep_l + T_creep_r) through the observer's own low-pass: within 3 % of the mean on the patch."""
    p, ts = wet_patch_peak
    tp = traction_constants(p.control, p.supply.T_s)
    st = np.zeros(len(ra.RA_STATE_NAMES))
    w, T_ref = np.asarray(ts["omega_motor"]), np.asarray(ts["T_ref"])
    est = np.empty(len(w))
    for k in range(len(w)):  # row k: the state at t_k, T_ref the command held since t_(k-1)
        st[ra.RA_TPREV] = T_ref[k]
        est[k] = ra.load_torque_observer(st, 0, tp, w[k], 0.0, k == 0)
    true = p.drivetrain.chi * (np.asarray(ts["T_creep_l"]) + np.asarray(ts["T_creep_r"]))
    lag = np.empty_like(true)  # the true torque through the observer's low-pass, written out here
    lag[0], g = true[0], math.exp(-p.supply.T_s / p.control.observer_time)
    for k in range(1, len(true)):
        lag[k] = true[k] + (lag[k - 1] - true[k]) * g
    x = np.asarray(ts["x_vehicle"])
    on = (x >= 4.0) & (x < 24.0)
    err = np.sqrt(np.mean((est[on] - lag[on]) ** 2))
    assert err <= 0.03 * np.mean(lag[on]), (err, np.mean(lag[on]))


def runup_wet_patch(scheme):
    """runs/readhesion_runup_wet_patch.toml (the issue's run-up with the speed PI, its target above the patch)
    under ``scheme`` (reference model), a row every T_s."""
    p = load_config(RUNS / "readhesion_runup_wet_patch.toml", [f'control.readhesion="{scheme}"',
                                                               "simulation.output_dt=5e-4"])
    return p, simulate(p, "reference", progress=False).timeseries


def patch_criteria(p, ts):
    """The issue's wet-patch criteria worked out here: (mean μ used after the patch's first 0.5 s / mean peak μ
    of Polach's wet law scanned at each sample's speed, the largest creep of either wheel on the whole patch /
    the smallest peak creep there, the patch's rows, the peaks' rows, the scanned (s, μ) peaks)."""
    t, x, V = (np.asarray(ts[c]) for c in ("t", "x_vehicle", "V"))
    on = (x >= 4.0) & (x < 24.0)
    keep = on & (t >= t[on][0] + 0.5)
    rows = np.flatnonzero(on)[::100]
    peaks = np.array([scan_peak(lambda s, v=V[i]: polach_mu(s, v, Q=Q_WHEEL, **POLACH_WET), n=4001) for i in rows])
    used = (np.asarray(ts["T_creep_l"]) + np.asarray(ts["T_creep_r"])) / (R * 2 * Q_WHEEL)
    late = keep[rows]
    use = used[rows][late].mean() / peaks[late, 1].mean()
    creep = np.maximum(np.asarray(ts["slip_l"]), np.asarray(ts["slip_r"]))[on].max() / peaks[:, 0].min()
    return use, creep, on, rows, peaks


def test_runup_wet_patch_the_rail_sets_the_torque_and_the_peak_search_uses_it():
    """The issue's own wet patch (the run-up under the speed PI) with the PI's target above the patch: the rail,
    not the demand, limits the torque there (the PI's command is the full demand while V < v_ref −
    T_demand/kp_speed, the ramp is done, and the demand at the wheels exceeds the law's peak), and the
    peak-seeking scheme meets the issue's criteria (>= 90 % of the peak μ after the patch's first 0.5 s, the creep
    never above twice the peak's) and uses more of the adhesion than the threshold scheme."""
    p, ts = runup_wet_patch("peak")
    use, creep, on, rows, peaks = patch_criteria(p, ts)
    c, t, V = p.control, np.asarray(ts["t"]), np.asarray(ts["V"])
    assert V[on].max() < c.v_ref - c.T_demand / c.kp_speed, V[on].max()
    assert t[on][0] > c.T_demand / c.ramp_rate
    assert c.T_demand / CHI > R * 2 * Q_WHEEL * peaks[:, 1].max()
    assert use >= 0.9, use
    assert creep <= 2.0, creep
    use_threshold, _, _, _, _ = patch_criteria(*runup_wet_patch("threshold"))
    assert use > use_threshold, (use, use_threshold)


@pytest.mark.parametrize("override, words", [
    (["control.vehicle_speed_signal=false"], "needs the creep, and so a vehicle-speed signal"),
    (["control.peak_creep_start=0.5"], "must be in [peak_creep_min, peak_creep_max]"),
])
def test_a_peak_search_without_a_creep_signal_is_refused(override, words):
    with pytest.raises(ConfigError) as exc:
        loads_config("", FOC + ['control.readhesion="peak"'] + override)
    assert words in str(exc.value)


def test_a_peak_search_on_a_line_fed_drive_is_refused():
    with pytest.raises(ConfigError) as exc:
        loads_config("", ['control.readhesion="peak"'])
    assert "line-fed drive has no torque reference" in str(exc.value)
    assert "supply.kind = 'foc'" in str(exc.value)
    with pytest.raises(ConfigError) as exc:
        loads_config("", FOC + ['control.readhesion="summit"'])
    assert "must be 'threshold' or 'peak'" in str(exc.value)


def test_exudyn_equals_reference_with_the_peak_search():
    """The same sampled controller in both: every state, the voltage and T_ref to 1e-6 of their scale, on a
    run where the creep loop governs (Eq. (4) wet at a held 4 m/s, demand above the peak)."""
    p = loads_config("", FOC + ['control.readhesion="peak"', 'track.adhesion="wet"', "track.V=4.0",
                                'initial.state="rolling"', 'initial.currents="steady-state"',
                                "control.T_demand=2500", "control.ramp_rate=1e5",
                                "simulation.t_end=0.3", "simulation.output_dt=5e-4"])
    a = simulate(p, "reference", progress=False).timeseries
    b = simulate(p, "exudyn-rk4", progress=False).timeseries
    assert np.asarray(a["T_ref"]).min() < 0.9 * 2500  # the creep loop acted
    for col in STATES + ("u_s_alpha", "u_s_beta", "T_ref", "T_motor", "T_creep_l"):
        scale = max(np.max(np.abs(a[col])), 1e-9)
        assert np.max(np.abs(a[col] - b[col])) <= 1e-6 * scale, (col, np.max(np.abs(a[col] - b[col])) / scale)


def test_the_threshold_scheme_ignores_the_peak_fields():
    """Default ``readhesion = "threshold"``: a run with every peak-search field changed is byte-identical (the
    paper's Table 3 itself: tests/test_paper)."""
    common = FOC + ['track.adhesion="wet"', "track.V=4.0", 'initial.state="rolling"', "control.T_demand=2500",
                    "simulation.t_end=0.2"]
    a = simulate(loads_config("", common), "reference", progress=False).timeseries
    b = simulate(loads_config("", common + ["control.kp_creep=1", "control.seek_rate=9", "control.observer_inertia=1",
                                            "control.dither_frequency=50", "control.peak_creep_start=0.2"]),
                 "reference", progress=False).timeseries
    for col in STATES + ("T_ref",):
        assert np.array_equal(np.asarray(a[col]), np.asarray(b[col])), col
