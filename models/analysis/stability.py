"""Eigenvalues of the coupled motor–drivetrain–creep system at its operating point, stability maps and
critical values (beyond the paper).

The operating point and the synchronous-frame model whose Jacobian is taken here live in
``models.steady_state`` (its docstring gives the equations).
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..adhesion import law_dmu
from ..parameters import ConfigError
from ..parameters.errors import check_flag
from ..steady_state import (STATE_NAMES, NoOperatingPoint, OperatingPoint, SyncFrameModel, bisect, creep_damping,
                            foc_operating_point, foc_operating_point_with_notes, operating_point,
                            operating_point_rating)
from .ranges import parse_range, resolve_name

__all__ = ["STATE_NAMES", "NoOperatingPoint", "OperatingPoint", "operating_point", "creep_damping", "Mode", "modes",
           "axle_mode", "max_growth_rate", "critical_damping", "critical_creep", "parse_map", "stability_map"]


# ----------------------------------------------------------------------------------------------
# Modes
# ----------------------------------------------------------------------------------------------
@dataclass
class Mode:
    name: str
    eigenvalue: complex
    frequency_Hz: float
    growth_rate: float
    damping_ratio: float
    shares: dict
    creep_growth_rate: float = math.nan  # part of the growth rate that comes from the creep slope

    def to_dict(self):
        return {"mode": self.name, "eigenvalue_real": self.eigenvalue.real, "eigenvalue_imag": self.eigenvalue.imag,
                "frequency_Hz": self.frequency_Hz, "growth_rate_1_per_s": self.growth_rate,
                "damping_ratio": self.damping_ratio, "energy_shares": self.shares,
                "creep_growth_rate_1_per_s": self.creep_growth_rate}


def _contact_stiffness(model, side):
    """The creep relaxation's equivalent torsional contact stiffness r²·N·μ'(0)/L [Nm/rad] (the lag
    (L/V)·dT/dt + T = T* is a spring of this stiffness in series with the creep's damper; Kalker's
    relaxation length is the creep coefficient over the contact stiffness); μ'(0) is the law's slope at
    zero creep (its smooth part; with regularization μ(s_r)/s_r). Only scales the contact's share of a
    mode's energy."""
    r, N, law = model.wheels[side]
    if model.s_reg > 0:
        slope = abs(law.mu(model.s_reg, model.s_reg * model.V)) / model.s_reg
    else:
        slope = abs(law_dmu(law.kind, 0.0, 0.0, law.coefficients)[0])
    return r * r * N * max(slope, 1e-6) / model.relax_L


def _energy_shares(model, v):
    """Time-averaged energy of eigenvector ``v`` by part: inertias, springs, magnetic; with relaxation
    the contact (½T²/k_contact per wheel), with a vehicle mass the vehicle (½·m_v·|V|²)."""
    k1, k2, k3 = model.k
    kin = 0.5 * model.J * np.abs(v[3:7]) ** 2
    pot = 0.5 * np.array([k1, k2, k3]) * np.abs(v[0:3]) ** 2
    mag = 0.5 * float(np.real(np.conj(v[7:11]) @ model.L @ v[7:11]))
    contact = 0.0
    if model.i_T is not None:
        contact = sum(0.5 * abs(v[model.i_T + j]) ** 2 / _contact_stiffness(model, side)
                      for j, side in enumerate(("l", "r")))
    vehicle = 0.5 * model.mass * abs(v[model.i_V]) ** 2 / model.r ** 2 if model.i_V is not None else 0.0
    gear = mesh = 0.0
    if model.mesh is not None:  # a compliant gear mesh: the gear wheel's inertia, the mesh spring (in contact)
        g = model.i_mesh
        gear = 0.5 * model.mesh.I_g * abs(v[g + 1]) ** 2
        mesh = 0.5 * model.mesh.mesh_stiffness * abs(v[g]) ** 2
    total = kin.sum() + pot.sum() + mag + contact + vehicle + gear + mesh
    names = ("rotor", "pinion", "wheel_l", "wheel_r")
    shares = {n: float(e / total) for n, e in zip(names, kin)}
    shares.update({n: float(e / total) for n, e in zip(("clutch", "axle_l", "axle_r"), pot)})
    shares["magnetic"] = float(mag / total)
    if model.i_T is not None:
        shares["contact"] = float(contact / total)
    if model.i_V is not None:
        shares["vehicle"] = float(vehicle / total)
    if model.mesh is not None:
        shares["gear"], shares["mesh"] = float(gear / total), float(mesh / total)
    return shares


