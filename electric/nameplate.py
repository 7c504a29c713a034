"""A motor from its nameplate: the single-cage T-equivalent circuit estimated from manufacturer data, and
the check of an operating point against the motor's rating.

The method (one rated point, the power balance and one assumption on the reactive power)
------------------------------------------------------------------------------------------
The motor is the per-phase T-equivalent circuit of its equivalent star (a delta-connected machine gives the
parameters of the star with the same terminal behaviour; the nameplate's line current is its phase current)::

    U_ph ── Rs ── jXσs ──┬── jXσr ── Rr/s ──
                        jXm
    U_ph ────────────────┴──────────────────

From the nameplate (P_rated, U_rated, f_rated, p, n_rated or slip, η, cos φ):

1. the rated current from the input power, ``I = P/(η·√3·U·cos φ)``, and the rated impedance
   ``Z_in = (U/√3)/I · (cos φ + j·sin φ)``: magnitude from the current, angle from the power factor;
2. the power balance at rated slip ``s = 1 − n/n_sync`` (``n_sync = 60·f/p``): the shaft power is the air-gap
   power less the rotor copper loss, ``P = (1 − s)·P_ag``, so ``P_rotor_cu = s·P_ag = s·P/(1 − s)``;
3. the losses. The package's motor (paper Eqs. 5–7) has copper losses only: no iron, friction, windage or stray
   losses. So that the derived machine draws the nameplate's input power at the nameplate's shaft power (and so
   reproduces its efficiency), every loss other than the rotor copper loss is put into the stator resistance:
   ``3·I²·Rs = P/η − P_ag``. **Rs is therefore an effective resistance**, larger than the winding's DC
   resistance (typically 1.5–3×: the stator copper loss is commonly a third to a half of a motor's losses).
   The rotor copper loss, fixed by the slip, is exact. Consequences: the stator drop and the no-load loss are
   those of the whole machine; a test-measured Rs (IEC 60034-28) would be lower;
4. the reactances. With Rs known, ``Z_in − Rs − jXσs`` must equal ``jXm ∥ (Rr/s + jXσr)``: two real equations
   for Xm, Xσ = Xσs + Xσr and Rr, with the leakage split ``Xσs = k·Xσ`` stated (IEEE Std 112 gives k by
   design class: 0.5 for NEMA designs A and D and for wound rotors, 0.4 for design B, 0.3 for design C). The
   third condition is either
   - the **no-load current** I_0 where it is known: at no load the machine is ``Rs + j(Xσs + Xm)``, so
     ``Xσs + Xm = √((U_ph/I_0)² − Rs²)`` (the IEC 60034-28 / IEEE Std 112 no-load test, with the no-load loss
     in Rs as above); Xσ then follows by a one-dimensional root search; or
   - the **total leakage reactance** Xσ in per unit of the rated impedance (``x_leakage``), assumed when I_0 is
     not known: at standstill the machine is nearly its leakage, so ``x_leakage ≈ I_N / I_locked`` — a
     datasheet's starting-current ratio I_A/I_N gives it roughly (6–7 is typical of IEC 60034-12 design N
     motors, hence the default 0.15; the effective Rs and a deep bar's skin effect make one cage's starting
     current lower than 1/x_leakage). The rotor branch then follows in closed form.
   The rotor impedance is taken on the stable side of the torque–speed curve, and the derived machine must
   have a breakdown torque of at least 1.6 × its rated torque (IEC 60034-1's minimum for induction motors):
   that bounds the leakage from above and so I_0 from below.

This is the rated-point estimation of the manufacturer-data methods (J. Pedra, "On the determination of
induction motor parameters from manufacturer data for electromagnetic transient programs", IEEE Trans. Power
Syst. 23(4), 2008, which fits a double cage to rated, starting and breakdown data; K. Lee, S. Frank, P. K. Sen
et al., "Estimation of induction motor equivalent circuit parameters from nameplate data", North American Power
Symposium 2012, which uses the nameplate with NEMA design data and IEEE Std 112's split) reduced to a single
cage, which is what the package's motor is: one cage cannot reproduce both the rated point and the starting
current, so the rated point is kept exactly and the starting current only approximately.

The package's conventions (electric.motor): ``U`` is the peak phase voltage ``√2·U_rated/√3``; the T-equivalent
magnetising inductance is ``M = Xm/ω = 3/2·Lm``; ``Ls = Lσs + Lm``, ``Lr = Lσr + Lm``.
"""
from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

