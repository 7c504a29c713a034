"""The steady state of the inverter-fed drive in its sampled form (``supply.kind = "foc"``): the
one-sample-period map of the motor, the drivetrain, the contact and the controller, and its fixed point.

Over one sample period T_s the controller samples at its start (traction control, then ``foc_step``, whose
voltage command carries the one-sample computation delay), the inverter holds the voltage, and the reference
RK4 integrates the drive (``models.kernels.kernel``, the kernel the simulation uses). Written in the
rotor-flux frame of the controller (every αβ quantity rotated by −θ_s) and with relative mechanical angles,
this map z_k → z_{k+1} is time-invariant for the averaged inverter, and the drive's steady state is its fixed
point, found by Newton from the continuous approximation (``models.steady_state.foc_operating_point``). A
run started there (``initial.state = "operating-point"``) starts in equilibrium, and the map's Jacobian gives
the sampled system's eigenvalues (``models.analysis.sampled``).

State z, at a sample instant before the sample:

    θ_c = φ1 − φ2, θ_l = χφ2 − φ3, θ_r = χφ2 − φ4, ω1..ω4            drivetrain (7)
    i_s (d, q), i_r (d, q)                                            motor currents, flux frame (4)
    T_l, T_r                                                          creep torques (relaxation)
    V                                                                 vehicle speed (vehicle mass)
    ψ̂, x_d, x_q, u_next (d, q), u_d_next, u_q_next, u_prev (d, q)     current controller (9)
    T_ramped, x_speed, ω_wheel_prev                                   traction control (3)
    damp_bp1, damp_bp2 (, damp_ap)                                    the active damper's filter, when on

Left out, and said so: PWM (the carrier is not rotation invariant: the averaged inverter is taken) and the
anti-slip factor (a threshold scheme, not differentiable; held at 1).
"""
from __future__ import annotations

import math

import numpy as np

from .kernels import N_OUT, N_STATES, FocControl, combination, drive_plant, kernel
from .results import OVERCURRENT_FACTOR, DriveWarning  # noqa: I001
from .steady_state import foc_operating_point_with_notes

FOC_Z_NAMES_HEAD = ("theta_clutch", "theta_axle_l", "theta_axle_r", "omega_motor", "omega_pinion", "omega_wheel_l",
                    "omega_wheel_r", "i_s_d", "i_s_q", "i_r_d", "i_r_q")
_FIXED = {}  # params.to_toml() -> the fixed point of its map (a run asks for it twice)


def _rot(a, b, th):
    c, s = math.cos(th), math.sin(th)
    return c * a - s * b, s * a + c * b