def _name(model, lam, v, shares):
    oscillatory = abs(lam.imag) > 1e-6 * max(1.0, abs(lam))
    mech = 1.0 - shares["magnetic"] - shares.get("contact", 0.0) - shares.get("vehicle", 0.0)
    if shares.get("contact", 0.0) > 0.5 or (not oscillatory and shares.get("contact", 0.0) > 0.3):
        return "creep-relaxation"
    if shares.get("vehicle", 0.0) > 0.5:
        return "vehicle"
    if shares["magnetic"] > 0.5:
        return "electrical" if oscillatory else "electrical-real"
    if shares["magnetic"] > 0.2 and oscillatory:
        return "electromechanical"  # the drivetrain swinging on the motor's electromagnetic stiffness
    if not oscillatory:
        return "rigid-body" if shares["clutch"] + shares["axle_l"] + shares["axle_r"] < 0.5 * mech else "mechanical-real"
    pot = {k: shares[k] for k in ("clutch", "axle_l", "axle_r")}
    if shares.get("mesh", 0.0) > max(pot["clutch"], pot["axle_l"] + pot["axle_r"]):
        return "gear-mesh"
    if pot["clutch"] > pot["axle_l"] + pot["axle_r"]:
        return "clutch"
    w3, w4, w2 = v[5], v[6], v[4]
    gear = abs(model.chi * w2) if model.mesh is None else abs(v[model.i_mesh + 1])
    if np.real(w3 * np.conj(w4)) < 0 and gear < 0.5 * max(abs(w3), abs(w4)):
        return "axle-antisymmetric"
    return "drivetrain-symmetric"


def _foc_modes(params):
    """The modes of the inverter-fed drive from its sampled form (``models.analysis.sampled``), named from
    the energy shares of their drivetrain, motor-current, contact and vehicle parts."""
    from .sampled import sampled_foc_eigen
    lam, vec, m, z, _ = sampled_foc_eigen(params)
    b = SyncFrameModel(m.params)
    out = []
    for j in range(lam.size):
        lj = complex(lam[j])
        if lj.imag < -1e-9 * max(1.0, abs(lj)) or not np.isfinite(lj):
            continue
        v = vec[:, j]
        vb = np.zeros(b.n, dtype=complex)
        vb[:11] = v[:11]
        k = 11
        if b.i_T is not None:
            vb[b.i_T:b.i_T + 2] = v[k:k + 2]
            k += 2
        if b.i_V is not None:
            vb[b.i_V] = v[k]
        oscillatory = abs(lj.imag) > 1e-6 * max(1.0, abs(lj))
        ctrl = np.linalg.norm(v[m.i_ctrl:]) / max(np.linalg.norm(v), 1e-300)
        if not oscillatory and abs(lj) > 0.2 * params.supply.alpha_c and ctrl > 0.5:
            shares, name = {k: 0.0 for k in ("rotor", "pinion", "wheel_l", "wheel_r", "clutch", "axle_l", "axle_r",
                                             "magnetic")}, "controller"
        else:
            shares = _energy_shares(b, vb)
            name = _name(b, lj, vb, shares)
        mag = abs(lj)
        out.append(Mode(name=name, eigenvalue=lj, frequency_Hz=float(abs(lj.imag) / (2 * math.pi)),
                        growth_rate=float(lj.real), damping_ratio=float(-lj.real / mag) if mag > 0 else math.nan,
                        shares=shares, creep_growth_rate=math.nan))
    return out


def _linear_model(params, op=None):
    """(model, state, A, A without the creep slope, the states that carry the drive's motion) of the
    line-fed drive at its operating point (the synchronous-frame model)."""
    op = op or operating_point(params, scan=False)
    model = SyncFrameModel(params)
    return model, op.x, model.jacobian(op.x), model.jacobian(op.x, creep_slope=False), 11


def _shares_and_name(model, lam, v):
    shares = _energy_shares(model, v)
    return shares, _name(model, lam, v, shares)


