"""The campaign's new cases (``benchmarks/campaign.py``): bad inputs across every subcommand and the public
API, invented for this rerun of issue 24's campaign."""
from __future__ import annotations

EX = """
import exudyn as exu
from models import DriveParameters, load_config
from models.exudyn_drive import add_drive
SC = exu.SystemContainer(); mbs = SC.AddSystem()
p = DriveParameters()
"""
SIG = """
import numpy as np
from models.analysis.detect import detect
t = np.arange(4096) / 2000.0
ia, ib = np.cos(377 * t), np.sin(377 * t)
"""


def add_new(cli, py, signals_csv, LOCO, BASE, EARLIER, SHORT, readonly, symlink):
    _simulate(cli, SHORT, EARLIER, readonly)
    _files(cli, BASE, LOCO)
    _sweep_stability(cli, SHORT)
    _detect_effort_runup(cli, signals_csv)
    _studies(cli)
    _api(py)


def _simulate(cli, SHORT, EARLIER, readonly):
    base = ["simulate", "{runs}/base.toml", "--out", "o", "--no-plot"]
    foc = ["simulate", "{runs}/foc.toml", "--out", "o", "--no-plot"]
    for i, (value, words) in enumerate([
            ('"abc"', ("drivetrain.k2", "abc")), ("[1,2]", ("drivetrain.k2", "[1, 2]")),
            ("{a=1}", ("drivetrain.k2",)), ("true", ("drivetrain.k2", "true")), ("nan", ("drivetrain.k2", "nan")),
            ("inf", ("drivetrain.k2", "inf")), ("-1", ("drivetrain.k2", "-1")), ("0", ("drivetrain.k2", "0")),
            ("1e300", ("drivetrain.k2",))]):
        cli(f"S{i + 1:02d}-k2={value}", base + ["--set", f"drivetrain.k2={value}"], words=words)
    cli("S10-key-misspelt", base + ["--set", "drivetrain.k22=1e7"], words=("k22", "did you mean", "k2"))
    cli("S11-section-misspelt", base + ["--set", "drivetrian.k2=1e7"], words=("drivetrian", "did you mean",
                                                                              "drivetrain"))
    cli("S12-set-no-section", base + ["--set", "k2=1e7"], words=("k2=1e7", "section.key=value"))
    cli("S13-set-no-equals", base + ["--set", "drivetrain.k2"], words=("drivetrain.k2", "section.key=value"))
    cli("S14-set-empty-key", base + ["--set", "=5"], words=("=5", "section.key=value"))
    cli("S15-set-empty-value", base + ["--set", "drivetrain.k2="], words=("drivetrain.k2",))
    cli("S16-set-repeated", base + [*SHORT, "--set", "drivetrain.k2=1e7", "--set", "drivetrain.k2=2e7"],
        expect="warn", words=("drivetrain.k2", "twice", "2e7"))
    cli("S17-solver-unknown", base + ["--solver", "bogus"], words=("bogus", "choose from"))
    cli("S18-set-solver-unknown", base + ["--set", 'simulation.solver="rk45"'],
        words=("simulation.solver", "rk45", "exudyn-rk4"))
    cli("S19-law-unknown", base + ["--set", "track.adhesion=sticky"], words=("sticky", "dry"))
    cli("S20-law-table-incomplete", base + ["--set", "track.adhesion={a=1}"], words=("track.adhesion",))
    cli("S21-h-zero", base + ["--set", "simulation.h=0"], words=("simulation.h", "0"))
    cli("S22-output_dt-not-multiple", base + ["--set", "simulation.output_dt=3.3e-4"],
        words=("output_dt", "multiple"))
    cli("S23-t_end-negative", base + ["--set", "simulation.t_end=-1"], words=("simulation.t_end", "-1"))
    cli("S24-output_dt-below-h", base + ["--set", "simulation.h=1e-3", "--set", "simulation.output_dt=1e-4"],
        words=("output_dt",))
    cli("S25-supply-kind-unknown", base + ["--set", "supply.kind=dc"], words=("supply.kind", "dc", "foc"))
    cli("S26-initial-state-unknown", base + ["--set", "initial.state=resting"],
        words=("initial.state", "resting", "synchronous"))
    cli("S27-initial-currents-unknown", base + ["--set", "initial.currents=full"],
        words=("initial.currents", "full", "zero"))
    cli("S28-pole_pairs-float", base + ["--set", "motor.pole_pairs=2.5"], words=("pole_pairs", "2.5"))
    cli("S29-pole_pairs-zero", base + ["--set", "motor.pole_pairs=0"], words=("pole_pairs", "0"))
    cli("S30-r-zero", base + ["--set", "wheelset.r=0"], words=("wheelset.r", "0"))
    cli("S31-V-and-s0", base + ["--set", "track.V=5"], words=("V", "s0"), expect="any")
    cli("S32-s0-minus-one", base + ["--set", "track.s0=-1"], words=("track.s0", "-1"))
    cli("S33-V-1000", base + ["--set", "track.V=1000", "--set", "track.s0=none"], words=("track.V", "1000", "200"))
    cli("S34-chi-zero", base + ["--set", "drivetrain.chi=0"], words=("drivetrain.chi", "0"))
    cli("S35-T_s-negative", foc + ["--set", "supply.T_s=-1e-4"], words=("supply.T_s", "-0.0001"))
    cli("S36-alpha_c-zero", foc + ["--set", "supply.alpha_c=0"], words=("supply.alpha_c", "0"))
    cli("S37-T_s-not-multiple", foc + ["--set", "supply.T_s=3e-5"], words=("supply.T_s", "multiple"))
    cli("S38-i_max-negative", foc + ["--set", "supply.i_max=-5"], words=("supply.i_max", "-5"))
    cli("S39-v_ref-nan", foc + ["--set", "control.v_ref=nan"], words=("control.v_ref", "nan"))
    cli("S40-speed_feedback-unknown", foc + ["--set", "control.speed_feedback=tacho"],
        words=("control.speed_feedback", "tacho", "wheel"))
    cli("S41-T_max-negative", foc + ["--set", "control.T_max=-1"], words=("control.T_max", "-1"))
    cli("S42-alpha_c-huge", foc + ["--set", "supply.alpha_c=1e9", "--set", "simulation.t_end=0.05"],
        words=("alpha_c",))
    cli("S43-U-zero", base + ["--set", "motor.U=0"], words=("motor.U", "0"))
    cli("S44-f_supply-negative", base + ["--set", "motor.f_supply=-60"], words=("motor.f_supply", "-60"))
    cli("S45-patches-str", base + ["--set", "track.patches=wet"], words=("track.patches", "wet"))
    cli("S46-patch-incomplete", base + ["--set", "track.patches=[{start=0.1}]"], words=("patch",))
    cli("S47-backlash-negative", base + ["--set", "drivetrain.backlash=-0.01"], words=("backlash", "-0.01"))
    cli("S48-relaxation-unknown", base + ["--set", "track.relaxation=fast"], words=("track.relaxation", "fast"))
    cli("S49-bool-as-number", base + ["--set", "vehicle.external=1"], words=("vehicle.external", "1"))
    cli("S50-mass-negative", base + ["--set", "vehicle.mass=-5"], words=("vehicle.mass", "-5"))
    cli("S51-bool-as-str", foc + ["--set", 'control.antislip="yes"'], words=("control.antislip", "yes"))
    cli("S52-t_end-1e9", base + ["--set", "simulation.t_end=1e9"], words=("--allow-large",))
    cli("S53-out-nonempty", base + ["--set", "simulation.t_end=0.01"], files=dict(EARLIER),
        keep=("o/summary.json",), words=("--force",))
    cli("S54-out-is-file", ["simulate", "{runs}/base.toml", *SHORT, "--out", "f.txt"], files={"f.txt": "x\n"},
        keep=("f.txt",), words=("f.txt",))
    cli("S55-out-readonly", ["simulate", "{runs}/base.toml", *SHORT, "--out", "ro/sub"], setup=readonly("ro"),
        expect="any", words=("ro/sub",), note="as root the permission bits do not apply")
    cli("S56-valid-short", base + [*SHORT], expect="run")
    cli("S57-wheel-law-valid", base + [*SHORT, "--set", "track.adhesion_l=wet"], expect="run")
    cli("S58-Q-tiny", base + ["--set", "wheelset.Q=1e-300"], expect="refuse", warn_ok=True, words=("wheelset.Q",))
    cli("S59-force-and-out-config", ["simulate", "c/base.toml", *SHORT, "--out", "c", "--force"],
        files={"c/base.toml": "[simulation]\nt_end = 0.01\n"}, keep=("c/base.toml",), words=("c/base.toml",))
    cli("S60-no-config-arg", ["simulate"], words=("config", "required"))
    cli("S61-t_end-below-h", base + ["--set", "simulation.t_end=1e-9"], words=("simulation.t_end", "1e-09"))
    cli("S62-output_dt-above-t_end", base + ["--set", "simulation.t_end=0.01", "--set", "simulation.output_dt=0.02"],
        words=("output_dt", "0.02", "t_end"))
    cli("S63-out-empty", ["simulate", "{runs}/base.toml", *SHORT, "--out="], words=("--out ''", "empty"))
    cli("S64-set-section-only", base + ["--set", "drivetrain=5"], words=("drivetrain=5", "section.key=value"))
    cli("S65-set-unicode-key", base + ["--set", "drivetrain.k²=1e7"], words=("k²", "did you mean"))
    cli("S66-jobs-huge", ["sweep", "{runs}/base.toml", *SHORT, "--param", "drivetrain.k2=1e7", "--jobs", "100000",
                          "--out", "o", "--quiet"], expect="warn", words=("--jobs", "100000"))


