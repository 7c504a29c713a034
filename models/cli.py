"""Command line: ``wheelset-drive simulate CONFIG.toml [--set section.key=value ...] [--solver NAME] [--out DIR]``."""
from __future__ import annotations

import argparse
import math
import os
import sys
import warnings
from pathlib import Path

import numpy as np

from .cli_input import ctrl_c_in_a_finalizer, join_dash_values, warn_repeated_sets
from .output import check_inputs_outside, check_writable, default_out, prepare_out, short_hash, write_run
from .parameters import SOLVERS, ConfigError, load_config, loads_config
from .steady_state import NoOperatingPoint


def cmd_simulate(args) -> int:
    from .checks import check_run
    from .simulate import SimulationDiverged, SimulationInterrupted, check_sampled_drive, simulate
    from .vehicle import load_drive_or_vehicle
    overrides = list(args.set or []) + ([f'simulation.solver="{args.solver}"'] if args.solver else [])
    params = load_drive_or_vehicle(args.config, overrides)
    drives = getattr(params, "axles", (params,))
    out_dir = output_folder(args)
    prepare_out(out_dir, args.force, inputs=[args.config])  # before any work: never over an earlier result
    for k, p in enumerate(drives):  # refusals before mkdir (a vehicle's series is not streamed)
        check_run(p, params.simulation.solver, allow_large=args.allow_large,
                  stream_dir=out_dir if p is params else None, emit=False)
        try:  # an unstable sampled current loop (cached: simulate checks it again)
            check_sampled_drive(p)
        except ConfigError as exc:
            raise ConfigError(f"{params.axle_names[k]}: {exc}" if p is not params else str(exc)) from None
    out_dir.mkdir(parents=True, exist_ok=True)
    if not hasattr(params, "axles"):  # an active damper to be commissioned to this drive (control.damping_commissioning)
        from .analysis.damper_commissioning import commissioned
        params = commissioned(params)
    try:
        result = simulate(params, progress=not args.quiet, allow_large=args.allow_large,
                          timeseries_path=out_dir / "timeseries.csv")
    except SimulationDiverged as exc:
        write_run(out_dir, exc.result)  # the folder was new, empty or --force: no complete result is replaced
        print(f"error: {exc}\npartial results written to {out_dir}/", file=sys.stderr)
        return 1
    except SimulationInterrupted as exc:  # Ctrl-C: the rows so far, summary.json marked "interrupted"
        write_run(out_dir, exc.result)
        print(f"\nwheelset-drive: {exc}: written to {out_dir}/ (summary.json status \"interrupted\"); a run does "
              f"not resume: rerun it with --force to replace this partial result", file=sys.stderr)
        return 130
    write_run(out_dir, result)
    written = "timeseries.csv, config.toml, summary.json" + (", exudyn.log" if result.solver_log is not None else "")
    if not args.no_plot and "timeseries_file" not in result.extra:
        from .analysis.figures import draw_run, run_title  # a streamed run's series is not in memory
        written += "".join(", " + name for name in draw_run(
            result, out_dir, run_title(Path(args.config).name, result.solver, args.set or ())))
    s = result.summary()
    print(f"{s['solver']}: {s['steps']} steps of h = {s['h_s']:g} s to t = {s['t_end_s']:g} s "
          f"in {s['wall_time_s']:.3f} s wall")
    print(f"P_el = {s['P_el_kW']:.3f} kW (mean power, Eq. 7), E_el = {s['E_el_kWs']:.3f} kWs")
    if result.timeseries.drive_names:
        print(f"vehicle: {s['arrangement']}, {s['axles']} driven axles, {s['mass_kg'] / 1e3:g} t, "
              f"V {s['V_start_m_s']:.4g} -> {s['V_end_m_s']:.4g} m/s")
    for name, figures in [(name, s[name]) for name in result.timeseries.drive_names] or [("", s)]:
        _print_twist(f"{name}: " if name else "", figures)
        for line in figures.get("rating", {}).get("lines", ()):
            print(f"{name}: {line}" if name else line)
    print(f"written: {out_dir}/{written}")
    return 0


def _print_twist(label, s):
    """The twist and creep lines of a drive's summary figures ``s``."""
    if "twist_amplitude_rad" not in s:
        return
    freq = s["twist_frequency_Hz"]
    energy = f"E_el {s['E_el_kWs']:.1f} kWs, " if label else ""
    print(f"{label}{energy}twist amplitude (last 20 %) = {s['twist_amplitude_rad']:.4g} rad at "
          + (f"{freq:.1f} Hz" if freq is not None else "(frequency not reported: aliased)")
          + f"; mean creep {s['slip_l_mean']:.4f}")
    for note in ("twist_frequency_note", "twist_amplitude_note"):
        if note in s:
            print(f"  note: {s[note]}")


