"""Command line: ``wheelset-drive simulate CONFIG.toml [--set section.key=value ...] [--solver NAME] [--out DIR]``."""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from .parameters import SOLVERS, ConfigError, load_config, loads_config


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_run(out_dir: Path, result) -> None:
    """Write ``timeseries.csv``, ``config.toml`` and ``summary.json`` of ``result`` into ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    result.timeseries.write_csv(out_dir / "timeseries.csv")
    (out_dir / "config.toml").write_text(result.params.to_toml(), encoding="utf-8")
    summary = {k: _json_safe(v) for k, v in result.summary().items()}
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")


def _check_writable(out_dir: Path) -> None:
    probe = out_dir
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK):
        raise ConfigError(f"--out {str(out_dir)!r}: cannot write there ({str(probe)!r} is not a writable folder)")


def cmd_simulate(args) -> int:
    from .simulate import SimulationDiverged, simulate

    overrides = list(args.set or [])
    if args.solver:
        overrides.append(f'simulation.solver="{args.solver}"')
    params = load_config(args.config, overrides)
    out_dir = Path(args.out) if args.out else Path("out") / Path(args.config).stem
    _check_writable(out_dir)
    try:
        result = simulate(params, progress=not args.quiet)
    except SimulationDiverged as exc:
        write_run(out_dir, exc.result)
        print(f"error: {exc}\npartial results written to {out_dir}/", file=sys.stderr)
        return 1
    write_run(out_dir, result)
    s = result.summary()
    print(f"{s['solver']}: {s['steps']} steps of h = {s['h_s']:g} s to t = {s['t_end_s']:g} s "
          f"in {s['wall_time_s']:.3f} s wall")
    print(f"P_el = {s['P_el_kW']:.3f} kW (mean power, Eq. 7), E_el = {s['E_el_kWs']:.3f} kWs")
    if "twist_amplitude_rad" in s:
        print(f"twist amplitude (last 20 %) = {s['twist_amplitude_rad']:.4g} rad at "
              f"{s['twist_frequency_Hz']:.1f} Hz; mean creep {s['slip_l_mean']:.4f}")
    print(f"written: {out_dir}/timeseries.csv, config.toml, summary.json")
    return 0


def _prepare_out(out_dir: Path, force: bool) -> None:
    """Refuse an output folder that cannot be written, or one with results in it unless ``force``."""
    _check_writable(out_dir)
    if out_dir.exists() and (not out_dir.is_dir() or any(out_dir.iterdir())) and not force:
        raise ConfigError(f"--out {str(out_dir)!r} exists and is not empty; use --force to overwrite it")


def _jobs(value):
    try:
        n = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--jobs {value!r}: must be an integer >= 1") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"--jobs {value!r}: must be an integer >= 1")
    return n


def cmd_paper(args) -> int:
    from .paper import run_paper

    overrides = list(args.set or [])
    params = load_config(args.config, overrides) if args.config else loads_config("", overrides)
    solver = args.solver or "exudyn-rk4"
    out_dir = Path(args.out)
    _prepare_out(out_dir, args.force)
    rows, table, failures, claim_list = run_paper(params, out_dir, solver, args.jobs, progress=not args.quiet)
    for claim, ok, _ in claim_list:
        print(f"  [{'yes' if ok else 'no '}] {claim}")
    print(f"report: {out_dir}/report.md")
    if failures:
        for name, err in failures:
            print(f"error: variant {name} failed: {err.splitlines()[0]}", file=sys.stderr)
        return 1
    return 0


def cmd_calibrate(args) -> int:
    from . import calibrate as cal

    overrides = list(args.set or [])
    params = load_config(args.config, overrides) if args.config else loads_config("", overrides)
    out_dir = Path(args.out)
    _prepare_out(out_dir, args.force)
    if args.write:
        _check_writable(Path(args.write).parent)
    out_dir.mkdir(parents=True, exist_ok=True)
    candidates = cal.calibrate(params, jobs=args.jobs, progress=not args.quiet)
    cal.write_results(out_dir / "calibration.csv", candidates)
    failed = [c for c in candidates if not c.ok]
    best = candidates[0]
    if not best.ok or not best.phenomenon:
        print("error: no grid point keeps the phenomenon; see calibration.csv", file=sys.stderr)
        return 1
    calibrated = cal.calibrated_config(params, best)
    header = (f"# Calibrated by `wheelset-drive calibrate` (models/calibrate.py): the grid point closest to the\n"
              f"# paper's Table 3 that keeps the self-excited axle mode. RMS relative difference {100 * best.residual:.1f} %.\n"
              f"# Point: {best.name}, t_k = {best.t_k:g} s.\n")
    text = header + calibrated.to_toml()
    (out_dir / "calibrated.toml").write_text(text, encoding="utf-8")
    if args.write:
        Path(args.write).write_text(text, encoding="utf-8")
    print(f"best: {best.name}, t_k = {best.t_k:g} s, RMS relative difference to Table 3 = {100 * best.residual:.1f} %")
    print("model E_el [kWs]: " + ", ".join(f"{e:.2f}" for e in best.energies))
    print(f"written: {out_dir}/calibration.csv, {out_dir}/calibrated.toml" + (f", {args.write}" if args.write else ""))
    if failed:
        print(f"error: {len(failed)} grid points failed, first: {failed[0].name}: {failed[0].error}", file=sys.stderr)
        return 1
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wheelset-drive",
        description="Self-excited torsional vibrations of an electric railway wheelset drive.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("simulate", help="run one simulation and write time series, config and summary")
    p.add_argument("config", help="TOML parameter file, e.g. runs/base.toml")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="override one parameter (repeatable), e.g. --set drivetrain.k2=2e7")
    p.add_argument("--solver", choices=SOLVERS, help="solver (default: simulation.solver of the config)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: out/<config name>)")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("paper", help="reproduce the paper's study: Figs. 3-5, Table 3 and report.md")
    p.add_argument("--config", help="TOML parameter file (default: the paper-literal defaults, runs/base.toml)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter (repeatable)")
    p.add_argument("--out", default="out/paper", metavar="DIR", help="output folder (default: out/paper)")
    p.add_argument("--jobs", type=_jobs, default=os.cpu_count() or 1,
                   help="parallel processes (default: the number of cores)")
    p.add_argument("--solver", choices=SOLVERS, help="solver (default: exudyn-rk4)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output folder")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_paper)

    p = sub.add_parser("calibrate", help="search r, s0, t_k, adhesion and initial state for the set closest to "
                                         "Table 3 that keeps the phenomenon")
    p.add_argument("--config", help="TOML parameter file for everything not searched (default: the defaults)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter (repeatable)")
    p.add_argument("--out", default="out/calibrate", metavar="DIR", help="output folder (default: out/calibrate)")
    p.add_argument("--write", metavar="FILE", help="also write the calibrated config here, e.g. runs/calibrated.toml")
    p.add_argument("--jobs", type=_jobs, default=os.cpu_count() or 1, help="parallel processes (default: cores)")
    p.add_argument("--force", action="store_true", help="overwrite an existing output folder")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_calibrate)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"wheelset-drive: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
