"""Operating point and eigenvalues of the coupled system (issue 5)."""
import json
import math

import numpy as np
import pytest
from finite_difference import sync_frame_jacobians

from models import DriveParameters, simulate
from models.analysis import stability as st
from models.adhesion import EQ4_DRY, EQ4_WET, POLACH_SETS, PolachLaw
from models.cli import main


@pytest.mark.parametrize("law", [EQ4_DRY, EQ4_WET, PolachLaw(**POLACH_SETS["polach-dry"], Q=47357.5),
                                 PolachLaw(**POLACH_SETS["polach-wet"], Q=47357.5)], ids=lambda l: l.name)
@pytest.mark.parametrize("s", [0.003, 0.02, 0.2, 0.6, -0.1])
def test_analytic_creep_slopes_match_finite_differences(law, s):
    from models.adhesion import law_dmu
    w, h = 5.78 * s, 1e-7
    mu_s, mu_w = law_dmu(law.kind, s, w, law.coefficients)
    assert mu_s == pytest.approx((law.mu(s + h, w) - law.mu(s - h, w)) / (2 * h), rel=1e-5, abs=1e-7)
    assert mu_w == pytest.approx((law.mu(s, w + h) - law.mu(s, w - h)) / (2 * h), rel=1e-5, abs=1e-7)


@pytest.mark.parametrize("adhesion", ["dry", "polach-dry"])
def test_jacobian_matches_finite_differences(adhesion):
    p = DriveParameters().replace(track=dict(adhesion=adhesion),
                                  drivetrain=dict(k2=3e7, c3=80.0, I_kr=70.0))
    op, J, Jn = sync_frame_jacobians(p)
    assert np.max(np.abs(J - Jn)) < 1e-6 * np.max(np.abs(J))


def test_operating_point_balances_torques_and_matches_equivalent_circuit(base):
    op = st.operating_point(base)
    chi = base.drivetrain.chi
    assert op.T_motor == pytest.approx(chi * (op.T_creep_l + op.T_creep_r), rel=1e-10)
    assert op.T_motor == pytest.approx(base.motor.steady_state_torque(op.omega_motor), rel=1e-9)
    law = base.adhesion_law()
    V, r, N = base.V, base.wheelset.r, base.normal_force
    assert op.T_creep_l == pytest.approx(r * N * law.mu(op.creep_l, op.creep_l * V), rel=1e-12)
    assert op.creep_l == pytest.approx((r * chi * op.omega_motor - V) / V, rel=1e-10)
    assert op.P_el == pytest.approx(base.motor.steady_state_power(op.omega_motor), rel=1e-9)


def test_operating_point_matches_long_simulation():
    """A stable case (dry, s0 = 0.01: the rising branch) from the magnetised synchronous start, 6 s:
    the reference run's final state is the operating point, to 1e-6. (h = 5e-5: at 1e-4 RK4's own error
    in the 60 Hz currents, ~(ω_e·h)⁴, is about 1e-6.)"""
    p = DriveParameters().replace(track=dict(s0=0.01), initial=dict(currents="steady-state", twist0=0.0),
                                  simulation=dict(t_end=6.0, h=5e-5, output_dt=1e-3))
    op = st.operating_point(p)
    assert max(m.growth_rate for m in st.modes(p, op)) < -1.0
    ts = simulate(p, "reference", progress=False).timeseries
    t = ts.t[-1]
    rot = np.exp(-1j * p.motor.omega_e * t)  # stationary → synchronous frame
    I_s = complex(ts["i_s_alpha"][-1], ts["i_s_beta"][-1]) * rot
    I_r = complex(ts["i_r_d"][-1], ts["i_r_q"][-1]) * rot
    assert ts["omega_motor"][-1] == pytest.approx(op.omega_motor, rel=1e-6)
    assert ts["omega_wheel_l"][-1] == pytest.approx(op.x[5], rel=1e-6)
    assert ts["slip_l"][-1] == pytest.approx(op.creep_l, abs=1e-6 * (1 + op.creep_l))  # s = rω/V − 1
    assert ts["T_motor"][-1] == pytest.approx(op.T_motor, rel=1e-6)
    for got, want in ((I_s.real, op.x[7]), (I_s.imag, op.x[8]), (I_r.real, op.x[9]), (I_r.imag, op.x[10])):
        assert got == pytest.approx(want, abs=1e-6 * abs(complex(op.x[7], op.x[8])))
    clutch = ts["phi_motor"][-1] - ts["phi_pinion"][-1]
    assert clutch == pytest.approx(op.x[0], rel=1e-6)


