"""The modes of a user's Exudyn system with drives (beyond the paper): :func:`linearize` takes the system
as the user built it (any bodies, rods, constraints; the drives of ``add_drive``) and gives

- its **mechanical** modes from Exudyn's own ``ComputeLinearizedSystem`` with correct settings (numerical
  differentiation of ODE2 connectors, so an ``…SpringDamperExt`` with factors is right, the drives' reduced
  gear or the user's own), with every drive's motor coordinates taken out;
- its **coupled electromechanical** modes: each line-fed drive's motor linearized in the synchronous frame
  at its operating point (``models.steady_state.SyncFrameModel``), coupled to the mechanics through its
  rotor coordinate; the creep couples wheels and vehicle coordinates (the user's bogie or body).

Why not Exudyn's linearization of the motor: with ``motor="charges"`` the motor's stator-frame currents are
ODE2 coordinates, and Exudyn linearizes them at one instant of a state that rotates at ω_e (the voltages
and currents are periodic, not an equilibrium): the eigenvalues of that snapshot are not the drive's
(docs/exudyn.md, "Linearizing a user's system"). In the synchronous frame the steady state is an
equilibrium, whose linearization is exact.

Exudyn's ``ComputeLinearizedSystem`` starts its static solver from the **initial** state, and sets the
current state to it: ``at="initial"`` (default) linearizes there; ``at="current"`` copies the current
state to the initial one for the linearization and restores both afterwards.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

import exudyn as exu

from .coordinates import _NODE_COORDINATES
from ..parameters.errors import check_flag
from .items import DRIVES_KEY, DriveItems, check_system
from .linearization import settings_for

OVT = exu.OutputVariableType
CONFIG = exu.ConfigurationType
LINEARIZE_AT = ("initial", "current")
_DRIVE_PARTS = ("rotor", "pinion", "gear", "wheel_l", "wheel_r")


@dataclass
class SystemMode:
    """One eigenvalue λ of the linearized system (Im λ ≥ 0), with its label and energy shares by group
    (a drive's mechanical coordinates ``<drive>``, its motor currents ``<drive>.magnetic``, the user's other
    nodes by name)."""

    eigenvalue: complex
    frequency_Hz: float
    growth_rate: float
    damping_ratio: float
    label: str
    shares: dict = field(default_factory=dict)

    def to_dict(self):
        return {"label": self.label, "frequency_Hz": self.frequency_Hz, "growth_rate_1_per_s": self.growth_rate,
                "damping_ratio": self.damping_ratio, "eigenvalue_real": self.eigenvalue.real,
                "eigenvalue_imag": self.eigenvalue.imag, "energy_shares": self.shares}


@dataclass
class SystemLinearization:
    """What :func:`linearize` found. ``M, K, D``: Exudyn's mechanical matrices on ``coordinates`` (the
    system's ODE2 coordinates without the motors' and the free ones); ``P``: q = P·z, the constraints'
    null space (the identity without constraints); ``A``: the first-order matrix of (z, ż, then the four
    synchronous-frame currents ΔI_sd, ΔI_sq, ΔI_rd, ΔI_rq of each drive with a motor), ``states`` its
    names; ``free``: the coordinates dropped because nothing but their own mass acts on them."""

    M: np.ndarray
    K: np.ndarray
    D: np.ndarray
    P: np.ndarray
    coordinates: list
    A: np.ndarray
    states: list
    mechanical_modes: list
    modes: list
    free: list
    electrical_drives: list

    def ordered(self, names):
        """(M, K, D) on the coordinates ``names`` in that order (e.g. a hand-built matrix's order);
        a name not among ``coordinates`` is refused, naming those there are."""
        missing = [n for n in names if n not in self.coordinates]
        if missing:
            raise ValueError(f"ordered: {', '.join(map(repr, missing))} not among the coordinates "
                             f"({', '.join(self.coordinates)})")
        o = [self.coordinates.index(n) for n in names]
        return tuple(X[np.ix_(o, o)] for X in (self.M, self.K, self.D))


def linearize(mbs, drives, include_creep=True, electrical=True, at="initial", drop_free=True):
    """The mechanical and the coupled electromechanical modes of ``mbs`` with ``drives`` (a ``DriveItems``,
    a list of them, or a ``VehicleItems``; every drive of the system): a :class:`SystemLinearization`.

    ``include_creep``: keep the wheel–rail contact in the linearization (its slopes damp the wheels and
    couple them to the vehicle coordinate), else switch every drive's contact off for it. ``electrical``:
    couple each drive's synchronous-frame motor (line-fed only; a drive under FOC is refused, name given,
    unless ``electrical=False``). ``at``: ``"initial"`` or ``"current"`` (module doc). ``drop_free``: drop
    the coordinates with no stiffness, damping, constraint or mass coupling (e.g. the unconstrained
    rotations of a rigid car body); each gives a double zero eigenvalue otherwise."""
    for flag, value in (("include_creep", include_creep), ("electrical", electrical), ("drop_free", drop_free)):
        check_flag("linearize", flag, value)
    drives = _check(mbs, drives, electrical, at)
    ss = settings_for(drives)
    if _has_ext_connector(mbs):  # the drives' reduced gear or the user's own: numerical differentiation
        ss.staticSolver.newton.numericalDifferentiation.forODE2Connectors = True
    M, K, D, C = _exudyn_matrices(mbs, drives, ss, include_creep, at)
    names, groups = _coordinate_names(mbs, drives, M.shape[0])
    keep = [i for i in range(M.shape[0]) if i not in _motor_coordinates(mbs, drives)]
    free = _free_coordinates(M, K, D, C, keep) if drop_free else []
    keep = [i for i in keep if i not in free]
    M, K, D = (X[np.ix_(keep, keep)] for X in (M, K, D))
    P = _null_space(C[keep, :]) if C is not None and C.size else np.eye(len(keep))
    Mz, Kz, Dz = (P.T @ X @ P for X in (M, K, D))
    m = Mz.shape[0]
    A = np.zeros((2 * m, 2 * m))
    Minv = np.linalg.inv(Mz)
    A[:m, m:] = np.eye(m)
    A[m:, :m] = -Minv @ Kz
    A[m:, m:] = -Minv @ Dz
    rows = _part_rows(mbs, drives, keep)
    mech = _modes(A, P, M, K, [groups[i] for i in keep], drives, [], rows)
    electric = [d for d in drives if electrical and d.motor in ("charges", "ode1")]
    A_full = _couple_motors(mbs, A, P, Minv, keep, electric, at)
    modes = _modes(A_full, P, M, K, [groups[i] for i in keep], drives, electric, rows,
                   np.array([x.eigenvalue for x in mech]))
    states = ([f"z{j}" for j in range(m)] + [f"z{j}_t" for j in range(m)]
              + [f"{d.name}.{c}" for d in electric for c in ("I_sd", "I_sq", "I_rd", "I_rq")])
    return SystemLinearization(M=M, K=K, D=D, P=P, coordinates=[names[i] for i in keep], A=A_full, states=states,
                               mechanical_modes=mech, modes=modes, free=[names[i] for i in free],
                               electrical_drives=[d.name for d in electric])


def _has_ext_connector(mbs):
    """Whether the system holds an ``ObjectConnectorCoordinateSpringDamperExt``, whose analytic Jacobian
    ignores its factors in Exudyn 1.13.6 (right only with numerical differentiation of connectors)."""
    return any(str(mbs.GetObject(i).get("objectType", "")) == "ConnectorCoordinateSpringDamperExt"
               for i in range(mbs.systemData.NumberOfObjects()))


def _check(mbs, drives, electrical, at):
    """The drives as a list, refused by name if one is not a drive of this assembled system."""
    check_system("linearize", mbs)
    drives = getattr(drives, "drives", drives)
    if isinstance(drives, (str, bytes)) or not (isinstance(drives, DriveItems) or hasattr(drives, "__iter__")):
        raise ValueError(f"linearize(drives={drives!r:.60}): a {type(drives).__name__}; allowed: the DriveItems of "
                         f"add_drive, a list of them or a VehicleItems")
    drives = [drives] if isinstance(drives, DriveItems) else list(drives)
    if at not in LINEARIZE_AT:
        raise ValueError(f"linearize(at={at!r}): allowed: {', '.join(LINEARIZE_AT)}")
    if not drives:
        raise ValueError("linearize(drives=[]): give the DriveItems that add_drive returned")
    known = set(mbs.variables.get(DRIVES_KEY, ()))
    for d in drives:
        if not isinstance(d, DriveItems):
            raise ValueError(f"linearize: drives holds a {type(d).__name__}, {d!r:.60}; allowed: the DriveItems of add_drive, "
                             f"a list of them or a VehicleItems")
        rotor = d.nodes.get("rotor")
        if d.name not in known or rotor is None or int(rotor) >= mbs.systemData.NumberOfNodes() \
                or mbs.GetNode(rotor).get("name") != d.name + ".rotor":
            raise ValueError(f"linearize: drive {d.name!r} is not a drive of this system (its drives: "
                             f"{', '.join(sorted(known)) or 'none'})")
        if electrical and d.params.foc:
            raise ValueError(f"linearize: drive {d.name!r} is under FOC (supply.kind = 'foc'): the synchronous-frame "
                             f"motor here is the line-fed one; pass electrical=False for the mechanical modes, or "
                             f"see models.analysis.stability.modes(params) for the controlled drive's sampled model")
    missing = sorted(known - {d.name for d in drives})
    if missing:
        raise ValueError(f"linearize: the system also holds the drives {', '.join(missing)}, not given: pass every "
                         f"drive of the system (each drive's motor coordinates must come out of the mechanics)")
    if not mbs.systemIsConsistent:
        raise ValueError("linearize: the system is not assembled; call mbs.Assemble() first")
    return drives


def _exudyn_matrices(mbs, drives, ss, include_creep, at):
    """Exudyn's (M, K, D, Cᵀ) of the whole system at ``at``, the contacts switched off unless
    ``include_creep``; Cᵀ is None without constraints."""
    sd = mbs.systemData
    saved = None
    if at == "current":
        saved = (sd.GetSystemState(CONFIG.Current), sd.GetSystemState(CONFIG.Initial))
        sd.SetSystemState(saved[0], configuration=CONFIG.Initial)
    switches = [] if include_creep else [d.contact_switch for d in drives]
    for sw in switches:
        sw.SetValue(0.0) if hasattr(sw, "SetValue") else sw.__setitem__(0, 0.0)
    try:
        out = mbs.ComputeLinearizedSystem(ss, returnConstraintJacobian=True)
    finally:
        for sw in switches:
            sw.SetValue(1.0) if hasattr(sw, "SetValue") else sw.__setitem__(0, 1.0)
        if saved is not None:
            sd.SetSystemState(saved[1], configuration=CONFIG.Initial)
            sd.SetSystemState(saved[0], configuration=CONFIG.Current)
    M, K, D = (np.asarray(x, dtype=float) for x in out[:3])
    C = np.asarray(out[3], dtype=float) if len(out) > 3 and len(out[3]) else None
    return M, K, D, C


def _node_size(data):
    kind = str(data.get("nodeType", ""))
    if kind == "GenericODE2":
        return int(data.get("numberOfODE2Coordinates", 0))
    return _NODE_COORDINATES.get(kind, (0,))[0]


def _coordinate_names(mbs, drives, size):
    """Each ODE2 coordinate's name (``<node name>`` or ``<node name>[j]``) and group (its drive's name for
    the drive's inertias, ``<drive>.contact`` for its creep lag's coordinates, else the node's name)."""
    names, groups = [f"q{i}" for i in range(size)], [f"q{i}" for i in range(size)]
    owner = {}
    for d in drives:
        for part in _DRIVE_PARTS + ("creep",):
            node = d.nodes.get(part)
            if node is not None:
                coord = d.wheel_coordinates.get(part, 0) if part in ("wheel_l", "wheel_r") else None
                owner[(int(node), coord)] = d.name + (".contact" if part == "creep" else "")
    for i in range(mbs.systemData.NumberOfNodes()):
        data = mbs.GetNode(i)
        n = _node_size(data)
        if n == 0:
            continue
        base = mbs.GetNodeODE2Index(i)
        label = data.get("name", "") or f"node{i}"
        for j in range(n):
            if base + j < size:
                names[base + j] = label if n == 1 else f"{label}[{j}]"
                groups[base + j] = owner.get((i, j), owner.get((i, None), label))
    return names, groups


