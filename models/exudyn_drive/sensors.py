"""The drive's outputs: Exudyn's own sensors of its states (stored in memory), their data, the 16 states
of ``models.timeseries.STATES`` from that data, and the project's one time-series format from them."""
from __future__ import annotations

import numpy as np

import exudyn as exu
from exudyn.itemInterface import SensorNode

from ..timeseries import TimeSeries, derived_columns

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

