"""The cases of the campaign (``benchmarks/campaign.py``): issue 24's listed ones (group ``issue24``), new
bad inputs across every subcommand and the public API (``new``), and the process faults (``faults``: Ctrl-C,
a Dask worker killed, the Dask client interrupted and resumed).

A case's ``words`` are what its message must contain (case-insensitive), chosen from the rule "the thing,
its value and what is allowed"; ``expect`` is "refuse", "warn", "run" (a valid request) or "any" (valid if it
runs, else its message must name the words)."""
from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHORT = ("--set", "simulation.t_end=0.01")


@dataclass
class Case:
    id: str
    group: str
    kind: str = "cli"               # "cli" | "py"
    argv: tuple = ()
    code: str = ""
    expect: str = "refuse"          # "refuse" | "warn" | "run" | "any"
    words: tuple = ()
    files: dict = field(default_factory=dict)
    setup: object = None            # f(folder) after the files are written
    keep: tuple = ()                # files (relative) that must be unchanged afterwards
    kept: tuple = ()                # globs that must match afterwards (what Ctrl-C keeps)
    timeout: float = 300.0
    sigint_on: str | None = None
    sigint_delay: float = 0.0
    expect_rc: int | None = None
    max_err_chars: int = 0
    warn_ok: bool = False           # expect "refuse": a warning naming the words is also acceptable
    runner: object = None           # f(case, folder, launch) -> (outcome, message), for several commands
    note: str = ""

    def shown(self) -> str:
        if self.kind == "py":
            text = " ".join(ln.strip() for ln in self.code.strip().splitlines()[-2:])
        else:
            text = "wheelset-drive " + " ".join(a if " " not in a else repr(a) for a in self.argv)
        text = text.replace("{runs}/", "runs/").replace("{d}/", "")
        return text if len(text) <= 140 else text[:137] + "..."


CASES: list[Case] = []


def cli(id, argv, expect="refuse", words=(), group="new", **kw):
    CASES.append(Case(id=id, group=group, argv=tuple(argv), expect=expect, words=tuple(words), **kw))


def py(id, code, expect="refuse", words=(), group="new", **kw):
    CASES.append(Case(id=id, group=group, kind="py", code=code, expect=expect, words=tuple(words), **kw))


def signals_csv(rows=4000, fs=2000.0, header="t,i_s_alpha,i_s_beta", bad=None) -> str:
    """A balanced 60-Hz current with a small 150-Hz modulation; ``bad(k, row)`` may alter row k."""
    lines = [header]
    for k in range(rows):
        t = k / fs
        m = 1.0 + 0.01 * math.sin(2 * math.pi * 150.0 * t)
        row = [f"{t:.6f}", f"{100 * m * math.cos(2 * math.pi * 60 * t):.6f}",
               f"{100 * m * math.sin(2 * math.pi * 60 * t):.6f}"]
        lines.append(",".join(bad(k, row) if bad else row))
    return "\n".join(lines) + "\n"


LOCO = (ROOT / "runs" / "locomotive_bobo.toml").read_text()
BASE = (ROOT / "runs" / "base.toml").read_text()
EARLIER = {"o/summary.json": '{"status": "ok", "earlier": true}\n', "o/timeseries.csv": "t\n0\n"}


def _sparse(name, size):
    def make(folder):
        with open(folder / name, "wb") as fh:
            fh.write(b"t,i_s_alpha,i_s_beta\n")
            fh.truncate(size)
    return make


def _symlink(target, name):
    def make(folder):
        os.symlink(folder / target, folder / name)
    return make


def _readonly(name):
    def make(folder):
        (folder / name).mkdir()
        os.chmod(folder / name, 0o555)
    return make


# ---------------------------------------------------------------- issue 24's "Why", the cases listed there
G = "issue24"
cli("I01-foc-unstable-loop", ["simulate", "{runs}/foc.toml", "--set", "simulation.t_end=0.1", "--set",
                              "supply.T_s=0.01", "--set", "supply.alpha_c=50", "--out", "o"],
    words=("current loop", "supply.T_s", "alpha_c"), group=G)
cli("I02-control-under-line", ["simulate", "{runs}/base.toml", *SHORT, "--set", "control.v_ref=5", "--out", "o",
                               "--no-plot"], expect="warn", words=("control.v_ref", "line"), group=G)
cli("I03-axle-index-twice", ["simulate", "v.toml", "--out", "o"], group=G,
    files={"v.toml": LOCO + "\n[[axle]]\nindex = 3\ntrack.adhesion = \"dry\"\n"}, words=("index = 3", "twice"))
py("I04-matrix-base-label", """
from models import load_config
from models.analysis.matrix import base_description
d = base_description(load_config(R("foc.toml")))
if "line supply" in d or "field-oriented" not in d: wrong(d)
print(d)""", expect="run", group=G)
py("I05-matrix-short-t_k", """
from models import load_config
from models.analysis.paper import short_t_k_note
note = short_t_k_note(load_config(R("base.toml"), ["simulation.t_end=0.01"]))
if not note or "0.01" not in note: wrong(repr(note))
print(note)""", expect="run", group=G)
py("I06-allow_large-no", """
from models import load_config, simulate
simulate(load_config(R("base.toml"), ["simulation.t_end=0.001"]), allow_large="no", progress=False)""",
   words=("allow_large='no'", "True or False"), group=G)