@pytest.mark.parametrize("s0, c2", [(0.2, 50.0), (0.1, 300.0), (0.3, 20.0)])
def test_axle_mode_equals_closed_form(s0, c2):
    """Equal wheels: the antisymmetric subspace is invariant, so the axle mode solves exactly
    I_kl·λ² + (c2 + c_creep)·λ + k2 = 0 with c_creep = r²·N·(∂μ/∂s / V + ∂μ/∂w)."""
    p = DriveParameters().replace(track=dict(s0=s0), drivetrain=dict(c2=c2, c3=c2))
    op = st.operating_point(p)
    axle = st.axle_mode(st.modes(p, op))
    d = p.drivetrain
    law = p.adhesion_law()
    w = op.creep_l * p.V
    h = 1e-7
    dmu = (law.mu(op.creep_l + h, w) - law.mu(op.creep_l - h, w)) / (2 * h)  # Eq. 4: no w dependence
    c_creep = p.wheelset.r ** 2 * p.normal_force * dmu / p.V
    c = c2 + c_creep
    lam = (-c + np.sqrt(complex(c * c - 4 * d.I_kl * d.k2))) / (2 * d.I_kl)
    assert axle.growth_rate == pytest.approx(lam.real, rel=1e-5)
    assert axle.frequency_Hz == pytest.approx(abs(lam.imag) / (2 * math.pi), rel=1e-9)
    # the creep's part of the growth rate is −c_creep/(2 I_kl)
    assert axle.creep_growth_rate == pytest.approx(-c_creep / (2 * d.I_kl), rel=1e-5)


def _creep_damping_fd(params, op):
    """r²·N/V·dμ/ds at the operating creep, by a central difference of the law itself."""
    law, V, h = params.adhesion_law(), params.V, 1e-7
    s = op.creep_l
    dmu = (law.mu(s + h, (s + h) * V) - law.mu(s - h, (s - h) * V)) / (2 * h)
    return params.wheelset.r ** 2 * params.normal_force * dmu / V


def test_critical_damping_and_creep_match_closed_form(base):
    op = st.operating_point(base)
    assert st.critical_damping(base) == pytest.approx(-_creep_damping_fd(base, op), rel=1e-4)
    lo, hi = st.critical_creep(base)
    # at both critical creeps the axle mode's net damping c2 + c_creep vanishes
    for s in (lo, hi):
        p = base.replace(track=dict(s0=s))
        assert _creep_damping_fd(p, st.operating_point(p)) == pytest.approx(-base.drivetrain.c2, rel=1e-3)
    assert 0.015 < lo < 0.03 and 0.3 < hi < 0.45


