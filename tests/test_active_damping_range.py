"""The active damper over the issue's range (docs/foc.md, "Active damping: the range"): the speed loop's
operating point where it needs more torque than Eq. (4)'s law gives at zero creep, the commissioning's
first-order sensitivity against the map, the commissioned damper at a light-wheel corner against a simulation
with the reference model, and the claims matrix's column."""
import math

import numpy as np
import pytest

from models.analysis.damper_commissioning import (PROBE_GAIN, changed_modes, commission_damper, damped_modes,
                                                  damper_sensitivity, same_mode)
from models.analysis.stability import modes
from models.parameters import loads_config
from models.simulate import simulate
from models.steady_state import SyncFrameModel
from models.steady_state_sampled import foc_fixed_point

FOC = ["supply.kind=\"foc\"", "supply.T_s=5e-4", "supply.alpha_c=400.0", "control.speed_control=true",
       "control.v_ref=6.93", "control.antislip=false", 'initial.state="operating-point"', "control.T_demand=3000.0",
       "drivetrain.k2=1.7e8", "drivetrain.k3=4.3e7"]  # runs/foc_active_damping.toml


def _axle(mode_list):
    return next(m for m in mode_list if m.name.startswith("axle"))


def test_speed_loop_operating_point_at_v_ref_above_the_zero_creep_torque():
    """s0 = 0.05: holding v_ref needs 2.56 kNm, above the 2.09 kNm the law gives at zero creep, so the torque
    balances on the rising branch too; the sampled map's fixed point is the speed loop's: the wheels at
    v_ref/r̄ as the drive measures them (χ·ω_motor at the sample, to 1e-9; the wheels themselves within the
    sampling ripple, 1e-4), where the creep torques need 2.5-2.6 kNm through the gear (hand balance)."""
    p = loads_config("", FOC + ["track.s0=0.05"])
    y, _, _, res, m, _ = foc_fixed_point(p)
    assert res < 1e-10
    w = p.control.v_ref / p.mean_wheel_radius
    assert abs(m.chi * y[4] - w) <= 1e-9 * w
    assert abs(y[6] - w) <= 1e-4 * w and abs(y[7] - w) <= 1e-4 * w
    model = SyncFrameModel(p)
    T = model.chi * (model.creep_torque(w, "l") + model.creep_torque(w, "r"))
    assert 2.5e3 < T < 2.6e3


def test_first_order_sensitivity_predicts_a_third_phase():
    """Re Δλ(φ) = K·|b|·cos(φ + arg b), |b| and arg b from the probes at 0° and 90°: at φ = 45° and 200° the
    map's eigenvalue at the probe gain moves as this closed form says, to 3 % of K·|b|."""
    p = loads_config("", FOC + ["track.s0=0.2"])
    axle = _axle(modes(p))
    b, arg = damper_sensitivity(p, axle.eigenvalue, axle.frequency_Hz)
    assert b > 1e-4
    for phase in (45.0, -160.0):
        q = p.replace(control={"active_damping": True, "damping_gain": PROBE_GAIN,
                               "damping_frequency": axle.frequency_Hz, "damping_phase": phase})
        moved = same_mode(modes(q), axle).growth_rate - axle.growth_rate
        predicted = PROBE_GAIN * b * math.cos(math.radians(phase) + arg)
        assert abs(moved - predicted) <= 0.03 * PROBE_GAIN * b, (phase, moved, predicted)


def test_symmetric_wheelset_commissioning_skips_the_axle_mode():
    """Equal axle halves: the axle mode's sensitivity is the map's noise, so the damper is commissioned on a
    mode it reaches (not the axle mode), and the axle mode's eigenvalue stays where it was (to 1e-6)."""
    p = loads_config("", FOC + ["drivetrain.k2=6.9e7", "drivetrain.k3=6.9e7", "track.s0=0.2",
                                "control.active_damping=true"])
    off = modes(p.replace(control={"active_damping": False}))
    axle = _axle(off)
    b, _ = damper_sensitivity(p, axle.eigenvalue, axle.frequency_Hz)
    assert b < 1e-8
    tuned, name, _, _ = commission_damper(p)
    assert not name.startswith("axle")
    assert abs(_axle(modes(tuned)).eigenvalue - axle.eigenvalue) <= 1e-6 * abs(axle.eigenvalue)


def test_matrix_column_commissions_the_damper_under_foc():
    from models.analysis.matrix import MODEL_VARIANTS, _resolve
    names = [v[0] for v in MODEL_VARIANTS]
    assert names.index("active damping") == names.index("FOC") + 1
    base = loads_config("", [])
    over = dict((n, o) for n, _, o in MODEL_VARIANTS)
    foc, damped = _resolve(base, "FOC", over["FOC"]), _resolve(base, "active damping", over["active damping"])
    assert damped.control.active_damping and damped.control.damping_commissioning
    assert damped.replace(control={"active_damping": False, "damping_commissioning": False}) == foc


def test_uncommissioned_damper_is_refused_by_simulate():
    from models.parameters import ConfigError
    p = loads_config("", FOC + ["track.s0=0.2", "control.active_damping=true", "control.damping_commissioning=true"])
    with pytest.raises(ConfigError, match=r"control\.damping_commissioning = true: the damper is commissioned"):
        simulate(p, "reference", progress=False)


def test_commissioned_damper_holds_the_axle_mode_at_the_worst_points_of_the_range():
    """The issue's range at its worst points (s0 = 0.05 and 0.1, where Eq. (4)'s falling branch is steepest:
    the undamped axle mode grows at +7 to +16 1/s), the corners of k2 and the wheel inertias (×0.7, ×1.3) and
    the nominal drive, K_d = 5500 (the scenario's): commissioned, the damped modes (the axle mode and the
    filter mode it hybridises with) decay in the sampled map (delay and ZOH exact). The drivetrain-symmetric
    mode, out of the band, is not part of this (docs/foc.md, "the range")."""
    for s0, k2, inertia in ((0.05, 1.19e8, 54.6), (0.05, 1.7e8, 78.0), (0.05, 2.21e8, 101.4), (0.1, 1.19e8, 54.6),
                            (0.1, 2.21e8, 54.6)):
        p = loads_config("", FOC + [f"track.s0={s0}", f"drivetrain.k2={k2}", f"drivetrain.I_kl={inertia}",
                                    f"drivetrain.I_kr={inertia}", "control.active_damping=true",
                                    "control.damping_gain=5500.0"])
        off = modes(p.replace(control={"active_damping": False}))
        axle = _axle(off)
        assert axle.growth_rate > 5.0  # the point is one of the range's hard ones
        tuned = commission_damper(p)[0]
        growth = max(m.growth_rate for m in damped_modes(modes(tuned), off, axle))
        assert growth < 0.0, (s0, k2, inertia, axle.growth_rate, growth)