def _sweep_overrides(args) -> list:
    return list(args.set or []) + ([f'simulation.solver="{args.solver}"'] if args.solver else [])


def default_out_base(args, params=None) -> Path:
    """Where the command of ``args`` writes without ``--out``, before numbering: ``out/<name>``, the name from
    the command and its input (a sweep's also from the sweep's hash, so that a rerun resumes there)."""
    def stem(path):
        return Path(path).stem
    command = args.command
    if command == "simulate":
        name = stem(args.config)
    elif command in ("paper", "calibrate"):
        name = command + (f"-{stem(args.config)}" if args.config else "")
        name += "-matrix" if getattr(args, "matrix", False) else ""
        name += "-axle-load" if getattr(args, "axle_load", False) else ""
    elif command == "detect":
        signals = Path(args.signals)
        name = (signals.parent.name if signals.stem == "timeseries" and signals.parent.name else signals.stem)
        name += "-detect"
    elif command == "sweep":
        from .analysis.sweep import sweep_spec
        params = params if params is not None else load_config(args.config, _sweep_overrides(args))
        name = f"{stem(args.config)}-sweep-{short_hash(sweep_spec(params, args.param or [], params.simulation.solver))}"
    else:  # stability, effort, runup
        name = f"{stem(args.config)}-{command}"
    return Path("out") / name


def output_folder(args, params=None, announce=True) -> Path:
    """``--out``, or the default folder (``default_out_base``; numbered -2, -3, ... where it holds a result,
    but a sweep's is its own), said at the start."""
    if args.out is not None and not args.out.strip():
        raise ConfigError(f"--out {args.out!r}: an empty folder name; give a folder, or leave --out out for the "
                          f"default folder ({default_out_base(args, params)}, numbered if it holds a result)")
    if args.out:
        return Path(args.out)
    base = default_out_base(args, params)
    out = base if args.command == "sweep" else default_out(base, args.force)
    if announce:
        held = f", as {base} holds an earlier result" if out != base else ""
        print(f"output folder: {out}{held} (--out DIR to choose)", flush=True)
    return out


