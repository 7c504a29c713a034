"""The gear mesh with backlash (issue 22 item 5; ``models.gear_mesh``): the rigid gear unchanged by default,
the compliant mesh converging to it at the closed-form rate, free relative rotation in the gap (conservation
laws), the reference against Exudyn with a gap, and the refusals."""
import dataclasses
import math

import numpy as np
import pytest

from models import DriveParameters
from models.gear_mesh import dead_zone, effective_inertia, mesh_matrices, mesh_torque
from models.kernels import combination
from models.parameters import ConfigError
from models.reference import matrices, rhs, simulate
from models.timeseries import STATES

# a representative mesh (runs/backlash_variants.py): ISO 6336's c_γ ≈ 20 N/(mm·µm) × 100 mm face, r_b2 ≈ 0.33 m:
# k_c ≈ 2e9 N/m × 0.33² ≈ 2.2e8 Nm/rad; 0.3 mm backlash at a 0.35 m pitch radius ≈ 0.86 mrad
MESH = dict(mesh_stiffness=2.2e8, backlash=8.6e-4, mesh_damping=300.0)


def _run(params):
    return simulate(params, progress=False).timeseries


def test_the_default_is_the_rigid_gear_and_its_mesh_torque_is_the_gear_wheels_balance():
    p = DriveParameters()
    assert p.drivetrain.mesh_stiffness is None and p.drivetrain.backlash == 0.0 and p.drivetrain.mesh_damping == 0.0
    assert combination(p).mesh is False
    # the rigid T_mesh column against the gear wheel's own equation I_g·χ·φ̈2 = T_mesh − T_axle_l − T_axle_r, the
    # acceleration φ̈2 from the reference's right-hand side at rows of a run
    p = p.replace(simulation=dict(t_end=0.02))
    ts = _run(p)
    d = p.drivetrain
    for row in (5, 20, 40):
        y = np.array([ts[s][row] for s in STATES])
        y[12:14] = 0.0  # not states without relaxation
        acc = rhs(p, ts.t[row], y)[5]
        want = ts["T_axle_l"][row] + ts["T_axle_r"][row] + d.I_g * d.chi * acc
        assert abs(ts["T_mesh"][row] - want) <= 1e-9 * max(1.0, abs(want))
    assert np.array_equal(ts["phi_gear"], d.chi * ts["phi_pinion"])


def test_dead_zone_and_mesh_torque_by_hand():
    assert dead_zone(0.4e-3, 0.5e-3) == 0.0 and dead_zone(-0.4e-3, 0.5e-3) == 0.0
    assert dead_zone(0.7e-3, 0.5e-3) == pytest.approx(0.2e-3, rel=1e-12)
    assert dead_zone(-0.7e-3, 0.5e-3) == pytest.approx(-0.2e-3, rel=1e-12)
    assert mesh_torque(0.3e-3, 5.0, 1e8, 100.0, 0.5e-3) == 0.0  # in the gap: no spring, no damper
    assert mesh_torque(0.7e-3, 5.0, 1e8, 100.0, 0.5e-3) == pytest.approx(1e8 * 0.2e-3 + 500.0, rel=1e-12)
    assert mesh_torque(-0.7e-3, -5.0, 1e8, 100.0, 0.5e-3) == pytest.approx(-(1e8 * 0.2e-3 + 500.0), rel=1e-12)
    assert mesh_torque(0.0, 2.0, 1e8, 100.0, 0.0) == 200.0  # no gap: always in contact


def test_mesh_modes_converge_to_the_rigid_gear_as_one_over_the_stiffness():
    """Inside the contact the mesh is a spring k_c in series. First-order perturbation (the series compliance adds
    T_m²/(2k_c) of strain energy to a mode of unit modal mass): ω_i²(k_c) = ω_i² − T_m,i²/k_c + O(1/k_c²), T_m,i
    the rigid gear's mesh torque in mode i (its formula in ``models.timeseries``), the modes of
    ``models.drivetrain.matrices``. The axle-antisymmetric mode has the gear wheel at rest: unchanged."""
    p = DriveParameters()
    d = p.drivetrain
    I, K, _ = matrices(p)
    s = 1.0 / np.sqrt(np.diag(I))
    w2_rigid, vec = np.linalg.eigh(K * s[:, None] * s[None, :])
    for k_c in (1e11, 1e12):
        dm = dataclasses.replace(d, mesh_stiffness=k_c)
        Im, Km, _ = mesh_matrices(dm)
        sm = 1.0 / np.sqrt(np.diag(Im))
        w2 = np.sort(np.linalg.eigvalsh(Km * sm[:, None] * sm[None, :]))
        assert w2[4] > 0.9 * k_c / effective_inertia(dm)  # the fifth: the mesh's own mode, ≈ k_c/I_eff
        for j in (1, 2, 3):
            phi = vec[:, j] * s  # unit modal mass
            T_clutch = d.k1 * (phi[0] - phi[1])
            T_axles = d.k2 * (d.chi * phi[1] - phi[2]) + d.k3 * (d.chi * phi[1] - phi[3])
            T_m = (d.I_z * T_axles + d.chi * d.I_g * T_clutch) / (d.I_z + d.chi ** 2 * d.I_g)
            shift = (w2[j] - w2_rigid[j]) * k_c
            if abs(T_m) < 1e-6:  # the antisymmetric axle mode
                assert abs(w2[j] - w2_rigid[j]) < 1e-9 * w2_rigid[j]
            else:
                assert shift == pytest.approx(-T_m ** 2, rel=3e-2 if k_c == 1e11 else 3e-3)