class SampledFocMap:
    """The one-period map of ``params`` (see the module docstring)."""

    def __init__(self, params):
        from electric import FOC_STATE_NAMES, TRACTION_STATE_NAMES
        self.params = params.replace(supply={"pwm": False}, control={"antislip": False})
        p = self.params
        self.h = p.simulation.h
        self.chi = p.drivetrain.chi
        self.relax = p.track.relaxation_length > 0
        self.vehicle = p.vehicle.mass > 0
        from electric import N_FOC_OUT, N_FOC_STATE, N_TRACTION_OUT, N_TRACTION_STATE, foc_constants, traction_constants
        self.plant = drive_plant(p)
        self.kernel = kernel(combination(p, self.plant.ct))
        s = p.supply
        self.n_sub = int(round(s.T_s / self.h))
        self.cp = foc_constants(s, p.motor)
        self.tp = traction_constants(p.control, s.T_s)
        self.fstate0, self.fout = np.zeros(N_FOC_STATE), np.zeros(N_FOC_OUT)
        self.tstate0, self.tout = np.zeros(N_TRACTION_STATE), np.zeros(N_TRACTION_OUT)
        self.u_dc, self.f_sw = float(s.u_dc), float(s.f_sw)
        self.T_s = self.n_sub * self.h
        self.fs = {n: i for i, n in enumerate(FOC_STATE_NAMES)}
        self.ts = {n: i for i, n in enumerate(TRACTION_STATE_NAMES)}
        names = list(FOC_Z_NAMES_HEAD)
        if self.relax:
            names += ["T_creep_l", "T_creep_r"]
        if self.vehicle:
            names.append("V")
        self.i_ctrl = len(names)
        names += ["psi_hat", "x_d", "x_q", "u_next_d", "u_next_q", "u_d_next", "u_q_next", "u_prev_d", "u_prev_q",
                  "T_ramped", "x_speed", "omega_wheel_prev"]
        # the active damper's filter (electric.active_damping), when on; the all-pass only when it is used
        self.damp = tuple(n for n in ("damp_bp1", "damp_bp2", "damp_ap") if self.tp.active_damping > 0.5
                          and (n != "damp_ap" or self.tp.damp_allpass > 0.5))
        names += self.damp
        self.names = tuple(names)
        self.n = len(names)
        self.out = np.empty((2, N_OUT))

    # -- z <-> the kernel's arrays -------------------------------------------------------------------
    def to_arrays(self, z):
        p, fs, ts = self.params, self.fs, self.ts
        y = np.zeros(N_STATES + 1)
        y[0], y[1], y[2], y[3] = z[0], 0.0, -z[1], -z[2]
        y[4:8] = z[3:7]
        y[8:12] = z[7:11]  # θ = 0: the stationary frame is the flux frame now
        k = 11
        if self.relax:
            y[12], y[13] = z[k], z[k + 1]
            k += 2
        y[14] = 0.0
        if self.vehicle:
            y[15] = z[k]
            k += 1
        else:
            y[15] = p.V
        f = np.zeros_like(self.fstate0)
        f[fs["psi_hat"]], f[fs["theta_s"]], f[fs["x_d"]], f[fs["x_q"]] = z[k], 0.0, z[k + 1], z[k + 2]
        f[fs["u_alpha_next"]], f[fs["u_beta_next"]] = z[k + 3], z[k + 4]
        f[fs["u_d_next"]], f[fs["u_q_next"]] = z[k + 5], z[k + 6]
        f[fs["u_alpha_prev"]], f[fs["u_beta_prev"]] = z[k + 7], z[k + 8]
        t = self.tstate0.copy()
        t[ts["T_ramped"]], t[ts["x_speed"]], t[ts["omega_wheel_prev"]] = z[k + 9], z[k + 10], z[k + 11]
        t[ts["k_antislip"]], t[ts["started"]] = 1.0, 1.0
        for j, n in enumerate(self.damp):
            t[ts[n]] = z[k + 12 + j]
        return y, f, t

    def from_arrays(self, y, f, t):
        fs, ts = self.fs, self.ts
        th = f[fs["theta_s"]]
        z = np.empty(self.n)
        chi = self.chi
        z[0] = y[0] - y[1]
        z[1] = chi * y[1] - y[2]
        z[2] = chi * y[1] - y[3]
        z[3:7] = y[4:8]
        z[7], z[8] = _rot(y[8], y[9], -th)
        z[9], z[10] = _rot(y[10], y[11], -th)
        k = 11
        if self.relax:
            z[k], z[k + 1] = y[12], y[13]
            k += 2
        if self.vehicle:
            z[k] = y[15]
            k += 1
        z[k], z[k + 1], z[k + 2] = f[fs["psi_hat"]], f[fs["x_d"]], f[fs["x_q"]]
        z[k + 3], z[k + 4] = _rot(f[fs["u_alpha_next"]], f[fs["u_beta_next"]], -th)
        z[k + 5], z[k + 6] = f[fs["u_d_next"]], f[fs["u_q_next"]]
        z[k + 7], z[k + 8] = _rot(f[fs["u_alpha_prev"]], f[fs["u_beta_prev"]], -th)
        z[k + 9], z[k + 10], z[k + 11] = t[ts["T_ramped"]], t[ts["x_speed"]], t[ts["omega_wheel_prev"]]
        for j, n in enumerate(self.damp):
            z[k + 12 + j] = t[ts[n]]
        return z

    def step(self, z):
        """z after one sample period."""
        y, f, t = self.to_arrays(z)
        hold = np.zeros(3)
        ctl = FocControl(self.n_sub, self.chi, self.cp, f, self.fout, self.tp, t, self.tout, hold, False, self.u_dc,
                         self.f_sw)
        self.kernel(y, 0.0, self.h, 0, self.n_sub, self.n_sub + 1, self.out, 0, self.plant, ctl)
        return self.from_arrays(y, f, t)

    def jacobian(self, z):
        J = np.empty((self.n, self.n))
        for j in range(self.n):
            dz = 1e-6 * max(1.0, abs(z[j]))
            zp, zm = z.copy(), z.copy()
            zp[j] += dz
            zm[j] -= dz
            J[:, j] = (self.step(zp) - self.step(zm)) / (2.0 * dz)
        return J

    def initial_guess(self):
        """z at the controlled drive's operating point of the continuous approximation
        (``models.steady_state.foc_operating_point_with_notes``): the controller at the steady state of an
        ideal current loop (``electric.foc_magnetized_state`` with the torque)."""
        from electric import foc_magnetized_state, traction_initial_state
        p = self.params
        op = foc_operating_point_with_notes(p)
        y = np.zeros(N_STATES + 1)
        w = op.omega_motor
        y[:8] = (op.theta_clutch, 0.0, -op.theta_axle_l, -op.theta_axle_r, w, w, self.chi * w, self.chi * w)
        y[8:12] = op.currents
        y[12], y[13], y[15] = op.T_creep_l, op.T_creep_r, p.V
        f = self.fstate0.copy()
        foc_magnetized_state(f, self.cp, w, op.T_motor)
        t = self.tstate0.copy()
        c = p.control
        # the ramp reaches the demand; the limits (the envelope with field weakening, P_max) act after it
        held = c.speed_control or (p.supply.field_weakening and abs(op.T_motor) < abs(c.T_demand))
        traction_initial_state(t, c.T_demand if held else op.T_motor)
        t[self.ts["omega_wheel_prev"]] = self.chi * w
        t[self.ts["started"]] = 1.0
        if self.damp:  # the filter in steady state at the operating speed
            from electric.active_damping import damping_initial_state
            ts = self.ts
            damping_initial_state(t, self.tp, w, ts["damp_bp1"], ts["damp_bp2"], ts["damp_ap"])
        if c.speed_control:  # the integrator that holds the operating torque at the operating speed
            v_fb = p.V if c.speed_feedback == "vehicle" else p.mean_wheel_radius * self.chi * w
            e = c.v_ref - v_fb
            if op.T_motor >= c.T_demand * (1 - 1e-12) and e > 0:
                # saturated at the demand: put the PI well inside its limit, where the integrator is frozen
                t[self.ts["x_speed"]] = c.T_demand * 1.1 - c.kp_speed * e
            else:
                t[self.ts["x_speed"]] = op.T_motor - c.kp_speed * e
        return self.from_arrays(y, f, t), op

    def fixed_point(self, z0, iterations=30):
        """Newton on z = step(z), the vehicle speed held (quasi-static with a vehicle mass): the Jacobian is
        taken once and again only when the residual stops falling fast (a chord method)."""
        z = z0.copy()
        free = np.array([j for j in range(self.n) if self.names[j] != "V"])
        res, J = math.inf, None
        for _ in range(iterations):
            g = self.step(z) - z
            new = float(np.max(np.abs(g[free]) / np.maximum(1.0, np.abs(z[free]))))
            if new < 1e-12:
                res = new
                break
            if J is None or new > 0.1 * res:
                J = (self.jacobian(z) - np.eye(self.n))[np.ix_(free, free)]
            res = new
            # least squares: a state that nothing drives and that drives nothing (the speed PI's integrator
            # while the PI is saturated) is neutral, and its Newton direction is left alone
            dz = np.linalg.lstsq(J, g[free], rcond=1e-12)[0]
            if not np.all(np.isfinite(dz)):
                break
            z[free] -= dz
        return z, res