def _motor_coordinates(mbs, drives):
    """The ODE2 indices of the drives' charge-form motors (their stator-frame currents)."""
    out = set()
    for d in drives:
        if d.motor == "charges":
            base = mbs.GetNodeODE2Index(d.nodes["motor"])
            out.update(range(base, base + 5))
    return out


def _free_coordinates(M, K, D, C, keep):
    """The kept coordinates on which only their own mass acts: no stiffness, damping or constraint entry,
    and no mass coupling to a coordinate outside the set."""
    cand = [i for i in keep if not (np.any(K[i, keep]) or np.any(K[keep, i]) or np.any(D[i, keep])
                                    or np.any(D[keep, i]) or (C is not None and C.size and np.any(C[i])))]
    rest = [i for i in keep if i not in cand]
    if cand and rest and np.any(M[np.ix_(cand, rest)]):
        return []
    return cand


def _null_space(Ct):
    """P with orthonormal columns spanning the null space of the constraint Jacobian C (``Ct`` = Cᵀ)."""
    U, s, _ = np.linalg.svd(Ct)
    rank = int(np.sum(s > 1e-12 * max(1.0, s.max() if s.size else 1.0)))
    return U[:, rank:]


def _couple_motors(mbs, A, P, Minv, keep, electric, at):
    """A with each drive's four synchronous-frame currents: the torque on the rotor row, the rotor speed
    in the currents' rows (``SyncFrameModel.jacobian`` at the drive's rotor speed, steady currents there)."""
    from ..steady_state import SyncFrameModel
    m = P.shape[1]
    out = np.zeros((2 * m + 4 * len(electric),) * 2)
    out[:2 * m, :2 * m] = A
    cfg = CONFIG.Initial if at == "initial" else CONFIG.Current
    for k, d in enumerate(electric):
        b = P[keep.index(mbs.GetNodeODE2Index(d.nodes["rotor"])), :]   # rotor angle = b·z
        omega = float(np.atleast_1d(mbs.GetNodeOutput(d.nodes["rotor"], OVT.Coordinates_t, configuration=cfg))[0])
        model = SyncFrameModel(d.params)
        x = np.zeros(model.n)
        x[3] = x[4] = omega
        x[5] = x[6] = d.params.drivetrain.chi * omega
        I_s, I_r = d.params.motor.steady_state_phasors(omega)
        x[7:11] = (I_s.real, I_s.imag, I_r.real, I_r.imag)
        if model.i_V is not None:
            x[model.i_V] = d.params.V
        J = model.jacobian(x)
        e = slice(2 * m + 4 * k, 2 * m + 4 * k + 4)
        out[m:2 * m, e] = np.outer(Minv @ b, J[3, 7:11] * model.J[0])   # ∂M_s/∂I on the rotor
        out[e, e] = J[7:11, 7:11]
        out[e, m:2 * m] = np.outer(J[7:11, 3], b)
    return out