from .bisection import bisection
from .fieldspec import PLAIN_TYPES, check_fields, documented, param
from .motor import InductionMotor

#: A motor's rated slip above this is not a motor at its rating (large motors slip 0.5–2 %, small ones up to
#: 5–8 %, high-slip NEMA design D up to 13 %).
SLIP_MAX = 0.2
#: the least breakdown torque / rated torque of a derived motor: IEC 60034-1's occasional excess torque (an
#: induction motor must carry 1.6 × its rated torque for 15 s at rated voltage and frequency); a circuit below it
#: is not the nameplate's motor
BREAKDOWN_MIN = 1.6
#: the default total leakage reactance when I_0 is not given [pu of the rated impedance]
X_LEAKAGE_DEFAULT = 0.15
#: the root search for Xσ when I_0 is given: grid points over the feasible range, then bisection
_GRID = 400


#: the keys a nameplate must give
REQUIRED = ("P_rated", "U_rated", "f_rated", "pole_pairs", "efficiency", "power_factor")


class NameplateError(ValueError):
    """A nameplate that no single-cage induction machine satisfies; the message names the value and what is
    allowed."""


@documented
@dataclass(frozen=True)
class Nameplate:
    """An induction motor's nameplate (``[nameplate]``), the data a manufacturer gives, from which
    :func:`motor_from_nameplate` estimates the equivalent circuit (method: this module's docstring). Give
    ``n_rated`` or ``slip_rated``, and ``I_0`` or ``x_leakage`` (or neither: ``x_leakage`` is then assumed).
    The keys without a default must be given."""

    FIELD_TYPES = PLAIN_TYPES

    P_rated: float = param(None, "W", "rated power, mechanical at the shaft (nameplate)", gt=0,
                           default_text="required")
    U_rated: float = param(None, "V", "rated voltage, RMS line to line (nameplate)", gt=0, default_text="required")
    f_rated: float = param(None, "Hz", "rated supply frequency (nameplate)", gt=0, default_text="required")
    pole_pairs: int = param(None, "–", "pole pairs p (a 4-pole motor has p = 2; nameplate: from the synchronous "
                            "speed 60·f/p)", ge=(1, "must be an integer >= 1"), default_text="required")
    efficiency: float = param(None, "–", "rated efficiency η, shaft power / electric input power (nameplate, IEC "
                              "60034-2-1)", gt=0, lt=1, default_text="required")
    power_factor: float = param(None, "–", "rated power factor cos φ (nameplate)", gt=0, lt=1,
                                default_text="required")
    n_rated: float | None = param(None, "rpm", "rated speed (nameplate); or give slip_rated instead", gt=0)
    slip_rated: float | None = param(
        None, "–", "rated slip 1 − n_rated/n_sync, n_sync = 60·f/p; instead of n_rated", gt=0,
        le=(SLIP_MAX, f"a motor at its rating slips a few per cent; allowed: 0 < slip_rated <= {SLIP_MAX:g}"))
    I_0: float | None = param(None, "A", "no-load (magnetising) current, RMS line, at U_rated and f_rated "
                              "(datasheet or the IEC 60034-28 no-load test); fixes the magnetising reactance",
                              gt=0)
    x_leakage: float | None = param(None, "pu", "total leakage reactance (Xσs + Xσr)·I_rated/U_ph at f_rated, used "
                                    "when I_0 is not given: ≈ I_rated/I_locked, the inverse of a datasheet's "
                                    "starting-current ratio I_A/I_N. Assumed 0.15 when neither is given "
                                    "(I_A/I_N ≈ 6.7, typical of design N motors)", gt=0, lt=1,
                                    default_text="0.15 assumed")
    leakage_split: float = param(0.5, "–", "stator share Xσs/(Xσs + Xσr) of the leakage reactance: IEEE Std 112's "
                                 "empirical split, 0.5 for NEMA designs A and D and wound rotors (the default), 0.4 "
                                 "design B, 0.3 design C", gt=0, lt=1)

    def __post_init__(self):
        missing = [name for name in REQUIRED if getattr(self, name) is None]
        if missing:
            raise NameplateError(f"{', '.join(f'nameplate.{m}' for m in missing)} is missing: a nameplate needs "
                                 f"{', '.join(REQUIRED)}, and n_rated or slip_rated")
        eta, pf = self.efficiency, self.power_factor
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (eta, pf)) and eta * pf >= 1.0:
            raise NameplateError(
                f"nameplate.efficiency = {eta!r}, nameplate.power_factor = {pf!r}: efficiency × power factor = "
                f"{eta * pf:.4g} >= 1, the shaft power would reach the apparent power √3·U·I; no machine does this "
                f"(allowed: each in (0, 1))")
        check_fields("nameplate", self)
        if (self.n_rated is None) == (self.slip_rated is None):
            raise NameplateError(
                f"nameplate.n_rated = {self.n_rated!r}, nameplate.slip_rated = {self.slip_rated!r}: give the rated "
                f"speed n_rated [rpm] or the rated slip slip_rated, exactly one")
        if self.I_0 is not None and self.x_leakage is not None:
            raise NameplateError(
                f"nameplate.I_0 = {self.I_0!r} A and nameplate.x_leakage = {self.x_leakage!r} given together: each "
                f"fixes the magnetising reactance; give one (I_0 where it is known)")
        n_sync = self.n_sync
        if self.n_rated is not None and not self.n_rated < n_sync:
            raise NameplateError(
                f"nameplate.n_rated = {self.n_rated!r} rpm: a motor turns below its synchronous speed 60·f/p = "
                f"{n_sync:.6g} rpm (f_rated = {self.f_rated!r} Hz, pole_pairs = {self.pole_pairs!r}); allowed: "
                f"{n_sync * (1 - SLIP_MAX):.6g} <= n_rated < {n_sync:.6g} rpm (slip 0 to {SLIP_MAX:g})")
        if self.slip > SLIP_MAX:
            raise NameplateError(
                f"nameplate.n_rated = {self.n_rated!r} rpm: slip {self.slip:.4g} against the synchronous speed "
                f"{n_sync:.6g} rpm; a motor at its rating slips a few per cent, allowed: slip <= {SLIP_MAX:g}, "
                f"n_rated >= {n_sync * (1 - SLIP_MAX):.6g} rpm (is pole_pairs = {self.pole_pairs!r} right?)")
        if not self.efficiency < 1.0 - self.slip:
            raise NameplateError(
                f"nameplate.efficiency = {self.efficiency!r} with slip {self.slip:.4g}: the rotor copper loss alone is "
                f"s/(1 − s) of the shaft power, so the efficiency must be below 1 − s = {1 - self.slip:.6g} "
                f"(the stator and iron losses come on top)")

    # -- what the nameplate says directly ---------------------------------------------------------------
    @property
    def n_sync(self) -> float:
        """Synchronous speed 60·f/p [rpm]."""
        return 60.0 * self.f_rated / self.pole_pairs

    @property
    def slip(self) -> float:
        """Rated slip 1 − n_rated/n_sync [–]."""
        return self.slip_rated if self.slip_rated is not None else 1.0 - self.n_rated / self.n_sync

    @property
    def omega_rated(self) -> float:
        """Rated mechanical speed [rad/s]."""
        return 2.0 * math.pi * self.f_rated / self.pole_pairs * (1.0 - self.slip)

    @property
    def torque_rated(self) -> float:
        """Rated shaft torque P_rated/ω_rated [Nm]."""
        return self.P_rated / self.omega_rated

    @property
    def current_rated(self) -> float:
        """Rated current P/(η·√3·U·cos φ) [A RMS line = phase of the equivalent star]."""
        return self.P_rated / (self.efficiency * math.sqrt(3.0) * self.U_rated * self.power_factor)


