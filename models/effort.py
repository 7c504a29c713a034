"""The steady tractive effort against speed of an inverter-fed drive or vehicle (``wheelset-drive effort``),
drawn against the specified envelope, the machine's envelope and the adhesion limit.

For each vehicle speed v [m/s] and each driven axle (a drive config is one axle; a vehicle config sums its
axles, each with its own parameters):

- **Delivered.** The motor torque is the least of the demand ``control.T_demand``, the traction control's
  ``control.T_max``, its power limit ``control.P_max``/ω (motor shaft; ∞ = off) and the
  envelope the controller delivers at the motor speed ω (``electric.current_control.sampled_max_torque_point``: the voltage-limited
  maximum-torque law of ``electric.field_weakening``, at the voltage the field-weakening controller's
  sampled steady state leaves the machine; with ``supply.field_weakening = false`` the fixed-flux bound
  ``fixed_flux_torque`` instead). The motor speed includes the steady creep: the wheels turn at the speed
  where the creep torques of both wheels, from the adhesion law at v, balance the wheel torque T/χ
  (the lowest non-negative creep, as ``models.steady_state.foc_operating_point``), ω = ω_wheel/χ with
  ω_wheel = (v + s·max(v, v_min))/r̄; torque and creep are iterated to a fixed point (they move each other
  by ≈ the creep, ~1 %). The axle's effort is the rail force Σ T_i*/r_i of its wheels (= T/(χ·r) for equal
  wheels). Where the wheel torque exceeds the adhesion peak, no steady state exists: the axle is
  *adhesion-limited*, its effort given as the drive's T/(χ·r̄) at the creep-free speed.
- **Specified.** min(F_start, P/v) with F_start = Σ T_max/(χ·r̄) and P = Σ P_max: the starting effort flat
  to the base speed, then constant power.
- **Machine.** Σ T_env(ω0)/(χ·r̄) at the creep-free speed ω0 = v/(χ·r̄): the machine alone, its three
  regions (current-limited, constant power, breakdown-limited ∝ 1/ω²) named per speed.
- **Adhesion.** The largest steady rail force of each axle at v, both wheels at one wheel speed (for equal
  wheels Σ μ_peak·N), the peak found on a creep grid from 1e-7 to 1 and refined by golden section.
- **Load transfer** (a vehicle with ``locomotive.load_transfer``). The wheel loads at the delivered forces, a
  fixed point forces → ``VehicleParameters.axle_load_changes`` (a = (F − R)/m inside, as the simulation's
  transfer) → each axle at its own loads → forces; the adhesion limit at those loads. An axle whose torque
  asks more than the adhesion up to the anti-slip's threshold is, with ``control.antislip``, held at the
  threshold creep (the anti-slip's creep (r_c·ω − V)/max(V, control.V_min) = ``creep_threshold``, each wheel's
  law at that wheel speed): limit ``antislip``; without anti-slip it is ``adhesion`` (docs/effort.md).

The line-fed motor is refused (``supply.kind = "line"``): at the fixed supply frequency it gives torque
only in a band of a few per cent around its synchronous speed, so a curve over the speed range does not
exist for it.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from electric.current_control import sampled_max_torque_point
from electric.field_weakening import envelope_point, fixed_flux_torque

from .parameters import V_MAX, ConfigError
from .steady_state import SyncFrameModel, bisect

#: creeps scanned for the adhesion peak (log-spaced; refined by golden section around the best)
PEAK_CREEPS = np.concatenate(([0.0], np.logspace(-7.0, 0.0, 281)))
GOLDEN = 0.5 * (math.sqrt(5.0) - 1.0)


@dataclass(frozen=True)
class EffortCurve:
    """The steady tractive effort against speed (module docstring). Arrays over the speeds ``v``; the
    per-axle arrays have one column per axle, front first."""

    v: np.ndarray                 # vehicle speed [m/s]
    F: np.ndarray                 # steady tractive effort the drive delivers, all axles [N]
    F_spec: np.ndarray            # specified envelope min(F_start, P/v) [N]
    F_machine: np.ndarray         # machine envelope alone at the creep-free speed [N]
    F_adhesion: np.ndarray        # adhesion limit [N]
    region: tuple                 # the front axle's machine region at the creep-free speed, per speed
    T_motor: np.ndarray           # (speeds, axles) delivered motor torque [Nm]
    omega_motor: np.ndarray       # (speeds, axles) motor speed with the steady creep [rad/s]
    creep: np.ndarray             # (speeds, axles) steady creep of the mean radius [–] (NaN: adhesion-limited)
    limit: tuple                  # (speeds × axles) what limits the torque: demand, T_max, P_max, machine, adhesion,
    #                               antislip (load transfer: held at the anti-slip threshold creep)
    F_start: float                # Σ T_max/(χ·r̄) [N]
    P: float                      # Σ P_max [W] (inf: no power limit)
    axle_names: tuple

    @property
    def adhesion_limited(self) -> np.ndarray:
        return np.array([any(x == "adhesion" for x in row) for row in self.limit])

    def region_spans(self) -> list:
        """[(region, first speed, last speed)] [m/s] of the front axle's machine regions, in order of speed."""
        spans = []
        for v, r in zip(self.v, self.region):
            if spans and spans[-1][0] == r:
                spans[-1][2] = float(v)
            else:
                spans.append([r, float(v), float(v)])
        return [tuple(x) for x in spans]