def cmd_paper(args) -> int:
    from .analysis.paper import run_paper

    if args.matrix and args.axle_load:
        raise ConfigError("--matrix and --axle-load are two studies: give one (each writes its own folder)")
    for flag, value in (("--s0", args.s0), ("--k2", args.k2)):
        if value is not None and not args.axle_load:
            raise ConfigError(f"{flag} {','.join(f'{v:g}' for v in value)}: only with --axle-load (the grid of "
                              f"the axle-load map); the paper's study takes s0 and k2 from the config")
    overrides = list(args.set or [])
    params = load_config(args.config, overrides) if args.config else loads_config("", overrides)
    solver = args.solver or "exudyn-rk4"
    out_dir = output_folder(args)
    prepare_out(out_dir, args.force, inputs=[args.config])
    from .checks import check_run
    check_run(params, solver)  # the base's refusals and warnings before the study (its variants vary k2, c2)
    if args.axle_load:
        from .analysis.axle_load import DEFAULT_K2, DEFAULT_S0, run_axle_load
        points = run_axle_load(params, out_dir, args.s0 or DEFAULT_S0, args.k2 or DEFAULT_K2)
        for pt in points:
            print(f"  s0 = {pt.s0:g}, k2 = {pt.k2:.4g}: {pt.amplitude_Nm / 1e3:.4g} kNm, closed form "
                  f"{pt.closed_form_Nm / 1e3:.4g} kNm ({pt.ratio:.3f})")
        print(f"axle load: {out_dir}/axle_load.md, axle_load.csv, axle_load.png")
        return 0
    if args.matrix:
        from .analysis.matrix import run_matrix
        results, fails = run_matrix(params, out_dir, solver, args.jobs, progress=not args.quiet)
        names = list(results)
        claims = []
        for lst in results.values():
            claims += [c for c, _, _ in lst if c not in claims]
        print("claim".ljust(82) + " ".join(n[:13].rjust(13) for n in names))
        for claim in claims:
            cells = []
            for n in names:
                hit = next((ok for c, ok, _ in results[n] if c == claim), None)
                cells.append(("–" if hit is None else ("yes" if hit else "no")).rjust(13))
            print(claim[:81].ljust(82) + " ".join(cells))
        print(f"matrix: {out_dir}/claims_matrix.md, one report per model variant in {out_dir}/<variant>/")
        for n, errs in fails.items():
            for e in errs:
                print(f"error: {n}: {e}", file=sys.stderr)
        return 1 if fails else 0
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
    from .analysis import calibrate as cal

    overrides = list(args.set or [])
    params = load_config(args.config, overrides) if args.config else loads_config("", overrides)
    out_dir = output_folder(args)
    prepare_out(out_dir, args.force, inputs=[args.config])
    from .checks import check_run
    check_run(params)  # the base's refusals and warnings before the search
    if args.write:
        if Path(args.write).is_dir():
            raise ConfigError(f"--write {args.write!r} is a folder: give the file to write the calibrated config to, "
                              f"e.g. --write {str(Path(args.write) / 'calibrated.toml')!r}")
        check_writable(Path(args.write).parent, "--write")
        if args.config and Path(args.write).exists() and os.path.samefile(args.write, args.config):
            raise ConfigError(f"--write {args.write!r} is the input config --config {args.config!r}: it would be "
                              f"replaced, even with --force; write the calibrated config to another file")
        if Path(args.write).exists() and not args.force:
            raise ConfigError(f"--write {args.write!r} exists: give a new file, or --force to replace it")
    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        candidates = cal.calibrate(params, jobs=args.jobs, progress=not args.quiet)
    except cal.CalibrationInterrupted as exc:  # Ctrl-C: the grid points evaluated so far
        cal.write_results(out_dir / "calibration.csv", exc.candidates)
        print(f"\nwheelset-drive: calibrate {exc}: they are written to {out_dir}/calibration.csv (no calibrated "
              f"config); calibrate does not resume: rerun it with --force", file=sys.stderr)
        return 130
    cal.write_results(out_dir / "calibration.csv", candidates)
    failed = [c for c in candidates if not c.ok]
    best = candidates[0]
    if not best.ok or not best.phenomenon:
        print("error: no grid point keeps the phenomenon; see calibration.csv", file=sys.stderr)
        return 1
    cal.write_calibrated(params, best, [out_dir / "calibrated.toml"] + ([Path(args.write)] if args.write else []))
    print(f"best: {best.name}, t_k = {best.t_k:g} s, RMS relative difference to Table 3 = {100 * best.residual:.1f} %")
    print("model E_el [kWs]: " + ", ".join(f"{e:.2f}" for e in best.energies))
    print(f"written: {out_dir}/calibration.csv, {out_dir}/calibrated.toml" + (f", {args.write}" if args.write else ""))
    if failed:
        print(f"error: {len(failed)} grid points failed, first: {failed[0].name}: {failed[0].error}", file=sys.stderr)
        return 1
    return 0