@dataclass(frozen=True)
class EquivalentCircuit:
    """The per-phase T-equivalent circuit of the equivalent star at f_rated [Ω]."""

    Rs: float
    Rr: float
    X_sigma_s: float
    X_sigma_r: float
    X_m: float


def _rotor_branch(Z_parallel: complex, X_sigma_r: float):
    """(R2 = Rr/s, Xm) with ``jXm ∥ (R2 + jXσr) = Z_parallel``, R2 on the stable side (R2 > Xσr), or None where
    no positive R2 and Xm exist. From the admittance ``G − jB = 1/Z_parallel``: ``R2/(R2² + Xσr²) = G`` and
    ``1/Xm = B − Xσr/(R2² + Xσr²)``."""
    Y = 1.0 / Z_parallel
    G, B = Y.real, -Y.imag
    if G <= 0.0:
        return None
    disc = 1.0 - 4.0 * G * G * X_sigma_r * X_sigma_r
    if disc < 0.0:
        return None
    R2 = (1.0 + math.sqrt(disc)) / (2.0 * G)
    inv_Xm = B - X_sigma_r / (R2 * R2 + X_sigma_r * X_sigma_r)
    if inv_Xm <= 0.0:
        return None
    return R2, 1.0 / inv_Xm


def _circuit(plate: Nameplate, Z_in: complex, Rs: float, X_sigma: float):
    """The circuit of the rated point for a total leakage ``X_sigma`` [Ω], or None where it has no rotor branch
    (see :func:`_rotor_branch`) or its breakdown torque is below ``BREAKDOWN_MIN`` × the rated torque (or the
    rated slip not below the breakdown slip)."""
    k, s = plate.leakage_split, plate.slip
    branch = _rotor_branch(Z_in - Rs - 1j * k * X_sigma, (1.0 - k) * X_sigma)
    if branch is None:
        return None
    c = EquivalentCircuit(Rs=Rs, Rr=s * branch[0], X_sigma_s=k * X_sigma, X_sigma_r=(1.0 - k) * X_sigma,
                          X_m=branch[1])
    ok = s < breakdown_slip(c) and breakdown_torque(c, plate) >= BREAKDOWN_MIN * plate.torque_rated
    return c if ok else None


