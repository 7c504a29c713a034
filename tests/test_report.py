"""The report's figures of merit (issue 14) against closed forms and Newton's law, and the claims matrix."""
import math

import numpy as np
import pytest

from models import loads_config, simulate
from models.analysis import merit
from models.timeseries import COLUMNS, INDEX, TimeSeries


@pytest.mark.parametrize("f0, A", [(149.7, 5.4e-3), (57.0, 0.3), (123.4567, 2.0)])
def test_hann_spectrum_reads_a_sinusoids_amplitude_and_interpolated_frequency(f0, A):
    fs, T = 2000.0, 1.0
    t = np.arange(int(fs * T)) / fs
    y = A * np.sin(2 * math.pi * f0 * t + 0.3) + 0.1 * A
    f, amp = merit.hann_spectrum(t, y)
    fp, ap = merit.peak(f, amp, f_min=5.0)
    assert fp == pytest.approx(f0, abs=0.02 * (f[1] - f[0]))  # a fiftieth of a bin, where the bin is 1 Hz
    assert ap == pytest.approx(A, rel=0.02)  # the Hann lobe's scalloping, refined by the same parabola


def test_saturation_and_t90_of_a_known_envelope():
    """Envelope A(t) = A_s / √(1 + (A_s²/A_0² − 1)·e^(−2σt)) (a Landau-type growth to saturation): the
    saturated amplitude is A_s, and it reaches 90 % at t90 = ln((A_s²/A_0² − 1)/(1/0.81 − 1))/(2σ)."""
    fs, f0, sigma, A0, As = 4000.0, 150.0, 4.0, 1e-4, 5e-3
    t = np.arange(int(6.0 * fs)) / fs
    env = As / np.sqrt(1 + (As ** 2 / A0 ** 2 - 1) * np.exp(-2 * sigma * t))
    data = np.zeros((t.size, len(COLUMNS)))
    data[:, INDEX["t"]] = t
    data[:, INDEX["twist"]] = env * np.sin(2 * math.pi * f0 * t)
    sat = merit.saturation(TimeSeries(data), 1.0 / f0)
    t90 = math.log((As ** 2 / A0 ** 2 - 1) / (1 / 0.81 - 1)) / (2 * sigma)
    assert sat.saturated and sat.amplitude_rad == pytest.approx(As, rel=2e-3)
    assert sat.t90_s == pytest.approx(t90, abs=2.0 / f0)  # within the two-period window of the envelope
    # cut before saturation: not saturated
    assert not merit.saturation(TimeSeries(data[t < 1.2]), 1.0 / f0).saturated


def test_axle_torque_is_what_the_wheel_feels_newtons_law():
    """The axle half's torque minus the creep torque accelerates the wheel: T_axle − T_creep = I_kl·dω/dt."""
    p = loads_config("", ['initial.currents="steady-state"', "simulation.t_end=0.3", "simulation.output_dt=1e-4",
                          "drivetrain.c2=80", "track.creep_regularization=0.01"])
    ts = simulate(p, "reference", progress=False).timeseries
    dw = np.gradient(ts["omega_wheel_l"], ts.t)
    lhs = ts["T_axle_l"] - ts["T_creep_l"]
    rhs = p.drivetrain.I_kl * dw
    inner = slice(5, -5)
    assert np.max(np.abs(lhs[inner] - rhs[inner])) < 2e-3 * np.max(np.abs(ts["T_axle_l"]))


def test_energy_until_is_the_trapezoid_of_p_el():
    p = loads_config("", ["simulation.t_end=0.2", "simulation.output_dt=1e-4"])
    r = simulate(p, "reference", progress=False)
    assert merit.energy_until(r.timeseries, 0.2) == pytest.approx(r.E_el, rel=1e-3)
    half = merit.energy_until(r.timeseries, 0.1)
    assert 0 < half < merit.energy_until(r.timeseries, 0.2)


def test_paper_report_has_the_figures_of_merit_and_the_convergence_claim(tmp_path, monkeypatch):
    from models.analysis import paper
    from models.cli import main
    monkeypatch.setattr(paper, "SATURATION_T_END", 3.0)
    out = tmp_path / "p"
    assert main(["paper", "--solver", "reference", "--set", 'initial.currents="steady-state"', "--out", str(out),
                 "--quiet", "--jobs", "1"]) == 0
    report = (out / "report.md").read_text()
    assert "## Figures of merit per variant" in report and "More damping shortens the convergence time" in report
    for fig in ("fig3_adhesion.png", "fig4_damping.png", "fig5_stiffness.png", "fig6_spectrogram.png"):
        assert (out / fig).stat().st_size > 10_000
    import csv
    rows = {r["name"]: r for r in csv.DictReader(open(out / "variants.csv"))}
    base = rows["k2=k3=6.9e+07"]
    # the limit cycle of the base case: ~5.4 mrad, saturated, and the axle torque amplitude near k2·twist/2
    assert float(base["saturated_amplitude_rad"]) == pytest.approx(5.4e-3, rel=0.05)
    assert base["saturated"] == "True"
    amp = float(base["T_axle_l_amplitude_kNm"]) * 1e3
    assert amp == pytest.approx(6.9e7 * float(base["saturated_amplitude_rad"]) / 2, rel=0.05)


def test_claims_matrix_command_writes_one_table(tmp_path, monkeypatch):
    from models.analysis import paper
    from models.cli import main
    monkeypatch.setattr(paper, "SATURATION_T_END", 0.5)
    out = tmp_path / "m"
    assert main(["paper", "--matrix", "--solver", "reference", "--set", "simulation.t_end=0.2", "--out", str(out),
                 "--quiet", "--jobs", "1"]) == 0
    text = (out / "claims_matrix.md").read_text()
    for name in ("paper-literal", "FOC", "active damping", "asymmetric", "relaxation", "relaxation-slope",
                 "regularized"):
        assert name in text and (out / name / "report.md").exists()
    lines = (out / "claims_matrix.csv").read_text().splitlines()
    assert lines[0].count(",") == 7 and len(lines) == 7  # the claim and seven variants; header + six claims