def modes(params, op: OperatingPoint | None = None):
    """The eigenvalues of the linearized coupled system at the operating point, named by eigenvector.
    Oscillatory modes appear once (positive frequency). Sorted by frequency. Under FOC
    (``supply.kind = "foc"``) the model is the controlled drive's continuous-time equivalent at its own
    operating point, in its sampled form (``models.analysis.sampled``; ``op`` is then not used, and the
    creep's share of a growth rate is not computed)."""
    if params.foc:
        out = _foc_modes(params)
        return _sorted_unique(out)
    model, x, A, A0, n_drive = _linear_model(params, op)
    lam, vec = np.linalg.eig(A)
    lam0, vec0 = np.linalg.eig(A0)
    out = []
    for j in range(lam.size):
        if lam[j].imag < -1e-9 * max(1.0, abs(lam[j])):
            continue
        v = vec[:, j]
        shares, name = _shares_and_name(model, lam[j], v)
        # the same mode without the creep slope: the eigenvector most parallel to this one in the drive's
        # states (the creep torques, the vehicle speed and the controller's have other units), of the same
        # kind (oscillatory or real)
        u, u0 = v[:n_drive], vec0[:n_drive]
        norms = np.linalg.norm(u0, axis=0) * max(np.linalg.norm(u), 1e-300)
        overlap = np.abs(np.conj(u0.T) @ u) / np.maximum(norms, 1e-300)
        overlap[lam0.imag < -1e-9 * np.maximum(1.0, np.abs(lam0))] = 0.0
        oscillatory = abs(lam[j].imag) > 1e-6 * max(1.0, abs(lam[j]))
        overlap[(np.abs(lam0.imag) > 1e-6 * np.maximum(1.0, np.abs(lam0))) != oscillatory] = 0.0
        j0 = int(np.argmax(overlap))
        mag = abs(lam[j])
        out.append(Mode(name=name, eigenvalue=complex(lam[j]), frequency_Hz=float(abs(lam[j].imag) / (2 * math.pi)),
                        growth_rate=float(lam[j].real), damping_ratio=float(-lam[j].real / mag) if mag > 0 else math.nan,
                        shares=shares, creep_growth_rate=float(lam[j].real - lam0[j0].real)))
    return _sorted_unique(out)


def _sorted_unique(out):
    out.sort(key=lambda m: (m.frequency_Hz, m.growth_rate))
    # make names unique where two modes share a class
    seen = {}
    for m in out:
        seen[m.name] = seen.get(m.name, 0) + 1
    counters = {}
    for m in out:
        if seen[m.name] > 1:
            counters[m.name] = counters.get(m.name, 0) + 1
            m.name = f"{m.name}-{counters[m.name]}"
    return out


def axle_mode(mode_list):
    for m in mode_list:
        if m.name.startswith("axle-antisymmetric"):
            return m
    raise LookupError("no axle-antisymmetric mode found")


#: Arithmetic failures of absurd parameters (a creep of 1e12, a speed of 1e-300) inside the operating-point
#: search or the Jacobian: reported as "no operating point", with the cause.
NUMERIC_ERRORS = (OverflowError, FloatingPointError, ZeroDivisionError, np.linalg.LinAlgError)


def safe_operating_point(params, scan=False):
    """:func:`operating_point`, with an arithmetic failure reported as :class:`NoOperatingPoint`."""
    try:
        return operating_point(params, scan=scan)
    except NUMERIC_ERRORS as exc:
        raise NoOperatingPoint(f"the operating-point search failed numerically ({type(exc).__name__}: {exc}) at "
                               f"V = {params.V:.4g} m/s, s0 = {params.s0:.4g}: the parameters are far outside "
                               f"the physical range") from None


def max_growth_rate(params, with_reason=False):
    """Largest real part over all modes [1/s]; NaN if there is no operating point (``with_reason``:
    returns ``(value, reason)``)."""
    try:
        if params.foc:
            value = max(m.growth_rate for m in _foc_modes(params))
        else:
            A, reason = _jacobian_or_reason(params)
            if A is None:
                raise NoOperatingPoint(reason)
            value = float(np.max(np.linalg.eigvals(A).real))
    except NoOperatingPoint as exc:
        return (math.nan, str(exc)) if with_reason else math.nan
    except NUMERIC_ERRORS as exc:
        reason = f"the eigenvalues failed numerically ({type(exc).__name__}: {exc})"
        return (math.nan, reason) if with_reason else math.nan
    return (value, "") if with_reason else value


