"""The bad-input and fault campaign of issue 24, rerun as a whole (not a test: it takes minutes).

Every case (``benchmarks/campaign_cases.py``) is a CLI command (``python -m models.cli ...``) or a Python
API call, each in its own subprocess, in its own scratch folder, with a timeout. Its outcome is classified
from what is seen:

- ``hang``: still running at the timeout (it is killed with its process group);
- ``traceback``: a Python traceback on stderr, or an internal exception type (AttributeError, KeyError, ...)
  from the API;
- ``lost``: a file that was to be kept (an earlier result, the rows computed before Ctrl-C) is gone or changed;
- ``late``: a refusal after more than 60 s (``LATE_S``): it could have come before the work;
- ``silently wrong``: a case that must be refused or warned of ran with exit 0 and no warning, or a Python
  case's own check of the result failed;
- ``unclear``: refused, but the message lacks the words the case requires (the key, the value, what is
  allowed), or is longer than the case allows;
- ``orphans``: a process of the command (a pool or Dask worker) alive 5 s after the command left;
- ``clear``: refused or warned of, with every required word;
- ``valid and fine``: a valid request that ran.

    python benchmarks/campaign.py                      # every case, a markdown table and the counts
    python benchmarks/campaign.py --only 'detect|D0'   # the cases whose id or command matches
    python benchmarks/campaign.py --write              # also write docs/campaign.md
"""
from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from campaign_cases import CASES, Case  # noqa: E402
from campaign_faults import default_sigint  # noqa: E402

LATE_S = 60.0
TRACEBACK = "Traceback (most recent call last)"
INTERNAL = ("AttributeError", "KeyError", "IndexError", "NameError", "UnboundLocalError", "RecursionError",
            "SystemError", "ZeroDivisionError", "NotImplementedError", "StopIteration", "AssertionError")

#: The wrapper of a Python case: its code is argv[1]; an exception is printed as one "error:" line, an
#: internal one with its traceback; warnings as "warning:" lines.
PRELUDE = f"""
import os, sys, warnings, traceback
RUNS = {str(ROOT / 'runs')!r}
def R(name):
    return os.path.join(RUNS, name)
def wrong(text):
    print("WRONG: " + text, file=sys.stderr)
    sys.exit(5)
def _show(message, category, filename, lineno, file=None, line=None):
    print(f"warning: {{category.__name__}}: {{message}}", file=sys.stderr)
warnings.showwarning = _show
warnings.simplefilter("always")
try:
    exec(compile(sys.argv[1], "<case>", "exec"), {{"R": R, "wrong": wrong, "__name__": "__case__"}})
except SystemExit:
    raise
except BaseException as exc:
    if type(exc).__name__ in {INTERNAL!r}:
        traceback.print_exc()
        sys.exit(4)
    print(f"error: {{type(exc).__name__}}: {{exc}}", file=sys.stderr)
    sys.exit(3)
print("ok")
"""


def command(case: Case, folder: Path) -> list:
    def fill(s):
        return s.replace("{runs}", str(ROOT / "runs")).replace("{d}", str(folder))
    if case.kind == "py":
        return [sys.executable, "-c", PRELUDE, fill(case.code)]
    return [sys.executable, "-m", "models.cli", *[fill(a) for a in case.argv]]


def run_case(case: Case, scratch: Path) -> dict:
    """Set up ``case`` in its own folder, run it, and classify its outcome."""
    folder = scratch / case.id
    folder.mkdir(parents=True)
    for name, content in case.files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
    if case.setup:
        case.setup(folder)
    before = {k: (folder / k).read_bytes() for k in case.keep if (folder / k).is_file()}
    if case.runner:  # a case of several commands (Dask faults): its own function classifies
        t0 = time.monotonic()
        outcome, message = case.runner(case, folder, lambda argv, **kw: launch(argv, folder, **kw))
        return dict(case=case, outcome=outcome, message=message, seconds=time.monotonic() - t0)
    rc, out, err, seconds, timed_out, survivors = launch(command(case, folder), folder, timeout=case.timeout,
                                                         sigint_on=case.sigint_on, sigint_delay=case.sigint_delay)
    outcome, message = classify(case, folder, rc, out, err, seconds, timed_out, before)
    if survivors and outcome in ("clear", "valid and fine"):
        outcome, message = "orphans", f"{survivors} processes of the command alive 5 s after it left; {message}"
    return dict(case=case, outcome=outcome, message=message, seconds=seconds, rc=rc)


