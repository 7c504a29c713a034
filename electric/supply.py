"""The inverter-fed supply as configured (``[supply] kind = "foc"``): the parameters of the DC link, the
inverter and the current control, :class:`SupplyFOC`.

The equations are elsewhere: the current controller in ``electric.current_control`` (which also checks a
set-up against the integration step and the DC link, :func:`~electric.current_control.check_foc`), the
inverter in ``electric.inverter``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .inverter import SQRT2, SQRT3


def check_positive(owner, name, value, allow_zero=False):
    """Refuse (ValueError naming ``owner.name`` and the value) anything but a finite number > 0 (≥ 0 with
    ``allow_zero``)."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (value >= 0.0 if allow_zero else value > 0.0)
    if not ok:
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{owner}.{name} = {value!r}: must be a finite number {bound}")


@dataclass(frozen=True)
class SupplyFOC:
    """Inverter supply with rotor-flux-oriented current control (``[supply] kind = "foc"``).

    =====================  =====  ==========  ===========================================================
    parameter              unit   default     description and source
    =====================  =====  ==========  ===========================================================
    u_dc                   V      5196.15     DC-link voltage. Default √3·U (U = 3000 V, the paper's
                                              peak phase voltage): the largest linear-SVPWM vector,
                                              u_dc/√2, then equals the line supply's |u| = √(3/2)·U.
    modulation_limit       –      1.0         fraction of u_dc/√2 the controller may use (≤ 1: the
                                              circle inscribed in the hexagon; assumed)
    T_s                    s      250e-6      controller sample time (traction controllers: 0.25–1 ms;
                                              motulator's default 250 µs)
    psi_r_ref              Vs     9.0         rotor-flux reference ψ_r (power-invariant). Assumed:
                                              0.94 × the no-load flux of the line supply (9.54 Vs),
                                              which leaves ≈ 2 % voltage margin at 94 rad/s and 10 kNm
    alpha_c                rad/s  2π·200      current-loop bandwidth. Rule of thumb (assumed):
                                              α_c ≈ 2π·f_s/20, f_s = 1/T_s = 4 kHz, so α_c·T_s ≈ 0.3
                                              and the 1.5·T_s delay costs ≈ 27° at the crossover;
                                              equals motulator 0.5.0's default
    i_max                  A      800.0       current limit |i_s| (power-invariant magnitude; phase peak
                                              √(2/3)·800 = 653 A). Assumed: ≈ 5.5 × the magnetising
                                              current ψ_r_ref/M = 146 A; ≈ 28 kNm at ψ_r_ref
    k_comp                 –      1.5         angle delay compensation k_comp·T_s·ω_s (Bae & Sul 2003);
                                              0 switches it off
    current_controller     –      "imc"       "imc": IMC PI with active resistance and explicit
                                              decoupling (Harnefors & Nee 1998); "complex_2dof": 2DOF
                                              complex-vector PI without feedforward (Briz, Degner &
                                              Lorenz, IEEE TIA 36(3) 2000, the structure motulator
                                              0.5.0 uses), see the module docstring
    sampling_correction    –      True        feed the current loop and the flux model the period-mean
                                              current (sample + j·ω_s·T_s²/(12·L_σ)·u); off, the flux
                                              settles ≈ (ω_s·T_s)²/(12·σ) low (2.4 % at 60 Hz, 250 µs)
    pwm                    –      False       False: averaged inverter (command = stator voltage);
                                              True: carrier-based SVPWM, :func:`pwm_voltage`
    f_sw                   Hz     1000.0      carrier (switching) frequency for ``pwm`` (traction:
                                              500–1000 Hz). Only used when ``pwm`` is True
    =====================  =====  ==========  ===========================================================
    """

    u_dc: float = SQRT3 * 3000.0
    modulation_limit: float = 1.0
    T_s: float = 250e-6
    psi_r_ref: float = 9.0
    alpha_c: float = 2.0 * math.pi * 200.0
    i_max: float = 800.0
    k_comp: float = 1.5
    current_controller: str = "imc"
    sampling_correction: bool = True
    pwm: bool = False
    f_sw: float = 1000.0

    def __post_init__(self):
        for name in ("u_dc", "T_s", "psi_r_ref", "alpha_c", "i_max", "f_sw"):
            check_positive("supply", name, getattr(self, name))
        check_positive("supply", "k_comp", self.k_comp, allow_zero=True)
        m = self.modulation_limit
        if not (isinstance(m, (int, float)) and math.isfinite(m) and 0.0 < m <= 1.0):
            raise ValueError(f"supply.modulation_limit = {m!r}: must be in (0, 1] (fraction of the "
                             f"linear-modulation circle u_dc/sqrt(2))")
        for name in ("pwm", "sampling_correction"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"supply.{name} = {getattr(self, name)!r}: must be true or false")
        if self.current_controller not in ("imc", "complex_2dof"):
            raise ValueError(f"supply.current_controller = {self.current_controller!r}: must be 'imc' "
                             f"or 'complex_2dof'")
        if self.T_s > 0.01:
            raise ValueError(f"supply.T_s = {self.T_s!r} s: must be <= 0.01 s (traction controllers "
                             f"sample at 0.25-1 ms)")
        if self.alpha_c * self.T_s > 1.0:
            raise ValueError(f"supply.alpha_c = {self.alpha_c!r} rad/s: alpha_c*T_s = "
                             f"{self.alpha_c * self.T_s:.3g} must be <= 1 (the sampling delay would "
                             f"destabilise the current loop; typical alpha_c*T_s is 0.1-0.3)")

    @property
    def u_max(self) -> float:
        """Largest voltage vector the controller commands [V]: modulation_limit·u_dc/√2."""
        return self.modulation_limit * self.u_dc / SQRT2