def _modes(A, P, M, K, groups, drives, electric, rows, mechanical=None):
    """The eigenvalues of A with Im λ ≥ 0, labelled from their energy shares, sorted by frequency. With the
    ``mechanical`` eigenvalues (the system without its motors), a mode of a drive that is more than 20 % of
    |λ| from every one of them is the motor's doing: ``electromechanical``."""
    lam, vec = np.linalg.eig(A)
    m = P.shape[1]
    out = []
    for j in range(lam.size):
        lj = complex(lam[j])
        if lj.imag < -1e-9 * max(1.0, abs(lj)):
            continue
        q, v = P @ vec[:m, j], P @ vec[m:2 * m, j]
        energy = 0.5 * np.diag(M) * np.abs(v) ** 2 + 0.5 * np.abs(np.diag(K)) * np.abs(q) ** 2
        shares = {}
        for g, e in zip(groups, energy):  # the creep lag's coordinates (torques as velocities) have no energy
            if not g.endswith(".contact"):
                shares[g] = shares.get(g, 0.0) + float(e)
        for k, d in enumerate(electric):
            dI = vec[2 * m + 4 * k:2 * m + 4 * k + 4, j]
            L = np.array(d.params.motor.inductance_matrix())
            shares[d.name + ".magnetic"] = 0.5 * float(np.real(np.conj(dI) @ L @ dI))
        total = sum(shares.values())
        shares = {g: e / total for g, e in shares.items()} if total > 0 else shares
        mag = abs(lj)
        out.append(SystemMode(eigenvalue=lj, frequency_Hz=abs(lj.imag) / (2 * math.pi), growth_rate=lj.real,
                              damping_ratio=-lj.real / mag if mag > 0 else math.nan,
                              label=_label(lj, v, shares, drives, rows, _moved(lj, mechanical)), shares=shares))
    out.sort(key=lambda x: (x.frequency_Hz, x.growth_rate))
    return out


