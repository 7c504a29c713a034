"""The one time-series format shared by every solver.

A :class:`TimeSeries` is a 2-D float array with the columns :data:`COLUMNS` (SI units), written to CSV
with 17 significant digits (round-trip exact). Solvers deliver the 12 states; the derived columns
(torques, creep, power) are computed here from them, by :func:`derived_columns`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

COLUMNS = ("t", "phi_motor", "phi_pinion", "phi_wheel_l", "phi_wheel_r",
           "omega_motor", "omega_pinion", "omega_wheel_l", "omega_wheel_r", "twist",
           "i_s_alpha", "i_s_beta", "i_r_d", "i_r_q",
           "T_motor", "T_creep_l", "T_creep_r", "slip_l", "slip_r", "p_el",
           "V", "x_vehicle", "u_s_alpha", "u_s_beta", "T_ref", "T_axle_l", "T_axle_r",
           "phi_gear", "omega_gear", "T_mesh")
UNITS = {"t": "s", "phi_motor": "rad", "phi_pinion": "rad", "phi_wheel_l": "rad", "phi_wheel_r": "rad",
         "omega_motor": "rad/s", "omega_pinion": "rad/s", "omega_wheel_l": "rad/s", "omega_wheel_r": "rad/s",
         "twist": "rad", "i_s_alpha": "A", "i_s_beta": "A", "i_r_d": "A", "i_r_q": "A",
         "T_motor": "Nm", "T_creep_l": "Nm", "T_creep_r": "Nm", "slip_l": "-", "slip_r": "-", "p_el": "W",
         "V": "m/s", "x_vehicle": "m", "u_s_alpha": "V", "u_s_beta": "V", "T_ref": "Nm",
         "T_axle_l": "Nm", "T_axle_r": "Nm", "phi_gear": "rad", "omega_gear": "rad/s", "T_mesh": "Nm"}
#: Order of the 16 model states, as every solver delivers them. The creep torques are states with
#: creep relaxation (``track.relaxation_length > 0``); without it they are not, and their columns
#: come from the law. V and x_vehicle are the vehicle's speed and position (V constant without a
#: vehicle mass).
STATES = ("phi_motor", "phi_pinion", "phi_wheel_l", "phi_wheel_r",
          "omega_motor", "omega_pinion", "omega_wheel_l", "omega_wheel_r",
          "i_s_alpha", "i_s_beta", "i_r_d", "i_r_q",
          "T_creep_l", "T_creep_r", "x_vehicle", "V")
INDEX = {name: i for i, name in enumerate(COLUMNS)}
#: Units of a vehicle run's own columns beyond :data:`UNITS` (the wheel loads).
WHEEL_LOAD_UNIT = "N"


def unit_of(column: str) -> str:
    """The SI unit of a column of one drive's series (:data:`UNITS`) or of a vehicle's (``axle1.twist``: the
    drive column's; ``axle1.N_l``: N)."""
    prefix, _, name = column.partition(".") if "." in column else ("", "", column)
    if name in WHEEL_LOADS:
        return WHEEL_LOAD_UNIT
    if _is_bogie(prefix) and name in BOGIE_UNITS:
        return BOGIE_UNITS[name]
    return UNITS[name]
#: A vehicle run's time series (``models.vehicle``, docs/vehicle.md): these columns first, then for each axle
#: ``axleK.<c>`` for c in :data:`AXLE_COLUMNS` (the drive's columns but t, V, x_vehicle), then ``axleK.N_l``,
#: ``axleK.N_r`` (the wheel loads [N]); with the bogies on traction rods (``locomotive.rod_stiffness``) then
#: ``bogieJ.x``, ``bogieJ.V`` of each bogie, front first (:data:`BOGIE_COLUMNS`; V and x_vehicle are the car body's).
VEHICLE_COLUMNS = ("t", "V", "x_vehicle")
AXLE_COLUMNS = tuple(c for c in COLUMNS if c not in VEHICLE_COLUMNS)
WHEEL_LOADS = ("N_l", "N_r")
BOGIE_COLUMNS = ("x", "V")
BOGIE_UNITS = {"x": "m", "V": "m/s"}


def vehicle_columns(axle_names, n_bogies=0):
    """The column names of a vehicle run with the axles ``axle_names`` (front first) and, with the bogies on
    rods, ``n_bogies`` bogies' positions and speeds (``bogie1.x``, ``bogie1.V``, ...)."""
    cols = list(VEHICLE_COLUMNS)
    for a in axle_names:
        cols += [f"{a}.{c}" for c in AXLE_COLUMNS + WHEEL_LOADS]
    for j in range(n_bogies):
        cols += [f"bogie{j + 1}.{c}" for c in BOGIE_COLUMNS]
    return tuple(cols)


def _is_bogie(prefix):
    return prefix.startswith("bogie") and prefix[5:].isdigit()


def _prefixes(columns):
    names = []
    for c in columns:
        name = c.partition(".")[0] if "." in c else None
        if name and name not in names:
            names.append(name)
    return names


def _drive_names(columns):
    """The drives of a vehicle's ``columns`` (front first), or () for one drive's."""
    return tuple(n for n in _prefixes(columns) if not _is_bogie(n))


def _bogie_count(columns):
    """The number of bogies with their own columns (bogies on rods), 0 for a rigid vehicle."""
    return sum(1 for n in _prefixes(columns) if _is_bogie(n))


@dataclass
class TimeSeries:
    """Columns over time, SI units; ``ts["twist"]`` gives a column as a numpy view.

    One drive's series has the columns :data:`COLUMNS`. A vehicle's has :func:`vehicle_columns`: the
    vehicle's ``t, V, x_vehicle``, then each drive's columns with its name in front (``axle1.twist``) and
    its wheel loads (``axle1.N_l``); :meth:`drive` gives one drive's series in :data:`COLUMNS`."""

    data: np.ndarray
    columns: tuple = COLUMNS

    def __post_init__(self):
        self.data = np.asarray(self.data, dtype=float)
        self.columns = tuple(self.columns)
        if self.data.ndim != 2 or self.data.shape[1] != len(self.columns):
            raise ValueError(f"time series needs shape (n, {len(self.columns)}), got {self.data.shape}")
        self.drive_names = () if self.columns == COLUMNS else _drive_names(self.columns)
        self.n_bogies = 0 if self.columns == COLUMNS else _bogie_count(self.columns)
        if self.columns != COLUMNS and self.columns != vehicle_columns(self.drive_names, self.n_bogies):
            raise ValueError(f"not a wheelset-drive time series (columns {list(self.columns[:4])}...): the columns "
                             f"are models.timeseries.COLUMNS or vehicle_columns(axle names)")
        self._index = INDEX if not self.drive_names else {c: j for j, c in enumerate(self.columns)}

    def __getitem__(self, name):
        return self.data[:, self._index[name]]

    def __len__(self):
        return self.data.shape[0]

    @property
    def t(self):
        return self.data[:, 0]

    def rows(self, stop):
        """The first ``stop`` rows, as a time series of the same columns."""
        return TimeSeries(self.data[:stop], self.columns)

    def drive(self, name):
        """Drive ``name``'s series of a vehicle run, in :data:`COLUMNS` (t, V and x_vehicle the vehicle's: with the
        bogies on rods the car body's; the drive's slip columns are from its bogie's speed, ``bogieJ.V``)."""
        if name not in self.drive_names:
            raise KeyError(f"drive {name!r}: not in this time series; its drives: {', '.join(self.drive_names)}")
        return TimeSeries(np.column_stack([self[c if c in VEHICLE_COLUMNS else f"{name}.{c}"] for c in COLUMNS]))

    def without(self, *names):
        """The data array without the columns ``names`` (e.g. ``"T_ref"``, NaN on the line supply)."""
        keep = [j for j, c in enumerate(self.columns) if c not in names]
        return self.data[:, keep]

    def states(self):
        """The 16 states as an (n, 16) array in :data:`STATES` order (one drive's series)."""
        return self.data[:, [INDEX[s] for s in STATES]]

    def write_csv(self, path):
        path = Path(path)
        header = ",".join(self.columns)
        np.savetxt(path, self.data, delimiter=",", header=header, comments="", fmt="%.17g")

    @classmethod
    def read_csv(cls, path):
        with open(path, encoding="utf-8") as fh:
            header = tuple(fh.readline().strip().split(","))
        if header != COLUMNS and header != vehicle_columns(_drive_names(header), _bogie_count(header)):
            raise ValueError(f"{path}: not a wheelset-drive time series (columns {list(header[:4])}...)")
        return cls(np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2), header)

    @classmethod
    def of_vehicle(cls, drives, body=None, bogies=()):
        """A vehicle's series from its drives' ``drives`` = [(name, the drive's TimeSeries, wheel loads (n, 2))],
        front first, all on the vehicle's time and speed (t, V and x_vehicle from the first). With the bogies on
        rods: ``body`` = (x, V) of the car body (the vehicle's x_vehicle and V), ``bogies`` = [(x, V)] of each
        bogie, front first."""
        n = min([len(ts) for _, ts, _ in drives] + [len(x) for x, _ in ([body] if body else []) + list(bogies)])
        first = drives[0][1]
        head = [first[c][:n] for c in VEHICLE_COLUMNS]
        if body is not None:
            head[1], head[2] = np.asarray(body[1])[:n], np.asarray(body[0])[:n]
        blocks = [np.column_stack(head)]
        for _, ts, N in drives:
            blocks.append(np.column_stack([ts[c][:n] for c in AXLE_COLUMNS] + [N[:n, 0], N[:n, 1]]))
        for x, V in bogies:
            blocks.append(np.column_stack([np.asarray(x)[:n], np.asarray(V)[:n]]))
        return cls(np.hstack(blocks), vehicle_columns([name for name, _, _ in drives], len(bogies)))