def cmd_stability(args) -> int:
    import time

    from .analysis import stability as st

    params = load_config(args.config, list(args.set or []))
    if len(args.map or []) > 2:
        raise ConfigError(f"--map given {len(args.map)} times: at most two parameters")
    axes = [st.parse_map(spec, allow_large=args.allow_large) for spec in (args.map or [])]
    if len(axes) == 2 and set(axes[0][0]) & set(axes[1][0]):
        shared = ", ".join(f"{s}.{k}" for s, k in sorted(set(axes[0][0]) & set(axes[1][0])))
        raise ConfigError(f"--map: the two axes vary the same parameter ({shared}): give each parameter to one axis")
    st.check_map_size(axes, args.allow_large)  # the size first, then every value against the parameters
    axes = [st.parse_map(spec, params, allow_large=args.allow_large) for spec in (args.map or [])]
    out_dir = output_folder(args)
    prepare_out(out_dir, args.force, inputs=[args.config])
    try:
        op = st.drive_operating_point(params)
    except st.NoOperatingPoint as exc:
        st.write_no_operating_point(out_dir, exc)
        print(f"error: no operating point: {exc}", file=sys.stderr)
        return 1
    mode_list = st.modes(params, op)
    axle = st.write_modes(out_dir, params, op, mode_list)
    slip = "" if params.foc else f" (slip {100 * op.motor_slip:.3f} %)"
    print(f"operating point{' under FOC' if params.foc else ''}: motor {op.omega_motor:.6g} rad/s{slip}, creep "
          f"{op.creep_l:.5g} / {op.creep_r:.5g}, T_motor {op.T_motor:.5g} Nm, P_el {op.P_el / 1e3:.4g} kW")
    for note in getattr(op, "notes", ()):
        print(f"  note: {note}")
    for line in st.operating_point_rating(params, op).lines:
        print(f"  {line}")
    print(f"{'mode':24s} {'f [Hz]':>10s} {'growth [1/s]':>13s} {'damping ratio':>14s}")
    for m in mode_list:
        flag = "  UNSTABLE" if m.growth_rate > 0 else ""
        print(f"{m.name:24s} {m.frequency_Hz:10.3f} {m.growth_rate:13.4f} {m.damping_ratio:14.5f}{flag}")
    if axle is not None:
        print(f"axle mode: growth {axle.growth_rate:.4g} 1/s"
              + ("" if math.isnan(axle.creep_growth_rate) else
                 f", of which the creep slope gives {axle.creep_growth_rate:.4g} 1/s"))
    if params.foc:  # the check every FOC run passes first (docs/foc.md)
        from .steady_state_sampled import current_loop_growth
        lam = current_loop_growth(params)
        if lam is not None:
            print(f"current loop (wheels held): fastest mode {abs(lam.imag) / (2 * math.pi):.1f} Hz, growth "
                  f"{lam.real:.4g} 1/s" + ("  UNSTABLE: simulate refuses this run" if lam.real > 0 else ""))
    written = ["operating_point.json", "eigenvalues.csv"]
    if axes:
        t0 = time.perf_counter()
        grid, reasons = st.stability_map(params, axes, with_reasons=True)
        wall = time.perf_counter() - t0
        st.write_map(out_dir, axes, grid, reasons)
        written += ["stability_map.csv", "stability_map.png"]
        print(f"stability map: {grid.size} points in {wall:.2f} s; {int(np.sum(np.isnan(grid)))} without an operating point")
    print(f"written: {', '.join(str(out_dir / w) for w in written)}")
    return 0


def cmd_sweep(args) -> int:
    import time

    from .analysis.sweep import run_sweep

    params = load_config(args.config, _sweep_overrides(args))
    if args.scheduler and args.dask_local:
        raise ConfigError("--scheduler and --dask-local exclude each other: give one")
    out_dir = output_folder(args, params)
    check_writable(out_dir)
    check_inputs_outside(out_dir, [args.config])
    t0 = time.perf_counter()  # run_sweep validates every variant before any run (the number first)
    table, counts = run_sweep(params, args.param or [], out_dir, params.simulation.solver, jobs=args.jobs,
                              keep_timeseries=args.timeseries, scheduler=args.scheduler,
                              dask_local=args.dask_local, progress=not args.quiet, force=args.force,
                              allow_large=args.allow_large)
    wall = time.perf_counter() - t0
    n = len(table)
    print(f"sweep: {n} variants ({counts['variants']} distinct), {counts['run']} run, {counts['skipped']} already "
          f"complete, {counts['failed']} failed, {wall:.1f} s")
    print(f"written: {out_dir}/sweep.csv and {out_dir}/variants/<key>/")
    if counts["failed"]:
        print(f"error: {counts['failed']} variants failed; their rows in sweep.csv give the error", file=sys.stderr)
        return 1
    return 0