def _thevenin(c: EquivalentCircuit):
    """(voltage ratio, impedance) of the stator side seen from the rotor branch: jXm ∥ (Rs + jXσs)."""
    Z_s = c.Rs + 1j * c.X_sigma_s
    return 1j * c.X_m / (Z_s + 1j * c.X_m), 1j * c.X_m * Z_s / (Z_s + 1j * c.X_m)


def breakdown_slip(c: EquivalentCircuit) -> float:
    """The slip of the breakdown (pull-out) torque on the line, Rr/|Z_th + jXσr| with the Thevenin source
    impedance Z_th = jXm ∥ (Rs + jXσs) [–]."""
    return c.Rr / abs(_thevenin(c)[1] + 1j * c.X_sigma_r)


def breakdown_torque(c: EquivalentCircuit, plate: Nameplate) -> float:
    """The breakdown torque on the line at U_rated, f_rated [Nm]: 3·U_th²/(2·ω_sync·(R_th + |Z_th + jXσr|))."""
    ratio, Z_th = _thevenin(c)
    U_th = abs(ratio) * plate.U_rated / math.sqrt(3.0)
    omega_sync = 2.0 * math.pi * plate.f_rated / plate.pole_pairs
    return 3.0 * U_th ** 2 / (2.0 * omega_sync * (Z_th.real + abs(Z_th + 1j * c.X_sigma_r)))


def _edge(holds, lo, hi, quantity):
    """The x in [lo, hi] where ``holds`` (True at lo, False at hi) stops holding, to rounding."""
    return bisection(lambda x: -1.0 if holds(x) else 1.0, lo, hi, quantity, f_lo=-1.0, f_hi=1.0)


def _leakage_from_no_load(plate: Nameplate, Z_in: complex, Rs: float, U_ph: float) -> float:
    """The total leakage Xσ [Ω] at which the circuit draws I_0 at no load: ``Xσs + Xm = √((U_ph/I_0)² − Rs²)``.
    Searched over the Xσ where the rated point has a stable rotor branch: on a grid, then by bisection."""
    X_top = Z_in.imag / plate.leakage_split  # Xσs < Im Z_in: the magnetising branch must stay inductive
    step = X_top / _GRID

    def X_no_load(X_sigma):  # Xσs + Xm at this leakage, or None
        c = _circuit(plate, Z_in, Rs, X_sigma)
        return None if c is None else c.X_sigma_s + c.X_m

    grid = [1e-6 * step] + [step * (i + 0.5) for i in range(_GRID)]  # the first: all but no leakage
    feasible = [(x, v) for x in grid for v in [X_no_load(x)] if v is not None]
    if not feasible:
        raise NameplateError(f"nameplate: no positive leakage and magnetising reactance reproduce the rated point "
                             f"(efficiency {plate.efficiency!r}, power factor {plate.power_factor!r})")
    I_at = [U_ph / math.hypot(Rs, v) for _, v in feasible]
    I_0_min, I_0_max = min(I_at), max(I_at)
    if U_ph / plate.I_0 > Rs:
        target = math.sqrt((U_ph / plate.I_0) ** 2 - Rs * Rs)
        for (x0, v0), (x1, v1) in zip(feasible, feasible[1:]):
            if (v0 - target) * (v1 - target) <= 0.0 and x1 - x0 < 1.01 * step:
                below = v0 <= target

                def on_x0_side(x):
                    v = X_no_load(x)
                    return v is not None and (v <= target) == below
                return _edge(on_x0_side, x0, x1, "nameplate: the leakage Xσ that draws I_0")
    raise _no_load_refusal(plate, I_0_min, I_0_max)


