"""Traction control above the current loop: the torque demand with a ramp, an optional speed PI (cruise
control), and anti-slip (``electric.antislip``) -> the motor-torque reference T_ref.

A sampled-data controller, sampled with the current loop at T_s; it knows nothing of Exudyn or of the
integrator that drives it. Its parameters are :class:`TractionControl` (``[control]``), packed for the hot
path into the NamedTuple of floats :class:`TractionConstants`; its state and outputs are float64 arrays with
the names :data:`TRACTION_STATE_NAMES` and :data:`TRACTION_OUT_NAMES` and named index constants.

One sample, :func:`traction_step`: the ramped demand (:func:`ramped_demand`), the speed PI when on
(:func:`speed_command`), the limits (:func:`torque_limits`: T_max, the power limit P_max/|ω_motor| and the
machine's torque envelope, which the caller passes in), then the anti-slip's creep, rim acceleration and
torque factor, or with ``readhesion = "peak"`` the peak-seeking re-adhesion of ``electric.readhesion`` (a creep
loop whose target seeks the adhesion peak; its states from :data:`TS_RA` on).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from .active_damping import damping_filter_coefficients, damping_initial_state, damping_torque
from .antislip import antislip_factor, antislip_torque, rim_acceleration, wheel_creep
from .readhesion import RA_STATE_NAMES, peak_readhesion, readhesion_initial_state
from .fieldspec import PLAIN_TYPES, check_fields, documented, param
from .sampled import SampledController, check_layout


# ================================================================================================
# Parameters
# ================================================================================================
#: what ``control.speed_feedback`` may be: the wheel's rim speed r·ω_wheel, or the vehicle speed V
SPEED_FEEDBACKS = ("wheel", "vehicle")
#: what ``control.readhesion`` may be: the threshold anti-slip (``electric.antislip``) or the peak-seeking
#: creep control (``electric.readhesion``)
READHESION_SCHEMES = ("threshold", "peak")
#: the paper's drivetrain reduced to the motor shaft, I_s + I_z + (I_g + I_kl + I_kr)·χ² (Table 2) [kg·m²]
PAPER_MOTOR_SIDE_INERTIA = 2.1 + 20.2 + (43.0 + 78.0 + 78.0) * 0.16 ** 2


@documented
@dataclass(frozen=True)
class TractionControl:
    """Traction control above the FOC (``[control]``): torque demand, speed PI, anti-slip.

    The table at the end is made from the declarations of the fields (unit, default, allowed values,
    source); the class's own rule is ``|T_demand| <= T_max``. The reference is limited to T_max, to the power
    limit P_max/|ω_motor| and to the machine's torque envelope (with field weakening, ``electric.field_weakening``):
    ``T_ref`` is the limited reference.

    Anti-slip is the threshold scheme used in locomotives and EMUs (Pichlík & Zděnek, "Overview of
    slip control methods used in locomotives", Trans. Electr. Eng. 3(2) 2014, 38–43: the wheel's
    circumferential speed is compared with the vehicle speed and the wheel acceleration with
    thresholds; when either is exceeded the tractive effort is cut and then restored slowly; also
    Zhao & Liang, Vehicle Syst. Dyn. 51(8) 2013, 1173–1185, https://doi.org/10.1080/00423114.2013.788194).
    Here a factor k ∈ [k_min, 1] multiplies the torque command: it falls at ``reduce_rate`` while
    the creep or the rim acceleration exceeds its threshold and rises at ``recover_rate`` otherwise.
    """

    FIELD_TYPES = PLAIN_TYPES  # Python's int and float: the values go to numba constants as they are

    T_demand: float = param(2000.0, "Nm", "motor-torque demand (tractive effort at the motor shaft). Assumed: ≈ "
                            "the direct-on-line operating torque")
    ramp_rate: float = param(20000.0, "Nm/s", "rate limit of the demand (assumed: 0 → 2 kNm in 0.1 s)", gt=0)
    T_max: float = param(30000.0, "Nm", "|T_ref| limit of traction control (assumed; the FOC's default current "
                         "limit gives ≈ 28 kNm)", gt=0)
    P_max: float = param(math.inf, "W", "motor-shaft power limit |T_ref|·|ω_motor| <= P_max (a traction drive's "
                         "rated power; above the speed P_max/T_max the reference falls as P_max/|ω_motor|). "
                         "inf (TOML ``inf``): off, no power limit", gt=0, finite=False,
                         default_text="inf (off)")
    speed_control: bool = param(False, "–", "True: a speed PI sets the torque, capped by the ramped demand "
                                "(cruise control)")
    speed_feedback: str = param("wheel", "–", "\"wheel\": r·ω_wheel; \"vehicle\": V", choices=SPEED_FEEDBACKS,
                                reason="must be 'wheel' or 'vehicle'")
    v_ref: float = param(20.0, "m/s", "speed target of the speed PI (assumed)", ge=0)
    kp_speed: float = param(5000.0, "Nm/(m/s)", "speed PI proportional gain (assumed)", ge=0)
    ki_speed: float = param(5000.0, "Nm/m", "speed PI integral gain (assumed); clamping anti-windup", ge=0)
    wheel_radius: float = param(0.5, "m", "r, converts ω_wheel to a rim speed (assumed; the paper does not give "
                                "r)", gt=0)
    antislip: bool = param(True, "–", "re-adhesion control on or off")
    creep_threshold: float = param(0.05, "–", "creep (r·ω_wheel − V)/V above which the torque is reduced "
                                   "(assumed; the dry peak of Eq. (4) is near 0.02, the wet one near 0.1)", gt=0)
    accel_threshold: float = param(5.0, "m/s²", "rim acceleration r·dω_wheel/dt above which the torque is "
                                   "reduced (assumed; ≈ 0.5 g, far above a train's)", gt=0)
    reduce_rate: float = param(20.0, "1/s", "rate at which the torque factor falls while slipping (assumed: to "
                               "zero in 50 ms)", gt=0)
    recover_rate: float = param(1.0, "1/s", "rate at which it recovers afterwards (assumed)", gt=0)
    k_min: float = param(0.0, "–", "lowest torque factor", ge=(0, "must be in [0, 1]"),
                         le=(1, "must be in [0, 1]"))
    V_min: float = param(0.5, "m/s", "creep denominator floor near standstill", gt=0)
    # peak-seeking re-adhesion (electric.readhesion): chosen by readhesion = "peak", on while antislip is
    readhesion: str = param("threshold", "–", "re-adhesion scheme: \"threshold\" (electric.antislip: creep and "
                            "rim-acceleration thresholds) or \"peak\" (electric.readhesion: a creep controller whose "
                            "target seeks the adhesion peak)", choices=READHESION_SCHEMES,
                            reason="must be 'threshold' or 'peak'")
    vehicle_speed_signal: bool = param(True, "–", "the drive measures the vehicle speed (radar, unbraked axle) and "
                                       "so the creep; the peak-seeking scheme needs it")
    observer_inertia: float = param(PAPER_MOTOR_SIDE_INERTIA, "kg·m²", "J_m of the load-torque observer: the "
                                    "drivetrain reduced to the motor shaft (default the paper's, I_s + I_z + "
                                    "(I_g + I_kl + I_kr)·χ², Table 2)", gt=0)
    torque_response_time: float = param(0.0025, "s", "the load-torque observer's model of the current loop: a "
                                        "first-order lag of this time constant from T_ref to the motor torque "
                                        "(1/α_c of the IMC current loop; default 1/400 rad/s, runs/foc_wet_patch)",
                                        gt=0)
    observer_time: float = param(0.01, "s", "low-pass time constant of the load-torque observer (assumed: above "
                                 "the current loop's few ms, below the dither period)", gt=0)
    dither_frequency: float = param(4.0, "Hz", "frequency of the creep target's dither (assumed: below the creep "
                                    "loop's ≈ 10 Hz bandwidth, far below the torsional modes)", gt=0)
    dither_amplitude: float = param(0.15, "–", "dither amplitude relative to the creep target's centre (assumed)",
                                    gt=0, lt=(1, "must be in (0, 1)"))
    mean_time: float = param(0.1, "s", "time constant of the slow means the slope regression subtracts "
                             "(assumed: ≈ 2.5 dither periods / 2π)", gt=0)
    correlation_time: float = param(0.25, "s", "averaging time of the slope regression's moments (assumed: one "
                                    "dither period)", gt=0)
    seek_rate: float = param(2.0, "1/s", "γ: d ln(creep target)/dt per unit elasticity of the adhesion curve "
                             "(assumed: the target doubles in ≈ 0.35 s on the curve's linear part)", gt=0)
    elasticity_scale: float = param(0.2, "–", "E_0: the elasticity (s/F)·dF/ds of the creep-force curve at which "
                                    "the search moves at its full rate seek_rate (assumed; the falling branches of "
                                    "Eq. (4) and Polach's laws have ≈ −0.1)", gt=0)
    peak_creep_start: float = param(0.05, "–", "creep target at the start (assumed: the threshold scheme's "
                                    "creep_threshold)", gt=0)
    peak_creep_min: float = param(0.005, "–", "lowest creep target of the search (assumed)", gt=0)
    peak_creep_max: float = param(0.3, "–", "highest creep target of the search (assumed: beyond any measured "
                                  "peak)", gt=0)
    kp_creep: float = param(2.0e4, "Nm/(m/s)", "creep loop's proportional gain on the rim-speed error (assumed: "
                            "≈ 8 Hz bandwidth with the default observer_inertia, r = 0.46 m, χ = 0.16)", gt=0)
    ki_creep: float = param(3.0e5, "Nm/m", "creep loop's integral gain (assumed: corner ≈ kp·ω_c/4)", ge=0)
    # active damping of the torsional mode (electric.active_damping): ΔT = −K_d·G(z)·ω_motor added to T_ref
    active_damping: bool = param(False, "–", "True: a virtual damper on the motor speed (band-pass around the "
                                 "mode, phase-corrected) adds ΔT to the torque reference (electric.active_damping)")
    damping_gain: float = param(4000.0, "Nm·s/rad", "K_d: the damper's gain at the motor shaft, ΔT = −K_d·ω at "
                                "the centre frequency (chosen from the sampled stability map, docs/foc.md "
                                "\"Active damping\")", ge=0)
    damping_frequency: float = param(122.0, "Hz", "f0: the band-pass's centre, the mode to damp (the axle mode "
                                     "of the paper's wheelset with the gear off-centre, runs/asymmetric.toml, 122 Hz; "
                                     "with equal halves it is near 150 Hz but unobservable); below 1/(2·T_s)", gt=0)
    damping_zeta: float = param(0.5, "–", "ζ of the band-pass 2ζω0·s/(s² + 2ζω0·s + ω0²): its half-power band "
                                "is ω0·(√(1+ζ²) ± ζ) (assumed: wide enough for ±30 % in stiffness and inertia)",
                                gt=0)
    damping_phase: float = param(150.0, "deg", "φ: the filter's phase at f0, a lead (> 0) making up the lag of "
                                 "the computation delay and the current loop (chosen from the sampled map)",
                                 gt=(-180, "must be in (-180, 180]"), le=(180, "must be in (-180, 180]"))
    damping_commissioning: bool = param(False, "–", "True: before the run, damping_frequency and damping_phase are "
                                        "set to this drive from its sampled map without the damper (the axle "
                                        "mode's frequency, the phase of its fastest decay at damping_gain; "
                                        "models.analysis.damper_commissioning, called by wheelset-drive simulate "
                                        "and the studies; simulate() refuses it uncommissioned); the run's config "
                                        "records them")

    def __post_init__(self):
        check_fields("control", self)
        self.check_rules()

    def check_rules(self):
        """The rule that joins fields (the fields themselves checked; ``models.parameters`` checks them
        with its own error types, then calls this)."""
        T = self.T_demand
        if abs(T) > self.T_max:
            raise ValueError(f"control.T_demand = {T!r} Nm: |T_demand| must be <= T_max = {self.T_max!r} Nm")
        if self.readhesion == "peak":
            self.check_peak_search()

    def check_peak_search(self):
        """The peak-seeking scheme's rules: it needs the creep, so a vehicle-speed signal; its search range
        ordered around its start."""
        if not self.vehicle_speed_signal:
            raise ValueError("control.readhesion = 'peak' needs the creep, and so a vehicle-speed signal, but "
                             "control.vehicle_speed_signal = false: the drive does not measure the vehicle speed. "
                             "Use control.readhesion = 'threshold', or give the drive a vehicle-speed signal")
        lo, s0, hi = self.peak_creep_min, self.peak_creep_start, self.peak_creep_max
        if not lo <= s0 <= hi:
            raise ValueError(f"control.peak_creep_start = {s0!r}: must be in [peak_creep_min, peak_creep_max] = "
                             f"[{lo!r}, {hi!r}]")

    def check_damping(self, T_s):
        """The active damper's centre below the Nyquist frequency of the sample period ``T_s`` [s]."""
        if self.active_damping and not self.damping_frequency < 0.5 / T_s:
            raise ValueError(f"control.damping_frequency = {self.damping_frequency!r} Hz: must be below the "
                             f"Nyquist frequency 1/(2·T_s) = {0.5 / T_s:g} Hz of supply.T_s = {T_s!r} s")


# ================================================================================================
# Constants for the hot path
# ================================================================================================
class TractionConstants(NamedTuple):
    """Constant parameters of :func:`traction_step` (floats; flags as 0.0/1.0)."""

    T_s: float
    T_demand: float
    ramp_rate: float
    T_max: float
    P_max: float
    speed_control: float
    speed_on_vehicle: float
    v_ref: float
    kp_speed: float
    ki_speed: float
    r: float
    antislip: float
    creep_threshold: float
    accel_threshold: float
    reduce_rate: float
    recover_rate: float
    k_min: float
    V_min: float
    readhesion_peak: float
    observer_inertia: float
    torque_response_time: float
    observer_time: float
    dither_frequency: float
    dither_amplitude: float
    mean_time: float
    correlation_time: float
    seek_rate: float
    elasticity_scale: float
    peak_creep_start: float
    peak_creep_min: float
    peak_creep_max: float
    kp_creep: float
    ki_creep: float
    active_damping: float
    damping_gain: float
    damp_b0: float
    damp_a1: float
    damp_a2: float
    damp_c: float
    damp_sign: float
    damp_allpass: float


def traction_constants(control: TractionControl, T_s: float) -> TractionConstants:
    """Pack the traction controller's constants (sampled at ``T_s``, usually the FOC's)."""
    c = control
    b0, a1, a2, ap_c, sign, allpass = damping_filter_coefficients(T_s, c.damping_frequency, c.damping_zeta,
                                                                  c.damping_phase)
    return TractionConstants(
        T_s=T_s, T_demand=float(c.T_demand), ramp_rate=c.ramp_rate, T_max=c.T_max, P_max=float(c.P_max),
        speed_control=1.0 if c.speed_control else 0.0,
        speed_on_vehicle=1.0 if c.speed_feedback == "vehicle" else 0.0,
        v_ref=c.v_ref, kp_speed=c.kp_speed, ki_speed=c.ki_speed, r=c.wheel_radius,
        antislip=1.0 if c.antislip else 0.0, creep_threshold=c.creep_threshold,
        accel_threshold=c.accel_threshold, reduce_rate=c.reduce_rate, recover_rate=c.recover_rate,
        k_min=c.k_min, V_min=c.V_min, readhesion_peak=1.0 if c.readhesion == "peak" else 0.0,
        observer_inertia=c.observer_inertia, torque_response_time=c.torque_response_time,
        observer_time=c.observer_time, dither_frequency=c.dither_frequency,
        dither_amplitude=c.dither_amplitude, mean_time=c.mean_time, correlation_time=c.correlation_time,
        seek_rate=c.seek_rate, elasticity_scale=c.elasticity_scale, peak_creep_start=c.peak_creep_start,
        peak_creep_min=c.peak_creep_min, peak_creep_max=c.peak_creep_max, kp_creep=c.kp_creep, ki_creep=c.ki_creep,
        active_damping=1.0 if c.active_damping else 0.0,
        damping_gain=c.damping_gain, damp_b0=b0, damp_a1=a1, damp_a2=a2, damp_c=ap_c, damp_sign=sign,
        damp_allpass=allpass)


# ================================================================================================
# Array layouts
# ================================================================================================
#: Traction-control state (float64 array, updated in place by :func:`traction_step`).
TRACTION_STATE_NAMES = (("T_ramped", "x_speed", "k_antislip", "omega_wheel_prev", "started") + RA_STATE_NAMES
                        + ("damp_bp1", "damp_bp2", "damp_ap"))
TS_TRAMP, TS_XSPEED, TS_KAS, TS_WPREV, TS_STARTED = range(5)
#: the first slot of the peak-seeking re-adhesion's states (``electric.readhesion.RA_STATE_NAMES``)
TS_RA = 5
#: the active damper's filter states, after the re-adhesion's
TS_DBP1, TS_DBP2, TS_DAP = range(TS_RA + len(RA_STATE_NAMES), TS_RA + len(RA_STATE_NAMES) + 3)
N_TRACTION_STATE = len(TRACTION_STATE_NAMES)

#: Traction-control outputs.
TRACTION_OUT_NAMES = ("T_ref", "creep", "rim_accel", "slipping", "T_command", "T_damping")
TO_TREF, TO_CREEP, TO_ACCEL, TO_SLIP, TO_TCMD, TO_TDAMP = range(len(TRACTION_OUT_NAMES))
N_TRACTION_OUT = len(TRACTION_OUT_NAMES)


# ================================================================================================
# Hot path: plain scalar code (numba-compilable, ``electric.jitable``; also callable from Python)
# ================================================================================================
def ramped_demand(state, tp):
    """The torque demand after its rate limit ``ramp_rate`` [Nm]; advances ``state[TS_TRAMP]``."""
    T_r = state[TS_TRAMP]
    step = tp.ramp_rate * tp.T_s
    dT = tp.T_demand - T_r
    if dT > step:
        dT = step
    elif dT < -step:
        dT = -step
    T_r += dT
    state[TS_TRAMP] = T_r
    return T_r


def speed_command(state, tp, T_r, omega_wheel, V, T_hi, T_lo):
    """The speed PI's torque [Nm], in [−T_lo, min(T_r⁺, T_hi)] (cruise control: it never asks for more than the
    ramped demand; T_hi, T_lo the limits of :func:`torque_limits`), with clamping anti-windup (the integrator
    only integrates back into the range)."""
    v = V if tp.speed_on_vehicle > 0.5 else tp.r * omega_wheel
    e = tp.v_ref - v
    T_sp = tp.kp_speed * e + state[TS_XSPEED]
    upper = T_r if T_r > 0.0 else 0.0
    if upper > T_hi:
        upper = T_hi
    lower = -T_lo
    if T_sp > upper:
        T_sp = upper
        if e < 0.0:
            state[TS_XSPEED] += tp.T_s * tp.ki_speed * e
    elif T_sp < lower:
        T_sp = lower
        if e > 0.0:
            state[TS_XSPEED] += tp.T_s * tp.ki_speed * e
    else:
        state[TS_XSPEED] += tp.T_s * tp.ki_speed * e
    return T_sp


def torque_limits(tp, omega_motor, T_cap_pos, T_cap_neg):
    """(T_hi, T_lo) [Nm]: the limits of the torque reference, T_ref in [−T_lo, T_hi]: T_max, the power limit
    P_max/|ω_motor| and the machine's envelope (``T_cap_pos``, ``T_cap_neg``, magnitudes, from
    ``electric.current_control.torque_capability``; infinite: none)."""
    T_hi = tp.T_max
    T_lo = tp.T_max
    if T_cap_pos < T_hi:
        T_hi = T_cap_pos
    if T_cap_neg < T_lo:
        T_lo = T_cap_neg
    w_abs = abs(omega_motor)
    if w_abs * T_hi > tp.P_max:  # written as a product: no division at standstill or with P_max = inf
        T_hi = tp.P_max / w_abs
    if w_abs * T_lo > tp.P_max:
        T_lo = tp.P_max / w_abs
    return T_hi, T_lo


def traction_step(state, tp, omega_wheel, V, out, omega_motor=0.0, T_cap_pos=math.inf, T_cap_neg=math.inf):
    """One sample of traction control: torque demand with a ramp, optional speed PI, the limits, anti-slip.

    ``state`` (:data:`TRACTION_STATE_NAMES`) is updated in place; ``tp`` a
    :class:`TractionConstants`; ``omega_wheel`` [rad/s] the measured wheel speed, ``V`` [m/s] the
    vehicle speed, ``omega_motor`` [rad/s] the motor's, ``T_cap_pos``, ``T_cap_neg`` [Nm] the machine's torque
    envelope there (magnitudes; ``electric.current_control.torque_capability``, infinite without field
    weakening; the defaults: no power limit and no envelope, as before these inputs). Writes ``out`` (:data:`TRACTION_OUT_NAMES`); ``out[TO_TREF]`` is the motor-torque
    reference [Nm] for :func:`~electric.current_control.foc_step`, limited to
    [−T_lo, T_hi] (:func:`torque_limits`): the limited reference. Nothing is allocated.
    """
    T_hi, T_lo = torque_limits(tp, omega_motor, T_cap_pos, T_cap_neg)
    T_r = ramped_demand(state, tp)
    T_cmd = speed_command(state, tp, T_r, omega_wheel, V, T_hi, T_lo) if tp.speed_control > 0.5 else T_r
    if T_cmd > T_hi:
        T_cmd = T_hi
    elif T_cmd < -T_lo:
        T_cmd = -T_lo

    # anti-slip (electric.antislip): creep and rim acceleration against thresholds
    creep = wheel_creep(tp, omega_wheel, V)
    dT = damped_correction(state, tp, omega_motor) if tp.active_damping > 0.5 else 0.0
    accel = rim_acceleration(tp, omega_wheel, state[TS_WPREV], state[TS_STARTED])
    state[TS_WPREV] = omega_wheel
    state[TS_STARTED] = 1.0
    if tp.readhesion_peak > 0.5 and tp.antislip > 0.5:
        # peak-seeking re-adhesion (electric.readhesion): a creep loop whose target seeks the adhesion peak
        out[TO_TREF] = peak_readhesion(state, TS_RA, tp, T_cmd, creep, omega_wheel, omega_motor, V)
        slipping = 1.0 if out[TO_TREF] < T_cmd else 0.0
    else:
        k, slipping = antislip_factor(tp, state[TS_KAS], creep, accel)
        state[TS_KAS] = k
        out[TO_TREF] = antislip_torque(T_cmd, k)

    if tp.active_damping > 0.5:  # ΔT on the reference, the limits again
        out[TO_TREF] = limited(out[TO_TREF] + dT, T_hi, T_lo)
    out[TO_TDAMP] = dT
    out[TO_CREEP] = creep
    out[TO_ACCEL] = accel
    out[TO_SLIP] = slipping
    out[TO_TCMD] = T_cmd


def damped_correction(state, tp, omega_motor):
    """The active damper's ΔT [Nm] (``electric.active_damping``) from the motor speed; its filter starts in
    steady state at the first sample."""
    if state[TS_STARTED] < 0.5:
        damping_initial_state(state, tp, omega_motor, TS_DBP1, TS_DBP2, TS_DAP)
    return damping_torque(state, tp, omega_motor, TS_DBP1, TS_DBP2, TS_DAP)


def limited(T, T_hi, T_lo):
    """T [Nm] in [−T_lo, T_hi]."""
    if T > T_hi:
        return T_hi
    if T < -T_lo:
        return -T_lo
    return T


#: the steps :func:`traction_step` calls besides the anti-slip's and the active damper's (``electric.jitable``)
HOT_PATH = (ramped_demand, speed_command, torque_limits, damped_correction, limited)


def traction_initial_state(state, T_start=0.0):
    """Reset the traction state: ramp at ``T_start`` [Nm], integrator 0, torque factor 1."""
    state[TS_TRAMP] = T_start
    state[TS_XSPEED] = 0.0
    state[TS_KAS] = 1.0
    state[TS_WPREV] = 0.0
    state[TS_STARTED] = 0.0
    readhesion_initial_state(state, TS_RA)
    state[TS_DBP1] = 0.0
    state[TS_DBP2] = 0.0
    state[TS_DAP] = 0.0


# ================================================================================================
# Python-level wrapper for users' own scripts
# ================================================================================================
@dataclass(frozen=True)
class TractionInputs:
    """Inputs of traction control: measured wheel speed [rad/s], vehicle speed [m/s], motor speed [rad/s] (the
    power limit) and the machine's torque envelope there [Nm] (magnitudes; infinite: none)."""

    omega_wheel: float
    V: float
    omega_motor: float = 0.0
    T_cap_pos: float = math.inf
    T_cap_neg: float = math.inf


@dataclass(frozen=True)
class TractionOutputs:
    """Outputs of traction control (:data:`TRACTION_OUT_NAMES`): torque reference [Nm], creep,
    rim acceleration [m/s²], slipping flag, command before anti-slip [Nm]."""

    T_ref: float
    creep: float
    rim_accel: float
    slipping: float
    T_command: float
    T_damping: float


@dataclass(frozen=True)
class TractionState:
    """Traction-control states (:data:`TRACTION_STATE_NAMES`)."""

    T_ramped: float
    x_speed: float
    k_antislip: float
    omega_wheel_prev: float
    started: float
    ra_creep_centre: float
    ra_dither_phase: float
    ra_x_creep: float
    ra_omega_motor_prev: float
    ra_T_ref_prev: float
    ra_T_motor: float
    ra_T_load: float
    ra_creep_filtered: float
    ra_T_load_mean: float
    ra_creep_mean: float
    ra_cov: float
    ra_var: float
    ra_active: float
    damp_bp1: float
    damp_bp2: float
    damp_ap: float


check_layout(TractionOutputs, TRACTION_OUT_NAMES)
check_layout(TractionState, TRACTION_STATE_NAMES)


class TractionController(SampledController):
    """Traction control for scripts: ``sample(omega_wheel, V)`` → motor-torque reference [Nm]."""

    State = TractionState
    Outputs = TractionOutputs

    def __init__(self, control: TractionControl, T_s: float):
        super().__init__()
        self.control = control
        self.tp = traction_constants(control, T_s)
        self.reset()

    def reset(self, T_start=0.0):
        traction_initial_state(self.state, T_start)
        self.out[:] = 0.0

    def sample(self, omega_wheel, V, omega_motor=0.0, T_cap_pos=math.inf, T_cap_neg=math.inf):
        """Run one sample; returns the motor-torque reference [Nm]. ``omega_motor`` [rad/s] for the power limit
        P_max, ``T_cap_pos``, ``T_cap_neg`` [Nm] the machine's envelope (``torque_capability``; default none)."""
        traction_step(self.state, self.tp, omega_wheel, V, self.out, omega_motor, T_cap_pos, T_cap_neg)
        return float(self.out[TO_TREF])

    def step(self, inputs: TractionInputs) -> TractionOutputs:
        self.sample(inputs.omega_wheel, inputs.V, inputs.omega_motor, inputs.T_cap_pos, inputs.T_cap_neg)
        return self.outputs()
