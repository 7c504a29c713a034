"""The wheelset drive as Exudyn multibody items (the solvers that use them: ``models.exudyn_solver``).

:func:`add_drive` adds the drive to a user's ``exu.MainSystem`` and returns :class:`DriveItems`, the
indices a user needs to connect it to a larger model. It does not assemble and does not solve:
add, then ``mbs.Assemble()``, then solve, as in any Exudyn script::

    SC = exu.SystemContainer(); mbs = SC.AddSystem()
    drive = add_drive(mbs, params, gear="reduced")       # "reduced" for RK44, "constraint" for implicit
    mbs.Assemble()
    mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.RK44)

The drive reads like the diagram of Fig. 1 (the room that builds each part in brackets):

- five inertias, ``Node1D`` + ``ObjectRotationalMass1D``: rotor (I_s), pinion (I_z), gear (I_g), left wheel
  (I_kl), right wheel (I_kr) [``builder``];
- the disc clutch (k1, c1) between rotor and pinion, an ``ObjectConnectorCoordinateSpringDamper``
  [``builder``];
- the gear mesh, gear angle = χ·pinion angle, in one of two forms [``builder``]:

  * ``gear="constraint"``: the gear has its own node, tied to the pinion by an
    ``ObjectConnectorCoordinate`` with ``factor1 = χ``; the axle halves are coordinate spring-dampers
    from the gear to each wheel. Exudyn's implicit solvers handle this; its explicit ones refuse a
    two-node coordinate constraint.
  * ``gear="reduced"``: the gear's inertia χ²·I_g sits on the pinion node (a second
    ``ObjectRotationalMass1D`` named ``gear``), and each axle half is an
    ``ObjectConnectorCoordinateSpringDamperExt`` acting on ``q_wheel − χ·q_pinion``, its force a symbolic
    user function (so that Exudyn's own linearization is right with its default settings, docs/exudyn.md).
    This is the form for explicit solvers (RK44).

- the motor, Eqs. (5)–(7), in one of two forms (same equations, same results) [``motor``]:

  * ``motor="charges"`` (default): a ``NodeGenericODE2`` of electric charges whose velocities are the
    four currents (and a fifth coordinate whose velocity is ∫p_el dt), and an ``ObjectGenericODE2`` on
    the rotor and charge nodes with the inductance matrix as mass matrix; its force function reads only
    its own nodes, so it is an Exudyn symbolic user function, evaluated in C++;
  * ``motor="ode1"``: the currents (and ∫p_el dt) as a ``NodeGenericODE1`` with an ``ObjectGenericODE1``
    whose Python right-hand side reads the rotor speed, and the torque (Eq. 6) as a ``LoadCoordinate``
    Python user function on the rotor — the form to start from when the motor needs Python logic;

- the creep torques r·μ(s)·N (Eqs. 2–4) as one ``ObjectGenericODE2`` over the wheel nodes (and the creep
  and vehicle nodes) whose force function is the adhesion law (symbolic by default, or Python)
  [``contact``, which also holds ``add_vehicle_mass``, a vehicle of translational mass];
- with ``supply.kind = "foc"`` the inverter and its control as a sampled-data ``DriveController`` run by the
  system's pre-step function, beside the user's own (``add_user_prestep``; a replaced pre-step function is
  reported at solve time, ``PreStepReplaced``) [``controller``];
- Exudyn sensors for the states; ``timeseries_from_sensors`` gives the project's time series [``sensors``].

The other rooms: ``items`` (``DriveItems``, the drives' names, the shared rail ground), ``coordinates``
(the user's vehicle and wheel coordinates and wheel loads, and their initial-speed check),
``contact_split`` (the contact over a rigid-body vehicle node as symbolic objects of at most 7
coordinates), ``mount`` (``add_drive(mount=)``: the stator's and the gearbox's reactions on the user's
bogie or body), ``linearization`` (``linearized_mechanics``, ``settings_for``, ``reduction_matrix``,
``drive_tractive_force``: the assembled system at its current state) and ``system_modes`` (``linearize``: the
modes of a user's whole system with drives, the motors in the synchronous frame). Every public name is importable
from ``models.exudyn_drive``.

**Where the vehicle speed enters.** By default V is the constant of the parameters (an infinitely heavy
vehicle). Pass ``vehicle_node=`` a ``Node1D``, a ``(node, coordinate)`` pair of any node with a
longitudinal coordinate (e.g. a rigid body's x) or a ``MarkerNodeCoordinate``, and the creep reads V from
it and pushes it with μ·N per wheel (``runs/example_vehicle_mass.py``, ``runs/example_rigid_body.py``).

**Several drives.** Each drive's items are named ``<name>.<part>`` (``add_drive(..., name="axle1")``);
``models.vehicle.add_vehicle`` builds a whole vehicle of them (docs/vehicle.md).

Speed notes (``ode1`` form): Exudyn's explicit RK44 evaluates, per stage, the ODE1 right-hand sides
before the ODE2 loads. The motor's ODE1 function therefore computes the torque from the stage's currents
and leaves it for the rotor load, which saves one ``GetNodeOutput`` per stage; the rotor load checks the
stage time and falls back to reading the currents if that order ever changes. The cross-check tests
against the reference model (1e-6) would catch any inconsistency.
"""
from .builder import GEAR_FORMS, add_drive
from .contact import CREEP_FUNCTIONS, SYMBOLIC_MAX_COORDINATES, add_vehicle_mass, esym, symbolic_mu
from .controller import (CONTROLLERS_KEY, PRESTEP_KEY, DriveController, PreStepReplaced, add_prestep, add_user_prestep,
                         run_controllers)
from .items import DRIVES_KEY, GROUND_NAME, DriveItems, rail_ground
from .linearization import OVT, drive_tractive_force, linearized_mechanics, reduction_matrix, settings_for
from .motor import MOTOR_COORDINATES, MOTOR_FORMS
from .sensors import add_torque_sensors, creep_torques_now, sensor_data, sensor_states, timeseries_from_sensors
from .system_modes import SystemLinearization, SystemMode, linearize

__all__ = ["add_drive", "DriveItems", "GEAR_FORMS", "MOTOR_FORMS", "CREEP_FUNCTIONS", "MOTOR_COORDINATES",
           "add_vehicle_mass", "symbolic_mu", "SYMBOLIC_MAX_COORDINATES",
           "DriveController", "run_controllers", "add_prestep", "add_user_prestep", "PreStepReplaced",
           "sensor_data", "sensor_states", "timeseries_from_sensors", "add_torque_sensors", "creep_torques_now",
           "linearized_mechanics", "settings_for", "reduction_matrix", "drive_tractive_force",
           "linearize", "SystemLinearization", "SystemMode",
           "rail_ground", "GROUND_NAME", "DRIVES_KEY", "PRESTEP_KEY", "CONTROLLERS_KEY", "OVT", "esym"]