def _files(cli, BASE, LOCO):
    sim = ["simulate", "c.toml", "--out", "o", "--no-plot"]
    cli("F01-empty-config", sim + ["--set", "simulation.t_end=0.01"], files={"c.toml": ""}, expect="run")
    cli("F02-toml-syntax", sim, files={"c.toml": "[motor\nRs = 0.3\n"}, words=("c.toml", "not valid TOML", "line"))
    cli("F03-non-utf8", sim, files={"c.toml": b"[motor]\nRs = 0.3 # \xe9\n"}, words=("c.toml", "UTF-8", "line 2"))
    cli("F04-folder-as-config", ["simulate", "d", "--out", "o"], files={"d/x": "1"}, words=("'d'", "folder"))
    cli("F05-missing-config", ["simulate", "nope.toml", "--out", "o"], words=("nope.toml", "No such file"))
    cli("F06-section-misspelt", sim, files={"c.toml": "[motr]\nRs = 0.3\n"}, words=("motr", "did you mean", "motor"))
    cli("F07-key-misspelt", sim, files={"c.toml": "[motor]\nRss = 0.3\n"}, words=("Rss", "did you mean", "Rs"))
    cli("F08-section-not-table", sim, files={"c.toml": "motor = 5\n"}, words=("motor", "5"))
    cli("F09-value-wrong-type", sim, files={"c.toml": "[drivetrain]\nk2 = \"stiff\"\n"}, words=("k2", "stiff"))
    cli("F10-duplicate-key", sim, files={"c.toml": "[motor]\nRs = 0.3\nRs = 0.4\n"}, words=("c.toml", "Rs"))
    cli("F11-top-level-key", sim, files={"c.toml": "t_end = 2\n"}, words=("t_end",))
    cli("F12-binary-config", sim, files={"c.toml": bytes(range(256)) * 4}, words=("c.toml",))
    cli("F13-vehicle-zero-axles", sim, files={"c.toml": LOCO.replace("arrangement = \"Bo'Bo'\"", "arrangement = []")},
        words=("locomotive.arrangement", "zero axles"))
    cli("F14-vehicle-arrangement-unknown", sim,
        files={"c.toml": LOCO.replace("arrangement = \"Bo'Bo'\"", "arrangement = \"Xy'Xy'\"")},
        words=("locomotive.arrangement", "Xy'Xy'", "Bo'"))
    cli("F15-vehicle-axle-index-beyond", sim, files={"c.toml": LOCO.replace("index = 3", "index = 9")},
        words=("index", "9"))
    cli("F16-vehicle-axle-index-str", sim, files={"c.toml": LOCO.replace("index = 3", "index = \"three\"")},
        words=("index", "three"))
    cli("F17-vehicle-section-misspelt", sim, files={"c.toml": LOCO.replace("[locomotive]", "[locomotiv]")},
        words=("locomotiv", "did you mean"))
    cli("F18-vehicle-mass-negative", sim, files={"c.toml": LOCO.replace("car_body_mass = 56.0e3", "car_body_mass = -1")},
        words=("car_body_mass", "-1"))
    cli("F19-vehicle-wheel_loads-unknown", sim,
        files={"c.toml": LOCO.replace("wheel_loads = \"from-mass\"", "wheel_loads = \"guess\"")},
        words=("wheel_loads", "guess"))
    cli("F20-vehicle-axle-law-unknown", sim, files={"c.toml": LOCO.replace('"polach-wet"', '"mud"')},
        words=("mud", "dry"))
    cli("F21-vehicle-axle-key-misspelt", sim, files={"c.toml": LOCO + "motor.Rss = 0.3\n"},
        words=("Rss", "did you mean"))
    cli("F22-vehicle-arrangement-number", sim,
        files={"c.toml": LOCO.replace("arrangement = \"Bo'Bo'\"", "arrangement = 4")},
        words=("locomotive.arrangement", "4"))
    cli("F23-vehicle-axle-not-table", sim, files={"c.toml": "axle = 5\n" + LOCO.rsplit("[[axle]]", 1)[0]},
        words=("axle", "5"))
    cli("F25-set-axle-table", ["simulate", "{runs}/locomotive_bobo.toml", "--set", "axle.index=2", "--out", "o"],
        words=("axle.index=2", "[[axle]]"))
    cli("F26-trailing-mass-negative", ["simulate", "{runs}/locomotive_bobo.toml", "--set", "trailing.mass=-1", "--out",
                                       "o"], words=("trailing.mass = -1", ">= 0"))
    cli("F27-locomotive-key-unknown", ["simulate", "{runs}/locomotive_bobo.toml", "--set", "locomotive.bogus=1",
                                       "--out", "o"], words=("locomotive.bogus", "arrangement"))
    cli("F24-include-missing", sim, files={"c.toml": "extends = \"nope.toml\"\n" + LOCO},
        words=("nope.toml",), expect="refuse")


