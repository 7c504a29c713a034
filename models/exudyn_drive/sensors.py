"""The drive's outputs: Exudyn's own sensors of its states (stored in memory), their data, the 16 states
of ``models.timeseries.STATES`` from that data, and the project's one time-series format from them; and, on
request, named sensors of the twist, the axle torques and the creep torques (:func:`add_torque_sensors`)."""
from __future__ import annotations

import numpy as np

import exudyn as exu
from exudyn.itemInterface import SensorNode, SensorUserFunction

from ..timeseries import TimeSeries, derived_columns
from .items import _coordinate

OVT = exu.OutputVariableType


def _add_sensors(mbs, params, items):
    """Exudyn's own sensors, stored in memory: angle and speed of the rotor, pinion and both wheels, the
    motor coordinates (currents and ∫p_el dt), with relaxation the creep torques, and with a vehicle node
    its position and speed. The remaining columns (twist, T_motor, p_el, creep) follow from these by the
    formulas of ``models.timeseries.derived_columns``; no Python sensor function slows the run."""
    pre = items.name + "."

    def node_sensor(node, ovt, name):
        return mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=ovt, storeInternal=True,
                                        writeToFile=False, name=pre + name))

    s = items.sensors
    cols = items.sensor_columns
    for part, col in (("rotor", "motor"), ("pinion", "pinion"), ("wheel_l", "wheel_l"), ("wheel_r", "wheel_r")):
        s["phi_" + col] = node_sensor(items.nodes[part], OVT.Coordinates, "phi_" + col)
        s["omega_" + col] = node_sensor(items.nodes[part], OVT.Coordinates_t, "omega_" + col)
        if part in items.wheel_coordinates and len(mbs.GetNode(items.nodes[part])["referenceCoordinates"]) > 1:
            cols["phi_" + col] = cols["omega_" + col] = items.wheel_coordinates[part]
    motor_output = OVT.Coordinates_t if items.motor == "charges" else OVT.Coordinates
    s["motor"] = node_sensor(items.nodes["motor"], motor_output, "motor_coordinates")
    if "creep" in items.nodes:  # with relaxation the creep torques are the creep node's velocities
        s["T_creep"] = node_sensor(items.nodes["creep"], OVT.Coordinates_t, "T_creep")
    if items.vehicle is not None:
        node, coord, size = items.vehicle
        s["x_vehicle"] = node_sensor(node, OVT.Coordinates, "vehicle_position")
        s["V"] = node_sensor(node, OVT.Coordinates_t, "vehicle_speed")
        if size > 1:
            cols["x_vehicle"] = cols["V"] = coord


def sensor_data(mbs, items) -> dict:
    """The drive's stored sensor data, ``{name: array of rows [t, values...]}`` (of a multi-coordinate
    node, such as a rigid body, only the coordinate the drive uses: rows [t, value])."""
    out = {}
    for name, sensor in items.sensors.items():
        d = np.atleast_2d(np.asarray(mbs.GetSensorStoredData(sensor), dtype=float))
        j = items.sensor_columns.get(name)
        out[name] = d[:, [0, j + 1]] if j is not None and d.shape[1] > 2 else d
    return out


def sensor_states(data, params):
    """(rows, t, the 16 states in ``models.timeseries.STATES`` order) from :func:`sensor_data`."""
    n = min(len(d) for d in data.values())
    t = data["phi_motor"][:n, 0]
    states = np.empty((n, 16))
    for j, col in enumerate(("phi_motor", "phi_pinion", "phi_wheel_l", "phi_wheel_r",
                             "omega_motor", "omega_pinion", "omega_wheel_l", "omega_wheel_r")):
        states[:, j] = data[col][:n, 1]
    states[:, 8:12] = data["motor"][:n, 1:5]
    if "T_creep" in data:
        states[:, 12:14] = data["T_creep"][:n, 1:3]
    else:
        states[:, 12:14] = np.nan  # not states without relaxation: the time series takes them from the law
    if "V" in data:
        states[:, 14] = data["x_vehicle"][:n, 1]
        states[:, 15] = data["V"][:n, 1]
    else:
        states[:, 14] = params.V * t
        states[:, 15] = params.V
    return n, t, states


def timeseries_from_sensors(mbs, items, params=None, data=None) -> tuple[TimeSeries, float]:
    """The time series (one format for every solver) from the drive's sensors, and ∫p_el dt [J].
    ``params`` defaults to the parameters the drive was built with; ``data`` to :func:`sensor_data`."""
    params = params or items.params
    data = data or sensor_data(mbs, items)
    if not data:
        raise ValueError("the drive has no sensors (add_drive(..., sensors=False)): there is no time series "
                         "to build; add the drive with sensors=True")
    n, t, states = sensor_states(data, params)
    extra = {}
    if items.controller is not None:
        held = items.controller.held(t)
        extra = dict(voltages=(held[:, 0], held[:, 1]), T_ref=held[:, 2])
    if "phi_gear" in data:  # a compliant gear mesh: the gear wheel's own node (models.exudyn_drive.mesh)
        extra["gear"] = (data["phi_gear"][:n, 1], data["omega_gear"][:n, 1])
    ts = derived_columns(params, t, states, **extra)
    E_el = float(data["motor"][n - 1, 5]) if n else 0.0
    return ts, E_el



