"""runs/foc_wet_patch.toml with and without anti-slip, and one figure comparing them (docs/foc.md).

    python runs/foc_wet_patch.py [--out out/foc_wet_patch] [--force]

A 20 t vehicle runs up from standstill under field-oriented control and crosses 20 m of wet rail. Without
anti-slip the torque demand exceeds the wet adhesion and the wheels slip away from the vehicle; with it the
traction controller cuts the torque reference when the creep passes its threshold and restores it slowly.
Writes each run's folder (time series, config, summary) and wet_patch.png: the wheel creep, the left axle
half's torque, T_ref and the motor torque, and the stator current.
"""
import argparse
from pathlib import Path

from models import load_config, simulate
from models.analysis.figures import compare
from models.output import default_out, prepare_out, write_run

HERE = Path(__file__).resolve().parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", help="output folder (default out/foc_wet_patch, numbered -2, -3, ... where it holds a "
                                   "result)")
    ap.add_argument("--force", action="store_true", help="replace an earlier result in --out")
    args = ap.parse_args(argv)
    out = Path(args.out) if args.out else default_out(Path("out/foc_wet_patch"), args.force)
    print(f"output folder: {out}", flush=True)
    prepare_out(out, args.force, inputs=[HERE / "foc_wet_patch.toml"])
    runs = {}
    for label, antislip in (("anti-slip on", "true"), ("anti-slip off", "false")):
        params = load_config(HERE / "foc_wet_patch.toml", [f"control.antislip={antislip}"])
        result = simulate(params, progress=False)
        write_run(out / label.replace(" ", "_").replace("-", ""), result)
        runs[label] = result.timeseries
        ts = result.timeseries
        on = (ts["x_vehicle"] >= 4.0) & (ts["x_vehicle"] < 24.0)
        print(f"{label}: largest creep on the patch {ts['slip_l'][on].max():.3f}, lowest T_ref there "
              f"{ts['T_ref'][on].min():.0f} Nm, V at {ts.t[-1]:g} s = {ts['V'][-1]:.2f} m/s")
    compare(runs, out / "wet_patch.png", "Run-up under FOC across 20 m of wet rail, with and without anti-slip",
            load_config(HERE / "foc_wet_patch.toml"))
    print(f"written: {out}/wet_patch.png and one folder per run")
    return runs


if __name__ == "__main__":
    main()
