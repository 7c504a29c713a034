"""The sampled current loop's stability check before a FOC run, and the overcurrent trip during it (issue 24).

Independent references: the simulation itself (an unstable loop's currents run away, a stable one's stay
below i_max), the two solvers against each other, and the trip row read off the series by hand."""
import numpy as np
import pytest

from models import reference
from models.parameters import ConfigError, load_config
from models.results import OVERCURRENT_FACTOR, SimulationDiverged
from models.simulate import simulate
from models.steady_state_sampled import check_current_loop, foc_fixed_point, map_eigen

UNSTABLE = ["simulation.t_end=0.1", "supply.T_s=0.01", "supply.alpha_c=50"]  # the campaign's case


def test_unstable_current_loop_refused_before_the_run_and_named():
    p = load_config("runs/foc.toml", UNSTABLE)
    with pytest.raises(ConfigError) as exc:
        simulate(p, "reference", progress=False)
    msg = str(exc.value)
    for part in ("supply.T_s = 0.01 s", "supply.alpha_c = 50 rad/s", "50.0 Hz", "grows at +", "stable for T_s up to"):
        assert part in msg, msg


def test_unstable_loop_really_runs_away_and_trips_at_the_first_row_beyond():
    """The refused case, run anyway (the reference RK4 below the check): its current passes 3 x i_max within
    ms, and the run stops at the first output row beyond it, the rows up to it kept."""
    p = load_config("runs/foc.toml", UNSTABLE)
    with pytest.raises(SimulationDiverged) as exc:
        reference.simulate(p, progress=False)
    ts = exc.value.result.timeseries
    i_s = np.hypot(ts["i_s_alpha"], ts["i_s_beta"])
    limit = OVERCURRENT_FACTOR * p.supply.i_max
    assert i_s[-1] > limit and np.all(i_s[:-1] <= limit)
    assert ts.t[-1] < 0.1
    assert f"t = {ts.t[-1]:.6g} s" in str(exc.value) and "overcurrent trip" in str(exc.value)
    assert exc.value.result.steps == round(ts.t[-1] / p.simulation.h)


def test_trip_same_in_exudyn():
    from models import exudyn_solver
    p = load_config("runs/foc.toml", UNSTABLE)
    with pytest.raises(SimulationDiverged) as ref:
        reference.simulate(p, progress=False)
    with pytest.raises(SimulationDiverged) as exu:
        exudyn_solver.simulate(p, "exudyn-rk4", progress=False)
    a, b = ref.value.result, exu.value.result
    assert len(a.timeseries) == len(b.timeseries)
    assert b.timeseries.t[-1] == pytest.approx(a.timeseries.t[-1], abs=1e-12)
    assert b.E_el == pytest.approx(a.E_el, rel=1e-9)
    assert "overcurrent trip" in str(exu.value)


def test_self_excited_axle_mode_is_not_refused():
    """runs/foc.toml's axle mode grows by design (the sampled map's fastest mode, on the wheels), yet its
    current loop decays, and a short run stays well below i_max."""
    p = load_config("runs/foc.toml", ["simulation.t_end=0.05"])
    _, _, _, _, m, z = foc_fixed_point(p)
    lam, _ = map_eigen(m, z)
    assert np.nanmax(lam.real) > 1.0  # the self-excited mode
    assert check_current_loop(p) < 0
    ts = simulate(p, "reference", progress=False).timeseries
    assert np.max(np.hypot(ts["i_s_alpha"], ts["i_s_beta"])) < p.supply.i_max


def test_vehicle_refused_and_its_reference_run_cut_at_the_trip():
    from models import vehicle_reference
    from models.vehicle import load_vehicle_config
    v = load_vehicle_config("runs/locomotive_bobo.toml", UNSTABLE)
    with pytest.raises(ConfigError, match="axle1: supply.T_s = 0.01 s"):
        simulate(v, "reference", progress=False)
    with pytest.raises(SimulationDiverged, match="overcurrent trip") as exc:
        vehicle_reference.simulate(v)
    ts = exc.value.result.timeseries
    limit = OVERCURRENT_FACTOR * v.axles[0].supply.i_max
    worst = np.max([np.hypot(ts.drive(n)["i_s_alpha"], ts.drive(n)["i_s_beta"]) for n in ts.drive_names], axis=0)
    assert worst[-1] > limit and np.all(worst[:-1] <= limit)


def test_a_growing_mode_no_loop_setting_removes_is_warned_of_not_refused():
    """Braking at 2× base speed in field weakening: the map at the operating point has a growing real mode that
    neither a smaller alpha_c nor a shorter T_s removes (a limit active there, not the current loop): the run is
    allowed with a warning (the Exudyn-against-reference test of this case runs it), and the trip still guards."""
    import warnings

    from models import loads_config
    from models.checks import DriveWarning
    from models.steady_state_sampled import check_current_loop
    p = loads_config("", ['supply.kind="foc"', "supply.T_s=5e-4", "wheelset.Q=4.0e5", "control.antislip=false",
                          "track.V=13.2", 'initial.state="rolling"', 'initial.currents="steady-state"',
                          "simulation.t_end=0.3", "control.T_demand=-25000", "control.ramp_rate=1e5",
                          "simulation.output_dt=5e-4"])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        growth = check_current_loop(p)
    assert growth > 0
    assert any(issubclass(w.category, DriveWarning) and "not the current loop's instability" in str(w.message)
               for w in caught)
