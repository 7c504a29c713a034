"""runs/foc_wet_patch.toml with and without anti-slip, and one figure comparing them (docs/foc.md).

    python runs/foc_wet_patch.py [--out DIR] [--force]

A 20 t vehicle runs up from standstill under field-oriented control and crosses 20 m of wet rail. Without
anti-slip the torque demand exceeds the wet adhesion and the wheels slip away from the vehicle; with it the
traction controller cuts the torque reference when the creep passes its threshold and restores it slowly.
Writes each run's folder (time series, config, summary) and wet_patch.png: the wheel creep, the left axle
half's torque, T_ref and the motor torque, and the stator current. Printed for the run with anti-slip, the
issue's measure (docs/foc.md, "The issue's wet patch"): the creep and the adhesion used on the patch after its
first 0.5 s against the law's peak, split where the speed PI's command falls below the demand (the PI replayed
on the logged speeds: from there the demand, not the anti-slip, sets the torque).
"""
import argparse
from pathlib import Path

import numpy as np

from electric.traction_control import TO_TCMD, TractionController
from models import load_config, simulate
from models.analysis.figures import compare
from models.output import add_out_options, script_out, write_run

HERE = Path(__file__).resolve().parent
PATCH = (4.0, 24.0)  # the wet patch [m], foc_wet_patch.toml


def speed_command(ts, params):
    """The traction controller's command before anti-slip (the speed PI's, capped by the ramped demand) [Nm]
    per row, replayed on the logged motor speed and vehicle speed; row k's command acts from row k + 1. Needs
    a row every T_s (``simulation.output_dt = supply.T_s``)."""
    ctl = TractionController(params.control, params.supply.T_s)
    w, V = np.asarray(ts["omega_motor"]), np.asarray(ts["V"])
    cmd = np.empty(len(w))
    for k in range(len(w)):
        ctl.sample(params.drivetrain.chi * w[k], V[k], w[k])
        cmd[k] = ctl.out[TO_TCMD]
    return cmd


def patch_report(ts, params, settle=0.5):
    """Print the issue's measure on the patch after its first ``settle`` s: mean and range of the creep, μ used
    against the law's peak μ (both as in runs/readhesion_compare.py), over the whole window and split where the
    speed PI's command first falls below the demand."""
    from readhesion_compare import mu_used, peak_along  # the sibling script in runs/
    t, x, V, s = (np.asarray(ts[c]) for c in ("t", "x_vehicle", "V", "slip_l"))
    rows, s_pk, mu_pk = peak_along(ts, params, every=10)
    mu = mu_used(ts, params)
    on = (x >= PATCH[0]) & (x < PATCH[1])
    keep = on & (t >= t[on][0] + settle)
    cmd = speed_command(ts, params)
    below = np.flatnonzero(on & (cmd < params.control.T_demand - 1.0))
    t_rel = t[below[0]] if below.size else np.inf
    print(f"on the patch t {t[on][0]:.2f}-{t[on][-1]:.2f} s, V {V[on][0]:.2f}-{V[on][-1]:.2f} m/s; the speed PI's "
          f"command below the demand from t = {t_rel:.2f} s" + (f" (V {V[below[0]]:.2f} m/s, x {x[below[0]]:.1f} m)"
                                                                if below.size else ""))
    for label, m in (("after the first 0.5 s", keep), ("  while the demand is full", keep & (t < t_rel)),
                     ("  after the PI's release", keep & (t >= t_rel))):
        if not m.any():
            continue
        r = m[rows]
        print(f"{label}: t {t[m][0]:.2f}-{t[m][-1]:.2f} s, creep mean {s[m].mean():.4f} "
              f"({s[m].min():.4f}-{s[m].max():.4f}), μ used {mu[rows][r].mean():.4f} / law's peak "
              f"{mu_pk[r].mean():.4f} = {mu[rows][r].mean() / mu_pk[r].mean():.3f} (peak creep "
              f"{s_pk[r].min():.3f}-{s_pk[r].max():.3f})")
    full = keep & (t < t_rel)
    up = np.flatnonzero(full[1:] & (s[1:] > params.control.creep_threshold) & (s[:-1] <= params.control.creep_threshold))
    if up.size > 1:
        print(f"  the saw-tooth while the demand is full: {up.size} crossings of the creep threshold, "
              f"{(up.size - 1) / (t[up[-1]] - t[up[0]]):.2f} Hz")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_out_options(ap, "out/foc_wet_patch")
    args = ap.parse_args(argv)
    out = script_out(ap, args, inputs=[HERE / "foc_wet_patch.toml"])
    runs = {}
    for label, antislip in (("anti-slip on", "true"), ("anti-slip off", "false")):
        params = load_config(HERE / "foc_wet_patch.toml", [f"control.antislip={antislip}", "simulation.output_dt=5e-4"])
        result = simulate(params, progress=False)
        write_run(out / label.replace(" ", "_").replace("-", ""), result)
        runs[label] = result.timeseries
        ts = result.timeseries
        on = (ts["x_vehicle"] >= 4.0) & (ts["x_vehicle"] < 24.0)
        print(f"{label}: largest creep on the patch {ts['slip_l'][on].max():.3f}, lowest T_ref there "
              f"{ts['T_ref'][on].min():.0f} Nm, V at {ts.t[-1]:g} s = {ts['V'][-1]:.2f} m/s")
        if antislip == "true":
            patch_report(ts, params)
    compare(runs, out / "wet_patch.png", "Run-up under FOC across 20 m of wet rail, with and without anti-slip",
            load_config(HERE / "foc_wet_patch.toml"))
    print(f"written: {out}/wet_patch.png and one folder per run")
    return runs


if __name__ == "__main__":
    main()
