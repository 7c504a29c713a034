"""The wheel–rail contact of each wheel: its radius, load and adhesion law, the laws through zero creep,
creep-force relaxation, adhesion that changes along the track, and the vehicle the creep forces drive
(docs/contact.md).

Per wheel i (l, r), with the vehicle speed V and position x:

    N_i   = Q_i + (m/2)·g                                           (Eq. 2, MODEL-NOTES 5)
    w_i   = r_i·φ̇_i − V,   s_i = w_i / max(|V|, v_min)              (Eq. 3, MODEL-NOTES 6)
    μ_i   = law_i(x)(s_i, w_i);  for |s| < s_r:  μ(s_r, s_r·V̄)·s/s_r   (creep regularization)
    T*_i  = r_i·μ_i·N_i
    L = 0:  T_i = T*_i                                              (the paper: instantaneous)
    L > 0:  (L/V̄)·dT_i/dt + T_i = T*_i,  V̄ = max(|V|, v_min)         (relaxation, a first-order lag)
            relaxation = "slope":  L = L0·max(μ'_i, φ·μ'_0)/μ'_0,        (the lag follows the law's slope:
            μ'_i = dμ/ds at V (∂μ/∂s + V̄·∂μ/∂w), μ'_0 its value at 0       Kalker, L = f11/k_c; docs/contact.md)
    m_v·dV/dt = Σ T_i/r_i − F_res(V),  dx/dt = V                     (the vehicle; m_v = 0: V constant)
    F_res = a·sat(V/v_min) + b·V + c·V·|V|                           (Davis form, regularized at rest)

The functions below are the hot path: plain scalar code, compiled by numba for the reference model
(``models.compiled``) and mirrored as Exudyn symbolic expressions by the builder. :func:`contact_tables`
packs one parameter set into the constant arrays the compiled kernel takes.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .adhesion import N_COEFFS
from .adhesion import law_dmu as law_slopes  # (∂μ/∂s, ∂μ/∂w) of the law ``kind``
from .adhesion import law_mu as law_value  # μ(s, w) of the law ``kind`` with coefficients ``c``


def regularized_mu(kind, s, w, c, s_reg, V_reg):
    """μ(s, w) of a law made linear through zero creep below ``s_reg``: μ(s_r, s_r·V̄)·s/s_r for
    |s| < s_r (continuous at ±s_r, a finite slope at 0); the law as given for ``s_reg = 0``."""
    if s_reg > 0.0 and -s_reg < s < s_reg:
        return law_value(kind, s_reg, s_reg * V_reg, c) * (s / s_reg)
    return law_value(kind, s, w, c)


def regularized_slope(kind, s, w, c, s_reg, V_reg):
    """dμ/ds of :func:`regularized_mu` along the creep at the vehicle speed (w = s·V̄ moves with s):
    μ(s_r, s_r·V̄)/s_r on the linear part, else ∂μ/∂s + V̄·∂μ/∂w."""
    if s_reg > 0.0 and -s_reg < s < s_reg:
        return law_value(kind, s_reg, s_reg * V_reg, c) / s_reg
    d_s, d_w = law_slopes(kind, s, w, c)
    return d_s + V_reg * d_w


def slope_relaxation_length(slope, L0, slope0, floor):
    """The slope-following relaxation length L0·max(slope/slope0, floor) [m] (``track.relaxation = "slope"``):
    Kalker's L = (∂F/∂s)/k_c with the contact stiffness k_c = N·slope0/L0 that makes L(0) = L0; on the
    falling branch and where the law saturates the floor φ·L0."""
    q = slope / slope0
    return L0 * (q if q > floor else floor)


def origin_slope(law, s_reg):
    """μ'_0, the law's slope at zero creep as the contact uses it: μ(s_r, 0)/s_r with regularization, else
    ∂μ/∂s(0⁺, 0) (the right-hand slope of a law that jumps at 0)."""
    if s_reg > 0.0:
        return float(law.mu(s_reg, 0.0)) / s_reg
    return float(law.dmu(0.0, 0.0)[0])


def wheel_law(x, base, seg_start, seg_end, seg_law):
    """Index of the law under a wheel at track position ``x`` [m]: a patch's law on the patch (the
    last one listed wins where patches overlap), else ``base``. ``seg_law[j] < 0``: patch j does not
    touch this wheel."""
    law = base
    for j in range(seg_start.shape[0]):
        if seg_law[j] >= 0 and seg_start[j] <= x < seg_end[j]:
            law = seg_law[j]
    return law


def creep_speed(V, v_min):
    """The creep's denominator max(|V|, v_min) [m/s]."""
    a = -V if V < 0.0 else V
    return a if a > v_min else v_min