def foc_fixed_point(params):
    """(y (16 states), FOC controller state, traction state, relative residual, the map) at the fixed point of
    the sampled FOC drive: its exact steady state, the vehicle speed held."""
    key = params.to_toml()
    if key not in _FIXED:
        m = SampledFocMap(params)
        z0, _ = m.initial_guess()
        z, res = m.fixed_point(z0)
        if not res < 1e-6:  # Newton did not converge: keep the continuous approximation, and say how far off
            z1 = m.step(z0) - z0
            z, res = z0, float(np.max(np.abs(z1) / np.maximum(1.0, np.abs(z0))))
        y, f, t = m.to_arrays(z)
        if len(_FIXED) > 32:
            _FIXED.clear()
        _FIXED[key] = (y[:N_STATES].copy(), f, t, res, m, z)
    y, f, t, res, m, z = _FIXED[key]
    return y.copy(), f.copy(), t.copy(), res, m, z


def map_eigen(m, z):
    """(λ, eigenvectors over all of z) of the map ``m`` linearized at ``z``: λ = ln(μ)/T_s of the Jacobian's
    eigenvalues μ, the states the controller does not use here left out."""
    J = m.jacobian(z)
    # states the controller does not use here stay where they are (μ = 1) or are overwritten (μ = 0):
    # take them out of the eigenproblem
    unused = {"x_speed"} if not m.params.control.speed_control else set()
    unused |= {"omega_wheel_prev", "T_ramped"}
    e = np.eye(m.n)
    for j, n in enumerate(m.names):  # neutral: drives nothing and nothing drives it (a saturated PI's integrator)
        if np.allclose(J[:, j], e[:, j], rtol=0, atol=1e-12) and np.allclose(J[j], e[j], rtol=0, atol=1e-12):
            unused.add(n)
    keep = np.array([j for j, n in enumerate(m.names) if n not in unused])
    J = J[np.ix_(keep, keep)]
    mu, vec_k = np.linalg.eig(J)
    vec = np.zeros((m.n, vec_k.shape[1]), dtype=complex)
    vec[keep] = vec_k
    with np.errstate(divide="ignore", invalid="ignore"):  # μ = 0: a state the next sample overwrites
        lam = np.log(mu.astype(complex)) / m.T_s
    return lam, vec


