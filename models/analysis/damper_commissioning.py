"""Commissioning the active damper (``control.active_damping``, ``electric.active_damping``) to the drive it is
fitted to: its centre frequency and phase from the drive's own sampled map, as a commissioning engineer sets a
drive-train damper from a measured resonance and a phase test.

1. The target mode: the axle-antisymmetric mode of the sampled map without the damper (delay and ZOH exact,
   ``models.analysis.sampled``); its frequency is f0. Where the damper cannot reach it (equal axle halves: the
   mode leaves the rotor at rest, docs/foc.md "Active damping"), the least stable oscillatory mechanical mode
   it does reach instead.
   Reachable means: to first order in the gain the mode's eigenvalue moves by Δλ = K·b·e^{jφ} (the filter's
   unit gain and set phase at its centre), so Re Δλ(φ) = K·|b|·cos(φ + arg b); two small-gain probes of the
   map at φ = 0° and 90° give |b| and arg b (the eigenvalue sensitivity to a feedback gain, measured on the
   map; first-order perturbation of a simple eigenvalue), and |b| must exceed :data:`REACHABLE`.
2. The phase at the working gain ``control.damping_gain``: stepped over the circle in 15° and refined to
   0.47° (a phase test on the drive: set φ, measure the decay), the one where the damped modes grow slowest:
   the modes the damper moves within ±25 % of f0 (:data:`NEAR`: the target, and a mode of the filter that
   couples with it: near f0 they can hybridise, and the target's own decay alone would pick a phase that
   leaves its partner growing). Modes outside the band (the drivetrain-symmetric mode at 200-330 Hz) are
   not in the cost: the band-pass does not damp them, and trading the target's decay for theirs left the
   target growing at +10.7 1/s where it can reach −18.7 (docs/foc.md, "the range"). The optimum is narrow
   (at s0 = 0.05 with light wheels −18.7 1/s at the best phase, −0.65 at 2.4° from it), hence the fine
   steps. The first-order phase
   180° − arg b is not used: at the working gain the filter's own poles (near f0) couple with the mode and the
   best phase moves (measured on the off-centre wheelset: 114° first-order, −2.6 1/s; 165° at K_d = 4000,
   −6.8 1/s; docs/foc.md).

The gain and ζ are not commissioned: ``control.damping_gain`` and ``damping_zeta`` as given.
"""
from __future__ import annotations

import math

import numpy as np

#: the probes' gain [Nms/rad]: 5 % of the default K_d, where Δλ is linear in K to < 1 % (docs/foc.md)
PROBE_GAIN = 200.0
#: the target must move by at least this much per unit gain [1/s per Nms/rad] to count as reachable; the
#: finite-difference noise of an unreachable mode's eigenvalue is ~1e-9·|λ| ≈ 1e-6 1/s over PROBE_GAIN
REACHABLE = 1e-7
#: the damped modes: those the damper moves within this fraction of f0 (the target and its filter partner)
NEAR = 0.25
MECHANICAL = ("axle", "drivetrain", "clutch", "electromechanical")


def _eigen(params):
    from .sampled import sampled_foc_eigen
    lam = sampled_foc_eigen(params)[0]
    return lam[np.isfinite(lam)]


def _moved(lam0, lam):
    """The eigenvalue of ``lam`` nearest ``lam0`` (the same mode with a small gain)."""
    return complex(lam[int(np.argmin(np.abs(lam - lam0)))])


def damper_sensitivity(params, eigenvalue, f0):
    """(|b|, arg b [rad]): Re Δλ = K·|b|·cos(φ + arg b) of the mode at ``eigenvalue`` (of ``params`` without the
    damper) with the damper centred at ``f0`` [Hz], from the two probes of the module docstring."""
    probe = {"active_damping": True, "damping_gain": PROBE_GAIN, "damping_frequency": float(f0)}
    re = []
    for phase in (0.0, 90.0):
        lam = _eigen(params.replace(control={**probe, "damping_phase": phase}))
        re.append(_moved(eigenvalue, lam).real - eigenvalue.real)
    # Re Δλ(0) = K|b| cos(arg b), Re Δλ(90°) = −K|b| sin(arg b)
    return math.hypot(re[0], re[1]) / PROBE_GAIN, math.atan2(-re[1], re[0])


