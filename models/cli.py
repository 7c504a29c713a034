"""Command line: ``wheelset-drive simulate CONFIG.toml [--set section.key=value ...] [--solver NAME] [--out DIR]``."""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

from .parameters import SOLVERS, ConfigError, load_config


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
