"""The paper's qualitative claims judged on the study's rows (``models.analysis.paper``): each as a
:class:`Claim` (claim, reproduced, evidence; the quantity it was judged on)."""
from __future__ import annotations

import math

import numpy as np

from .merit import SATURATION_TOLERANCE
from .paper_study import BASE_C, BASE_K, PAPER_DAMPING, PAPER_STIFFNESS, row_names


def _monotonic(values, sign):
    d = np.diff(np.asarray(values, dtype=float))
    return bool(np.all(sign * d > 0))


class Claim(tuple):
    """One of the paper's claims judged: unpacks as ``(claim, reproduced, evidence)``; ``quantity`` names
    what the verdict was judged on (the matrix prints it in each cell)."""

    def __new__(cls, claim, reproduced, evidence, quantity):
        self = super().__new__(cls, (claim, bool(reproduced), evidence))
        self.quantity = quantity
        return self

    @property
    def claim(self):
        return self[0]

    @property
    def reproduced(self):
        return self[1]

    @property
    def evidence(self):
        return self[2]


#: A fall of the saturated amplitude counts only beyond the resolution to which the limit cycle is measured
#: (the saturation check's tolerance, ``models.analysis.merit.SATURATION_TOLERANCE``).
AMPLITUDE_RESOLUTION = SATURATION_TOLERANCE


def _mrad(values):
    return ", ".join(f"{1e3 * a:.4g}" for a in values)


def _saturated(rows):
    """The rows' saturated amplitudes and limit-cycle frequencies, or None where a row has no saturation
    run or did not saturate (then the claim is not decided by the limit cycle)."""
    if not all(math.isfinite(r.get("saturated_amplitude_rad", math.nan)) for r in rows):
        return None
    freqs = [r.get("saturated_frequency_Hz", r["twist_frequency_Hz"]) for r in rows]
    return [r["saturated_amplitude_rad"] for r in rows], freqs, all(r.get("saturated", False) for r in rows)


def _amplitude_claim(claim, rows, values, unit, symbol, freq_ok, freq_text):
    """An amplitude claim ("the amplitude falls with ...") judged on the saturated limit-cycle amplitude: it
    falls when it decreases monotonically and by more than AMPLITUDE_RESOLUTION over the row. The twist at
    t_k (a transient still growing after a 1-s run) is given as the paper's reading."""
    transient = [r["twist_amplitude_rad"] for r in rows]
    reading = (f"the paper's reading, the twist at t_k (a transient): {_mrad(transient)} mrad "
               f"({'falls' if _monotonic(transient, -1) else 'does not fall'})")
    over = f" for {symbol} = " + ", ".join(f"{v:g}" for v in values) + f" {unit}"
    sat = _saturated(rows)
    if sat is None:
        freqs = [r["twist_frequency_Hz"] for r in rows]
        return Claim(claim, _monotonic(transient, -1) and freq_ok(freqs),
                     f"no saturation runs: judged on {reading}{over}; frequency {freq_text(freqs)}",
                     "twist at t_k (paper's reading; no limit cycle)")
    amps, freqs, all_sat = sat
    fall = (amps[0] - amps[-1]) / amps[0]
    falls = _monotonic(amps, -1) and fall > AMPLITUDE_RESOLUTION
    ok = all_sat and falls and freq_ok(freqs)
    evidence = (f"saturated limit-cycle twist amplitude {_mrad(amps)} mrad{over} ({-100 * fall:+.2g} % over the row; "
                f"a fall counts beyond the {100 * AMPLITUDE_RESOLUTION:g} % the limit cycle is resolved to); "
                f"limit-cycle frequency {freq_text(freqs)}; {reading}")
    if not all_sat:
        evidence += "; not every run saturated, so the limit cycle does not decide"
    return Claim(claim, ok, evidence, "saturated limit-cycle amplitude")


def _frequency_spread(freqs):
    return (max(freqs) - min(freqs)) / np.mean(freqs)


def _damping_decides_claim(damp):
    """"Damping does not decide whether self-excitation occurs", judged on the sign of the axle mode's
    eigenvalue at each damping: reproduced when the mode is unstable (Re λ > 0) at every damping of the row.
    Without eigenvalues (no operating point), on the growth factor over t_k, labelled as such."""
    claim = "Damping does not decide whether self-excitation occurs"
    grow = [r["growth_factor"] for r in damp]
    reading = ("the paper's reading, the growth of the twist from its seed within t_k: a factor "
               + ", ".join(f"{g:.3g}" for g in grow))
    rates = [r.get("axle_growth_rate_1_s", math.nan) for r in damp]
    over = " for c2 = c3 = " + ", ".join(f"{c:g}" for c in PAPER_DAMPING) + " Nms/rad"
    if not all(math.isfinite(x) for x in rates):
        return Claim(claim, all(g > 3 for g in grow), f"no eigenvalues at the operating point: judged on {reading}"
                     f"{over} (self-excited: > 3)", "growth factor over t_k (no eigenvalues)")
    unstable = [x > 0 for x in rates]
    verdict = ("unstable at every damping" if all(unstable) else "stable at every damping: no self-excitation"
               if not any(unstable) else "the sign changes within the row: damping decides")
    return Claim(claim, all(unstable),
                 "axle-antisymmetric mode's growth rate Re λ = " + ", ".join(f"{x:.4g}" for x in rates) + f" 1/s{over} "
                 f"({verdict}); {reading}", "sign of the axle mode's eigenvalue")


