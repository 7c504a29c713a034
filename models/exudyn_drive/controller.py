"""The controlled supply and the pre-step plumbing: :class:`DriveController`, the inverter and its
control (``electric``) as the sampled-data system it is, and :func:`run_controllers`, the system's
pre-step user function that samples every drive controller and runs the functions of :func:`add_prestep`
(e.g. the wheel loads of a load transfer) at the start of each step, then the user's own pre-step functions
of :func:`add_user_prestep`. A system has one pre-step function: a watch (:func:`_watch_prestep`, a sensor
user function Exudyn evaluates at every sensor output) stops the solve with :class:`PreStepReplaced` if
``run_controllers`` has stopped running because the user's ``mbs.SetPreStepUserFunction`` replaced it."""
from __future__ import annotations

import math

import numpy as np

import exudyn as exu

from electric.inverter import phase_references, pwm_voltage, symbolic_pwm_voltage

from .items import _coordinate, _scalar, check_system

OVT = exu.OutputVariableType
esym = exu.symbolic
CONTROLLERS_KEY = "wheelset_drive_controllers"  # in mbs.variables: the drive controllers of that system
PRESTEP_KEY = "wheelset_drive_prestep"  # in mbs.variables: functions f(mbs, t_start) run before each step
USER_PRESTEP_KEY = "wheelset_drive_user_prestep"  # in mbs.variables: the user's f(mbs, t) (Exudyn's arguments)
HEARTBEAT_KEY = "wheelset_drive_prestep_heartbeat"  # in mbs.variables: Exudyn's t of run_controllers' last call
WATCH_NAME = "wheelset_drive.prestep_watch"  # the watch sensor's name (one per system)


def add_prestep(mbs, function):
    """Run ``function(mbs, t_start)`` at the start of every step (with the drive controllers), ``t_start``
    the start of the coming step. Installs the system's pre-step function :func:`run_controllers`."""
    mbs.variables.setdefault(PRESTEP_KEY, []).append(function)
    install_prestep(mbs)


def add_user_prestep(mbs, function):
    """The user's own pre-step function beside the drives': ``function(mbs, t)`` is called at the start of
    every step exactly as ``mbs.SetPreStepUserFunction(function)`` would call it (``t`` the *end* of the
    coming step, Exudyn's convention; return False to stop the solve), after the drives' controllers.
    Use it instead of ``mbs.SetPreStepUserFunction`` in a system with drives: a system has one pre-step
    function, and the drives' is :func:`run_controllers`. Any number of functions, called in the order added."""
    check_system("add_user_prestep", mbs)
    if not callable(function):
        raise ValueError(f"add_user_prestep(function={function!r}): must be a function f(mbs, t) -> bool")
    mbs.variables.setdefault(USER_PRESTEP_KEY, []).append(function)
    install_prestep(mbs)


def install_prestep(mbs):
    """Make :func:`run_controllers` the system's pre-step function, keeping a pre-step function the user set
    before (it is then called by ``run_controllers`` as by :func:`add_user_prestep`, and a ``DriveWarning``
    says so), and add the watch that reports its later replacement at solve time."""
    current = mbs.GetPreStepUserFunction()
    current = current.get("function") if isinstance(current, dict) else current
    if callable(current) and current is not run_controllers:
        import warnings

        from ..checks import DriveWarning
        mbs.variables.setdefault(USER_PRESTEP_KEY, []).append(current)
        warnings.warn(f"the system's pre-step function {getattr(current, '__name__', current)!r} was set before the "
                      f"drives': the drives' run_controllers now calls it every step after the controllers (as "
                      f"add_user_prestep(mbs, function) does); set your pre-step functions with add_user_prestep",
                      DriveWarning, stacklevel=4)
    mbs.SetPreStepUserFunction(run_controllers)
    _watch_prestep(mbs)