def cmd_detect(args) -> int:
    """``wheelset-drive detect SIGNALS.csv``: the paper's monitoring idea (models/analysis/detect.py)."""
    from .analysis import detect as dt

    from .parameters import check_input_file
    check_input_file(args.signals, "signal file")
    if args.window is not None and not (math.isfinite(args.window) and args.window > 0):
        raise ConfigError(f"--window {args.window:g}: the analysis window must be a positive number of seconds "
                          f"(default 0.25; it must hold 2 periods of the band's lower edge)")
    out_dir = output_folder(args)
    prepare_out(out_dir, args.force, inputs=[args.signals, args.config])
    band, extra = (20.0, 400.0), {}
    if args.config:
        from .analysis import stability as st
        params = load_config(args.config, [])
        try:
            band, mech = dt.band_from_config(params)
        except st.NoOperatingPoint as exc:
            raise ConfigError(f"--config {args.config!r}: no operating point to take the modes from: {exc}") from None
        extra["model_modes"] = [{"mode": n, "frequency_Hz": f, "growth_rate_1_per_s": g} for n, f, g in mech]
    if args.band:
        band = dt.parse_band(args.band)
    t, i_alpha, i_beta, omega = dt.read_signals(args.signals, allow_large=args.allow_large)
    window = {} if args.window is None else {"window_s": args.window}
    det = dt.detect(t, i_alpha, i_beta, omega, band=band, source=str(args.signals), **window)
    dt.write_detection(out_dir, det, extra={"input": str(args.signals), **extra})
    lo, hi = det.growth_rate_interval_1_per_s
    growth = f"growth {det.growth_rate_1_per_s:.3g} 1/s (95 % interval {lo:.3g} to {hi:.3g})"
    if det.present and not det.frequency_resolved:
        print(f"self-excited vibration PRESENT, frequency unresolved: {growth}, "
              f"onset {det.onset_s:.3f} s, confidence {det.confidence:.2f} ({det.signal}); {det.resolution}")
    elif det.present:
        print(f"self-excited vibration PRESENT: {det.frequency_Hz:.2f} Hz, {growth}, "
              f"onset {det.onset_s:.3f} s, confidence {det.confidence:.2f} ({det.signal}, SNR {det.snr_dB:.1f} dB)")
    elif det.verdict == "steady":
        c = det.candidate
        f_c = "frequency unresolved" if c.get("frequency_Hz") is None else f"{c['frequency_Hz']:.2f} Hz"
        print(f"no self-excited vibration: a steady line ({f_c}, SNR {c['snr_dB']:.1f} dB, growth "
              f"{c['growth_rate_1_per_s']:.3g} 1/s, not established) in {band[0]:g}-{band[1]:g} Hz")
    else:
        print(f"no self-excited vibration: confidence {det.confidence:.2f} in {band[0]:g}-{band[1]:g} Hz"
              + (" (a decaying line)" if det.verdict == "decaying" else ""))
    print(f"written: {out_dir}/detection.json, detection-details.json, spectrogram.png")
    return 0


#: ``effort --speeds``: the default (km/h) and the most speeds one curve takes (≈ 5 ms per speed and axle)
EFFORT_SPEEDS = "0:200:201"
EFFORT_MAX_SPEEDS = 20_000


def cmd_effort(args) -> int:
    from .analysis.ranges import parse_range
    from .effort import tractive_effort_curve, write
    from .vehicle import load_drive_or_vehicle
    speeds_kmh = parse_range(args.speeds, f"--speeds {args.speeds!r} [km/h]", max_n=EFFORT_MAX_SPEEDS)
    if min(speeds_kmh) < 0.0:
        raise ConfigError(f"--speeds {args.speeds!r}: {min(speeds_kmh):g} km/h is negative; the curve is for "
                          f"forward running, speeds >= 0")
    from .parameters import V_MAX
    if max(speeds_kmh) > 3.6 * V_MAX:
        raise ConfigError(f"--speeds {args.speeds!r}: {max(speeds_kmh):g} km/h is faster than any railway vehicle; "
                          f"allowed: 0 to {3.6 * V_MAX:g} km/h (track.V <= {V_MAX:g} m/s)")
    params = load_drive_or_vehicle(args.config, list(args.set or []))
    out_dir = output_folder(args)
    prepare_out(out_dir, args.force, inputs=[args.config])
    curve = tractive_effort_curve(params, np.asarray(speeds_kmh) / 3.6)
    written = write(curve, out_dir, f"{Path(args.config).name}: steady tractive effort")
    n = len(curve.axle_names)
    power = "no power limit (control.P_max)" if math.isinf(curve.P) else f"P = {curve.P / 1e3:.5g} kW"
    print(f"{n} driven axle{'s' if n > 1 else ''}: F_start = {curve.F_start / 1e3:.5g} kN, {power}")
    spans = [(r, 3.6 * lo, 3.6 * hi) for r, lo, hi in curve.region_spans()]
    print("machine regions (front axle, km/h): " + ", ".join(f"{r} {lo:.4g}-{hi:.4g}" for r, lo, hi in spans))
    demand = [a.control.T_demand for a in getattr(params, "axles", (params,))]
    t_max = [a.control.T_max for a in getattr(params, "axles", (params,))]
    if any(d < t for d, t in zip(demand, t_max)):
        print(f"  note: control.T_demand = {min(demand):g} Nm is below control.T_max = {max(t_max):g} Nm: the "
              f"delivered curve is at part load (set control.T_demand = T_max for full effort)")
    slipping = curve.adhesion_limited
    if slipping.any():
        print(f"  note: adhesion-limited (the wheel torque exceeds the adhesion peak) at "
              f"{int(slipping.sum())} of {len(curve.v)} speeds, up to {3.6 * curve.v[slipping].max():.4g} km/h")
    print(f"written: {', '.join(str(out_dir / w) for w in written)}")
    return 0