def _sweep_stability(cli, SHORT):
    sw = ["sweep", "{runs}/base.toml", *SHORT, "--out", "o", "--jobs", "1", "--quiet"]
    cli("W01-range-no-n", sw + ["--param", "drivetrain.k2=1e7:2e7"], words=("1e7:2e7", "start:stop:n"))
    cli("W02-range-n-zero", sw + ["--param", "drivetrain.k2=1e7:2e7:0"], words=("drivetrain.k2", "0"))
    cli("W03-range-n-float", sw + ["--param", "drivetrain.k2=1e7:2e7:2.5"], words=("2.5",))
    cli("W04-values-empty", sw + ["--param", "drivetrain.k2="], words=("drivetrain.k2",))
    cli("W05-param-misspelt", sw + ["--param", "drivetrain.kk2=1e7,2e7"], words=("kk2", "did you mean"))
    cli("W06-values-words", sw + ["--param", "drivetrain.k2=a,b"], words=("drivetrain.k2", "a"))
    cli("W07-values-nan", sw + ["--param", "drivetrain.k2=1e7,nan"], words=("drivetrain.k2", "nan"))
    cli("W08-values-negative", sw + ["--param", "drivetrain.k2=1e7,-5"], words=("drivetrain.k2", "-5"))
    cli("W09-param-twice", sw + ["--param", "drivetrain.k2=1e7", "--param", "drivetrain.k2=2e7"],
        words=("drivetrain.k2", "twice"))
    cli("W10-scheduler-and-local", sw + ["--param", "drivetrain.k2=1e7", "--scheduler", "tcp://127.0.0.1:1",
                                         "--dask-local", "2"], words=("--scheduler", "--dask-local"))
    cli("W11-jobs-zero", sw + ["--param", "drivetrain.k2=1e7", "--jobs", "0"], words=("--jobs", "0", ">= 1"))
    cli("W12-jobs-word", sw + ["--param", "drivetrain.k2=1e7", "--jobs", "two"], words=("--jobs", "two"))
    cli("W13-solver-as-param", sw + ["--param", "simulation.solver=reference,bogus"], words=("bogus",))
    cli("W14-range-huge-n", sw + ["--param", "drivetrain.k2=1e7:2e7:1000000000"], words=("1000000000",))
    cli("W15-param-no-equals", sw + ["--param", "k2"], words=("'k2'", "NAME=v1"), expect="refuse")
    cli("W16-valid-joined", sw + ["--param", "drivetrain.k2+drivetrain.k3=1e7,2e7"], expect="run")
    cli("W17-no-param", sw, expect="any", words=("--param",))
    cli("W18-twist0-swept", sw + ["--param", "initial.twist0=1,2"], words=("initial.twist0", "0.1"))
    cli("W19-dask-local-zero", sw + ["--param", "drivetrain.k2=1e7", "--dask-local", "0"],
        words=("--dask-local", "0"))
    cli("W20-param-section-misspelt", sw + ["--param", "drivetrian.k2=1e7"], words=("drivetrian", "did you mean"))
    cli("W21-values-bool", sw + ["--param", "drivetrain.k2=true,false"], words=("drivetrain.k2", "true"))
    st = ["stability", "{runs}/base.toml", "--out", "o"]
    cli("T01-map-no-n", st + ["--map", "drivetrain.c2=0:1000"], words=("0:1000", "start:stop:n"))
    cli("T02-map-n-zero", st + ["--map", "drivetrain.c2=0:1000:0"], words=("drivetrain.c2", "0"))
    cli("T03-map-section-unknown", st + ["--map", "bogus.c2=0:1:3"], words=("bogus",))
    cli("T04-map-same-twice", st + ["--map", "drivetrain.c2=0:1:3", "--map", "drivetrain.c2=0:1:3"],
        words=("same parameter",))
    cli("T05-map-three", st + ["--map", "drivetrain.c2=0:1:3"] * 3, words=("3 times", "at most two"),
        expect="refuse")
    cli("T06-map-twist0", st + ["--map", "initial.twist0=0:1e-4:3"], words=("initial.twist0",))
    cli("T07-map-no-equals", st + ["--map", "drivetrain.c2"], words=("drivetrain.c2", "PARAM=start:stop:n"))
    cli("T08-map-words", st + ["--map", "drivetrain.c2=a:b:c"], words=("a:b:c",))
    cli("T09-map-negative-k2", st + ["--map", "drivetrain.k2=-1e7:1e7:3"], words=("--map", "drivetrain.k2", "-1e+07"))
    cli("T10-valid", st, expect="run")
    cli("T11-map-string-key", st + ["--map", "track.adhesion=0:1:3"], words=("track.adhesion",))
    cli("T12-map-solver-key", st + ["--map", "simulation.h=1e-4:2e-4:3"], words=("simulation.h",), expect="any")