def test_zero_gap_converges_to_the_rigid_gear_as_one_over_the_stiffness():
    """A run from the operating point (the mesh preloaded, no start transient): the deviation from the rigid gear
    falls as 1/k_c (4× stiffer: 4× smaller) and is at the 1e-9 level at k_c = 4e10."""
    base = DriveParameters().replace(simulation=dict(t_end=0.05, h=5e-5), initial=dict(state="operating-point"))
    rigid = _run(base)
    cols = ("omega_motor", "omega_pinion", "omega_wheel_l", "twist", "T_axle_l", "T_mesh")
    dev = {}
    for k_c in (1e10, 4e10):
        ts = _run(base.replace(drivetrain=dict(mesh_stiffness=k_c)))
        dev[k_c] = np.array([np.max(np.abs(ts[c] - rigid[c])) / np.max(np.abs(rigid[c])) for c in cols])
    ratio = dev[1e10] / dev[4e10]
    assert np.all(np.abs(ratio - 4.0) < 0.4), dict(zip(cols, ratio))
    assert dev[4e10][cols.index("twist")] < 2e-9


def test_in_the_gap_pinion_and_gear_wheel_turn_freely():
    """A gap the pinion never crosses in the run: T_mesh is 0 throughout, and each side keeps its own angular
    momentum balance, d/dt(I_s·ω1 + I_z·ω2) = T_motor and d/dt(I_g·ω_g + I_kl·ω3 + I_kr·ω4) = −T_creep_l −
    T_creep_r (trapezoidal integral of the output against the change)."""
    p = DriveParameters().replace(simulation=dict(t_end=0.01, output_dt=1e-4),
                                  drivetrain=dict(mesh_stiffness=2.2e8, backlash=2.0))
    ts = _run(p)
    d = p.drivetrain
    delta = d.chi * ts["phi_pinion"] - ts["phi_gear"]
    assert np.max(np.abs(delta)) < 0.5 * d.backlash
    assert np.all(ts["T_mesh"] == 0.0)
    t = ts.t

    def integral(y):
        return np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(t))])

    L_drive = d.I_s * ts["omega_motor"] + d.I_z * ts["omega_pinion"]
    L_axle = d.I_g * ts["omega_gear"] + d.I_kl * ts["omega_wheel_l"] + d.I_kr * ts["omega_wheel_r"]
    drive_change = integral(ts["T_motor"])
    axle_change = integral(-ts["T_creep_l"] - ts["T_creep_r"])
    assert np.max(np.abs(L_drive - L_drive[0] - drive_change)) < 1e-3 * np.max(np.abs(drive_change))
    assert np.max(np.abs(L_axle - L_axle[0] - axle_change)) < 1e-3 * np.max(np.abs(axle_change))


@pytest.mark.parametrize("motor", ["charges", "ode1"])
def test_reference_and_exudyn_agree_with_a_gap(motor):
    from models.exudyn_solver import simulate as exudyn_simulate
    p = DriveParameters().replace(simulation=dict(t_end=0.2), drivetrain=MESH)
    ref = _run(p)
    got = exudyn_simulate(p, "exudyn-rk4", progress=False, motor=motor).timeseries
    assert np.min(ref["T_mesh"]) < 0.0 < np.max(ref["T_mesh"])  # the mesh torque reverses: the gap is crossed
    delta = p.drivetrain.chi * ref["phi_pinion"] - ref["phi_gear"]
    assert np.mean(np.abs(delta) < 0.5 * p.drivetrain.backlash) > 0.01  # and some time is spent in it
    for col in STATES[:12] + ("phi_gear", "omega_gear", "T_mesh", "T_axle_l", "twist"):
        scale = max(1.0, float(np.max(np.abs(ref[col]))))
        assert np.max(np.abs(got[col] - ref[col])) < 1e-6 * scale, col