def _positive_int(flag):
    def parse(value):
        try:
            n = int(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} {value!r}: must be an integer >= 1") from None
        if n < 1:
            raise argparse.ArgumentTypeError(f"{flag} {value!r}: must be an integer >= 1")
        return n
    return parse


def _float_list(flag):
    """An argparse type: a comma-separated list of numbers, refused with the flag and the value otherwise."""
    def parse(value):
        try:
            return tuple(float(x) for x in value.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"{flag} {value!r}: must be numbers separated by commas") from None
    return parse


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wheelset-drive",
        description="Self-excited torsional vibrations of an electric railway wheelset drive.")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (_add_simulate, _add_studies, _add_stability, _add_effort, _add_runup, _add_sweep, _add_detect):
        add(sub)
    return parser


def _add_simulate(sub) -> None:
    """The ``simulate`` command: one drive or one vehicle."""
    p = sub.add_parser("simulate", help="run one simulation and write time series, config and summary")
    p.add_argument("config", help="TOML parameter file, e.g. runs/base.toml")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="override one parameter (repeatable), e.g. --set drivetrain.k2=2e7")
    p.add_argument("--solver", choices=SOLVERS, help="solver (default: simulation.solver of the config)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: out/<config name>, numbered -2, -3, ... "
                                                "if it holds a result); must be new or empty")
    p.add_argument("--force", action="store_true", help="write into a non-empty output folder")
    p.add_argument("--allow-large", action="store_true",
                   help="run beyond the documented limits of time and size (docs/hardening.md)")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.add_argument("--no-plot", action="store_true", help="do not draw overview.png")
    p.set_defaults(func=cmd_simulate)


def _add_studies(sub) -> None:
    """The ``paper`` and ``calibrate`` commands."""
    def study_options(p, config_help, default_out):
        p.add_argument("--config", help=config_help)
        p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter (repeatable)")
        p.add_argument("--out", metavar="DIR", help=f"output folder (default: {default_out}, numbered -2, -3, ... "
                                                     f"if it holds a result); must be new or empty")
        p.add_argument("--jobs", type=_positive_int("--jobs"), default=os.cpu_count() or 1,
                       help="parallel processes (default: the number of cores)")
        p.add_argument("--force", action="store_true", help="overwrite an existing output folder")
        p.add_argument("--quiet", action="store_true", help="no progress line")

    p = sub.add_parser("paper", help="reproduce the paper's study: Figs. 3-5, Table 3 and report.md")
    study_options(p, "TOML parameter file (default: the paper-literal defaults, runs/base.toml)",
                  "out/paper[-<config name>][-matrix|-axle-load]")
    p.add_argument("--solver", choices=SOLVERS, help="solver (default: exudyn-rk4)")
    p.add_argument("--matrix", action="store_true",
                   help="judge the claims under each model variant (paper-literal, FOC, active damping, asymmetric, "
                        "relaxation, relaxation-slope, regularized): claims_matrix.md and one report per variant")
    p.add_argument("--axle-load", action="store_true",
                   help="map the limit cycle's axle-torque amplitude over s0 and k2 = k3 beside its closed form and "
                        "the press fit (axle_load.md, .csv, .png; docs/paper.md)")
    p.add_argument("--s0", type=_float_list("--s0"), metavar="LIST",
                   help="with --axle-load: nominal creeps, comma-separated (default 0.05,0.1,0.2)")
    p.add_argument("--k2", type=_float_list("--k2"), metavar="LIST",
                   help="with --axle-load: axle stiffnesses k2 = k3 [Nm/rad], comma-separated (default 6.95e6,2e7,6.9e7)")
    p.set_defaults(func=cmd_paper)

    p = sub.add_parser("calibrate", help="search r, s0, t_k, adhesion and initial state for the set closest to "
                                         "Table 3 that keeps the phenomenon")
    study_options(p, "TOML parameter file for everything not searched (default: the defaults)", "out/calibrate[-<config name>]")
    p.add_argument("--write", metavar="FILE", help="also write the calibrated config here, e.g. runs/calibrated.toml")
    p.set_defaults(func=cmd_calibrate)