def _detect_effort_runup(cli, signals_csv):
    d = ["detect", "s.csv", "--out", "o"]
    def nan_rows(k, row):
        return [row[0], "nan", row[2]] if 100 <= k < 110 else row
    cli("D01-nan-rows", d, files={"s.csv": signals_csv(bad=nan_rows)}, words=("s.csv", "line", "nan"))
    cli("D02-one-row", d, files={"s.csv": "t,i_s_alpha,i_s_beta\n0,1,0\n"}, words=("s.csv", "1"))
    cli("D03-unsorted-time", d, files={"s.csv": signals_csv(bad=lambda k, r: [f"{(4000 - k) / 2000:.6f}"] + r[1:])},
        words=("s.csv", "t", "increas"))
    cli("D04-wrong-header", d, files={"s.csv": signals_csv(header="time,a,b")}, words=("s.csv", "time", "t,"))
    cli("D05-empty", d, files={"s.csv": ""}, words=("s.csv", "empty"))
    cli("D06-band-reversed", d + ["--band", "400:20"], files={"s.csv": signals_csv()}, words=("400:20",))
    cli("D07-band-words", d + ["--band", "abc"], files={"s.csv": signals_csv()}, words=("abc", "LO:HI"))
    cli("D08-band-zero", d + ["--band", "0:100"], files={"s.csv": signals_csv()}, words=("0:100",), expect="any")
    cli("D09-window-negative", d + ["--window", "-1"], files={"s.csv": signals_csv()}, words=("--window", "-1"))
    cli("D10-window-zero", d + ["--window", "0"], files={"s.csv": signals_csv()}, words=("--window", "0"))
    cli("D11-window-word", d + ["--window", "abc"], files={"s.csv": signals_csv()}, words=("--window", "abc"))
    cli("D12-folder-as-signals", ["detect", "s", "--out", "o"], files={"s/x": "1"}, words=("'s'", "folder"))
    cli("D13-non-utf8", d, files={"s.csv": b"t,i_s_alpha,i_s_beta\n0,1,\xff\n"}, words=("s.csv",))
    cli("D14-text-in-data", d, files={"s.csv": signals_csv(bad=lambda k, r: ["a", "b", "c"] if k == 7 else r)},
        words=("s.csv", "line 9", "'a'"))
    cli("D15-repeated-time", d, files={"s.csv": signals_csv(bad=lambda k, r: ["0.5"] + r[1:] if k in (5, 6) else r)},
        words=("s.csv", "t"))
    cli("D16-inf-value", d, files={"s.csv": signals_csv(bad=lambda k, r: [r[0], "inf", r[2]] if k == 9 else r)},
        words=("s.csv", "inf"))
    cli("D17-config-missing", d + ["--config", "nope.toml"], files={"s.csv": signals_csv()}, words=("nope.toml",))
    cli("D18-ragged-row", d, files={"s.csv": signals_csv(bad=lambda k, r: r[:2] if k == 11 else r)},
        words=("s.csv", "line 13", "fields"))
    cli("D19-valid", d, files={"s.csv": signals_csv()}, expect="run")
    cli("D20-window-too-long", d + ["--window", "100"], files={"s.csv": signals_csv()}, words=("windows of 100 s", "at least 4"),
        expect="refuse")
    cli("D21-irregular-grid", d, files={"s.csv": signals_csv(bad=lambda k, r: [f"{k / 2000 + (k % 2) * 3e-4:.6f}"] + r[1:])},
        words=("s.csv", "grid"))
    cli("D22-out-is-signals-folder", ["detect", "s.csv", "--out", ".", "--force"], files={"s.csv": signals_csv()},
        keep=("s.csv",), words=("s.csv",))
    e = ["effort", "{runs}/foc.toml", "--out", "o"]
    cli("E01-speeds-no-n", e + ["--speeds", "0:200"], words=("--speeds", "0:200"))
    cli("E02-speeds-negative", e + ["--speeds", "-10:100:5"], words=("--speeds", "-10"))
    cli("E03-speeds-n-zero", e + ["--speeds", "0:200:0"], words=("--speeds", "0"))
    cli("E04-speeds-word", e + ["--speeds", "abc"], words=("--speeds", "abc"))
    cli("E05-line-supply", ["effort", "{runs}/base.toml", "--out", "o"], words=("supply.kind", "foc"))
    cli("E06-speeds-huge-n", e + ["--speeds", "0:200:1000000000"], words=("--speeds", "1000000000"))
    cli("E07-speeds-nan", e + ["--speeds", "0:nan:5"], words=("--speeds", "nan"))
    cli("E08-valid", e + ["--speeds", "0:100:5"], expect="run")
    cli("E09-speeds-1e9-kmh", e + ["--speeds", "0:1e9:3"], words=("--speeds", "km/h"))
    cli("E11-speeds-to-720", e + ["--speeds", "0:720:9"], expect="any", words=("--speeds",))
    cli("E12-vehicle-speeds-to-720", ["effort", "{runs}/locomotive_bobo.toml", "--speeds", "0:720:9", "--out", "o"],
        expect="any", words=("--speeds",))
    cli("E10-set-bad", e + ["--set", "control.T_max=abc"], words=("control.T_max", "abc"))
    u = ["runup", "{runs}/traxx_runup_1000t.toml", "--out", "o"]
    cli("U01-drive-config", ["runup", "{runs}/base.toml", "--out", "o"], words=("base.toml", "vehicle"))
    cli("U02-speed-negative", u + ["--speed", "-5"], words=("--speed", "-5"))
    cli("U03-speed-nan", u + ["--speed", "nan"], words=("--speed", "nan"))
    cli("U04-solver-unknown", u + ["--solver", "bogus"], words=("bogus", "exudyn-rk4"))
    cli("U05-speed-huge", u + ["--speed", "1e6"], words=("--speed", "1e+06"), expect="refuse")
    cli("U06-missing-config", ["runup", "nope.toml", "--out", "o"], words=("nope.toml",))
    cli("U07-speed-word", u + ["--speed", "fast"], words=("--speed", "fast"))
    cli("U08-set-bad", u + ["--set", "simulation.t_end=abc"], words=("simulation.t_end", "abc"))
    cli("U12-non-utf8-config", ["runup", "c.toml", "--out", "o"], files={"c.toml": b"[locomotive]\narrangement = \"\xe9\"\n"},
        words=("c.toml", "UTF-8"))
    cli("U09-speed-above-v_ref", u + ["--speed", "150"], words=("--speed", "150", "v_ref"), timeout=180)
    cli("U10-t_end-too-short", u + ["--set", "simulation.t_end=50"], words=("simulation.t_end", "50"), timeout=180)
    cli("U11-speed-beyond-F=R", u + ["--speed", "400", "--set", "control.v_ref=1000"], words=("control.v_ref", "1000"),
        expect="refuse", timeout=180)