def check_active_damping(params, margin=0.0):
    """Refuse an active damper (``control.active_damping``) that makes the sampled drive less stable: the
    largest growth rate of the sampled map (delay and zero-order hold exact) with the loop, against without
    it. Raises ``ValueError`` naming the gain, the filter, the mode's frequency and its growth rate when a mode
    grows with the loop (λ > ``margin``) faster than the fastest one without it; returns (the largest growth
    rate with, without) [1/s] otherwise. Nothing is checked with the damper off or on the line supply."""
    c = params.control
    if not (params.foc and c.active_damping):
        return None
    def fastest(p):
        _, _, _, _, m, z = foc_fixed_point(p)
        lam, _ = map_eigen(m, z)
        lam = lam[np.isfinite(lam)]
        j = int(np.argmax(lam.real))
        return complex(lam[j])
    on, off = fastest(params), fastest(params.replace(control={"active_damping": False}))
    # a mode the loop cannot reach (equal axle halves: the axle mode) comes out equal to the Jacobian's
    # finite-difference noise, ~1e-9 of |λ|
    if on.real > margin and on.real > off.real + 1e-6 * abs(on):
        raise ValueError(
            f"control.damping_gain = {c.damping_gain!r} Nms/rad (damping_frequency = {c.damping_frequency!r} Hz, "
            f"damping_zeta = {c.damping_zeta!r}, damping_phase = {c.damping_phase!r} deg) makes the mode at "
            f"{abs(on.imag) / (2 * math.pi):.1f} Hz grow at {on.real:+.3g} 1/s in the sampled map (without the "
            f"damper the fastest mode grows at {off.real:+.3g} 1/s): lower the gain or correct the phase "
            f"(docs/foc.md, \"Active damping\")")
    return on.real, off.real


