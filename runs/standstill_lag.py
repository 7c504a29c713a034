"""The 158 Hz oscillation at standstill (docs/contact.md, issue 21 item 4): the first 0.6 s of
runs/foc_wet_patch.toml (anti-slip on) with the constant creep-force lag and with the lag that follows the law
(``track.relaxation = "slope"``), their numbers, one figure, and the linearization at standstill.

    python runs/standstill_lag.py [--out DIR] [--force] [--eigen-only]

The linearization: the drivetrain with the motor torque as a source (under FOC the current loop holds it),
both wheels at creep s on the v_min floor (V = 0), the creep torques lagged; its oscillatory eigenvalues for
each creep, constant L and the slope form.
"""
import argparse
from pathlib import Path

import numpy as np

from models import load_config, simulate
from models.contact import origin_slope, regularized_slope, slope_relaxation_length
from models.drivetrain import drivetrain_constants
from models.output import add_out_options, script_out

HERE = Path(__file__).resolve().parent
CONFIG = HERE / "foc_wet_patch.toml"
WINDOW = ["simulation.t_end=0.6", "simulation.output_dt=1e-4", "control.antislip=true"]
MODES = {"constant": [], "slope": ['track.relaxation="slope"']}


def standstill_matrix(params, s, mode):
    """The linearization at standstill: states φ1..φ4, φ̇1..φ̇4, T_l, T_r; returns (A, μ', L)."""
    d = drivetrain_constants(params)
    t = params.track
    law, r, N = params.adhesion_law("l"), params.wheel_radius("l"), params.wheel_normal_force("l")
    V_reg = t.creep_speed_min
    slope = regularized_slope(law.kind, s, s * V_reg, law.coefficients, 0.0, V_reg)
    L = t.relaxation_length if mode == "constant" else slope_relaxation_length(
        slope, t.relaxation_length, origin_slope(law, 0.0), t.relaxation_floor)
    inertia = [1 / d.inv_I_rotor, 1 / d.inv_I_pinion, 1 / d.inv_I_wheel_l, 1 / d.inv_I_wheel_r]
    K = np.array([[d.k1, -d.k1, 0, 0], [-d.k1, d.k_pinion, -d.chi_k2, -d.chi_k3], [0, -d.chi_k2, d.k2, 0],
                  [0, -d.chi_k3, 0, d.k3]])
    C = np.array([[d.c1, -d.c1, 0, 0], [-d.c1, d.c_pinion, -d.chi_c2, -d.chi_c3], [0, -d.chi_c2, d.c2, 0],
                  [0, -d.chi_c3, 0, d.c3]])
    A = np.zeros((10, 10))
    A[0:4, 4:8] = np.eye(4)
    for i in range(4):
        A[4 + i, 0:4] = -K[i] / inertia[i]
        A[4 + i, 4:8] = -C[i] / inertia[i]
    A[6, 8], A[7, 9] = -1 / inertia[2], -1 / inertia[3]
    rate, dT_dw = V_reg / L, r * r * N * slope / V_reg
    A[8, 6], A[8, 8], A[9, 7], A[9, 9] = rate * dT_dw, -rate, rate * dT_dw, -rate
    return A, slope, L


def eigen_table(params):
    print("creep s | mode | mu' | L [mm] | oscillatory eigenvalues [1/s at Hz], wheels' phase (antisymmetric: 180)")
    for s in (0.0, 0.002, 0.004, 0.01, 0.05, 0.2):
        for mode in MODES:
            A, slope, L = standstill_matrix(params, s, mode)
            ev, vec = np.linalg.eig(A)
            cells = []
            for k in np.argsort(-ev.real):
                if ev[k].imag > 1.0:
                    phase = abs(np.angle(vec[3, k] / vec[2, k], deg=True))
                    cells.append(f"{ev[k].real:+.2f} at {ev[k].imag / 2 / np.pi:.1f} Hz ({phase:.0f} deg)")
            print(f"{s:5.3f} | {mode:8s} | {slope:7.2f} | {L * 1e3:6.3f} | " + ", ".join(cells))


def window_numbers(ts):
    t = ts.t
    m = (t > 0.05) & (t < 0.5)
    x = ts["slip_l"][m]
    f = np.fft.rfftfreq(x.size, t[1] - t[0])
    line = f[1:][np.abs(np.fft.rfft(x - x.mean()))[1:].argmax()]
    diff = 0.5 * (ts["slip_l"][m] - ts["slip_r"][m])
    return (f"creep s_l {x.min():+.3f} … {x.max():+.3f}, (s_l − s_r)/2 ±{np.abs(diff).max():.3f}, left axle torque "
            f"{ts['T_axle_l'][m].min() / 1e3:+.2f} … {ts['T_axle_l'][m].max() / 1e3:+.2f} kNm, largest line of s_l "
            f"{line:.1f} Hz, V at 0.5 s {ts['V'][m][-1]:.3f} m/s")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_out_options(ap, "out/standstill_lag")
    ap.add_argument("--eigen-only", action="store_true", help="only the linearization's table (writes nothing)")
    args = ap.parse_args(argv)
    out = None if args.eigen_only else script_out(ap, args, inputs=[CONFIG])
    eigen_table(load_config(CONFIG))
    if args.eigen_only:
        return
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for (mode, extra), colour in zip(MODES.items(), ("C3", "C0")):
        ts = simulate(load_config(CONFIG, WINDOW + extra), progress=False).timeseries
        print(f"relaxation = {mode!r}: {window_numbers(ts)}")
        ax[0].plot(ts.t, ts["slip_l"], colour, lw=0.6, label=f'relaxation = "{mode}"')
        ax[1].plot(ts.t, ts["T_axle_l"] / 1e3, colour, lw=0.6)
        ax[2].plot(ts.t, ts["T_creep_l"] / 1e3, colour, lw=0.8)
    for a, label in zip(ax, ("creep s_l [–]", "axle torque T_axle_l [kNm]", "creep torque T_l [kNm]")):
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    ax[2].set_xlabel("t [s]")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[0].set_title("runs/foc_wet_patch.toml, anti-slip on: the first 0.6 s from standstill")
    fig.tight_layout()
    fig.savefig(out / "standstill_lag.png", dpi=110)
    print(f"written: {out}/standstill_lag.png")


if __name__ == "__main__":
    main()