def _add_stability(sub) -> None:
    """The ``stability`` command."""
    p = sub.add_parser("stability", help="operating point, eigenvalues of the coupled system, stability maps")
    p.add_argument("config", help="TOML parameter file, e.g. runs/base.toml")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter (repeatable)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: out/<config name>-stability, numbered -2, -3, "
                                                "... if it holds a result); new or empty")
    p.add_argument("--force", action="store_true", help="write into a non-empty output folder")
    p.add_argument("--allow-large", action="store_true",
                   help=f"a map beyond the documented limit of points (docs/hardening.md)")
    p.add_argument("--map", action="append", metavar="PARAM=start:stop:n",
                   help="map the largest growth rate over PARAM (section.key, or keys joined by + to vary "
                        "together, e.g. drivetrain.c2+drivetrain.c3=0:1000:41); give twice for a 2-D map")
    p.set_defaults(func=cmd_stability)


def _add_effort(sub) -> None:
    """The ``effort`` command."""
    p = sub.add_parser("effort", help="steady tractive effort against speed under FOC: CSV and figure")
    p.add_argument("config", help="TOML drive or vehicle config with supply.kind = \"foc\"")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter (repeatable)")
    p.add_argument("--speeds", default=EFFORT_SPEEDS, metavar="START:STOP:N",
                   help=f"vehicle speeds in km/h, evenly spaced (default {EFFORT_SPEEDS})")
    p.add_argument("--out", metavar="DIR", help="output folder (default: out/<config name>-effort, numbered -2, -3, "
                                                "... if it holds a result); new or empty")
    p.add_argument("--force", action="store_true", help="write into a non-empty output folder")
    p.set_defaults(func=cmd_effort)


def _add_runup(sub) -> None:
    """The ``runup`` command (models.runup, docs/vehicle.md): a vehicle's run-up against the hand integration."""
    from .runup import add_arguments
    p = sub.add_parser("runup", help="a train's run-up: simulate, compare with the hand integration, figure")
    add_arguments(p)
    p.add_argument("--force", action="store_true", help="write into a non-empty output folder")
    p.set_defaults(func=cmd_runup)


def cmd_runup(args) -> int:
    from .parameters import check_input_file
    from .runup import report_line, run_runup
    check_input_file(args.config, "config")
    out_dir = output_folder(args)
    prepare_out(out_dir, args.force, inputs=[args.config])  # before the run: never over an earlier result
    print(report_line(*run_runup(args.config, out_dir, args.speed, args.solver, args.set or ())))
    return 0


def _add_sweep(sub) -> None:
    """The ``sweep`` command."""
    p = sub.add_parser("sweep", help="run many variants (resumable), on processes or a Dask cluster")
    p.add_argument("config", help="TOML parameter file, e.g. runs/base.toml")
    p.add_argument("--param", action="append", metavar="NAME=VALUES",
                   help="swept parameter: NAME=v1,v2,... or NAME=start:stop:n; NAME is key or section.key, keys "
                        "joined by + vary together (k2+k3=1e7,2e7); repeat for a Cartesian product")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override one parameter (repeatable)")
    p.add_argument("--solver", choices=SOLVERS, help="solver (default: simulation.solver of the config)")
    p.add_argument("--jobs", type=_positive_int("--jobs"), default=os.cpu_count() or 1, help="parallel processes (default: cores)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: out/<config name>-sweep-<hash of the "
                                                "sweep>, its own folder per sweep); rerun to resume")
    p.add_argument("--timeseries", action="store_true", help="also write each variant's timeseries.csv")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty folder, or replace a different sweep's sweep.csv there")
    p.add_argument("--allow-large", action="store_true",
                   help="a sweep beyond the documented limits of variants and time (docs/hardening.md)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on an existing Dask cluster (tcp://host:8786)")
    p.add_argument("--dask-local", type=_positive_int("--dask-local"), metavar="N",
                   help="run on a local Dask cluster of N worker processes")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_sweep)