def _envelope_fit(ts, t0=0.3):
    """Growth rate and frequency of the twist from its positive peaks after t0 (log-linear fit)."""
    y, t = ts["twist"], ts.t
    i = np.where((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (t[1:-1] > t0))[0] + 1
    # refine each peak by a parabola through three samples
    a, b, c = y[i - 1], y[i], y[i + 1]
    off = 0.5 * (a - c) / (a - 2 * b + c)
    dt = t[1] - t[0]
    tp = t[i] + off * dt
    yp = b - 0.25 * (a - c) * off
    growth = np.polyfit(tp, np.log(yp), 1)[0]
    freq = (len(tp) - 1) / (tp[-1] - tp[0])
    return growth, freq


@pytest.mark.parametrize("solver", ["reference", "exudyn-rk4"])
def test_simulated_growth_matches_axle_eigenvalue(solver):
    """Dry, s0 = 0.2: start at the operating point with a 1e-6 rad twist seed; over 1.2 s the twist grows
    ~150× and stays linear. Its envelope's growth rate and its frequency against the eigenvalue."""
    p = DriveParameters().replace(initial=dict(state="operating-point", twist0=1e-6),
                                  simulation=dict(t_end=1.2, output_dt=1e-4))
    axle = st.axle_mode(st.modes(p))
    ts = simulate(p, solver, progress=False).timeseries
    growth, freq = _envelope_fit(ts)
    assert growth == pytest.approx(axle.growth_rate, rel=0.05)
    assert freq == pytest.approx(axle.frequency_Hz, rel=0.01)
    assert np.abs(ts["twist"]).max() < 1e-3  # still linear


def test_no_operating_point_is_reported_with_the_reason(tmp_path, capsys):
    p = DriveParameters().replace(wheelset=dict(Q=2.0e6))  # creep demand far beyond breakdown
    with pytest.raises(st.NoOperatingPoint, match="breakdown torque"):
        st.operating_point(p)
    assert math.isnan(st.max_growth_rate(p))
    cfg = tmp_path / "heavy.toml"
    cfg.write_text("[wheelset]\nQ = 2.0e6\n")
    assert main(["stability", str(cfg), "--out", str(tmp_path / "o")]) == 1
    assert "breakdown torque" in capsys.readouterr().err
    doc = json.loads((tmp_path / "o" / "operating_point.json").read_text())
    assert doc["exists"] is False and "breakdown" in doc["reason"]


def test_stability_command_writes_eigenvalues_and_map(tmp_path, capsys):
    from pathlib import Path
    base = Path(__file__).resolve().parents[1] / "runs" / "base.toml"
    out = tmp_path / "stab"
    code = main(["stability", str(base), "--out", str(out), "--map", "drivetrain.c2+drivetrain.c3=0:1000:6",
                 "--map", "track.s0=0.05:0.4:4"])
    assert code == 0
    header = (out / "eigenvalues.csv").read_text().splitlines()[0]
    assert header == "mode,frequency_Hz,growth_rate_1_per_s,damping_ratio"
    lines = [line.split(",") for line in (out / "eigenvalues.csv").read_text().splitlines()[1:]]
    names = [line[0] for line in lines]
    assert "axle-antisymmetric" in names and "clutch" in names and "drivetrain-symmetric" in names
    axle = lines[names.index("axle-antisymmetric")]
    assert float(axle[1]) == pytest.approx(149.69, abs=0.01) and float(axle[2]) > 0
    doc = json.loads((out / "operating_point.json").read_text())
    assert doc["exists"] and doc["axle_mode"]["growth_rate_1_per_s"] > 0
    import csv
    with open(out / "stability_map.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 24 and (out / "stability_map.png").exists()
    # c2 = c3 = 1000 is beyond the critical damping (714 at s0 = 0.2): only the drivetrain-symmetric
    # mode may still grow there, and more slowly than the axle mode at c2 = 0
    at = {}
    for r in rows:
        if abs(float(r["track.s0"]) - 0.2833333) < 1e-6:
            at[float(r["drivetrain.c2+drivetrain.c3"])] = float(r["max_growth_rate_1_per_s"])
    assert at[0.0] > 0 and at[0.0] > at[1000.0]


@pytest.mark.parametrize("specs, words", [
    (["k_2=0:1:3"], "did you mean 'k2'"), (["drivetrain.c9=0:1:3"], "unknown parameter"),
    (["drivetrain.c2=0:1"], "start:stop:n"), (["drivetrain.c2=1:1:3"], "start != stop"),
    (["drivetrain.c2"], "PARAM=start:stop:n"), (["k2=-1:1:3"], "drivetrain.k2 = -1.0"),
    (["simulation.h=1e-4:2e-4:3"], "cannot be mapped"), (["pole_pairs=1:4:4"], "cannot be mapped"),
    (["c2=0:100:3", "c2+c3=0:100:3"], "same parameter")])
def test_bad_map_is_refused_before_work(specs, words, capsys, tmp_path):
    from pathlib import Path
    base = Path(__file__).resolve().parents[1] / "runs" / "base.toml"
    out = tmp_path / "o"
    argv = ["stability", str(base), "--out", str(out)]
    for spec in specs:
        argv += ["--map", spec]
    assert main(argv) == 2
    assert words in capsys.readouterr().err
    assert not out.exists()


def test_the_batched_map_equals_max_growth_rate_point_by_point():
    from models import load_config
    from models.analysis import stability as st2
    p = load_config(str(__import__("pathlib").Path(__file__).parent.parent / "runs" / "base.toml"))
    axes = [st2.parse_map("c2+c3=0:1000:3", p), st2.parse_map("s0=0.005:0.5:4", p)]
    grid, reasons = st2.stability_map(p, axes, True)
    for i, b in enumerate(axes[1][1]):
        for j, a in enumerate(axes[0][1]):
            q = p.replace(drivetrain=dict(c2=float(a), c3=float(a)), track=dict(s0=float(b)))
            value, reason = st2.max_growth_rate(q, True)
            assert (np.isnan(value) and np.isnan(grid[i, j])) or value == grid[i, j]
            assert reason == reasons[i, j]


def test_replace_builds_only_the_given_sections_and_equals_from_dict():
    from models import DriveParameters
    from models.parameters import from_dict
    p = DriveParameters()
    for over in (dict(drivetrain=dict(c2=5.0)), dict(track=dict(V=10.0)), dict(motor=dict(U=2000.0))):
        d = p.to_dict()
        for k, v in over.items():
            d[k].update(v)
        if "V" in over.get("track", {}):
            d["track"].pop("s0", None)
        q = p.replace(**over)
        assert q == from_dict(d) and q.to_toml() == from_dict(d).to_toml()
        assert q.wheelset is p.wheelset  # not built again
