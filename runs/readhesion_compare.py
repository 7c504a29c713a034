"""The threshold anti-slip against the peak-seeking re-adhesion (issue 21, item 1; docs/foc.md, "Peak-seeking
re-adhesion"), on the wet patch and on a track where the adhesion peak moves (dry → wet → contaminated → dry).

    python runs/readhesion_compare.py [--out DIR] [--force] [--only wet_patch|moving_peak|runup_wet_patch]
                                       [--set section.key=value ...]

Each scenario (runs/readhesion_<name>.toml) runs with ``control.readhesion = "threshold"`` and ``"peak"``; one
figure per scenario compares them: the creep against the law's peak creep, the adhesion used against the law's
peak μ, the torque reference and the vehicle speed. ``runup_wet_patch`` is the issue's own wet patch
(runs/foc_wet_patch.toml's run-up with its speed PI) with a speed target the vehicle does not reach on the patch.
Printed per patch, the issue's criteria: the adhesion use after the patch's first 0.5 s (mean μ used / mean
peak μ: >= 0.9) and the largest creep of either wheel anywhere on the patch against the peak's creep at that
moment (<= 2).

The law's peak is found by a scan of the law under the wheel (``models.contact.WheelLaws``) at each sample's
vehicle speed (Polach's laws fall with the slip velocity w = s·V, so their peak moves with V).
"""
import argparse
from pathlib import Path

import numpy as np

from models import load_config, simulate
from models.contact import WheelLaws
from models.output import add_out_options, script_out, write_run

HERE = Path(__file__).resolve().parent
SCENARIOS = ("wet_patch", "moving_peak", "runup_wet_patch")
SCHEMES = ("threshold", "peak")


def law_peak(law, V, s_max=0.5):
    """(s_peak, μ_peak) of ``law`` at vehicle speed ``V`` [m/s]: a scan of μ(s, w = s·V) over (0, s_max],
    refined once around its best point."""
    grid = np.linspace(s_max / 2000, s_max, 2000)
    for _ in range(2):
        mu = np.array([law.mu(s, s * V) for s in grid])
        k = int(np.argmax(mu))
        step = grid[1] - grid[0]
        best = grid[k], mu[k]
        grid = np.linspace(max(grid[k] - step, step / 100), grid[k] + step, 201)
    return best


def peak_along(ts, params, every=50):
    """(rows, s_peak, μ_peak): the law's peak under the left wheel at every ``every``-th row of ``ts``."""
    laws = WheelLaws(params)
    rows = np.arange(0, len(ts["t"]), every)
    V = np.maximum(np.abs(np.asarray(ts["V"])), params.track.creep_speed_min)
    x = np.asarray(ts["x_vehicle"])
    peaks = np.array([law_peak(laws.at("l", x[i]), V[i]) for i in rows])
    return rows, peaks[:, 0], peaks[:, 1]


def mu_used(ts, params):
    """The adhesion the wheels use, Σ T_creep,i/r_i / Σ N_i, per row."""
    N_l, N_r = params.wheel_normal_force("l"), params.wheel_normal_force("r")
    F = np.asarray(ts["T_creep_l"]) / params.wheel_radius("l") + np.asarray(ts["T_creep_r"]) / params.wheel_radius("r")
    return F / (N_l + N_r)


def patch_use(ts, params, start, end, settle=0.5, every=50):
    """The issue's criteria on the patch [start, end) [m]: (mean μ used / mean peak μ after the patch's first
    ``settle`` seconds, the largest creep of either wheel anywhere on the patch / the peak's creep at that row,
    mean μ used, mean peak μ), from every ``every``-th row."""
    rows, s_pk, mu_pk = peak_along(ts, params, every)
    t, x = np.asarray(ts["t"])[rows], np.asarray(ts["x_vehicle"])[rows]
    on = (x >= start) & (x < end)
    if not on.any():
        raise ValueError(f"the run does not reach the patch [{start}, {end}) m")
    keep = on & (t >= t[on][0] + settle)
    used = mu_used(ts, params)[rows][keep]
    slip = np.maximum(np.asarray(ts["slip_l"]), np.asarray(ts["slip_r"]))[rows]
    return used.mean() / mu_pk[keep].mean(), np.max(slip[on] / s_pk[on]), used.mean(), mu_pk[keep].mean()