# ----------------------------------------------------------------------------------------------
# Critical values
# ----------------------------------------------------------------------------------------------
def axle_growth(params):
    return axle_mode(modes(params)).growth_rate


def critical_damping(params, c_max=1e4):
    """The c2 = c3 [Nms/rad] at which the axle-antisymmetric mode becomes stable (growth rate 0)."""
    def g(c):
        return axle_growth(params.replace(drivetrain=dict(c2=c, c3=c)))
    return bisect(g, 0.0, c_max, 1e-6 * c_max)


def critical_creep(params, s_lo=1e-3, s_hi=1.0, n=200):
    """The nominal creeps s0 at which the axle mode's growth rate changes sign, on [s_lo, s_hi]."""
    grid = np.linspace(s_lo, s_hi, n)

    def g(s):
        try:
            return axle_growth(params.replace(track=dict(s0=float(s))))
        except (NoOperatingPoint, LookupError):
            return math.nan
    values = [g(s) for s in grid]
    out = []
    for i in range(n - 1):
        if np.isfinite(values[i]) and np.isfinite(values[i + 1]) and values[i] * values[i + 1] < 0:
            out.append(bisect(g, grid[i], grid[i + 1], 1e-7))
    return out


#: Documented limits of a stability map (docs/hardening.md); beyond them ``--allow-large``.
MAX_MAP_POINTS = 20_000
MAX_MAP_SECONDS = 3600.0
SECONDS_PER_MAP_POINT = 2.0e-3  # measured: operating point + 11×11 eigenvalues


def check_map_size(axes_or_counts, allow_large=False):
    """Refuse a map of more than ``MAX_MAP_POINTS`` points (or ``MAX_MAP_SECONDS`` estimated) unless
    ``allow_large``. ``axes_or_counts``: the (keys, values) axes or their point counts."""
    check_flag("check_map_size", "allow_large", allow_large)
    counts = [c if isinstance(c, int) else len(c[1]) for c in axes_or_counts]
    n = int(np.prod(counts)) if counts else 0
    seconds = n * SECONDS_PER_MAP_POINT
    if (n > MAX_MAP_POINTS or seconds > MAX_MAP_SECONDS) and not allow_large:
        raise ConfigError(f"--map: {' × '.join(map(str, counts))} = {n:.4g} points, estimated {seconds:.3g} s "
                          f"({1e3 * SECONDS_PER_MAP_POINT:g} ms per point); above the limit of {MAX_MAP_POINTS} points; "
                          f"use fewer points, or pass --allow-large")
    return n, seconds


def parse_map(spec: str, params=None, allow_large=False):
    """``PARAM=start:stop:n`` with PARAM a key or ``section.key``, or several joined by ``+`` (set to the
    same value, e.g. ``c2+c3=0:300:61``) → (keys, values). With ``params``, every value is applied once
    here, so that a value the parameters refuse is an error before any work (the number of points is
    checked first)."""
    if "=" not in spec:
        raise ConfigError(f"--map {spec!r}: expected PARAM=start:stop:n, e.g. drivetrain.c2+drivetrain.c3=0:300:61")
    lhs, rhs = spec.split("=", 1)
    try:
        keys = [resolve_name(name) for name in lhs.split("+")]
    except ConfigError as exc:
        raise ConfigError(f"--map {spec!r}: {str(exc).replace('--param ', '')}") from None
    for section, key in keys:
        if section == "initial":
            raise ConfigError(f"--map {spec!r}: {section}.{key} cannot be mapped: the eigenvalues are taken at the "
                              f"operating point, which the initial state ({section}.{key}) never enters (a map over "
                              f"it is flat); map a physical parameter, e.g. drivetrain.c2 or track.s0, or run a sweep "
                              f"(wheelset-drive sweep --param {section}.{key}=...) to see its effect on a run")
        if section == "simulation" or (section, key) in (("track", "adhesion"), ("track", "adhesion_l"),
                                                          ("track", "adhesion_r"), ("track", "patches"),
                                                          ("motor", "pole_pairs")):
            raise ConfigError(f"--map {spec!r}: {section}.{key} cannot be mapped (the map takes continuous "
                              f"physical parameters; simulation settings do not enter the eigenvalues)")
    parts = rhs.split(":")
    if len(parts) == 3:
        try:
            check_map_size([int(parts[2])], allow_large)
        except ValueError:
            pass  # parse_range reports it
    values = np.array(parse_range(rhs, f"--map {spec!r}", min_n=2))
    if params is not None:
        for v in values:
            try:
                _apply(params, keys, v)
            except ConfigError as exc:
                raise ConfigError(f"--map {spec!r}, the point {v:g}: {exc}") from None
    return keys, values