def _no_load_refusal(plate, I_0_min, I_0_max):
    I_N = plate.current_rated
    if plate.I_0 >= I_N:
        why = f"the no-load current must be below the rated current {I_N:.5g} A"
    elif plate.I_0 >= I_0_max:
        why = (f"with power factor {plate.power_factor!r} the rated point's reactive current is "
               f"{I_N * math.sqrt(1 - plate.power_factor ** 2):.5g} A; a no-load current this large leaves no "
               f"positive leakage reactance")
    else:
        why = (f"a magnetising current this small puts so much of the rated reactive power into the leakage that the "
               f"breakdown torque falls below {BREAKDOWN_MIN:g} × the rated torque (IEC 60034-1's minimum)")
    return NameplateError(f"nameplate.I_0 = {plate.I_0!r} A: {why}; allowed here: {I_0_min:.5g} A < I_0 < "
                          f"{I_0_max:.5g} A (rated current {I_N:.5g} A)")


def equivalent_circuit(plate: Nameplate) -> EquivalentCircuit:
    """The per-phase T-equivalent circuit of the nameplate (method: the module's docstring). Raises
    :class:`NameplateError` where no single-cage machine with positive resistances and leakages reproduces it."""
    I = plate.current_rated
    U_ph = plate.U_rated / math.sqrt(3.0)
    Z_in = cmath.rect(U_ph / I, math.acos(plate.power_factor))
    s = plate.slip
    # all losses but the rotor copper loss s·P_ag in Rs: the model has no iron, friction or stray loss
    Rs = (plate.P_rated / plate.efficiency - plate.P_rated / (1.0 - s)) / (3.0 * I * I)
    if not Rs > 0.0:  # Nameplate refuses η >= 1 − s already
        raise NameplateError(f"nameplate: the losses leave no stator resistance (Rs = {Rs:.4g} Ω)")
    k = plate.leakage_split
    if plate.I_0 is not None:
        X_sigma = _leakage_from_no_load(plate, Z_in, Rs, U_ph)
    else:
        X_sigma = (X_LEAKAGE_DEFAULT if plate.x_leakage is None else plate.x_leakage) * abs(Z_in)
    c = _circuit(plate, Z_in, Rs, X_sigma)
    if c is None:
        x_max = _edge(lambda x: _circuit(plate, Z_in, Rs, x) is not None, 1e-9 * abs(Z_in), Z_in.imag / k,
                      "nameplate: the largest feasible leakage Xσ")
        raise NameplateError(
            f"nameplate.x_leakage = {X_sigma / abs(Z_in):.4g} pu"
            + (" (the default, I_0 not given)" if plate.x_leakage is None else "")
            + f": with power factor {plate.power_factor!r}, efficiency {plate.efficiency!r} and slip {s:.4g} this "
            f"much leakage leaves no positive magnetising reactance and rotor resistance with a breakdown torque of at "
            f"least {BREAKDOWN_MIN:g} × the rated torque (IEC 60034-1's minimum); allowed here: 0 < x_leakage < "
            f"{x_max / abs(Z_in):.4g} pu (or give I_0)")
    return c