def derived_columns(params, t, states, creep_torques=None, voltages=None, T_ref=None, gear=None) -> TimeSeries:
    """Assemble the full time series from times ``t`` (n,) and ``states`` (n, 16): twist, motor torque
    (Eq. 6), creep (Eq. 3, ``models.contact``), creep torques r·μ·N (Eq. 2) and p_el (Eq. 7).
    ``creep_torques`` (left, right), when a solver measured them, are taken as given; with creep
    relaxation they are the states. ``voltages`` (u_alpha, u_beta) are the applied stator voltage where
    it is not the line supply of Eq. (5): under FOC the inverter's command held over each sample period
    (with PWM its average over a carrier period, not the switched voltage). ``T_ref`` is the torque
    reference under FOC after anti-slip and the current limit; NaN on the line. ``gear`` (φ_g, φ̇_g) are the
    gear wheel's states of a compliant mesh (``drivetrain.mesh_stiffness``, ``models.gear_mesh``), required
    there; the rigid gear's are χ·φ2, χ·φ̇2. ``T_mesh`` is the torque of the pinion on the gear wheel: the mesh
    law of ``models.gear_mesh``, or for the rigid gear (I_z·(T_axle_l + T_axle_r) + χ·I_g·T_clutch)/(I_z + χ²·I_g),
    the pinion's and the gear wheel's equations with φ̈_g = χ·φ̈2 (T_clutch = k1·(φ1 − φ2) + c1·(φ̇1 − φ̇2))."""
    t = np.asarray(t, dtype=float)
    states = np.asarray(states, dtype=float)
    if params.drivetrain.mesh_stiffness is not None and gear is None:
        raise ValueError("derived_columns: a compliant gear mesh (drivetrain.mesh_stiffness) needs the gear wheel's "
                         "states gear = (phi_gear, omega_gear)")
    with np.errstate(over="ignore", invalid="ignore"):  # a diverged run's rows are cut off by the caller
        out = _derived(params, t, states, creep_torques, voltages, T_ref, gear)
    return TimeSeries(out)