def _moved(lam, mechanical):
    """Whether no eigenvalue of ``mechanical`` lies within 20 % of |λ| of ``lam`` (Im ≥ 0 taken)."""
    if mechanical is None or not len(mechanical):
        return False
    return bool(np.min(np.abs(mechanical - lam)) > 0.2 * abs(lam))


def _label(lam, v, shares, drives, rows, moved=False):
    """A mode's label: ``<drive> electrical`` / ``electromechanical`` / ``clutch`` / ``axle-symmetric`` /
    ``axle-antisymmetric``, or the user's bodies that carry it (``bogie1/body``), or ``rigid-body``."""
    oscillatory = abs(lam.imag) > 1e-6 * max(1.0, abs(lam))
    if not shares or sum(shares.values()) == 0:
        return "rigid-body"
    names = [d.name for d in drives]
    mag = {n: shares.get(n + ".magnetic", 0.0) for n in names}
    top = max(mag, key=mag.get)
    if mag[top] > 0.5:
        return f"{top} electrical" + ("" if oscillatory else "-real")
    mech = {n: shares.get(n, 0.0) for n in names}
    if sum(mech.values()) + sum(mag.values()) >= 0.5:
        d = drives[names.index(max(mech, key=mech.get))]
        if oscillatory and (mag[d.name] > 0.2 or moved):
            return f"{d.name} electromechanical"
        if not oscillatory:
            return f"{d.name} real"
        return f"{d.name} {_drive_shape(d, v, rows[d.name])}"
    body = {g: s for g, s in shares.items() if g not in mech and not g.endswith(".magnetic")}
    best = max(body.values()) if body else 0.0
    if best == 0.0 or (not oscillatory and abs(lam) < 1e-6):
        return "rigid-body"
    return "/".join(g for g, s in sorted(body.items(), key=lambda x: -x[1]) if s >= 0.25 * best) \
        + ("" if oscillatory else " real")