def launch(cmd, folder, timeout=300.0, sigint_on=None, sigint_delay=0.0):
    """Run ``cmd`` in ``folder`` in its own process group; with ``sigint_on``, send SIGINT to the group (as
    a terminal's Ctrl-C) ``sigint_delay`` s after that text appears on stderr (or at the delay from the start
    when it is ""). Returns (rc, stdout, stderr, seconds, timed_out)."""
    if cmd and cmd[0] not in (sys.executable,) and not cmd[0].startswith("/"):
        cmd = [sys.executable, "-m", "models.cli", *cmd]
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONUNBUFFERED="1", COLUMNS="120")
    out_path, err_path = folder / ".stdout", folder / ".stderr"
    with open(out_path, "wb") as fo, open(err_path, "wb") as fe:
        t0 = time.monotonic()
        proc = subprocess.Popen(cmd, cwd=folder, env=env, stdout=fo, stderr=fe, stdin=subprocess.DEVNULL,
                                start_new_session=True, preexec_fn=default_sigint)
        timed_out, sent = False, sigint_on is None
        seen_at = None
        while proc.poll() is None:
            now = time.monotonic()
            if now - t0 > timeout:
                timed_out = True
                break
            if not sent:
                if seen_at is None and (sigint_on == "" or sigint_on in err_path.read_text(errors="replace")):
                    seen_at = now
                if seen_at is not None and now - seen_at >= sigint_delay:
                    os.killpg(proc.pid, signal.SIGINT)
                    sent = True
                    timeout = min(timeout, now - t0 + 120.0)  # after Ctrl-C: 120 s to leave, else a hang
            time.sleep(0.1)
        seconds = time.monotonic() - t0
        if proc.poll() is None:
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except OSError:
                pass
            proc.wait()
            survivors = 0
        else:  # no process of the group may outlive the command (pool or Dask workers) by more than 5 s
            from campaign_faults import group_pids
            deadline = time.monotonic() + 5.0
            while group_pids(proc.pid) and time.monotonic() < deadline:
                time.sleep(0.1)
            survivors = len(group_pids(proc.pid))
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except OSError:
                pass
    return (proc.returncode, out_path.read_text(errors="replace"), err_path.read_text(errors="replace"),
            seconds, timed_out, survivors)


def classify(case, folder, rc, out, err, seconds, timed_out, before):
    lines = [ln.strip() for ln in err.splitlines()]
    first = next((ln for ln in lines if re.match(r"(wheelset-drive: )?error:|WRONG|usage:", ln)), "")
    first = first or next((ln for ln in lines if re.match(r"(wheelset-drive: )?(warning:|.*interrupted)", ln)), "")
    first = first or (err.strip().splitlines() or out.strip().splitlines() or [""])[-1].strip()
    if timed_out:
        return "hang", f"still running after {seconds:.0f} s"
    for name, data in before.items():
        path = folder / name
        if not path.is_file() or path.read_bytes() != data:
            return "lost", f"{name} was replaced or removed; {first}"
    for name in case.kept:
        if not list(folder.glob(name)):
            return "lost", f"nothing matches {name} after the command; {first}"
    if case.sigint_on is not None and "nothing partial is kept" in err:
        written = [p.name for p in folder.glob("o/*")]
        if written:
            return "unclear", f"says nothing partial is kept, but o/ holds {written[:4]}"
    if TRACEBACK in err or rc == 4:
        last = [ln for ln in err.splitlines() if ln.strip()][-1:] or [""]
        return "traceback", last[0].strip()
    if rc == 5:
        return "silently wrong", first
    text = (out + "\n" + err).lower()
    named = all(w.lower() in text for w in case.words)
    if case.max_err_chars and len(err) > case.max_err_chars:
        return "unclear", f"stderr has {len(err)} characters (allowed {case.max_err_chars}); {first[:120]}"
    if case.expect_rc is not None and rc != case.expect_rc:
        return ("silently wrong" if rc == 0 else "unclear"), f"exit {rc}, expected {case.expect_rc}; {first}"
    if case.expect == "run":
        return ("valid and fine", first) if rc == 0 and named else ("unclear", f"exit {rc}; {first}")
    if rc == 0 and case.expect == "refuse" and not (case.warn_ok and "warning" in text and named):
        return "silently wrong", f"exit 0; {first}"
    if rc == 0 and case.expect == "warn" and not ("warning" in text and named):
        return "silently wrong", f"exit 0 without the warning; {first}"
    if rc == 0 and case.expect == "any" and not (case.words and "warning" in text):
        return "valid and fine", first
    if not named:
        missing = [w for w in case.words if w.lower() not in text]
        return "unclear", f"lacks {missing}; {first}"
    if rc != 0 and seconds > LATE_S and case.sigint_on is None:  # a Ctrl-C case's time is the work before it
        return "late", f"refused after {seconds:.0f} s; {first}"
    return "clear", first