def _main_inductance(k, ima, imb):
    """3/2·Lm, or with main-flux saturation the secant inductance at each row's magnetising current (as
    electric.park_torque)."""
    if k.sat_n == 0:
        return k.M
    from electric.saturation import secant_inductance
    return np.array([secant_inductance(a, b, k) for a, b in zip(ima.tolist(), imb.tolist())])


def _derived(params, t, states, creep_torques, voltages, T_ref, gear):
    n = t.shape[0]
    out = np.empty((n, len(COLUMNS)))
    out[:, 0] = t
    for j, name in enumerate(STATES):
        out[:, INDEX[name]] = states[:, j]
    out[:, INDEX["twist"]] = states[:, 2] - states[:, 3]
    k = params.motor.k
    ia, ib, ird, irq = (states[:, j] for j in range(8, 12))
    out[:, INDEX["T_motor"]] = k.p * _main_inductance(k, ia + ird, ib + irq) * (ib * ird - ia * irq)  # Eq. (6)
    if voltages is None:
        wt = k.omega_e * t
        ua, ub = k.u_amp * np.cos(wt), k.u_amp * np.sin(wt)  # Eq. (5), the line supply
    else:
        ua, ub = (np.asarray(v, dtype=float) for v in voltages)
    out[:, INDEX["u_s_alpha"]] = ua
    out[:, INDEX["u_s_beta"]] = ub
    out[:, INDEX["p_el"]] = ua * ia + ub * ib  # Eq. (7) integrand
    out[:, INDEX["T_ref"]] = np.nan if T_ref is None else T_ref
    # the torque each axle half carries from the gear to its wheel: k·(χφ2 − φ_wheel) + c·(χφ̇2 − φ̇_wheel), with
    # a compliant mesh from the gear wheel's own angle
    d = params.drivetrain
    if gear is None:
        phi_g, om_g = d.chi * states[:, 1], d.chi * states[:, 5]
        for col, k, c, j in (("T_axle_l", d.k2, d.c2, 2), ("T_axle_r", d.k3, d.c3, 3)):
            out[:, INDEX[col]] = k * (d.chi * states[:, 1] - states[:, j]) + c * (d.chi * states[:, 5] - states[:, 4 + j])
        T_clutch = d.k1 * (states[:, 0] - states[:, 1]) + d.c1 * (states[:, 4] - states[:, 5])
        T_axles = out[:, INDEX["T_axle_l"]] + out[:, INDEX["T_axle_r"]]
        out[:, INDEX["T_mesh"]] = (d.I_z * T_axles + d.chi * d.I_g * T_clutch) / (d.I_z + d.chi * d.chi * d.I_g)
    else:
        phi_g, om_g = (np.asarray(g, dtype=float) for g in gear)
        for col, k, c, j in (("T_axle_l", d.k2, d.c2, 2), ("T_axle_r", d.k3, d.c3, 3)):
            out[:, INDEX[col]] = k * (phi_g - states[:, j]) + c * (om_g - states[:, 4 + j])
        out[:, INDEX["T_mesh"]] = mesh_torque_array(d.chi * states[:, 1] - phi_g, d.chi * states[:, 5] - om_g, d)
    out[:, INDEX["phi_gear"]] = phi_g
    out[:, INDEX["omega_gear"]] = om_g
    V = states[:, 15]
    V_reg = np.maximum(np.abs(V), params.track.creep_speed_min)  # as contact.creep_speed
    relaxed = params.track.relaxation_length > 0
    ct = None
    for side, (col_slip, col_T, j, s) in enumerate((("slip_l", "T_creep_l", 6, "l"), ("slip_r", "T_creep_r", 7, "r"))):
        out[:, INDEX[col_slip]] = (params.wheel_radius(s) * states[:, j] - V) / V_reg
        if creep_torques is not None:
            out[:, INDEX[col_T]] = creep_torques[side]
        elif not relaxed:
            from .compiled import creep_torque_vector  # the laws of models.contact, compiled
            from .contact import contact_tables
            ct = ct or contact_tables(params)
            out[:, INDEX[col_T]] = creep_torque_vector(side, np.ascontiguousarray(states[:, j]),
                                                       np.ascontiguousarray(V), np.ascontiguousarray(states[:, 14]), ct)
    return out