def _add_detect(sub) -> None:
    """The ``detect`` command."""
    p = sub.add_parser("detect", help="detect a self-excited vibration in measured or simulated motor signals")
    p.add_argument("signals", metavar="SIGNALS.csv",
                   help="CSV with a header: t,i_a,i_b,i_c or t,i_s_alpha,i_s_beta (e.g. a timeseries.csv), "
                        "optionally omega_motor; see docs/detect.md")
    p.add_argument("--out", metavar="DIR", help="output folder (default: out/<csv name>-detect, or out/<folder>-detect for a timeseries.csv; "
                        "numbered -2, -3, ... if it holds a result)")
    p.add_argument("--config", metavar="TOML", help="drive config: search a band around its mechanical modes")
    p.add_argument("--band", metavar="LO:HI", help="frequency band in Hz (default 20:400, or from --config)")
    p.add_argument("--window", metavar="S", type=float,
                   help="analysis window in s (default 0.25; it must hold 2 periods of the band's LO)")
    p.add_argument("--force", action="store_true", help="overwrite a non-empty output folder")
    p.add_argument("--allow-large", action="store_true",
                   help="read a signal file above 200 MB (it is read whole into memory, about 10x its size)")
    p.set_defaults(func=cmd_detect)


def _print_warning(message, category, filename, lineno, file=None, line=None):
    from .checks import DriveWarning
    if issubclass(category, DriveWarning):
        print(f"wheelset-drive: warning: {message}", file=sys.stderr)
    else:
        sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(join_dash_values(list(sys.argv[1:] if argv is None else argv)))
    warn_repeated_sets(args)
    previous_hook = sys.unraisablehook
    sys.unraisablehook = ctrl_c_in_a_finalizer(previous_hook)
    try:
        return _run_command(args)
    finally:
        sys.unraisablehook = previous_hook


def _run_command(args) -> int:
    if getattr(args, "jobs", None):
        from .analysis.study import effective_jobs
        with warnings.catch_warnings():
            warnings.showwarning = _print_warning
            args.jobs = effective_jobs(args.jobs)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _print_warning
            return args.func(args)
    except ConfigError as exc:
        print(f"wheelset-drive: error: {exc}", file=sys.stderr)
        return 2
    except NoOperatingPoint as exc:
        print(f"wheelset-drive: error: no operating point: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # a file or folder the checks before the run could not foresee (a disk full, a race)
        where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
        print(f"wheelset-drive: error: cannot read or write{where}: {exc.strerror or exc}; the files written "
              f"before it are kept", file=sys.stderr)
        return 1
    except (OverflowError, FloatingPointError, ZeroDivisionError) as exc:
        print(f"wheelset-drive: error: a numeric overflow ({type(exc).__name__}: {exc}): the parameters are far "
              f"outside the physical range; see the plausible ranges in docs/parameters.md", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        if args.command == "runup" and getattr(exc, "result", None) is not None:  # it says what it wrote
            print(f"\nwheelset-drive: {exc}", file=sys.stderr)
            return 130
        key = args.command + (" --matrix" if getattr(args, "matrix", False) else
                              " --axle-load" if getattr(args, "axle_load", False) else "")
        print(f"\nwheelset-drive: interrupted; {INTERRUPTED.get(key, INTERRUPTED[None])}", file=sys.stderr)
        return 130


#: What each command keeps when Ctrl-C stops it (``simulate`` says it itself, with the time reached).
INTERRUPTED = {
    "sweep": "each finished variant is saved under the output folder's variants/ and in sweep.csv; rerun the "
             "same command to resume (only the missing variants run)",
    "paper": "each finished variant is saved under the output folder's variants/; the tables, figures and "
             "report are not written or not all, and paper does not resume: rerun it with --force",
    "paper --matrix": "each model variant's finished paper variants are saved under its folder's variants/; the "
                      "matrix is not written, and it does not resume: rerun it with --force",
    "paper --axle-load": "axle_load.csv and axle_load.md, where written, hold the whole map (they are written "
                         "after its last run), axle_load.png may be missing; it does not resume: rerun it with --force",
    "stability": "operating_point.json and eigenvalues.csv are written before a --map starts, the map is not "
                 "written, and it does not resume: rerun it with --force",
    None: "nothing partial is kept and the command does not resume: rerun it (with --force if its output "
          "folder was created)",
}


def run() -> None:
    """The ``wheelset-drive`` console script."""
    from .analysis.study import WORKERS_ENDED
    code = main()
    if code == 130 and WORKERS_ENDED:  # Ctrl-C ended pool workers mid-task: all that is kept is written; leave
        sys.stdout.flush()  # without the interpreter's exit hooks, where the pool's manager thread can wait
        sys.stderr.flush()  # forever on a worker ended mid-reply (seen with paper --jobs 2); otherwise exit as usual
        os._exit(130)
    sys.exit(code)


if __name__ == "__main__":
    run()