#: The states of the sampled map that make up the current loop and what it drives directly: the motor's
#: currents, the flux estimator, the current controller's integrators, the held and delayed voltage commands, and
#: the motor side of the drivetrain (rotor, clutch, pinion). The axle, the wheels, the creep torques, the vehicle
#: speed, the traction control (speed PI, ramp) and the active damper's filter are held: the modes the creep
#: slope excites (the paper's axle mode, the rigid-body runaway) need the wheels and are not part of it.
CURRENT_LOOP_STATES = ("i_s_d", "i_s_q", "i_r_d", "i_r_q", "psi_hat", "x_d", "x_q", "u_next_d", "u_next_q",
                       "u_d_next", "u_q_next", "u_prev_d", "u_prev_q", "theta_clutch", "omega_motor", "omega_pinion")
_LOOP = {}  # params.to_toml() -> current_loop_growth(params): the check runs before every FOC run


def current_loop_modes(m, z):
    """λ = ln(μ)/T_s [1/s] of the current loop of the map ``m`` at ``z``: the eigenvalues μ of the map's
    Jacobian restricted to ``CURRENT_LOOP_STATES`` (every other state reset to ``z`` each period: the wheels,
    the creep and the torque reference held). A state that nothing drives and that drives nothing (μ = 1,
    unused by this controller) is left out. With the rotor speed held too the loop misses an instability of
    the rotor-clutch mode through the loop's delay (T_s = 2 ms, alpha_c = 400 rad/s: 217 Hz, +65 1/s)."""
    cols = [m.names.index(n) for n in CURRENT_LOOP_STATES]
    J = np.empty((len(cols), len(cols)))
    for k, j in enumerate(cols):
        dz = 1e-6 * max(1.0, abs(z[j]))
        zp, zm = z.copy(), z.copy()
        zp[j] += dz
        zm[j] -= dz
        J[:, k] = ((m.step(zp) - m.step(zm)) / (2.0 * dz))[cols]
    e = np.eye(len(cols))
    keep = [k for k in range(len(cols)) if not (np.allclose(J[:, k], e[:, k], rtol=0, atol=1e-12)
                                                and np.allclose(J[k], e[k], rtol=0, atol=1e-12))]
    mu = np.linalg.eigvals(J[np.ix_(keep, keep)])
    with np.errstate(divide="ignore", invalid="ignore"):  # μ = 0: a state the next sample overwrites (λ = −∞)
        return np.log(mu.astype(complex)) / m.T_s


def current_loop_growth(params):
    """The current loop's fastest mode under FOC, the wheels held (:func:`current_loop_modes`), linearized at
    the continuous approximation of the operating point (``SampledFocMap.initial_guess``; the loop's modes
    depend on the speed, the flux and the current there, not on the exact fixed point): λ [1/s], complex.
    None if the drive has no operating point to linearize at (the run-time overcurrent trip still acts)."""
    from .steady_state import NoOperatingPoint
    key = params.to_toml()
    if key not in _LOOP:
        try:
            m = SampledFocMap(params)
            z, _ = m.initial_guess()
        except NoOperatingPoint:
            lam = None
        else:
            modes = current_loop_modes(m, z)
            modes = modes[np.isfinite(modes)]
            lam = complex(modes[int(np.argmax(modes.real))]) if modes.size else None
        if len(_LOOP) > 256:
            _LOOP.clear()
        _LOOP[key] = lam
    return _LOOP[key]