def _drive_shape(d, v, where):
    """clutch (rotor and pinion carry more kinetic energy than the wheels), axle-antisymmetric (the wheels
    against each other, the gear nearly at rest) or axle-symmetric. ``where``: part -> row of ``v``."""
    w_m, w_p, w_l, w_r = (v[where[p]] if where.get(p) is not None else 0.0
                          for p in ("rotor", "pinion", "wheel_l", "wheel_r"))
    J = d.params.drivetrain
    if J.I_s * abs(w_m) ** 2 + J.I_z * abs(w_p) ** 2 > J.I_kl * abs(w_l) ** 2 + J.I_kr * abs(w_r) ** 2:
        return "clutch"
    if np.real(w_l * np.conj(w_r)) < 0 and abs(J.chi * w_p) < 0.5 * max(abs(w_l), abs(w_r)):
        return "axle-antisymmetric"
    return "axle-symmetric"


def _part_rows(mbs, drives, keep):
    """{drive name: {part: row among the kept coordinates}} of the drives' rotor, pinion and wheels."""
    out = {}
    for d in drives:
        rows = {}
        for part in ("rotor", "pinion", "wheel_l", "wheel_r"):
            node = d.nodes.get(part)
            if node is not None:
                i = mbs.GetNodeODE2Index(node) + d.wheel_coordinates.get(part, 0)
                rows[part] = keep.index(i) if i in keep else None
        out[d.name] = rows
    return out