def run_controllers(mbs, t):
    """Sample every drive controller of ``mbs`` that is due at the start of the coming step. Installed by
    :func:`add_drive` as the system's pre-step user function; a script with a pre-step function of its own
    passes it to :func:`add_user_prestep` (or calls this from it). Exudyn calls a pre-step function with ``t``
    the *end* of the coming step and the state at its start: the step starts at ``t − h``, h the solver's
    current step size. Records ``t`` for the watch (:func:`_watch_prestep`). A call from inside one of the
    user's functions (one that calls ``run_controllers`` itself, kept by :func:`install_prestep`) returns at
    once: each step runs the controllers once."""
    if mbs.variables.get(HEARTBEAT_KEY) == t:
        return True
    mbs.variables[HEARTBEAT_KEY] = t
    solver = mbs.sys.get("dynamicSolver")
    h = solver.it.currentStepSize if solver is not None else 0.0
    for function in mbs.variables.get(PRESTEP_KEY, ()):
        function(mbs, t - h)
    for ctrl in mbs.variables.get(CONTROLLERS_KEY, ()):
        ctrl.sample(mbs, t - h)
    go_on = True
    for function in mbs.variables.get(USER_PRESTEP_KEY, ()):
        go_on = (function(mbs, t) is not False) and go_on
    return go_on


class PreStepReplaced(RuntimeError):
    """The system's pre-step function no longer runs the drives' controllers and per-step functions (the
    user's ``mbs.SetPreStepUserFunction`` replaced :func:`run_controllers`): raised by the watch at the first
    sensor output of a solve after it; Exudyn stops the solve with it as the cause."""


def _watch_prestep(mbs):
    """Once per system, a ``SensorUserFunction`` (no data stored) that Exudyn evaluates at every sensor output
    (``solution.sensors.writePeriod``) after a step ending at ``t``: :func:`run_controllers` must have run
    for that step, i.e. recorded that very ``t``. If it did not, the pre-step function was replaced and the
    drives' controllers (the motors' voltages) and per-step functions (the wheel loads) are frozen: it raises
    :class:`PreStepReplaced`, naming the remedy. The solve's first output, before any step, is not checked."""
    if WATCH_NAME in (mbs.GetSensor(i).get("name") for i in range(mbs.systemData.NumberOfSensors())):
        return
    from exudyn.itemInterface import SensorUserFunction

    def watch(mbs, t, sensorNumbers, factors, configuration):
        solver = mbs.sys.get("dynamicSolver")
        if solver is None or t <= solver.it.startTime:
            return [0.0]
        beat = mbs.variables.get(HEARTBEAT_KEY)
        if beat is None or abs(beat - t) > 1e-9 * max(1.0, abs(t)):
            current = mbs.GetPreStepUserFunction()
            current = current.get("function") if isinstance(current, dict) else current
            raise PreStepReplaced(
                f"the system's pre-step function is {getattr(current, '__name__', current)!r}, which does not run "
                f"the drives' run_controllers (last run at t = {beat!r}, now t = {t:.6g} s): the drives' controllers "
                f"and per-step functions stopped, so an FOC motor would give 0 Nm. A system has one pre-step "
                f"function: give yours with models.exudyn_drive.add_user_prestep(mbs, function) instead of "
                f"mbs.SetPreStepUserFunction, or call run_controllers(mbs, t) from it")
        return [0.0]
    mbs.AddSensor(SensorUserFunction(sensorNumbers=[], factors=[], sensorUserFunction=watch, storeInternal=False,
                                     writeToFile=False, name=WATCH_NAME))