def table(results) -> str:
    lines = ["| case | command | outcome | s | first message line |", "|---|---|---|---|---|"]
    for r in results:
        c = r["case"]
        shown = c.shown()
        cell = r["message"].replace("|", "\\|").replace("\n", " ")
        cell = cell if len(cell) <= 200 else cell[:197] + "..."
        lines.append(f"| {c.id} | `{shown}` | {r['outcome']} | {r['seconds']:.1f} | {cell} |")
    return "\n".join(lines)


def summary(results) -> str:
    groups = sorted({r["case"].group for r in results})
    counts = {g: Counter(r["outcome"] for r in results if r["case"].group == g) for g in groups}
    total = Counter(r["outcome"] for r in results)
    order = ["clear", "valid and fine", "unclear", "late", "silently wrong", "lost", "hang", "traceback", "orphans"]
    order += sorted(set(total) - set(order))
    lines = ["| outcome | " + " | ".join(groups) + " | all |", "|---|" + "---|" * (len(groups) + 1)]
    for o in order:
        if total[o]:
            lines.append(f"| {o} | " + " | ".join(str(counts[g][o]) for g in groups) + f" | {total[o]} |")
    lines.append("| **cases** | " + " | ".join(str(sum(counts[g].values())) for g in groups) + f" | {len(results)} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", help="a regular expression: the cases whose id or command matches")
    ap.add_argument("--scratch", help="the scratch folder (default: a new temporary folder)")
    ap.add_argument("--write", action="store_true", help="write the table to docs/campaign.md")
    args = ap.parse_args(argv)
    cases = [c for c in CASES if not args.only or re.search(args.only, c.id + " " + c.shown())]
    scratch = Path(args.scratch or tempfile.mkdtemp(prefix="campaign-"))
    scratch.mkdir(parents=True, exist_ok=True)
    print(f"{len(cases)} cases in {scratch}", file=sys.stderr)
    results, t0 = [], time.monotonic()
    for k, case in enumerate(cases):
        r = run_case(case, scratch)
        results.append(r)
        print(f"[{k + 1}/{len(cases)}] {case.id}: {r['outcome']} ({r['seconds']:.1f} s) {r['message'][:100]}",
              file=sys.stderr, flush=True)
    wall = time.monotonic() - t0
    text = (f"{len(results)} cases in {wall:.0f} s, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
            f"load {os.getloadavg()[0]:.1f}\n\n" + summary(results) + "\n\n" + table(results) + "\n")
    print(text)
    if args.write:
        doc = ROOT / "docs" / "campaign.md"
        doc.write_text("# The bad-input and fault campaign (issue 24)\n\nWritten by `python benchmarks/campaign.py "
                       "--write` (the outcomes: its module docstring; the summary and the cases not clear: "
                       "docs/hardening.md).\n\n" + text)
    bad = [r for r in results if r["outcome"] not in ("clear", "valid and fine")]
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