def motor_from_nameplate(plate: Nameplate) -> InductionMotor:
    """The :class:`~electric.motor.InductionMotor` of the nameplate, in the package's conventions, with its
    rating fields set (rated power, rated current, rated voltage). It reproduces the nameplate's torque,
    current, power factor and efficiency at the rated speed exactly (up to rounding), and I_0 at no load where
    given."""
    if not isinstance(plate, Nameplate):
        raise TypeError(f"motor_from_nameplate({plate!r}): must be a Nameplate")
    c = equivalent_circuit(plate)
    omega = 2.0 * math.pi * plate.f_rated
    M = c.X_m / omega           # T-equivalent magnetising inductance = 3/2·Lm (electric.motor)
    Lm = M / 1.5
    return InductionMotor(
        Rs=c.Rs, Rr=c.Rr, Lm=Lm, Ls=c.X_sigma_s / omega + Lm, Lr=c.X_sigma_r / omega + Lm,
        pole_pairs=int(plate.pole_pairs), U=math.sqrt(2.0) * plate.U_rated / math.sqrt(3.0),
        f_supply=float(plate.f_rated), rated_power=float(plate.P_rated), rated_current=plate.current_rated,
        rated_voltage=float(plate.U_rated))


# ----------------------------------------------------------------------------------------------------------
# The rating check of an operating point (issue 20: "the operating point of any run reports whether the motor is
# within its rating"): one function, used by the steady state, the run summary and the command line
# ----------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RatingCheck:
    """Whether an operating point is within the motor's rating: ``within`` is True, False, or None when the
    motor gives no rating; ``lines`` say it in words, ``figures`` in numbers (SI, RMS phase current, RMS line
    voltage, mechanical power) for a summary file."""

    within: bool | None
    lines: tuple
    figures: dict

    def to_dict(self) -> dict:
        return {"within_rating": self.within, "lines": list(self.lines), **self.figures}


def _against(what, value, rated, unit):
    """(over?, the line) of ``value`` against ``rated`` (both > 0 given)."""
    ratio = abs(value) / rated
    over = ratio > 1.0 + 1e-9
    return over, f"{what} {abs(value):.5g} {unit} = {100 * ratio:.1f} % of rated {rated:.5g} {unit}: " \
                  f"{'OVER the rating' if over else 'within'}"


def rating_check(motor, i_s, u_s, power, i_s_peak=None, i_s_rms=None) -> RatingCheck:
    """The operating point against the motor's rating (``motor.rated_current``, ``rated_voltage``,
    ``rated_power``; each 0 = not given and then not checked).

    In the package's power-invariant space vectors: ``i_s`` = |i_s| the operating stator current [A] (the RMS
    phase current is |i_s|/√3), ``u_s`` = |u| the stator voltage [V] (= the RMS line voltage), ``power`` the
    mechanical power T·ω [W] (its magnitude is compared: braking too). A time run also gives ``i_s_peak``, the
    largest |i_s| of the run, and ``i_s_rms``, √(mean |i_s|²) over it (the thermal current), each stated
    against the rated current; a start's transient above it is stated, not judged otherwise."""
    rated = {"current": motor.rated_current, "voltage": motor.rated_voltage, "power": motor.rated_power}
    I_ph, U_line = i_s / math.sqrt(3.0), u_s
    figures = {"current_A_rms": I_ph, "voltage_V_rms_line": U_line, "mechanical_power_W": power,
               "rated_current_A_rms": rated["current"] or None, "rated_voltage_V_rms_line": rated["voltage"] or None,
               "rated_power_W": rated["power"] or None}
    checks = [("stator current", I_ph, rated["current"], "A"), ("stator voltage", U_line, rated["voltage"], "V"),
              ("mechanical power", power, rated["power"], "W")]
    if i_s_peak is not None:
        figures["current_peak_A_rms"] = i_s_peak / math.sqrt(3.0)
        checks.append(("highest stator current of the run", i_s_peak / math.sqrt(3.0), rated["current"], "A"))
    if i_s_rms is not None:
        figures["current_rms_over_run_A"] = i_s_rms / math.sqrt(3.0)
        checks.append(("RMS stator current over the run", i_s_rms / math.sqrt(3.0), rated["current"], "A"))
    if not any(rated.values()):
        return RatingCheck(None, ("motor rating: no rating given (set the motor from its [nameplate], or "
                                  "motor.rated_current, rated_voltage, rated_power)",), figures)
    lines, over_any = [], False
    for n, (what, value, rated_value, unit) in enumerate(checks):
        if rated_value > 0.0:
            over, line = _against(what, value, rated_value, unit)
            over_any |= over and n < 3  # the operating point judges; the run's peak and RMS are stated
            lines.append(line)
        else:
            lines.append(f"{what} {abs(value):.5g} {unit}: no rating given")
    head = f"motor rating: the operating point is {'OVER' if over_any else 'within'} the rating"
    return RatingCheck(not over_any, (head, *("  " + line for line in lines)), figures)