cli("I07-detect-403MB", ["detect", "big.csv", "--out", "o"], setup=_sparse("big.csv", 403_000_000), group=G,
    words=("big.csv", "200 MB", "--allow-large"), timeout=60)
cli("I08-ctrl-c-simulate-rk4", ["simulate", "{runs}/base.toml", "--solver", "exudyn-rk4", "--no-plot",
                                "--allow-large", "--set", "simulation.t_end=1000", "--set",
                                "simulation.output_dt=0.002", "--out", "o"], group=G,
    sigint_on="exudyn-rk4 [", sigint_delay=2.0, expect_rc=130, words=("interrupted", "does not resume"),
    kept=("o/timeseries.csv", "o/summary.json"))
cli("I09-ctrl-c-simulate-ref", ["simulate", "{runs}/base.toml", "--no-plot", "--allow-large", "--set",
                                "simulation.t_end=1000", "--set", "simulation.output_dt=0.002", "--out", "o"],
    group=G, sigint_on="reference [", sigint_delay=2.0, expect_rc=130, words=("interrupted", "does not resume"),
    kept=("o/timeseries.csv", "o/summary.json"))
cli("I10-ctrl-c-paper", ["paper", "--jobs", "2", "--solver", "reference", "--out", "o"], group=G,
    sigint_on="paper [", sigint_delay=1.0, expect_rc=130, words=("paper does not resume",),
    kept=("o/variants/*/summary.json",))
for i, argv in enumerate([["sweep", "{runs}/locomotive_bobo.toml", "--param", "drivetrain.k2=1e7,2e7"],
                          ["stability", "{runs}/locomotive_bobo.toml"],
                          ["detect", "s.csv", "--config", "{runs}/locomotive_bobo.toml"],
                          ["paper", "--matrix", "--config", "{runs}/locomotive_bobo.toml"]]):
    cli(f"I{11 + i}-vehicle-to-{argv[0]}{'-config' if argv[0] == 'detect' else ''}", argv + ["--out", "o"],
        words=("[locomotive] is a section of a vehicle config",), group=G, files={"s.csv": signals_csv()})
cli("I15-csv-no-i_s_beta", ["detect", "s.csv", "--out", "o"], files={"s.csv": "t,i_s_alpha\n0,1\n0.001,2\n"},
    words=("i_s_beta",), group=G)
cli("I16-arrangement-10000", ["simulate", "v.toml", "--out", "o"], group=G,
    files={"v.toml": LOCO.replace("arrangement = \"Bo'Bo'\"", "arrangement = [10000]")},
    words=("locomotive.arrangement", "10000", "1..4 axles per bogie"), timeout=90)
cli("I17-twist0-1e300", ["simulate", "{runs}/base.toml", "--set", "initial.twist0=1e300", "--out", "o"],
    words=("initial.twist0", "1e+300", "0.1"), group=G)
cli("I18-megabyte-value", ["simulate", "big.toml", "--out", "o"], group=G, max_err_chars=1000,
    files={"big.toml": "[track]\nadhesion = \"" + "x" * 1_000_000 + "\"\n"}, words=("track.adhesion", "characters"))
cli("I19-dangling-symlink-out", ["simulate", "{runs}/base.toml", *SHORT, "--out", "dangling"], group=G,
    setup=_symlink("nowhere", "dangling"), words=("dangling", "symlink"))
py("I20-Track-patches-str", "from models.parameters import Track\nTrack(patches='wet')",
   words=("track.patches = 'wet'", "list of tables"), group=G)
py("I21-detect-band-str", """
import numpy as np
from models.analysis.detect import detect
t = np.arange(4096) / 2000.0
detect(t, np.cos(377 * t), np.sin(377 * t), band='20:400')""", words=("band='20:400'", "pair of numbers"), group=G)
py("I22-load_vehicle_config-123", "from models.vehicle import load_vehicle_config\nload_vehicle_config(123)",
   words=("load_vehicle_config", "123", "str"), group=G)
py("I23-read_signals-None", "from models.analysis.detect import read_signals\nread_signals(None)",
   words=("read_signals", "None"), group=G)
py("I24-simulate_vehicle-path", "from models.vehicle import simulate_vehicle\n"
   "simulate_vehicle('runs/locomotive_bobo.toml')", words=("simulate_vehicle", "load_vehicle_config"), group=G)
cli("I25-runup-over-result", ["runup", "{runs}/traxx_runup_1000t.toml", "--out", "o"], files=dict(EARLIER),
    keep=("o/summary.json",), words=("--force",), group=G)

from campaign_new import add_new  # noqa: E402  (the new cases, split off to keep each module short)
from campaign_faults import add_faults  # noqa: E402

add_new(cli, py, signals_csv, LOCO, BASE, EARLIER, SHORT, _readonly, _symlink)
add_faults(cli, Case, CASES)
