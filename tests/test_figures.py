"""The figures where people look (issue 24 item 6): a long run's overview as its envelope with a zoom on the
last periods of the axle mode, a vehicle's overview per axle, titles with the overrides, a sweep's figures
of merit against its parameters. Signals are synthetic, with known frequency and amplitude."""
import numpy as np
import pytest

from models import DriveParameters
from models.analysis import figures
from models.analysis.sweep_figures import param_label, sweep_figure
from models.results import SimulationResult
from models.timeseries import COLUMNS, TimeSeries

F_AXLE = 37.0  # Hz: the synthetic twist's frequency
A_TWIST = 2e-3  # rad


def synthetic(n=8001, dt=5e-4):
    """A drive's series: the twist a sine of F_AXLE and A_TWIST, the speeds constant, the rest zero."""
    data = np.zeros((n, len(COLUMNS)))
    t = np.arange(n) * dt
    col = {c: j for j, c in enumerate(COLUMNS)}
    data[:, col["t"]] = t
    data[:, col["twist"]] = A_TWIST * np.sin(2 * np.pi * F_AXLE * t)
    data[:, col["V"]] = 5.0
    data[:, col["omega_wheel_l"]] = data[:, col["omega_wheel_r"]] = 5.0 / 0.625
    data[:, col["T_ref"]] = np.nan
    return TimeSeries(data)


def test_the_envelope_holds_each_bins_min_and_max():
    t = np.arange(1000) * 1e-3
    y = np.sin(2 * np.pi * 10.0 * t)  # 100 rows per period
    tb, lo, hi = figures._envelope(t, y, 10)  # 10 bins of 100 rows: one whole period each
    assert np.array_equal(tb, t[::100])
    assert np.allclose(hi, 1.0, atol=2e-3) and np.allclose(lo, -1.0, atol=2e-3)


def test_the_zoom_is_the_last_two_periods_of_the_axle_mode():
    ts = synthetic()
    start, end, what = figures.zoom_window(ts)
    assert end == pytest.approx(4.0)
    assert end - start == pytest.approx(figures.ZOOM_PERIODS / F_AXLE, rel=0.02)
    assert "37" in what


def test_the_title_names_every_override():
    title = figures.run_title("base.toml", "reference", ["drivetrain.c2=50", "simulation.t_end=60"])
    assert "--set drivetrain.c2=50" in title and "--set simulation.t_end=60" in title and "reference" in title


def test_a_long_overview_and_a_vehicles_per_axle_overviews_are_written(tmp_path):
    ts = synthetic()
    assert len(ts) > figures.ENVELOPE_ROWS
    one = SimulationResult(DriveParameters(), ts, "reference", len(ts), 0.0, 0.0)
    assert figures.draw_run(one, tmp_path, "one drive") == ["overview.png"]
    loads = np.ones((len(ts), 2))
    vts = TimeSeries.of_vehicle([("axle1", ts, loads), ("axle2", ts, loads)])

    class Vehicle:
        axles = (DriveParameters(), DriveParameters())

    vehicle = SimulationResult(Vehicle(), vts, "reference", len(ts), 0.0, 0.0)
    assert figures.draw_run(vehicle, tmp_path, "a vehicle") == ["overview_axle1.png", "overview_axle2.png"]
    for name in ("overview.png", "overview_axle1.png", "overview_axle2.png"):
        assert (tmp_path / name).stat().st_size > 10_000


def _rows(specs):
    """sweep.csv rows of a made-up sweep over ``specs`` {column: values}, P_el the sum of the values."""
    import itertools
    rows = []
    for combo in itertools.product(*specs.values()):
        row = {"key": str(len(rows)), **{c: str(v) for c, v in zip(specs, combo)}, "status": "ok",
               "P_el_kW": str(sum(v for v in combo if isinstance(v, float))), "twist_amplitude_rad": "0.001",
               "twist_frequency_Hz": "100.0", "slip_l_mean": "0.2"}
        rows.append(row)
    return rows


@pytest.mark.parametrize("specs", [{"drivetrain.c2": [50.0, 100.0, 200.0]},
                                   {"drivetrain.k2": [1e7, 6.9e7], "drivetrain.c2": [50.0, 100.0, 200.0]},
                                   {"drivetrain.k2": [1e7, 6.9e7], "drivetrain.c2": [50.0, 200.0],
                                    "track.adhesion": ["dry", "polach-dry"]}])
def test_a_sweeps_figure_of_merit_is_drawn_for_one_two_and_three_parameters(tmp_path, specs):
    path = tmp_path / "sweep.png"
    assert sweep_figure(_rows(specs), [[c] for c in specs], path, "a sweep")
    assert path.stat().st_size > 10_000


def test_a_sweeps_axes_carry_the_declared_units():
    assert param_label(["drivetrain.k2", "drivetrain.k3"]) == "drivetrain.k2 = drivetrain.k3 [Nm/rad]"
    assert param_label(["drivetrain.c2"]) == "drivetrain.c2 [Nms/rad]"


def test_a_sweep_with_no_finished_variant_draws_nothing(tmp_path):
    rows = _rows({"drivetrain.c2": [50.0]})
    rows[0]["status"] = "failed"
    assert not sweep_figure(rows, [["drivetrain.c2"]], tmp_path / "sweep.png", "a sweep")
    assert not (tmp_path / "sweep.png").exists()
