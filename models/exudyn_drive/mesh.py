"""The compliant gear mesh with backlash in Exudyn (``drivetrain.mesh_stiffness``; the physics and the
reference's form: ``models.gear_mesh``). With it the gear wheel has its own ``Node1D`` (I_g) in both gear forms,
the pinion node carries I_z alone, the axle halves are ``ObjectConnectorCoordinateSpringDamper`` from the gear
wheel to each wheel, and the mesh is an ``ObjectConnectorCoordinateSpringDamperExt`` on [pinion, gear] with
factor0 = χ, factor1 = 1 (its displacement φ_g − χ·φ2 = −δ) whose spring force is the dead zone of
``models.gear_mesh.mesh_torque``, a Python ``springForceUserFunction``. No constraint: the explicit solvers
take it (the rigid gear's "reduced"/"constraint" distinction does not arise), the implicit one too.

The Ext connector's force f acts as −factor1·f on the gear wheel and +factor0·f on the pinion (as the reduced
form's axle halves, ``builder._add_couplings``), so f = −T_mesh(δ = −Δq, δ̇ = −Δv). Its analytic Jacobian
ignores the factors and the user function: ``settings_for`` sets numerical differentiation for the reduced
form; with the implicit solver's constraint form Newton takes the connector's Jacobian as Exudyn gives it (it
converges to the same tolerance, only in more iterations where it is off)."""
from __future__ import annotations

from exudyn.itemInterface import (MarkerNodeCoordinate, Node1D, ObjectConnectorCoordinateSpringDamper,
                                  ObjectConnectorCoordinateSpringDamperExt, ObjectRotationalMass1D, SensorNode)

import exudyn as exu

from ..gear_mesh import mesh_torque


def add_gear_wheel(mbs, d, items, gear0):
    """The gear wheel's own node (I_g) at (φ_g, φ̇_g) = ``gear0``, with its marker and mass (``items`` keys
    ``gear``)."""
    pre = items.name + "."
    node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[gear0[0]],
                              initialVelocities=[gear0[1]], name=pre + "gear"))
    items.nodes["gear"] = node
    items.markers["gear"] = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0, name=pre + "gear"))
    items.objects["gear"] = mbs.AddObject(ObjectRotationalMass1D(nodeNumber=node, inertia=d.I_g, name=pre + "gear"))


def add_mesh_couplings(mbs, d, items):
    """The clutch (k1, c1) rotor → pinion, the axle halves gear wheel → wheels, and the dead-zone mesh pinion →
    gear wheel (``objects["gear_mesh"]``)."""
    pre = items.name + "."
    m = items.markers
    items.objects["clutch"] = mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
        markerNumbers=[m["rotor"], m["pinion"]], stiffness=d.k1, damping=d.c1, name=pre + "clutch"))
    for side, k, c in (("l", d.k2, d.c2), ("r", d.k3, d.c3)):
        items.objects["axle_" + side] = mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[m["gear"], m["wheel_" + side]], stiffness=k, damping=c, name=pre + "axle_" + side))
    k_c, c_c, half = float(d.mesh_stiffness), float(d.mesh_damping), 0.5 * d.backlash

    def mesh_force(mbs_, t, item, displacement, velocity, *unused):
        return -mesh_torque(-displacement, -velocity, k_c, c_c, half)

    items.symbolic.append(mesh_force)  # kept alive with the drive
    items.objects["gear_mesh"] = mbs.AddObject(ObjectConnectorCoordinateSpringDamperExt(
        markerNumbers=[m["pinion"], m["gear"]], stiffness=k_c, damping=c_c, factor0=d.chi, factor1=1.0,
        springForceUserFunction=mesh_force, name=pre + "gear_mesh"))


def add_gear_sensors(mbs, items):
    """The gear wheel's angle and speed, stored in memory (``sensors`` keys ``phi_gear``, ``omega_gear``)."""
    pre = items.name + "."
    node = items.nodes["gear"]
    for key, ovt in (("phi_gear", exu.OutputVariableType.Coordinates),
                     ("omega_gear", exu.OutputVariableType.Coordinates_t)):
        items.sensors[key] = mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=ovt, storeInternal=True,
                                                      writeToFile=False, name=pre + key))