def running_resistance(V, a, b, c, v_min):
    """F_res(V) = a·sat(V/v_min) + b·V + c·V·|V| [N] (Davis; the constant term regularized at rest)."""
    sat = V / v_min
    if sat > 1.0:
        sat = 1.0
    elif sat < -1.0:
        sat = -1.0
    absV = -V if V < 0.0 else V
    return a * sat + b * V + c * V * absV


class ContactTables(NamedTuple):
    """One parameter set's contact as the compiled kernel takes it (every law in one table)."""

    kinds: np.ndarray       # (n_laws,) int64: each law's kind (models.adhesion)
    coeffs: np.ndarray      # (n_laws, N_COEFFS) float64: each law's coefficients, zero-padded (Polach's hold
                            # its wheel's load)
    law_l: int              # index of the left wheel's own law
    law_r: int
    seg_start: np.ndarray   # (n_patches,) float64 [m]
    seg_end: np.ndarray
    seg_law_l: np.ndarray   # (n_patches,) int64: law index on the patch, −1 if the patch misses this wheel
    seg_law_r: np.ndarray
    r_l: float              # rolling radii [m]
    r_r: float
    N_l: float              # normal forces [N]
    N_r: float
    relaxation_length: float   # L [m] (with relax_slope: L at zero creep)
    relax_slope: float         # 1.0: relaxation = "slope", 0.0: "constant"
    relax_floor: float         # the slope form's floor φ [–]
    slope0: np.ndarray         # (n_laws,) float64: each law's μ'_0 (origin_slope)
    s_reg: float               # s_r [–]
    v_min: float               # [m/s]
    vehicle_mass: float        # m_v [kg]; 0: V constant
    res_a: float
    res_b: float
    res_c: float


class ContactScalars(NamedTuple):
    """The scalars of a ``ContactTables`` (no arrays): what the specialised and batched kernels take."""

    r_l: float
    r_r: float
    N_l: float
    N_r: float
    relaxation_length: float
    s_reg: float
    v_min: float
    vehicle_mass: float
    res_a: float
    res_b: float
    res_c: float
    relax_slope: float
    relax_floor: float
    slope0_l: float            # μ'_0 of each wheel's own law (ContactTables.slope0)
    slope0_r: float


def contact_scalars(ct: ContactTables) -> ContactScalars:
    """The scalar fields of ``ct``, and each wheel's own law's μ'_0."""
    own = {"slope0_l": ct.slope0[ct.law_l], "slope0_r": ct.slope0[ct.law_r]}
    return ContactScalars(*(float(own[f] if f in own else getattr(ct, f)) for f in ContactScalars._fields))


def law_coefficients(ct: ContactTables, law: int) -> tuple:
    """Law ``law``'s ``N_COEFFS`` coefficients (zero-padded) as a tuple of floats (the row of ``ct.coeffs``)."""
    return tuple(float(v) for v in ct.coeffs[law])


class WheelLaws:
    """The laws of both wheels and of every patch, one entry per distinct (law, load)."""

    def __init__(self, params):
        self.laws = []      # law objects
        self._keys = {}
        self.law_l = self._add(params.adhesion_law("l"))
        self.law_r = self._add(params.adhesion_law("r"))
        self.patches = []   # (start, end, law_l or −1, law_r or −1)
        from .parameters import make_adhesion_law
        for pt in params.track.patches:
            wheels = pt.get("wheels", "both")
            idx = {}
            for side in ("l", "r"):
                if wheels == "both" or wheels == ("left" if side == "l" else "right"):
                    idx[side] = self._add(make_adhesion_law(pt["adhesion"], params.wheel_normal_force(side)))
                else:
                    idx[side] = -1
            self.patches.append((float(pt["start"]), float(pt["start"]) + float(pt["length"]), idx["l"], idx["r"]))

    def _add(self, law):
        key = (law.kind, law.coefficients)
        if key not in self._keys:
            self._keys[key] = len(self.laws)
            self.laws.append(law)
        return self._keys[key]

    def at(self, side, x):
        """The law object under wheel ``side`` at position ``x`` [m]."""
        law = self.law_l if side == "l" else self.law_r
        for start, end, l_idx, r_idx in self.patches:
            j = l_idx if side == "l" else r_idx
            if j >= 0 and start <= x < end:
                law = j
        return self.laws[law]


#: RK4's stability limit on the negative real axis: |R(h·λ)| ≤ 1 for −2.785 ≤ h·λ ≤ 0
RK4_REAL_LIMIT = 2.785


