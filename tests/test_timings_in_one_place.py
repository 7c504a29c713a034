"""Timings are quoted in one place (issue 24, item 3): ``docs/performance.md``. The README and the other docs
link there and quote no wall or CPU time, speed ratio or throughput of their own; physics stays where it is
(frequencies, growth rates, rise times, time constants, T_s, t_end, simulated durations).

The patterns name a time as timings are written: with "wall" or "CPU", "per simulated second", "× real
time", "took ...", a throughput, a test module's or a scenario's minutes, a benchmark script named beside a
figure. A physics time ("1 s simulated", "t_end = 1 s", "T_s = 2 ms", "rise 4.35 ms", "after 0.13 s") has none
of these; ``test_the_patterns_flag_timings_and_leave_physics`` holds examples of both."""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PLACE = ROOT / "docs" / "performance.md"
#: Written by a script and quoting the program's own messages verbatim (benchmarks/campaign.py --write).
VERBATIM = {ROOT / "docs" / "campaign.md"}

NUM = r"(?<![\d.])\d+(?:\.\d+)?"  # a whole number: not the "3" of "1.3"
TIME = r"(?:s|ms|µs|us|min|h)"
TIMING = [re.compile(p) for p in (
    rf"{NUM}\s*{TIME}\s+(?:wall|CPU)\b",                                    # 36.8 s wall, 10.1 s CPU
    r"\bCPU s\b|\bs CPU\b",                                                  # CPU s per simulated s
    rf"{NUM}\s*(?:s|ms|µs|us)\s+per\s+(?:simulated|RK4 step|step|point|call|variant|speed|new parameter)",
    rf"{NUM}\s*[×x]\s*(?:real[- ]time|faster|slower)\b",                     # 266× real time
    rf"(?<!≤ )(?<!≤){NUM}\s*×\s*(?:the\s+)?`?(?:run time|the 1D|1D|the reference|--jobs|line\b|linear\b|the former"
    r"|the linear one|the C\+\+|one on a)",                                 # 2.3× the run time, 0.96× line
    rf"\b(?:took|takes|take|taking|ran in|runs in|finished in)\s+(?:about\s+|≈\s*|~\s*)?{NUM}\s*{TIME}\b",
    rf"{NUM}\s*(?:variants|runs|points|steps)/s\b",                          # 215 variants/s
    rf"(?<!estimated ){NUM}\s*min\b",                                        # ≈ 35 min, after 50 min
    r"benchmarks/(?:bench_\w+|floor|profile_exudyn|performance)\.py[^\n]*\d",  # a timing benchmark's figures
    rf"\bcompil\w*\b[^.\n]{{0,40}}?(?:about|≈|~)\s*{NUM}\s*(?:s\b|×)|{NUM}\s*s\s+(?:numba\s+)?compil",
    rf"\b(?:compile|run|wall|CPU)[ -]times?\b[^.\n]{{0,30}}?{NUM}\s*(?:×|s\b|ms\b)",
    rf"\b{NUM}\s+tests?\b[^)\n]{{0,12}}?{NUM}\s*{TIME}\b",                     # 46 tests, ≈ 11 s
    rf"{NUM}\s*{TIME}\b[^.\n]{{0,40}}\b(?:loaded|shared|idle|quiet)\b",       # 885 s on the loaded machine
)]


def timing_lines(text):
    """(line number, line) of each line of ``text`` that quotes a timing."""
    return [(n, line) for n, line in enumerate(text.splitlines(), 1) if any(p.search(line) for p in TIMING)]


def test_no_doc_but_performance_md_quotes_a_timing():
    found = []
    for path in [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md")):
        if path == PLACE or path in VERBATIM:
            continue
        found += [f"{path.relative_to(ROOT)}:{n}: {line.strip()[:120]}"
                  for n, line in timing_lines(path.read_text(encoding="utf-8"))]
    assert not found, ("timings belong in docs/performance.md (\"Engineering measurements\"); link there instead:\n"
                       + "\n".join(found))


def test_the_patterns_flag_timings_and_leave_physics():
    timings = [
        "36.8 s wall for 240 s simulated", "191.7 s wall, 92.5 s CPU", "| CPU s per simulated s |",
        "0.00593 s per simulated second", "Cost: about 12 ms per speed and axle", "0.038 s (266× real time)",
        "at about 2.3× the run time", "0.0089 (0.96× line)", "one worker costs 1.38× `--jobs 1`",
        "took 20.0 s against main's 21.2 s", "One call takes 0.38 ms.", "2.38 s: 215 variants/s",
        "(runs/foc_active_damping.toml, ≈ 1 min;", "it had not finished after 50 min",
        "`python benchmarks/bench_foc.py`, 2 s simulated", "a compilation of its own, about 50 s on first use",
        "compiling (first use of this combination, about 10 s on an idle machine", "46 tests, ≈ 11 s",
        "(885 s on the loaded machine)", "which runs in about 3 s", "an added drive costs 1.2–1.4× one on a `Node1D`",
        "the combinations' compile time rose 3–4×", "takes 2 ms after a ≈ 1.3 s numba compile",
    ]
    physics = [
        "1 s simulated at h = 1e-4", "simulation.t_end = 1 s", "T_s = 2 ms: +65 1/s at 217 Hz",
        "torque rise 10–90 % 4.35 ms, t63 2.66 ms", "at 0.13 s after the entry, 2.24× the contaminated peak's",
        "(≤ 1.3× the 1D cost per drive, linear within 15 %)", "the first ~0.1 s is", "a 10 s run of the base case",
        "20× the next line", "30× the operating current", "rise 10–90 motulator / ours [ms]",
        "python benchmarks/detect_accuracy.py --seeds 10", "the kick dies in about 20 ms",
        "| `checks.MAX_RUN_SECONDS` (one run's estimated wall time) | 1 h | `--allow-large` |",
        "wall time, solver, steps, twist amplitude", "the speed PI holding 6 m/s from about 5.5 s",
        "compile or load; a load that takes longer than 3 s is reported too", "(1e8 rows, estimated 35 min)",
    ]
    assert [t for t in timings if not timing_lines(t)] == []
    assert [p for p in physics if timing_lines(p)] == []


def _anchor(heading):
    """GitHub's anchor of a markdown heading: lower case, punctuation dropped, spaces as hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_every_link_into_performance_md_names_one_of_its_sections():
    anchors = {_anchor(line.lstrip("#")) for line in PLACE.read_text(encoding="utf-8").splitlines()
               if line.startswith("#")}
    broken = []
    for path in [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md")):
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            broken += [f"{path.relative_to(ROOT)}:{n}: #{a}" for a in re.findall(r"performance\.md#([\w-]+)", line)
                       if a not in anchors]
    assert len(anchors) > 10 and not broken, broken