def test_operating_point_start_has_the_mesh_preloaded():
    """From the operating point with no seed the compliant mesh starts in equilibrium: its deflection is
    T/k_c beyond half the gap, and nothing moves relative to the rigid steady state over a short run."""
    p = DriveParameters().replace(simulation=dict(t_end=0.005), initial=dict(state="operating-point", twist0=0.0),
                                  drivetrain=MESH)
    ts = _run(p)
    d = p.drivetrain
    delta0 = d.chi * ts["phi_pinion"][0] - ts["phi_gear"][0]
    T0 = ts["T_axle_l"][0] + ts["T_axle_r"][0]
    assert delta0 == pytest.approx(0.5 * d.backlash + T0 / d.mesh_stiffness, rel=1e-12)
    assert ts["T_mesh"][0] == pytest.approx(T0, rel=1e-9)
    assert np.ptp(ts["omega_wheel_l"]) < 1e-6 * abs(ts["omega_wheel_l"][0])


# -- refusals -------------------------------------------------------------------------------------------
def test_negative_backlash_is_refused_with_value_and_what_is_allowed():
    with pytest.raises(ConfigError, match=r"drivetrain.backlash = -0\.001 rad.*allowed 0 <= backlash"):
        DriveParameters().replace(drivetrain=dict(mesh_stiffness=2e8, backlash=-1e-3))


def test_a_gap_without_a_contact_stiffness_is_refused():
    with pytest.raises(ConfigError, match=r"drivetrain.backlash = 0.001 without drivetrain.mesh_stiffness"):
        DriveParameters().replace(drivetrain=dict(backlash=1e-3))


def test_a_contact_stiffness_rk4_cannot_step_is_refused_with_the_numbers():
    with pytest.raises(ConfigError) as exc:
        DriveParameters().replace(drivetrain=dict(mesh_stiffness=1e12))
    msg = str(exc.value)
    assert "mesh_stiffness = 1000000000000.0" in msg and "simulation.h = 0.0001" in msg
    limit = float(msg.split("mesh_stiffness <= about ")[1].split(" ")[0])
    # the bound it names steps, and a stiffness 20 % above it does not
    DriveParameters().replace(drivetrain=dict(mesh_stiffness=0.95 * limit))
    with pytest.raises(ConfigError):
        DriveParameters().replace(drivetrain=dict(mesh_stiffness=1.2 * limit))
    # the implicit solver steps it
    DriveParameters().replace(drivetrain=dict(mesh_stiffness=1e12), simulation=dict(solver="exudyn-implicit"))


def test_h_omega_bound_matches_the_contact_frequency():
    """The named limit is RK4's 2.785 on the mesh's fastest mode, close to sqrt(k_c/I_eff) for a stiff mesh."""
    p = DriveParameters()
    msg = ""
    try:
        p.replace(drivetrain=dict(mesh_stiffness=1e12))
    except ConfigError as exc:
        msg = str(exc)
    limit = float(msg.split("mesh_stiffness <= about ")[1].split(" ")[0])
    omega_limit = math.sqrt(limit / effective_inertia(p.replace(drivetrain=dict(mesh_stiffness=limit)).drivetrain))
    assert 0.9 * 2.785 < 1e-4 * omega_limit < 1.05 * 2.785


def test_the_linearization_holds_the_mesh_in_contact():
    """The synchronous-frame model with the mesh: its operating point is an equilibrium with the mesh deflected
    T/k_c beyond half the gap, its Jacobian equals central differences of its right-hand side, and the
    axle-antisymmetric mode (the gear wheel at its node with equal wheels) is the rigid gear's."""
    from finite_difference import sync_frame_jacobians

    from models.analysis import stability as st
    from models.steady_state import SyncFrameModel
    p = DriveParameters().replace(drivetrain=MESH)
    op, J, Jn = sync_frame_jacobians(p)
    model = SyncFrameModel(p)
    assert model.n == 13 and model.i_mesh == 11
    f = model.rhs(op.x)
    assert np.max(np.abs(f)) < 1e-6
    d = p.drivetrain
    T = op.T_creep_l + op.T_creep_r
    assert op.x[11] == pytest.approx(0.5 * d.backlash + T / d.mesh_stiffness, rel=1e-9)
    assert np.max(np.abs(J - Jn)) <= 1e-6 * np.max(np.abs(J))
    rigid, mesh = (st.axle_mode(st.modes(q)) for q in (DriveParameters(), p))
    assert mesh.growth_rate == pytest.approx(rigid.growth_rate, rel=1e-9)
    assert any(m.name == "gear-mesh" for m in st.modes(p))


def test_a_vehicle_refuses_the_compliant_mesh():
    from models.vehicle import vehicle_from_dict
    with pytest.raises(ConfigError, match=r"axle 1: drivetrain.mesh_stiffness = 220000000.0.*not yet for a vehicle"):
        vehicle_from_dict({"locomotive": {"arrangement": "Bo'Bo'"}, "drivetrain": {"mesh_stiffness": 2.2e8}})