def mesh_torque_array(delta, delta_rate, d):
    """``models.gear_mesh.mesh_torque`` over arrays of the mesh's relative angle and rate (drivetrain ``d``)."""
    a = 0.5 * d.backlash
    above, below = delta >= a, delta <= -a
    return np.where(above, d.mesh_stiffness * (delta - a) + d.mesh_damping * delta_rate,
                    np.where(below, d.mesh_stiffness * (delta + a) + d.mesh_damping * delta_rate, 0.0))


def trapezoid(y, t):
    """∫ y dt by the trapezoidal rule (numpy's name changed across versions)."""
    y = np.asarray(y, dtype=float)
    t = np.asarray(t, dtype=float)
    if y.shape[0] < 2:
        return 0.0
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def twist_amplitude(ts: TimeSeries, fraction=0.2) -> float:
    """Half the peak-to-peak twist over the last ``fraction`` of the run [rad]."""
    n = len(ts)
    tail = ts["twist"][int(n * (1.0 - fraction)):]
    return 0.5 * float(tail.max() - tail.min()) if tail.size else math.nan


def dominant_frequency(ts: TimeSeries, column="twist", fraction=0.5) -> float:
    """Frequency of the largest non-DC peak of ``column`` over the last ``fraction`` of the run [Hz]."""
    n = len(ts)
    start = int(n * (1.0 - fraction))
    y = ts[column][start:]
    t = ts.t[start:]
    if y.size < 8:
        return math.nan
    dt = (t[-1] - t[0]) / (y.size - 1)
    spec = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(y.size)))
    freq = np.fft.rfftfreq(y.size, dt)
    spec[0] = 0.0
    return float(freq[int(np.argmax(spec))])