def _drives(params):
    drives = tuple(getattr(params, "axles", (params,)))
    for i, p in enumerate(drives):
        where = f"axle {i + 1}: " if len(drives) > 1 else ""
        if p.supply.kind != "foc":
            raise ConfigError(
                f"{where}supply.kind = {p.supply.kind!r}: the tractive-effort curve is for an inverter-fed drive, "
                f"supply.kind = \"foc\"; the line-fed motor gives torque only near its synchronous speed "
                f"({p.motor.omega_sync:.4g} rad/s), e.g. --set 'supply.kind=\"foc\"'")
        if not p.control.T_demand > 0.0:
            raise ConfigError(f"{where}control.T_demand = {p.control.T_demand!r} Nm: a tractive-effort curve needs "
                              f"a motoring demand > 0")
    return drives


def check_speeds(speeds) -> np.ndarray:
    """The speeds as a float array; refused (ConfigError naming the value): none, negative, not finite."""
    try:
        v = np.asarray(speeds, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ConfigError(f"speeds = {speeds!r}: must be numbers [m/s]") from None
    if v.size == 0:
        raise ConfigError("speeds: none given; give at least one vehicle speed >= 0 [m/s]")
    bad = v[~np.isfinite(v) | (v < 0.0)]
    if bad.size:
        raise ConfigError(f"speeds: {float(bad[0])!r} m/s is not allowed; vehicle speeds must be finite and >= 0 "
                          f"(the curve is for forward running)")
    if v.max() > V_MAX:
        raise ConfigError(f"speeds: {float(v.max()):g} m/s ({3.6 * float(v.max()):g} km/h) is faster than any railway "
                          f"vehicle; allowed: 0 <= v <= {V_MAX:g} m/s ({3.6 * V_MAX:g} km/h), as track.V")
    return v


class _Axle:
    """One driven axle: its control limits, machine and wheels at a vehicle speed."""

    def __init__(self, p):
        self.p = p
        self.model = SyncFrameModel(p)
        self.chi = p.drivetrain.chi
        self.r = p.mean_wheel_radius
        self.radii = (p.wheel_radius("l"), p.wheel_radius("r"))
        self.v_min = float(p.track.creep_speed_min)
        self.P_max = float(p.control.P_max)
        self.field_weakening = bool(p.supply.field_weakening)
        self.envelope = sampled_max_torque_point  # the controller's sampled steady state: margin, sinc(ω_s·T_s/2)
        self.N0 = (p.wheel_normal_force("l"), p.wheel_normal_force("r"))
        self.scale = (1.0, 1.0)  # each wheel's load over its static one (the vehicle's load transfer)
        c = p.control
        self.antislip = bool(c.antislip)
        self.creep_threshold, self.r_control, self.V_min_control = float(c.creep_threshold), float(c.wheel_radius), \
            float(c.V_min)

    def machine(self, omega):
        """(T [Nm], region) of the machine at motor speed ``omega``."""
        s, m = self.p.supply, self.p.motor
        if self.field_weakening:
            pt = self.envelope(m, s, omega)
            return pt.T, pt.region
        return fixed_flux_torque(m, s.u_max, s.i_max, s.psi_r_ref, omega), "fixed-flux"

    def torque(self, omega):
        """(T [Nm], what limits it) at motor speed ``omega``."""
        options = [(self.p.control.T_max, "T_max"), (self.p.control.T_demand, "demand"),
                   (self.P_max / abs(omega) if omega != 0.0 else math.inf, "P_max"), (self.machine(omega)[0], "machine")]
        return min(options, key=lambda x: x[0])

    def wheel_speed(self, v, s):
        return (v + s * max(v, self.v_min)) / self.r

    def wheel_torque(self, v, s):
        """(T_l + T_r [Nm], rail force T_l/r_l + T_r/r_r [N]) at vehicle speed v and mean creep s."""
        w = self.wheel_speed(v, s)
        T_l = self.scale[0] * self.model.creep_torque(w, "l", V=v)
        T_r = self.scale[1] * self.model.creep_torque(w, "r", V=v)
        return T_l + T_r, T_l / self.radii[0] + T_r / self.radii[1]

    def peak(self, v):
        """(creep, wheel torque, rail force) at the adhesion peak at vehicle speed v."""
        g = [self.wheel_torque(v, s)[0] for s in PEAK_CREEPS]
        k = int(np.argmax(g))
        a, b = PEAK_CREEPS[max(k - 1, 0)], PEAK_CREEPS[min(k + 1, PEAK_CREEPS.size - 1)]
        x1, x2 = b - GOLDEN * (b - a), a + GOLDEN * (b - a)
        f1, f2 = self.wheel_torque(v, x1)[0], self.wheel_torque(v, x2)[0]
        while b - a > 1e-13 * max(b, 1e-6):
            if f1 >= f2:
                b, x2, f2 = x2, x1, f1
                x1 = b - GOLDEN * (b - a)
                f1 = self.wheel_torque(v, x1)[0]
            else:
                a, x1, f1 = x1, x2, f2
                x2 = a + GOLDEN * (b - a)
                f2 = self.wheel_torque(v, x2)[0]
        s = max([(g[k], PEAK_CREEPS[k]), (f1, x1), (f2, x2)])[1]
        T_w, F = self.wheel_torque(v, s)
        return s, T_w, F

    def steady(self, v, s_peak, T_w_peak):
        """(T [Nm], ω [rad/s], creep, rail force [N], limit) of the steady state at vehicle speed v."""
        omega0 = self.wheel_speed(v, 0.0) / self.chi
        omega, s = omega0, 0.0
        for _ in range(100):
            T, _ = self.torque(omega)
            need = lambda x: self.wheel_torque(v, x)[0] - T / self.chi  # noqa: E731
            f0 = need(0.0)
            # a law that jumps at s = 0 (Eq. 4 without regularization) holds a torque up to μ(0⁺) at s = 0
            s = 0.0 if f0 >= 0.0 else bisect(need, 0.0, s_peak, 1e-15, fa=f0)
            if T / self.chi > T_w_peak or math.isnan(s):  # beyond the peak: no steady state
                T, _ = self.torque(omega0)
                return T, omega0, math.nan, T / (self.chi * self.r), "adhesion"
            new = self.wheel_speed(v, s) / self.chi
            done = abs(new - omega) <= 1e-14 * max(abs(omega), 1.0)
            omega = new
            if done:
                break
        T, limit = self.torque(omega)
        if s == 0.0:  # held within the law's jump at zero creep: the rail force is what the torque asks
            return T, omega, s, T / (self.chi * self.r), limit
        return T, omega, s, self.wheel_torque(v, s)[1], limit


    # -- the vehicle's load transfer (``locomotive.load_transfer``) ------------------------------------------
    def set_load_change(self, dQ, where):
        """Load each wheel with ΔQ/2 [N] over its static N0 (``VehicleParameters.axle_load_changes``)."""
        N = (self.N0[0] + 0.5 * dQ, self.N0[1] + 0.5 * dQ)
        if min(N) <= 0.0:
            raise ConfigError(f"{where}: the load transfer ΔQ = {dQ:.4g} N lifts a wheel (static loads "
                              f"{self.N0[0]:.4g}, {self.N0[1]:.4g} N): no steady traction; lower control.T_max or "
                              f"check the locomotive's heights and distances")
        self.scale = (N[0] / self.N0[0], N[1] / self.N0[1])

    def peak_at_loads(self, v, static_peak):
        """:meth:`peak` at the current loads: the static peak scaled when both wheels scale alike (μ does not
        depend on the load), else searched again."""
        if self.scale[0] == self.scale[1]:
            s, T_w, F = static_peak
            return s, self.scale[0] * T_w, self.scale[0] * F
        return self.peak(v)

    def control_creep(self, v, s):
        """The anti-slip's creep (r_c·ω_wheel − V)/max(V, V_min) (``electric.antislip.wheel_creep``, r_c =
        ``control.wheel_radius``, V_min = ``control.V_min``) at the mean creep ``s`` of this module."""
        return (self.r_control * self.wheel_speed(v, s) - v) / max(v, self.V_min_control)

    def threshold_creep(self, v):
        """The mean creep s (ω_wheel = (v + s·max(v, track.creep_speed_min))/r̄) at which the anti-slip's creep
        is ``control.creep_threshold``: ω_thr = (v + s_thr·max(v, control.V_min))/r_c."""
        omega = (v + self.creep_threshold * max(v, self.V_min_control)) / self.r_control
        return (self.r * omega - v) / max(v, self.v_min)

    def steady_at_loads(self, v, peak):
        """:meth:`steady` at the current loads; where the torque asks more than the adhesion up to the anti-slip's
        threshold (beyond the peak, or a steady creep above the threshold) the anti-slip holds the axle at the
        threshold creep: rail force Σ μ(s_thr)·N_i, limit ``antislip`` (with ``control.antislip`` off:
        ``adhesion``, no steady state)."""
        T, omega, s, F, limit = self.steady(v, peak[0], peak[1])
        if not self.antislip or (limit != "adhesion" and self.control_creep(v, s) <= self.creep_threshold):
            return T, omega, s, F, limit
        s = self.threshold_creep(v)
        T_w, F = self.wheel_torque(v, s)
        return self.chi * T_w, self.wheel_speed(v, s) / self.chi, s, F, "antislip"


def _transferred_steady(vehicle, axles, v, static_peaks, tol=1e-11, max_iter=200):
    """([(T, ω, s, F, limit)] per axle, [peak at its load] per axle) at vehicle speed v with the load transfer:
    the fixed point forces → ΔQ (``axle_load_changes`` at the running resistances of v: the quasi-static
    transfer the simulation applies, a = (F − R)/m inside) → each axle's steady state at its own loads →
    forces. It contracts: ∂ΔQ/∂F ~ h/L ≈ 0.1 and ∂F_i/∂N_i ≈ μ < 0.5."""
    try:
        return _load_fixed_point(vehicle, axles, v, static_peaks, tol, max_iter)
    finally:  # the axles back at their static loads for the next speed
        for ax in axles:
            ax.scale = (1.0, 1.0)


def _load_fixed_point(vehicle, axles, v, static_peaks, tol, max_iter):
    R_locomotive, R_trailing = vehicle.running_resistances(v)
    forces = np.array([ax.steady(v, pk[0], pk[1])[3] for ax, pk in zip(axles, static_peaks)])
    for _ in range(max_iter):
        dQ = vehicle.axle_load_changes(forces, R_locomotive, R_trailing)
        peaks, states = [], []
        for j, (ax, pk) in enumerate(zip(axles, static_peaks)):
            ax.set_load_change(float(dQ[j]), f"axle {j + 1} at {3.6 * v:.4g} km/h")
            peaks.append(ax.peak_at_loads(v, pk))
            states.append(ax.steady_at_loads(v, peaks[-1]))
        new = np.array([x[3] for x in states])
        done = float(np.max(np.abs(new - forces))) <= tol * max(float(np.sum(np.abs(new))), 1.0)
        forces = new
        if done:
            return states, peaks
    raise ArithmeticError(f"the load transfer's fixed point did not converge at {v:g} m/s in {max_iter} iterations")


def tractive_effort_curve(params, speeds) -> EffortCurve:
    """The steady tractive effort at each vehicle speed in ``speeds`` [m/s, ≥ 0] of a ``DriveParameters`` or
    ``VehicleParameters`` under FOC (module docstring)."""
    drives = _drives(params)
    v = check_speeds(speeds)
    axles = [_Axle(p) for p in drives]
    n, m = v.size, len(axles)
    F, F_machine, F_adhesion = np.zeros(n), np.zeros(n), np.zeros(n)
    T_motor, omega_motor, creep = np.zeros((n, m)), np.zeros((n, m)), np.zeros((n, m))
    limits, regions = [], []
    transfer = bool(getattr(params, "load_transfer", False))
    for k, vk in enumerate(v):
        row = []
        peaks = [ax.peak(vk) for ax in axles]
        if transfer:
            states, peaks = _transferred_steady(params, axles, vk, peaks)
        else:
            states = [ax.steady(vk, pk[0], pk[1]) for ax, pk in zip(axles, peaks)]
        for j, ax in enumerate(axles):
            F_peak = peaks[j][2]
            T, omega, s, F_axle, limit = states[j]
            env = envelope_point(ax.p.motor, ax.p.supply, ax.wheel_speed(vk, 0.0) / ax.chi)
            F[k] += F_axle
            F_machine[k] += env.T / (ax.chi * ax.r)
            F_adhesion[k] += F_peak
            T_motor[k, j], omega_motor[k, j], creep[k, j] = T, omega, s
            row.append(limit)
            if j == 0:
                regions.append(env.region)
        limits.append(tuple(row))
    F_start = sum(ax.p.control.T_max / (ax.chi * ax.r) for ax in axles)
    P = sum(ax.P_max for ax in axles)
    with np.errstate(divide="ignore"):
        F_spec = np.minimum(F_start, np.where(v > 0.0, P / np.where(v > 0.0, v, 1.0), math.inf))
    names = tuple(getattr(params, "axle_names", ("axle1",)))
    return EffortCurve(v=v, F=F, F_spec=F_spec, F_machine=F_machine, F_adhesion=F_adhesion, region=tuple(regions),
                       T_motor=T_motor, omega_motor=omega_motor, creep=creep, limit=tuple(limits),
                       F_start=float(F_start), P=float(P), axle_names=names)


# ------------------------------------------------------------------------------------------------
# Files: effort.csv and effort.png
# ------------------------------------------------------------------------------------------------
def write_csv(curve: EffortCurve, path) -> None:
    """``effort.csv``: one row per speed, the units in the header."""
    head = ["v [m/s]", "v [km/h]", "F [kN]", "F_spec [kN]", "F_machine [kN]", "F_adhesion [kN]", "P_rail [kW]",
            "machine_region"]
    for name in curve.axle_names:
        head += [f"T_motor_{name} [Nm]", f"omega_motor_{name} [rad/s]", f"creep_{name} [-]", f"limit_{name}"]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for k, v in enumerate(curve.v):
            row = [repr(float(v)), f"{3.6 * v:.6g}", f"{curve.F[k] / 1e3:.9g}", f"{curve.F_spec[k] / 1e3:.9g}",
                   f"{curve.F_machine[k] / 1e3:.9g}", f"{curve.F_adhesion[k] / 1e3:.9g}",
                   f"{curve.F[k] * v / 1e3:.9g}", curve.region[k]]
            for j in range(len(curve.axle_names)):
                row += [f"{curve.T_motor[k, j]:.9g}", f"{curve.omega_motor[k, j]:.9g}", f"{curve.creep[k, j]:.6g}",
                        curve.limit[k][j]]
            w.writerow(row)


def plot(curve: EffortCurve, path, title="") -> None:
    """``effort.png``: the four curves against speed [km/h], the machine's regions shaded and named."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    v = 3.6 * curve.v
    fig, ax = plt.subplots(figsize=(9, 5.5))
    shades = {"current": "#e8f0fb", "power": "#fbf3e4", "voltage": "#fbe8e8"}
    labels = {"current": "I current-limited", "power": "II constant power", "voltage": "III breakdown-limited"}
    spans = curve.region_spans()
    for k, (r, lo, hi) in enumerate(spans):
        end = spans[k + 1][1] if k + 1 < len(spans) else hi  # shade up to where the next region starts
        ax.axvspan(3.6 * lo, 3.6 * end, color=shades.get(r, "#f0f0f0"), lw=0, label=f"machine region {labels.get(r, r)}")
    F_top = 1.15 * max(float(np.max(curve.F_spec[np.isfinite(curve.F_spec)], initial=0.0)),
                       float(np.max(curve.F)), 1.0)
    ax.plot(v, curve.F_adhesion / 1e3, "-.", color="tab:green", label="adhesion limit Σ μ_peak·N")
    ax.plot(v, curve.F_machine / 1e3, ":", color="tab:red", lw=2, label="machine envelope (field weakening)")
    ax.plot(v, curve.F_spec / 1e3, "--", color="k", label="specified min(F_start, P/v)")
    slip = curve.adhesion_limited
    ax.plot(v, np.where(slip, np.nan, curve.F) / 1e3, "-", color="tab:blue", lw=2, label="delivered (steady, with creep)")
    if slip.any():
        ax.plot(v, np.where(slip, curve.F, np.nan) / 1e3, "-", color="tab:blue", lw=0.8, alpha=0.6,
                label="drive's effort above the adhesion limit (no steady state)")
    ax.set_ylim(0.0, F_top / 1e3)
    ax.set_xlim(v[0], v[-1])
    ax.set_xlabel("vehicle speed v [km/h]")
    ax.set_ylabel("tractive effort F [kN]")
    ax.set_title(title or "steady tractive effort against speed")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write(curve: EffortCurve, out_dir, title="") -> list:
    """Write ``effort.csv`` and ``effort.png`` into ``out_dir`` (made if missing); returns the names."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_csv(curve, out_dir / "effort.csv")
    plot(curve, out_dir / "effort.png", title)
    return ["effort.csv", "effort.png"]
