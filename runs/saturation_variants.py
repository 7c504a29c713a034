"""What main-flux saturation changes in the paper's seven variants (issue 22, item 5; docs/saturation.md).

    python runs/saturation_variants.py [--out DIR] [--force] [--config runs/saturation.toml]
                                       [--knee 0.7] [--t-end 1.0]

Each of the paper's seven variants (Table 3: k2 = k3 and c2 = c3) runs twice with the reference RK4 (equal
to Exudyn's charges form to 1e-11, tests/test_saturation.py), from the paper's direct-on-line start: with
the linear motor (the paper) and with the magnetising curve of ``--config`` (runs/saturation.toml), or with
``--knee K`` the curve of :func:`frohlich_curve` with its knee at K·I0. Written: saturation_variants.csv (one
row per variant and motor) and saturation_variants.png (the base case's start: |i_s| and |i_m|, and the
axle mode's growth rate per variant). Columns: the start's peak |i_s| and |i_m| (|i_s + i_r|, over I0), the
peak motor torque, E_el (Table 3's quantity), the twist amplitude at t_k (the paper's reading), the steady
operating point (motor speed, |I_s|, L_m/(3/2·Lm)), and the axle mode's eigenvalue and verdict (its sign).
"""
import argparse
import csv
import math
from pathlib import Path

import numpy as np

from models import load_config, loads_config, simulate
from models.analysis.paper import paper_variants
from models.analysis.stability import axle_mode, modes
from models.output import add_out_options, script_out
from models.steady_state import operating_point
from models.timeseries import twist_amplitude

HERE = Path(__file__).resolve().parent
FRACTIONS = (0.5, 1.0, 1.1, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0)


def no_load_current(motor):
    """I0 = |u|/|Rs + jω_e·(L_σs + 3/2·Lm)| [A], the linear no-load magnetising current at the supply voltage."""
    return motor.k.u_amp / abs(motor.Rs + 1j * motor.omega_e * (motor.Ls - motor.Lm + 1.5 * motor.Lm))


def frohlich_curve(motor, knee=1.0, e_c=0.3, l_inf=0.1):
    """(currents, fluxes) of the representative curve (runs/saturation.toml's comment): linear to knee·I0, then
    Frohlich's form on the excess e = i/I0 − knee: ψ/ψ0 = knee + l_inf·e + (1 − l_inf)·e/(1 + e/e_c)."""
    M, I0 = 1.5 * motor.Lm, no_load_current(motor)

    def psi(x):
        e = x - knee
        return x if e <= 0 else knee + l_inf * e + (1.0 - l_inf) * e / (1.0 + e / e_c)
    return [I0 * f for f in FRACTIONS], [M * I0 * psi(f) for f in FRACTIONS]


def measure(params):
    """The row of one run: start peaks, Table 3's E_el, the twist at t_k, the operating point, the axle mode."""
    result = simulate(params, "reference", progress=False)
    ts = result.timeseries
    I0 = no_load_current(params.motor)
    i_s = np.hypot(ts["i_s_alpha"], ts["i_s_beta"])
    i_m = np.hypot(ts["i_s_alpha"] + ts["i_r_d"], ts["i_s_beta"] + ts["i_r_q"])
    op = operating_point(params, scan=False)
    I = op.x[7:11]
    im_op = math.hypot(I[0] + I[2], I[1] + I[3])
    k = params.motor.k
    if k.sat_n > 0:
        from electric.saturation import main_flux
        L_ratio = main_flux(im_op, k.sat_n, k.sat_i, k.sat_psi, k.sat_d)[1] / k.M
    else:
        L_ratio = 1.0
    lam = axle_mode(modes(params, op)).eigenvalue
    return {"peak_i_s_A": float(i_s.max()), "t_peak_i_s_s": float(ts.t[int(np.argmax(i_s))]),
            "peak_i_m_over_I0": float(i_m.max() / I0), "peak_T_motor_kNm": float(np.abs(ts["T_motor"]).max() / 1e3),
            "E_el_kWs": result.summary()["E_el_kWs"], "twist_amplitude_at_tk_mrad": 1e3 * twist_amplitude(ts),
            "op_omega_motor_rad_s": op.omega_motor, "op_I_s_A": math.hypot(I[0], I[1]),
            "op_i_m_over_I0": im_op / I0, "op_Lm_secant_over_Lm": L_ratio,
            "axle_growth_1_s": lam.real, "axle_frequency_Hz": abs(lam.imag) / (2 * math.pi),
            "axle_verdict": "unstable" if lam.real > 0 else "stable"}, ts