def commission_damper(params):
    """(params with ``control.damping_frequency`` and ``damping_phase`` commissioned, the target mode's name,
    its frequency [Hz], |b| [1/s per Nms/rad]) for an FOC drive (module docstring). Raises ``ValueError`` when
    the damper reaches no oscillatory mechanical mode."""
    from .stability import modes
    if not params.foc:
        raise ValueError(f"supply.kind = {params.supply.kind!r}: the active damper is part of the inverter's "
                         "traction control; commissioning needs supply.kind = \"foc\"")
    off = params.replace(control={"active_damping": False})
    nyquist = 0.5 / params.supply.T_s
    ms = [m for m in modes(off) if 1.0 < m.frequency_Hz < nyquist and m.name.startswith(MECHANICAL)]
    ms.sort(key=lambda m: (not m.name.startswith("axle"), -m.growth_rate))
    for m in ms:
        gain, arg = damper_sensitivity(off, m.eigenvalue, m.frequency_Hz)
        if gain > REACHABLE:
            phase = best_phase(params.replace(control={"active_damping": True,
                                                       "damping_frequency": float(m.frequency_Hz)}), m, ms)
            tuned = params.replace(control={"damping_frequency": float(m.frequency_Hz), "damping_phase": phase})
            return tuned, m.name, m.frequency_Hz, gain
    raise ValueError("the active damper reaches no oscillatory mechanical mode of this drive (every mode's "
                     f"eigenvalue moves by less than {REACHABLE:g} 1/s per Nms/rad): nothing to commission")


def commissioned(params):
    """``params`` to run: with ``control.damping_commissioning`` on an FOC drive with the damper, f0 and φ
    commissioned (:func:`commission_damper`) and the flag off (the config then records them); otherwise as
    given."""
    c = params.control
    if not (params.foc and c.active_damping and c.damping_commissioning):
        return params
    return commission_damper(params)[0].replace(control={"damping_commissioning": False})


def _wrap(phase):
    """``phase`` [°] in (−180, 180]."""
    phase = (phase + 180.0) % 360.0 - 180.0
    return 180.0 if phase == -180.0 else phase


def same_mode(mode_list, target):
    """The mode of ``mode_list`` (the drive with the damper) that is ``target`` (a mode without it): of those
    of the same kind (name up to its first '-'), the nearest in frequency."""
    kind = target.name.split("-")[0]
    same = [m for m in mode_list if m.name.startswith(kind)] or mode_list
    return min(same, key=lambda m: abs(m.frequency_Hz - target.frequency_Hz))


def changed_modes(mode_list, modes_off):
    """The modes of ``mode_list`` (the drive with the damper) that the damper moved: those without an eigenvalue
    of ``modes_off`` within 1e-3·|λ| + 1e-3 1/s (a mode it cannot reach stays to the map's noise, ~1e-9·|λ|)."""
    off = np.array([m.eigenvalue for m in modes_off])
    return [m for m in mode_list if np.min(np.abs(off - m.eigenvalue)) > 1e-3 * abs(m.eigenvalue) + 1e-3]


def damped_modes(mode_list, modes_off, target):
    """The modes of ``mode_list`` (the drive with the damper) that the damper moved within ±:data:`NEAR` of
    ``target``'s frequency (the target and a filter mode it can hybridise with); the target alone when none."""
    near = [m for m in changed_modes(mode_list, modes_off)
            if abs(m.frequency_Hz / target.frequency_Hz - 1.0) < NEAR]
    return near or [same_mode(mode_list, target)]


def best_phase(params, target, modes_off):
    """φ [°] with the damper of ``params`` (module docstring, step 2): the lowest largest growth rate of the
    damped modes (:func:`damped_modes`), then the target's."""
    from .stability import modes

    def cost(phase):
        ms = modes(params.replace(control={"damping_phase": _wrap(phase)}))
        return (max(m.growth_rate for m in damped_modes(ms, modes_off, target))
                + 0.01 * same_mode(ms, target).growth_rate)

    best = min(np.arange(-165.0, 180.1, 15.0), key=cost)
    for step in (7.5, 3.75, 1.875, 0.9375, 0.46875):
        best = min((best - step, best, best + step), key=cost)
    return float(_wrap(best))


__all__ = ["NEAR", "PROBE_GAIN", "best_phase", "changed_modes", "commission_damper", "commissioned", "damped_modes",
           "damper_sensitivity", "same_mode"]