def _studies(cli):
    cli("P01-s0-without-axle-load", ["paper", "--s0", "0.1", "--out", "o"], words=("--s0", "--axle-load"),
        timeout=120)
    cli("P02-matrix-and-axle-load", ["paper", "--matrix", "--axle-load", "--out", "o"],
        words=("--matrix", "--axle-load"), timeout=120)
    cli("P03-s0-words", ["paper", "--axle-load", "--s0", "a,b", "--out", "o"], words=("--s0", "a,b"))
    cli("P04-s0-negative", ["paper", "--axle-load", "--s0", "-0.1", "--out", "o"], words=("-0.1",), timeout=120)
    cli("P05-k2-zero", ["paper", "--axle-load", "--k2", "0", "--out", "o"], words=("k2 = 0", "> 0"), timeout=120)
    cli("P06-config-missing", ["paper", "--config", "nope.toml", "--out", "o"], words=("nope.toml",))
    cli("P07-jobs-zero", ["paper", "--jobs", "0", "--out", "o"], words=("--jobs", "0"))
    cli("P08-set-bad", ["paper", "--set", "drivetrain.k2=abc", "--out", "o"], words=("drivetrain.k2", "abc"))
    cli("P09-write-folder", ["calibrate", "--write", "d", "--out", "o"], files={"d/x": "1"},
        words=("--write", "'d'"), timeout=120)
    cli("P10-write-onto-config", ["calibrate", "--config", "c.toml", "--write", "c.toml", "--out", "o", "--force"],
        files={"c.toml": "[simulation]\nt_end = 1.0\n"}, keep=("c.toml",), words=("c.toml",))
    cli("P11-solver-unknown", ["paper", "--solver", "bogus", "--out", "o"], words=("bogus", "choose from"))
    cli("P12-calibrate-h-unstable", ["calibrate", "--set", "simulation.h=5e-3", "--set", "simulation.output_dt=5e-3",
                                     "--out", "o"], words=("simulation.h", "0.005"))
    cli("P19-write-folder-force", ["calibrate", "--write", "d", "--out", "o", "--force"], files={"d/x": "1"},
        words=("--write", "'d'", "folder"), timeout=120)
    cli("P13-paper-vehicle", ["paper", "--config", "{runs}/locomotive_bobo.toml", "--out", "o"],
        words=("[locomotive] is a section of a vehicle config",))
    cli("P14-calibrate-vehicle", ["calibrate", "--config", "{runs}/locomotive_bobo.toml", "--out", "o"],
        words=("[locomotive] is a section of a vehicle config",))
    cli("P15-k2-trailing-comma", ["paper", "--axle-load", "--k2", "1e7,", "--out", "o"], words=("--k2", "1e7,"))
    cli("P16-matrix-h-unstable", ["paper", "--matrix", "--set", "simulation.h=5e-3", "--set",
                                  "simulation.output_dt=5e-3", "--out", "o"], words=("simulation.h", "0.005"))
    cli("P17-paper-over-result", ["paper", "--out", "o"], files={"o/report.md": "earlier\n"}, keep=("o/report.md",),
        words=("--force",))
    cli("P18-write-new-parent", ["calibrate", "--write", "nodir/x.toml", "--out", "o"], expect="run",
        words=("nodir/x.toml",), timeout=300)