def _apply(p, keys, value):
    over = {}
    for section, key in keys:
        over.setdefault(section, {})[key] = float(value)
    return p.replace(**over)


def _jacobian_or_reason(params):
    """(A, "") of the line-fed drive at its operating point, or (None, reason): the first half of
    :func:`max_growth_rate`."""
    try:
        op = safe_operating_point(params, scan=False)
        model = SyncFrameModel(params)
        with np.errstate(all="ignore"):
            A = model.jacobian(op.x)
        if not np.all(np.isfinite(A)):
            raise NoOperatingPoint("the Jacobian at the operating point is not finite")
        return A, ""
    except NoOperatingPoint as exc:
        return None, str(exc)
    except NUMERIC_ERRORS as exc:
        return None, f"the eigenvalues failed numerically ({type(exc).__name__}: {exc})"


def _growth_rates(points):
    """:func:`max_growth_rate` (value, reason) of every parameter set in ``points``; the line-fed ones'
    eigenvalues in one stacked ``eigvals`` call per Jacobian size (the same LAPACK routine per matrix)."""
    out = [None] * len(points)
    stacks = {}
    for i, p in enumerate(points):
        if p.foc:
            out[i] = max_growth_rate(p, True)
            continue
        A, reason = _jacobian_or_reason(p)
        if A is None:
            out[i] = (math.nan, reason)
        else:
            stacks.setdefault(A.shape[0], []).append((i, A))
    for items in stacks.values():
        try:
            lam = np.linalg.eigvals(np.stack([A for _, A in items]))
        except NUMERIC_ERRORS:  # one at a time, each with its own reason
            for i, _ in items:
                out[i] = max_growth_rate(points[i], True)
            continue
        for (i, _), row in zip(items, lam):
            out[i] = (float(np.max(row.real)), "")
    return out