def figure(runs, params, path, title):
    """Both schemes in one figure: creep against the law's peak creep, μ used against μ peak, T_ref, V."""
    from models.analysis.figures import _plt
    plt = _plt()
    fig, ax = plt.subplots(4, 1, figsize=(7.5, 9.5), sharex=True, constrained_layout=True)
    for k, (label, ts) in enumerate(runs.items()):
        c = f"C{k}"
        t = np.asarray(ts["t"])
        ax[0].plot(t, ts["slip_l"], color=c, lw=0.7, label=f"{label}: creep s_l")
        ax[1].plot(t, mu_used(ts, params), color=c, lw=0.7, label=f"{label}: μ used")
        ax[2].plot(t, 1e-3 * np.asarray(ts["T_ref"]), color=c, lw=0.7, label=f"{label}: T_ref")
        ax[3].plot(t, ts["V"], color=c, lw=0.9, label=f"{label}: V")
        # the peak under the wheel of each run (the runs cross the patches at different times)
        rows, s_pk, mu_pk = peak_along(ts, params)
        ax[0].plot(t[rows], s_pk, color=c, ls=":", label=f"{label}: law's peak creep")
        ax[1].plot(t[rows], mu_pk, color=c, ls=":", label=f"{label}: law's peak μ")
        x = np.asarray(ts["x_vehicle"])
        for pt in params.track.patches:  # the patch's time in this run, shaded
            on = np.flatnonzero((x >= float(pt["start"])) & (x < float(pt["start"]) + float(pt["length"])))
            if on.size:
                for a in ax:
                    a.axvspan(t[on[0]], t[on[-1]], color=c, alpha=0.06, lw=0)
    if params.control.speed_control:
        ax[3].axhline(params.control.v_ref, color="k", ls="--", lw=0.7, label="speed PI's target v_ref")
    ax[0].set_ylabel("creep s [–]")
    ax[0].set_ylim(0.0, 0.3)
    ax[1].set_ylabel("adhesion μ [–]")
    ax[2].set_ylabel("T_ref [kNm]")
    ax[3].set_ylabel("vehicle speed V [m/s]")
    ax[3].set_xlabel("time t [s] (shaded: on the patches)")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="best")
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_out_options(ap, "out/readhesion")
    ap.add_argument("--only", choices=SCENARIOS, help="one scenario only")
    ap.add_argument("--set", action="append", default=[], metavar="section.key=value",
                    help='override a parameter of every run (TOML values, e.g. track.relaxation=\'"constant"\')')
    args = ap.parse_args(argv)
    names = (args.only,) if args.only else SCENARIOS
    out = script_out(ap, args, inputs=[HERE / f"readhesion_{n}.toml" for n in names])
    for name in names:
        toml = HERE / f"readhesion_{name}.toml"
        runs = {}
        for scheme in SCHEMES:
            params = load_config(toml, args.set + [f'control.readhesion="{scheme}"'])
            result = simulate(params, progress=False)
            write_run(out / f"{name}_{scheme}", result)
            runs[scheme] = result.timeseries
            for pt in params.track.patches:
                start, end = float(pt["start"]), float(pt["start"]) + float(pt["length"])
                use, creep_ratio, used, peak = patch_use(result.timeseries, params, start, end)
                print(f"{name}, {scheme}: patch [{start:g}, {end:g}) m: μ used {used:.4f} / peak {peak:.4f} = "
                      f"{use:.3f}; largest creep on the patch / peak creep = {creep_ratio:.2f}")
        figure(runs, load_config(toml, args.set), out / f"{name}.png",
               f"readhesion_{name}: threshold anti-slip against peak-seeking re-adhesion")
        print(f"written: {out}/{name}.png")


if __name__ == "__main__":
    main()