def _largest_stable_alpha_c(params, iterations=8):
    """The largest alpha_c [rad/s] below ``params.supply.alpha_c`` at which the current loop's fastest mode
    decays at this T_s and operating point (bisection in ln alpha_c down to 1e-3 × it), or None if none does."""
    a_hi = float(params.supply.alpha_c)
    a_lo = 1e-3 * a_hi

    def stable(a):
        lam = current_loop_growth(params.replace(supply={"alpha_c": a}))
        return lam is not None and lam.real <= 0.0
    if not stable(a_lo):
        return None
    for _ in range(iterations):
        a = math.sqrt(a_lo * a_hi)
        a_lo, a_hi = (a, a_hi) if stable(a) else (a_lo, a)
    return a_lo


def _largest_stable_T_s(params):
    """The largest T_s [s], a whole multiple of h below ``params.supply.T_s``, at which the current loop's
    fastest mode decays at this alpha_c (bisection on the multiple, assuming one boundary), or None."""
    from .parameters import ConfigError
    h = params.simulation.h

    def stable(n):
        try:
            lam = current_loop_growth(params.replace(supply={"T_s": n * h}))
        except ConfigError:  # e.g. a T_s the carrier does not allow
            return False
        return lam is not None and lam.real <= 0.0
    n_lo, n_hi = 1, int(round(params.supply.T_s / h))
    if not stable(n_lo):
        return None
    while n_hi - n_lo > 1:
        n = (n_lo + n_hi) // 2
        n_lo, n_hi = (n, n_hi) if stable(n) else (n_lo, n)
    return n_lo * h


def check_current_loop(params):
    """Refuse a FOC run whose sampled current loop is unstable: a mode of :func:`current_loop_growth` (the exact
    one-period map, delay and zero-order hold, the wheels held) that grows. Such a loop drives the currents
    to kA within tens of ms. The modes the creep slope excites (the self-excited axle mode) need the wheels:
    they are not part of it and are never refused. Raises ``ValueError`` naming T_s, alpha_c, the mode and
    the largest stable alpha_c (or T_s) measured on the map; returns the fastest mode's growth rate [1/s] (None: nothing to check)."""
    if not params.foc:
        return None
    lam = current_loop_growth(params)
    if lam is None or lam.real <= 0.0:
        return None if lam is None else lam.real
    s = params.supply
    a_max = _largest_stable_alpha_c(params)
    allowed = (f"at T_s = {s.T_s!r} s the loop is stable up to alpha_c ≈ {a_max:.3g} rad/s (alpha_c·T_s ≈ "
               f"{a_max * s.T_s:.3g}, measured on the map)" if a_max is not None else
               f"at T_s = {s.T_s!r} s no alpha_c down to {1e-3 * s.alpha_c:.3g} rad/s is stable")
    if a_max is None:
        T_max = _largest_stable_T_s(params)
        if T_max is None:  # neither the loop's gain nor its sampling makes it decay: not the current loop's mode
            import warnings
            warnings.warn(
                f"the sampled map at the operating point has a mode at {abs(lam.imag) / (2 * math.pi):.1f} Hz growing "
                f"at {lam.real:+.4g} 1/s (the wheels held) that no smaller supply.alpha_c and no shorter supply.T_s "
                f"removes: not the current loop's instability (a limit active at the operating point, e.g. the "
                f"voltage or torque envelope), so the run goes on; the overcurrent trip at "
                f"{OVERCURRENT_FACTOR:g} × supply.i_max still stops a runaway", DriveWarning, stacklevel=3)
            return lam.real
        allowed += (f"; at alpha_c = {s.alpha_c!r} rad/s it is stable for T_s up to {T_max:.3g} s (measured on the "
                    f"map, T_s a whole multiple of simulation.h)" if T_max is not None else "")
    raise ValueError(
        f"supply.T_s = {s.T_s!r} s with supply.alpha_c = {s.alpha_c!r} rad/s (alpha_c·T_s = {s.alpha_c * s.T_s:.3g}): "
        f"the sampled current loop is unstable, its mode at {abs(lam.imag) / (2 * math.pi):.1f} Hz grows at "
        f"{lam.real:+.4g} 1/s (the one-period map with its delay and zero-order hold, the wheels held); "
        f"{allowed}; docs/foc.md, \"Stability of the sampled current loop\"")