def figure(base_runs, rows, I0, path):
    from models.analysis.figures import _plt
    plt = _plt()
    fig, ax = plt.subplots(3, 1, figsize=(7.5, 8.0), constrained_layout=True)
    for label, ts in base_runs.items():
        late = ts.t <= 0.3
        ax[0].plot(ts.t[late], np.hypot(ts["i_s_alpha"], ts["i_s_beta"])[late], lw=0.8, label=label)
        ax[1].plot(ts.t[late], np.hypot(ts["i_s_alpha"] + ts["i_r_d"], ts["i_s_beta"] + ts["i_r_q"])[late] / I0,
                   lw=0.8, label=label)
    ax[1].axhline(1.0, color="k", ls=":", lw=0.8, label=r"$I_0$ (the curve's knee in runs/saturation.toml)")
    ax[0].set_ylabel(r"$|i_s|$ [A]")
    ax[1].set_ylabel(r"$|i_s + i_r| / I_0$ [–]")
    ax[1].set_xlabel(r"time $t$ [s] (base case, direct-on-line start)")
    names = sorted({r["variant"] for r in rows}, key=[r["variant"] for r in rows].index)
    x = np.arange(len(names))
    for j, motor in enumerate(("linear", "curve")):
        g = [next(r["axle_growth_1_s"] for r in rows if r["variant"] == n and r["motor"] == motor) for n in names]
        ax[2].bar(x + (j - 0.5) * 0.38, g, 0.38, label=motor)
    ax[2].set_xticks(x, names, rotation=20, fontsize=7)
    ax[2].set_ylabel(r"axle mode Re $\lambda$ [1/s]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_out_options(ap, "out/saturation")
    ap.add_argument("--config", default=str(HERE / "saturation.toml"), help="the curve's TOML (its [motor])")
    ap.add_argument("--knee", type=float, help="instead: frohlich_curve with its knee at KNEE·I0 (0 < KNEE <= 3)")
    ap.add_argument("--t-end", type=float, default=1.0, help="t_k [s] (default 1.0, the paper's)")
    args = ap.parse_args(argv)
    if args.knee is not None and not 0.0 < args.knee <= 3.0:
        ap.error(f"--knee {args.knee!r}: allowed 0 < KNEE <= 3 (times I0)")
    base = loads_config("", [f"simulation.t_end={args.t_end!r}"])
    if args.knee is not None:
        cur, flux = frohlich_curve(base.motor, args.knee)
        curved = base.replace(motor=dict(saturation="curve", i_m_curve=cur, psi_m_curve=flux))
    else:
        curved = base.replace(motor=load_config(args.config).motor)  # the curve checked here, before any run
    out = script_out(ap, args, inputs=[args.config])
    rows, base_runs = [], {}
    for name, overrides in paper_variants():
        for motor, p in (("linear", base), ("curve", curved)):
            row, ts = measure(p.replace(**overrides))
            rows.append({"variant": name, "motor": motor, **row})
            if name == paper_variants()[3][0]:  # k2 = k3 = 6.9e7, c2 = c3 = 50: the base case
                base_runs[motor] = ts
            print(f"{name:>16} {motor:>6}: peak |i_s| {row['peak_i_s_A']:.1f} A, |i_m|/I0 {row['peak_i_m_over_I0']:.4f}, "
                  f"E_el {row['E_el_kWs']:.3f} kWs, twist(t_k) {row['twist_amplitude_at_tk_mrad']:.4g} mrad, "
                  f"op |I_s| {row['op_I_s_A']:.2f} A, L_m/Lm {row['op_Lm_secant_over_Lm']:.4f}, "
                  f"axle Re λ {row['axle_growth_1_s']:+.4f} 1/s ({row['axle_verdict']})")
    with open(out / "saturation_variants.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    figure(base_runs, rows, no_load_current(base.motor), out / "saturation_variants.png")
    print(f"written: {out}/saturation_variants.csv, saturation_variants.png")


if __name__ == "__main__":
    main()