def stability_map(params, axes, with_reasons=False):
    """Largest growth rate over a 1-D or 2-D grid. ``axes`` is a list of (keys, values). With
    ``with_reasons`` also returns the reasons of the points without an operating point (same shape).
    The eigenvalues are taken batched (:func:`_growth_rates`); the values are those of
    :func:`max_growth_rate` point by point."""
    if len(axes) == 1:
        keys, values = axes[0]
        pairs = _growth_rates([_apply(params, keys, v) for v in values])
        grid = np.array([g for g, _ in pairs])
        reasons = np.array([r for _, r in pairs], dtype=object)
    else:
        (k1, v1), (k2, v2) = axes
        points = []
        for b in v2:
            pb = _apply(params, k2, b)
            points += [_apply(pb, k1, a) for a in v1]
        pairs = _growth_rates(points)
        grid = np.array([g for g, _ in pairs], dtype=float).reshape(v2.size, v1.size)
        reasons = np.empty((v2.size, v1.size), dtype=object)
        for n, (_, r) in enumerate(pairs):
            reasons[n // v1.size, n % v1.size] = r
    return (grid, reasons) if with_reasons else grid


# ----------------------------------------------------------------------------------------------
# Files
# ----------------------------------------------------------------------------------------------
def write_no_operating_point(out_dir, reason):
    """``operating_point.json`` saying there is none, and why."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "operating_point.json").write_text(json.dumps({"exists": False, "reason": str(reason)}, indent=2)
                                                  + "\n", encoding="utf-8")


def drive_operating_point(params):
    """The operating point the eigenvalues are taken at: the line-fed one, or under FOC the controlled
    drive's (with notes on its speed loop and anti-slip)."""
    if params.foc:
        return foc_operating_point_with_notes(params)
    return safe_operating_point(params, scan=True)


def write_modes(out_dir, params, op, mode_list):
    """``operating_point.json`` (the operating point and every mode) and ``eigenvalues.csv``; returns the
    axle-antisymmetric mode, or None if there is none."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    doc = {"exists": True, **op.to_dict(), "V_m_per_s": params.V, "s0": params.s0,
           "rating": operating_point_rating(params, op).to_dict(), "modes": [m.to_dict() for m in mode_list]}
    try:
        axle = axle_mode(mode_list)
        doc["axle_mode"] = {"frequency_Hz": axle.frequency_Hz, "growth_rate_1_per_s": axle.growth_rate,
                            "creep_growth_rate_1_per_s": axle.creep_growth_rate,
                            "growth_rate_without_creep_slope_1_per_s": axle.growth_rate - axle.creep_growth_rate}
    except LookupError:
        axle = None
    (out_dir / "operating_point.json").write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    with open(out_dir / "eigenvalues.csv", "w", encoding="utf-8") as fh:
        fh.write("mode,frequency_Hz,growth_rate_1_per_s,damping_ratio\n")
        for m in mode_list:
            fh.write(f"{m.name},{float(m.frequency_Hz)!r},{float(m.growth_rate)!r},{float(m.damping_ratio)!r}\n")
    return axle


def _axis_label(keys):
    units = {"c1": "Nms/rad", "c2": "Nms/rad", "c3": "Nms/rad", "k1": "Nm/rad", "k2": "Nm/rad", "k3": "Nm/rad",
             "s0": "–", "V": "m/s", "r": "m", "Q": "N", "chi": "–", "I_kl": "kg m²", "I_kr": "kg m²", "U": "V"}
    name = " = ".join(f"{s}.{k}" for s, k in keys)
    unit = units.get(keys[0][1])
    return f"{name} [{unit}]" if unit else name


def write_map(out_dir, axes, grid, reasons):
    """``stability_map.csv`` and ``stability_map.png`` of a 1-D or 2-D map from :func:`stability_map`."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = ["+".join(f"{s}.{k}" for s, k in keys) for keys, _ in axes]
    with open(out_dir / "stability_map.csv", "w", encoding="utf-8") as fh:
        w = csv.writer(fh)
        if len(axes) == 1:
            w.writerow([names[0], "max_growth_rate_1_per_s", "no_operating_point_reason"])
            for v, g, why in zip(axes[0][1], grid, reasons):
                w.writerow([repr(float(v)), repr(float(g)), why])
        else:
            w.writerow([names[0], names[1], "max_growth_rate_1_per_s", "no_operating_point_reason"])
            for i, b in enumerate(axes[1][1]):
                for j, a in enumerate(axes[0][1]):
                    w.writerow([repr(float(a)), repr(float(b)), repr(float(grid[i, j])), reasons[i, j]])
    fig, ax = plt.subplots(figsize=(6.3, 4.2), constrained_layout=True)
    if len(axes) == 1:
        ax.plot(axes[0][1], grid, "k-")
        ax.axhline(0.0, color="C3", lw=1, label="stability boundary (growth rate = 0)")
        ax.set_xlabel(_axis_label(axes[0][0]))
        ax.set_ylabel("largest growth rate [1/s]")
        ax.legend()
    else:
        X, Y = np.meshgrid(axes[0][1], axes[1][1])
        lim = np.nanmax(np.abs(grid)) if np.any(np.isfinite(grid)) else 1.0
        pcm = ax.pcolormesh(X, Y, grid, cmap="RdBu_r", vmin=-lim, vmax=lim, shading="auto")
        fig.colorbar(pcm, ax=ax, label="largest growth rate [1/s]")
        if np.nanmin(grid) < 0 < np.nanmax(grid):
            cs = ax.contour(X, Y, grid, levels=[0.0], colors="k", linewidths=1.5)
            ax.clabel(cs, fmt={0.0: "growth rate = 0"}, fontsize=8)
        ax.set_xlabel(_axis_label(axes[0][0]))
        ax.set_ylabel(_axis_label(axes[1][0]))
    ax.set_title("Stability of the operating point (red: unstable)")
    fig.savefig(out_dir / "stability_map.png", dpi=150)
    plt.close(fig)