def claims(rows, params=None):
    """Each of the paper's qualitative claims as a :class:`Claim` (claim, reproduced, evidence; quantity)."""
    by = {r["name"]: r for r in rows}
    damp = [by.get(n) for n in row_names("damping")]
    stiff = [by.get(n) for n in row_names("stiffness")]
    out = []
    if all(damp):
        out.append(_amplitude_claim(
            "The amplitude falls with damping while the dominant frequency stays", damp, PAPER_DAMPING, "Nms/rad",
            "c2 = c3", lambda f: _frequency_spread(f) < 0.02,
            lambda f: ", ".join(f"{x:.1f}" for x in f) + f" Hz (spread {100 * _frequency_spread(f):.2f} %)"))
        out.append(_damping_decides_claim(damp))
    if all(stiff):
        axle = ", ".join(f"{r['axle_frequency_Hz']:.1f}" for r in stiff)
        out.append(_amplitude_claim(
            "The amplitude falls with stiffness while the dominant frequency rises", stiff, PAPER_STIFFNESS, "Nm/rad",
            "k2 = k3", lambda f: _monotonic(f, +1),
            lambda f: ", ".join(f"{x:.1f}" for x in f) + f" Hz (axle mode √(k2/I_kl)/2π = {axle} Hz)"))
    if all(stiff) and all(damp):
        es = [r["E_el_kWs"] for r in stiff]
        ed = [r["E_el_kWs"] for r in damp]
        out.append(Claim("The energy rises with stiffness and with damping",
                         _monotonic(es, +1) and _monotonic(ed, +1),
                         "E_el over t_k (Table 3's quantity) = " + ", ".join(f"{e:.2f}" for e in es)
                         + " kWs over the stiffness row; " + ", ".join(f"{e:.2f}" for e in ed) + " kWs over the damping row",
                         "E_el over t_k (Table 3)"))
    base = by.get(row_names("damping")[0])
    if base:
        out.append(_current_claim(base, params))
    if all(damp) and all("t90_s" in r for r in damp):
        t90 = [r["t90_s"] for r in damp]
        sat = [r["saturated"] for r in damp]
        out.append(Claim("More damping shortens the convergence time of the vibration",
                         all(sat) and _monotonic(t90, -1),
                         "time to 90 % of the saturated twist amplitude, started at the operating point: "
                         + ", ".join(f"{t:.3f}" for t in t90) + " s for c2 = c3 = " + ", ".join(f"{c:g}" for c in PAPER_DAMPING)
                         + " Nms/rad" + ("" if all(sat) else " (not every run saturated within "
                                         f"{damp[0]['saturation_t_end_s']:g} s)"), "t90 of the limit cycle"))
    return out


def _current_claim(base, params):
    """The stator current carries the torsional frequency: the ‖i_s‖ line against the twist's frequency."""
    fc, ft = base["current_magnitude_frequency_Hz"], base["twist_frequency_Hz"]
    ok = any(abs(fc - m * ft) < 0.03 * m * ft for m in (1, 2)) and base["current_magnitude_oscillation_A"] > 0.1
    evidence = (f"base case: the stator current magnitude ‖i_s‖ oscillates by "
                f"±{base['current_magnitude_oscillation_A']:.3g} A at {fc:.1f} Hz; the twist's dominant "
                f"frequency is {ft:.1f} Hz")
    if params is not None:
        from ..checks import mechanical_modes
        modes = mechanical_modes(params.replace(drivetrain=dict(k2=BASE_K, k3=BASE_K, c2=BASE_C, c3=BASE_C)))
        evidence += ("; undamped drivetrain modes " + ", ".join(f"{m.frequency_Hz:.1f} Hz (pinion share "
                                                                f"{m.pinion_share:.2f})" for m in modes))
        if params.symmetric_wheels:
            evidence += (". With equal wheels the antisymmetric axle mode leaves pinion, gear and rotor at rest, "
                         "so the motor feels it only through the creep's nonlinearity; the current shows the "
                         "drivetrain modes that move the rotor")
    return Claim("The stator current carries the torsional frequency, so it can monitor the vibration",
                 ok, evidence, "‖i_s‖ spectrum line vs the twist frequency")