def add_torque_sensors(mbs, items, store=True) -> dict:
    """Named sensors of what the state sensors leave to the time series, for a user's own control or output:

    - ``<name>.twist``: φ3 − φ4 [rad], the wheel-to-wheel twist of the axle;
    - ``<name>.T_axle``: (left, right) [Nm], the torque each axle half carries from the gear to its wheel,
      k·(χ·φ2 − φ_wheel) + c·(χ·φ̇2 − φ̇_wheel) (k2, c2 left; k3, c3 right);
    - ``<name>.T_creep``: (left, right) [Nm], the creep torques r·μ(s)·N at the current state and the loads
      held over the step (with creep relaxation the creep node's torques, the sensor ``add_drive`` adds).

    ``SensorUserFunction`` sensors (Python, evaluated at every sensor output, ``solution.sensors.writePeriod``;
    the state sensors stay in C++), stored in memory with ``store``. Call after ``add_drive``, before
    ``mbs.Assemble()``. Returns ``{"twist": ..., "T_axle": ..., "T_creep": ...}``, also in ``items.sensors``
    (so :func:`sensor_data` gives their rows [t, values...])."""
    if "twist" in items.sensors:
        raise ValueError(f"add_torque_sensors: drive {items.name!r} has them already ({items.name}.twist, ...)")
    d = items.params.drivetrain
    get, OVT = mbs.GetNodeOutput, exu.OutputVariableType
    n_pinion = items.nodes["pinion"]
    wheels = [(items.nodes[p], items.wheel_coordinates[p]) for p in ("wheel_l", "wheel_r")]
    halves = ((d.k2, d.c2), (d.k3, d.c3))

    def wheel(j, ovt):
        return _coordinate(get(wheels[j][0], ovt), wheels[j][1])

    def twist(mbs, t, sensorNumbers, factors, configuration):
        return [wheel(0, OVT.Coordinates) - wheel(1, OVT.Coordinates)]

    def axle_torques(mbs, t, sensorNumbers, factors, configuration):
        phi2 = _coordinate(get(n_pinion, OVT.Coordinates), 0)
        omega2 = _coordinate(get(n_pinion, OVT.Coordinates_t), 0)
        return [k * (d.chi * phi2 - wheel(j, OVT.Coordinates)) + c * (d.chi * omega2 - wheel(j, OVT.Coordinates_t))
                for j, (k, c) in enumerate(halves)]

    def creep_torques(mbs, t, sensorNumbers, factors, configuration):
        return list(creep_torques_now(mbs, items))

    pre = items.name + "."
    out = {}
    for key, function in (("twist", twist), ("T_axle", axle_torques), ("T_creep", creep_torques)):
        if key == "T_creep" and "T_creep" in items.sensors:  # with relaxation: the creep node's sensor
            out[key] = items.sensors[key]
            continue
        out[key] = items.sensors[key] = mbs.AddSensor(SensorUserFunction(
            sensorNumbers=[], factors=[], sensorUserFunction=function, storeInternal=store, writeToFile=False,
            name=pre + key))
        items.item_names.append(pre + key)
    return out


def creep_torques_now(mbs, items):
    """The creep torques (T_l, T_r) [Nm] on the wheels at the system's current state: the creep node's
    velocities with relaxation, else the laws (``models.compiled.creep_torque_vector``) at the wheel and
    vehicle speeds and the wheel loads held over the step."""
    from ..compiled import creep_torque_vector
    from ..contact import contact_tables
    get, OVT = mbs.GetNodeOutput, exu.OutputVariableType
    if "creep" in items.nodes:
        T = get(items.nodes["creep"], OVT.Coordinates_t)
        return float(T[0]), float(T[1])
    ct = items.tables
    if ct is None:
        ct = items.tables = contact_tables(items.params)
    if items.vehicle is not None:
        node, coord, _ = items.vehicle
        x, V = _coordinate(get(node, OVT.Coordinates), coord), _coordinate(get(node, OVT.Coordinates_t), coord)
    else:
        V = items.params.V
        x = V * mbs.systemData.GetTime()
    out = []
    for side, part, N0 in ((0, "wheel_l", ct.N_l), (1, "wheel_r", ct.N_r)):
        w = _coordinate(get(items.nodes[part], OVT.Coordinates_t), items.wheel_coordinates.get(part, 0))
        T = float(creep_torque_vector(side, np.array([w]), np.array([V]), np.array([x]), ct)[0])
        out.append(T * (items.N_now[side] / N0 if items.N_now is not None else 1.0))
    return tuple(out)