def _api(py):
    A = "from models import DriveParameters, load_config, loads_config, simulate, from_dict\n"
    api = [
        ("A01-section-int", A + "DriveParameters(drivetrain=5)", ("drivetrain", "5")),
        ("A02-field-str", A + "DriveParameters(drivetrain={'k2': 'x'})", ("k2", "'x'")),
        ("A03-section-unknown", A + "DriveParameters(bogus={})", ("bogus",)),
        ("A04-replace-misspelt", A + "DriveParameters().replace(drivetrain=dict(k22=1.0))", ("k22", "did you mean")),
        ("A05-load_config-list", A + "load_config([R('base.toml')])", ("load_config", "list")),
        ("A06-overrides-str", A + "load_config(R('base.toml'), 'drivetrain.k2=1')", ("overrides", "list")),
        ("A07-override-int", A + "load_config(R('base.toml'), [5])", ("5", "string")),
        ("A08-loads-bytes", A + "loads_config(b'[motor]')", ("loads_config", "bytes")),
        ("A09-simulate-path", A + "simulate(R('base.toml'))", ("simulate", "load_config")),
        ("A10-simulate-None", A + "simulate(None)", ("simulate", "None")),
        ("A11-progress-str", A + "simulate(load_config(R('base.toml'), ['simulation.t_end=0.001']), progress='yes')",
         ("progress", "'yes'")),
        ("A12-timeseries_path-int", A + "simulate(DriveParameters().replace(simulation=dict(t_end=0.001)), "
         "progress=False, timeseries_path=5)", ("timeseries_path", "5")),
        ("A13-vehicle-loader-drive", "from models.vehicle import load_vehicle_config\nload_vehicle_config(R('base.toml'))",
         ("base.toml", "[locomotive]")),
        ("A14-simulate_vehicle-drive", A + "from models.vehicle import simulate_vehicle\nsimulate_vehicle(DriveParameters())",
         ("simulate_vehicle", "VehicleParameters")),
        ("A15-simulate_vehicle-solver", "from models.vehicle import load_vehicle_config, simulate_vehicle\n"
         "simulate_vehicle(load_vehicle_config(R('locomotive_bobo.toml')), solver='rk45')", ("rk45", "exudyn-rk4")),
        ("A16-add_drive-gear", EX + "add_drive(mbs, p, gear='bogus')", ("gear", "bogus", "reduced")),
        ("A17-add_drive-motor", EX + "add_drive(mbs, p, motor='ode2')", ("motor", "ode2", "charges")),
        ("A18-add_drive-creep", EX + "add_drive(mbs, p, creep_function='c++')", ("creep_function", "c++", "symbolic")),
        ("A19-add_drive-params-str", EX + "add_drive(mbs, R('base.toml'))", ("add_drive", "DriveParameters")),
        ("A20-add_drive-mbs-None", EX + "add_drive(None, p)", ("add_drive", "None")),
        ("A21-add_drive-name-int", EX + "add_drive(mbs, p, name=5)", ("name", "5")),
        ("A22-add_drive-name-twice", EX + "add_drive(mbs, p, name='a')\nadd_drive(mbs, p, name='a')", ("'a'",)),
        ("A23-add_drive-N-negative", EX + "add_drive(mbs, p, normal_force=-5.0)", ("normal_force", "-5")),
        ("A24-add_drive-N-str", EX + "add_drive(mbs, p, normal_force='big')", ("normal_force", "big")),
        ("A25-add_drive-wheel_nodes-int", EX + "add_drive(mbs, p, wheel_nodes=5)", ("wheel_nodes", "5")),
        ("A26-add_drive-vehicle_node-str", EX + "add_drive(mbs, p, vehicle_node='x')", ("vehicle_node", "'x'")),
        ("A27-add_vehicle-drive", EX + "from models.vehicle import add_vehicle\nadd_vehicle(mbs, p)",
         ("add_vehicle", "VehicleParameters")),
        ("A28-add_vehicle-gear", EX + "from models.vehicle import add_vehicle, load_vehicle_config\n"
         "add_vehicle(mbs, load_vehicle_config(R('locomotive_bobo.toml')), gear='bogus')", ("gear", "bogus")),
        ("A29-linearize-no-drives", EX + "from models.exudyn_drive import linearize\nmbs.Assemble()\nlinearize(mbs, [])",
         ("linearize", "drive")),
        ("A30-linearize-at", EX + "from models.exudyn_drive import linearize\nd = add_drive(mbs, p)\nmbs.Assemble()\n"
         "linearize(mbs, d, at='final')", ("at", "final", "initial")),
        ("A31-prestep-int", EX + "from models.exudyn_drive import add_user_prestep\nadd_user_prestep(mbs, 5)",
         ("add_user_prestep", "5")),
        ("A32-linearize-str", EX + "from models.exudyn_drive import linearize\nlinearize(mbs, 'axle1')",
         ("linearize", "axle1")),
        ("A33-detect-band-reversed", SIG + "detect(t, ia, ib, band=(400, 20))", ("band", "400")),
        ("A34-detect-three-samples", SIG + "detect([0, 1, 2], [1, 2, 3], [1, 2, 3])", ("samples",)),
        ("A35-detect-lengths", SIG + "detect(t, ia[:10], ib)", ("10 samples", "4096")),
        ("A36-detect-window-negative", SIG + "detect(t, ia, ib, window_s=-1)", ("window -1", "positive")),
        ("A37-detect-nan", SIG + "ia[5] = float('nan')\ndetect(t, ia, ib)", ("nan",)),
        ("A38-read_signals-folder", "from models.analysis.detect import read_signals\nread_signals(R(''))",
         ("runs", "Is a directory")),
        ("A39-read_signals-int", "from models.analysis.detect import read_signals\nread_signals(123)",
         ("read_signals", "123")),
        ("A40-Track-adhesion-int", "from models.parameters import Track\nTrack(adhesion=5)", ("adhesion", "5")),
        ("A41-Track-s0-str", "from models.parameters import Track\nTrack(s0='0.2')", ("s0", "'0.2'")),
        ("A42-Track-patch-start-str", "from models.parameters import Track\nTrack(patches=[{'start': 'a', 'length': 1.0, "
         "'adhesion': 'wet'}])", ("start", "'a'")),
        ("A43-Track-patch-key", "from models.parameters import Track\nTrack(patches=[{'bogus': 1}])", ("bogus",)),
        ("A44-h-nan", A + "DriveParameters(simulation={'h': float('nan')})", ("simulation", "nan")),
        ("A45-from_dict-list", A + "from_dict([1, 2])", ("table of sections", "list")),
        ("A46-from_dict-None-value", A + "from_dict({'motor': {'U': None}})", ("motor.U", "None")),
        ("A47-allow_large-None", A + "simulate(DriveParameters(), allow_large=None)", ("allow_large", "None")),
        ("A48-check_run-solver", A + "from models.checks import check_run\ncheck_run(DriveParameters(), 'bogus')",
         ("bogus", "reference")),
        ("A49-parse_band-dash", "from models.analysis.detect import parse_band\nparse_band('20-400')", ("20-400", "LO:HI")),
        ("A50-detect-channels-unknown", SIG + "detect(t, ia, ib, channels=['speed'])", ("speed", "stator_current")),
        ("A51-replace-section-list", A + "DriveParameters().replace(drivetrain=[1])", ("drivetrain",)),
        ("A52-loads-dup-key", A + "loads_config('[motor]\\nRs=1\\nRs=2\\n')", ("Rs",)),
        ("A53-Track-V-negative", A + "from models.parameters import Track\nDriveParameters(track=Track(V=-5.0, s0=None))", ("track.V", "-5")),
        ("A56-detect-t-str", SIG + "detect('t', ia, ib)", ("t = 't'", "1-D array")),
        ("A57-detect-None", SIG + "detect(None, None, None)", ("t = None", "1-D array")),
        ("A58-detect-zero_pad-0", SIG + "detect(t, ia, ib, zero_pad=0)", ("zero_pad", "0")),
        ("A59-detect-hop-0", SIG + "detect(t, ia, ib, hop_fraction=0)", ("hop_fraction", "0")),
        ("A60-detect-window-str", SIG + "detect(t, ia, ib, window_s='0.25')", ("window_s", "'0.25'")),
        ("A61-detect-threshold-nan", SIG + "detect(t, ia, ib, threshold_dB=float('nan'))", ("threshold_dB", "nan")),
        ("A62-add_drive-sensors-str", EX + "add_drive(mbs, p, sensors='no')", ("sensors='no'", "True or False")),
        ("A63-add_vehicle-name-int", EX + "from models.vehicle import add_vehicle, load_vehicle_config\n"
         "add_vehicle(mbs, load_vehicle_config(R('locomotive_bobo.toml')), name=5)", ("name=5", "str")),
        ("A64-add_vehicle-mbs-None", "from models.vehicle import add_vehicle, load_vehicle_config\n"
         "add_vehicle(None, load_vehicle_config(R('locomotive_bobo.toml')))", ("mbs=None", "MainSystem")),
        ("A65-prestep-mbs-None", "from models.exudyn_drive import add_user_prestep\n"
         "add_user_prestep(None, lambda m, t: True)", ("mbs=None", "MainSystem")),
        ("A66-linearize-flag-str", EX + "from models.exudyn_drive import linearize\nd = add_drive(mbs, p)\n"
         "mbs.Assemble()\nlinearize(mbs, d, include_creep='no')", ("include_creep='no'", "True or False")),
        ("A67-vehicle-overrides-str", "from models.vehicle import load_vehicle_config\n"
         "load_vehicle_config(R('locomotive_bobo.toml'), 'motor.Rs=1')", ("overrides = 'motor.Rs=1'", "list")),
        ("A68-simulate_vehicle-progress-str", "from models.vehicle import load_vehicle_config, simulate_vehicle\n"
         "simulate_vehicle(load_vehicle_config(R('locomotive_bobo.toml')), progress='x')", ("progress='x'", "True or False")),
        ("A69-detect-exclude-str", SIG + "detect(t, ia, ib, exclude_supply_harmonics='no')",
         ("exclude_supply_harmonics", "'no'")),
        ("A54-simulate-t_end-inf", A + "simulate(DriveParameters().replace(simulation=dict(t_end=float('inf'))))",
         ("t_end", "inf")),
    ]
    for id, code, words in api:
        py(id, code, words=words)
    py("A55-valid-simulate", A + "r = simulate(DriveParameters().replace(simulation=dict(t_end=0.01)), progress=False)\n"
       "import math\nif not math.isfinite(r.E_el): wrong('E_el')", expect="run")