def _check_floor_steppable(params):
    """Refuse a slope-following lag whose floor RK4 cannot step: the lag's fastest rate V̄/(φ·L0) times h
    must stay below :data:`RK4_REAL_LIMIT`, at the run's speed (with a vehicle mass its initial speed and the
    speed controller's v_ref, the speed it runs up to). The implicit solver has no such limit."""
    if params.simulation.solver == "exudyn-implicit":
        return
    t = params.track
    speeds = [abs(params.V or 0.0), float(t.creep_speed_min)]
    ctl = getattr(params, "control", None)
    if params.vehicle.mass > 0 and ctl is not None and getattr(ctl, "speed_control", False):
        speeds.append(abs(float(getattr(ctl, "v_ref", 0.0) or 0.0)))
    V = max(speeds)
    L_min = float(t.relaxation_floor) * float(t.relaxation_length)
    h = float(params.simulation.h)
    if h * V / L_min > RK4_REAL_LIMIT:
        from .parameters.errors import ConfigError
        need = h * V / (RK4_REAL_LIMIT * float(t.relaxation_length))
        raise ConfigError(
            f"track.relaxation_floor = {t.relaxation_floor:g}: with relaxation_length = {t.relaxation_length:g} m "
            f"the slope-following lag's fastest rate V/(floor·L) = {V / L_min:.4g} 1/s at V = {V:g} m/s is more than "
            f"RK4 can step at simulation.h = {h:g} s (h·rate = {h * V / L_min:.3g} > {RK4_REAL_LIMIT:g}); allowed: "
            f"relaxation_floor >= {need:.3g}, or a smaller h, or the implicit solver")


def lag_unsteppable_from(params, t, V):
    """The first time [s] at which the run's vehicle speed ``V`` [m/s] (over ``t``) took the slope-following
    lag's fastest rate beyond what RK4 can step at h (see :func:`_check_floor_steppable`, which checks the
    speeds known before the run), or None. A vehicle without a speed controller can run faster than any of
    them; past that time the creep forces are numerically unstable, not physical."""
    t_ = params.track
    if (t_.relaxation != "slope" or t_.relaxation_length <= 0 or params.simulation.solver == "exudyn-implicit"
            or len(V) == 0):
        return None
    V_limit = RK4_REAL_LIMIT * float(t_.relaxation_floor) * float(t_.relaxation_length) / float(params.simulation.h)
    over = np.nonzero(np.abs(np.asarray(V, dtype=float)) > V_limit)[0]
    return (float(t[over[0]]), V_limit) if over.size else None


def contact_tables(params) -> ContactTables:
    """The contact of ``params`` packed for the compiled kernel."""
    wl = WheelLaws(params)
    n = len(wl.laws)
    kinds = np.array([law.kind for law in wl.laws], dtype=np.int64)
    coeffs = np.zeros((n, N_COEFFS))
    for i, law in enumerate(wl.laws):
        c = law.coefficients
        coeffs[i, :len(c)] = c
    seg = np.array([p[:2] for p in wl.patches], dtype=float).reshape(-1, 2)
    seg_law = np.array([p[2:] for p in wl.patches], dtype=np.int64).reshape(-1, 2)
    t, v = params.track, params.vehicle
    slope = t.relaxation == "slope" and t.relaxation_length > 0.0
    slope0 = np.array([origin_slope(law, float(t.creep_regularization)) if slope else 1.0 for law in wl.laws])
    if slope:
        _check_floor_steppable(params)
    if slope and not np.all(slope0 > 0.0):
        raise ValueError(f"track.relaxation = 'slope' needs each law's slope at zero creep > 0, got "
                         f"{', '.join(f'{x:g}' for x in slope0)} (laws {', '.join(law.name for law in wl.laws)})")
    return ContactTables(
        kinds=kinds, coeffs=coeffs, law_l=int(wl.law_l), law_r=int(wl.law_r),
        seg_start=np.ascontiguousarray(seg[:, 0]), seg_end=np.ascontiguousarray(seg[:, 1]),
        seg_law_l=np.ascontiguousarray(seg_law[:, 0]), seg_law_r=np.ascontiguousarray(seg_law[:, 1]),
        r_l=params.wheel_radius("l"), r_r=params.wheel_radius("r"),
        N_l=params.wheel_normal_force("l"), N_r=params.wheel_normal_force("r"),
        relaxation_length=float(t.relaxation_length), relax_slope=1.0 if slope else 0.0,
        relax_floor=float(t.relaxation_floor), slope0=slope0, s_reg=float(t.creep_regularization),
        v_min=float(t.creep_speed_min), vehicle_mass=float(v.mass),
        res_a=float(v.resistance_a), res_b=float(v.resistance_b), res_c=float(v.resistance_c))