class DriveController:
    """The inverter and its control (``electric``: ``traction_step``, ``foc_step``, ``pwm_voltage``) as
    the sampled-data system it is: at each sample instant t_k = k·T_s (the first step that starts at or
    after it) it samples the stator currents, the rotor speed and the vehicle speed, and sets the voltage
    the inverter holds until the next sample. The voltage reaches the symbolic motor function through named
    symbolic reals, so the motor stays in C++: averaged, the command itself; with PWM, the phase references,
    compared there with the carrier. The controller knows nothing of Exudyn beyond this class."""

    def __init__(self, params, items, y0):
        from electric import N_FOC_OUT, N_TRACTION_OUT, foc_constants, traction_constants
        from ..initial import controller_initial_state
        s = params.supply
        self.items = items
        self.cp = foc_constants(s, params.motor)
        self.tp = traction_constants(params.control, s.T_s)
        self.fstate, self.tstate, hold = controller_initial_state(params, y0)
        self.fout = np.zeros(N_FOC_OUT)
        self.tout = np.zeros(N_TRACTION_OUT)
        self.T_s, self.chi, self.V0 = s.T_s, params.drivetrain.chi, params.V
        self.pwm, self.u_dc, self.f_sw = bool(s.pwm), float(s.u_dc), float(s.f_sw)
        self.hold = [float(hold[0]), float(hold[1]), float(hold[2])]
        self.next_k = 0        # the next sample number
        self.version = 0       # counts the samples taken (a change of the held voltage)
        self.log_t = [-math.inf]  # sample instants and the commands held from them, for the time series
        self.log = [list(self.hold)]
        self._reals = None

    def symbolic_voltage(self, t):
        """(u_alpha, u_beta) as symbolic expressions of the held command (and of ``t`` with PWM)."""
        if self._reals is None:
            pre = self.items.name + "."
            self._reals = [esym.Real(pre + "u_alpha", self.hold[0]), esym.Real(pre + "u_beta", self.hold[1]),
                           esym.Real(pre + "m_a", 0.0), esym.Real(pre + "m_b", 0.0), esym.Real(pre + "m_c", 0.0)]
            self._set_reals()
        ua, ub, ma, mb, mc = self._reals
        if not self.pwm:
            return ua, ub
        # carrier-based SVPWM in symbolic form: the carrier at the motor function's own times, the legs'
        # references m_a, m_b, m_c the reals _set_reals keeps at phase_references of the held command
        return symbolic_pwm_voltage(t, ma, mb, mc, self.u_dc, self.f_sw, esym)

    def voltage(self, t):
        """(u_alpha, u_beta) [V] applied at time ``t`` (Python motor form)."""
        if not self.pwm:
            return self.hold[0], self.hold[1]
        return pwm_voltage(t, self.hold[0], self.hold[1], self.u_dc, self.f_sw)

    def _set_reals(self):
        if self._reals is None:
            return
        ua, ub = self.hold[0], self.hold[1]
        self._reals[0].SetValue(ua)
        self._reals[1].SetValue(ub)
        if self.pwm:  # the legs' normalised references with the min–max zero sequence
            for real, m in zip(self._reals[2:], phase_references(ua, ub, self.u_dc)):
                real.SetValue(m)

    def attach(self, mbs):
        mbs.variables.setdefault(CONTROLLERS_KEY, []).append(self)
        install_prestep(mbs)
        self._get = mbs.GetNodeOutput
        items = self.items
        self._n_rotor, self._n_motor = items.nodes["rotor"], items.nodes["motor"]
        self._motor_ovt = OVT.Coordinates_t if items.motor == "charges" else OVT.Coordinates
        self._vehicle = items.vehicle  # (node, coordinate, size) or None

    def sample(self, mbs, t):
        """Take the samples due at the start of the step at ``t``."""
        from electric import foc_step, traction_step
        from electric.current_control import torque_capability
        if t < (self.next_k - 1e-6) * self.T_s:
            return
        self.next_k = int(math.floor(t / self.T_s + 1e-6)) + 1
        get = self._get
        currents = get(self._n_motor, self._motor_ovt)
        omega = _scalar(get(self._n_rotor, OVT.Coordinates_t))
        V = _coordinate(get(self._vehicle[0], OVT.Coordinates_t), self._vehicle[1]) if self._vehicle is not None \
            else self.V0
        T_pos, T_neg = torque_capability(self.cp, omega)  # the machine's envelope (infinite without FW)
        traction_step(self.tstate, self.tp, self.chi * omega, V, self.tout, omega, T_pos, T_neg)
        foc_step(self.fstate, self.cp, currents[0], currents[1], omega, self.tout[0], self.fout)
        self.hold = [float(self.fout[0]), float(self.fout[1]), float(self.fout[2])]
        self.version += 1
        self._set_reals()
        self.log_t.append(t)
        self.log.append(list(self.hold))

    def held(self, t):
        """(u_alpha, u_beta, T_ref) held over the step that ends at each time of ``t`` (the output rows):
        the command of the last sample taken before it."""
        log_t = np.array(self.log_t)
        log = np.array(self.log)
        j = np.searchsorted(log_t, np.asarray(t, dtype=float) - 1e-9 * self.T_s, side="left") - 1
        return log[np.clip(j, 0, len(log) - 1)]

