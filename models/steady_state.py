"""The drive's steady operating point, and the synchronous-frame model it is an equilibrium of (beyond
the paper). ``models.analysis.stability`` linearizes this model for the eigenvalues; a run that starts at
the operating point (``initial.state = "operating-point"``) takes its states from here.

Under the direct-on-line supply the stator quantities rotate at ω_e, so in the stationary frame the
steady state is periodic. Written in the synchronous frame, i = e^{jω_e t}·I (an exact transform of
Eq. 5 for stator and rotor currents alike), and with relative angles for the elastic coordinates, the
steady state is an equilibrium of an autonomous system with 11 states:

    x = (θ_c, θ_l, θ_r, ω1, ω2, ω3, ω4, I_sd, I_sq, I_rd, I_rq)
    θ_c = φ1 − φ2 (clutch),  θ_l = χ·φ2 − φ3,  θ_r = χ·φ2 − φ4 (axle halves)

    θ̇_c = ω1 − ω2,  θ̇_l = χω2 − ω3,  θ̇_r = χω2 − ω4
    I_s·ω̇1 = M_s − k1θ_c − c1(ω1 − ω2)                                   (Eq. 1, 6)
    (I_z + χ²I_g)·ω̇2 = k1θ_c + c1(ω1 − ω2) − χ[k2θ_l + c2(χω2 − ω3)] − χ[k3θ_r + c3(χω2 − ω4)]
    I_kl·ω̇3 = k2θ_l + c2(χω2 − ω3) − r·N·μ(s_l),  likewise the right wheel     (Eqs. 2–4)
    L·İ = v − [R + Ω(ω1)·L]·I,  v = (√(3/2)·U, 0, 0, 0),                    (Eq. 5, rotated)
    Ω = blockdiag(ω_e·J, (ω_e − p·ω1)·J),  J = [[0, −1], [1, 0]]
    M_s = p·(3/2)Lm·(I_sq·I_rd − I_sd·I_rq)                                  (Eq. 6, unchanged)

The equilibrium has ω1 = ω2 = ω, ω3 = ω4 = χω and reduces to one equation in ω, the motor's
equivalent-circuit torque against the creep's: T_m(ω) = χ·r·N·(μ(s_l) + μ(s_r)). It is bracketed on a
fine grid, refined by bisection, and then polished by Newton on all 11 equations. The Jacobian is
analytic, with dμ/ds and dμ/dw from ``models.adhesion``.
"""
from __future__ import annotations

# The model, the line-fed operating point and the FOC one live in their own modules; every name is importable
# from here as before.
from .steady_state_foc import (FocOperatingPoint, foc_operating_point, foc_operating_point_with_notes,
                               operating_point_rating)
from .steady_state_line import NoOperatingPoint, OperatingPoint, bisect, creep_damping, operating_point
from .sync_frame import STATE_NAMES, SyncFrameModel

__all__ = ["STATE_NAMES", "NoOperatingPoint", "OperatingPoint", "SyncFrameModel", "bisect", "operating_point",
           "creep_damping", "FocOperatingPoint", "foc_operating_point", "foc_operating_point_with_notes",
           "operating_point_rating"]
