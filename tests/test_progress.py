"""The progress lines (issue 24 item 2): the time left is right within a factor of 2 once 10 % of the work is
done, for a constant rate, for a run whose first step waits for a compilation, and for a slow start; a
kernel's first compilation is announced before it starts. A fake clock stands for time; the truth is the
time the fake work still takes."""
import io
import re

import pytest

from models.analysis.study import StudyProgress
from models.results import Progress, TimeLeft


class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def schedule(total, step, seconds_per_unit, wait_first=0.0, slow_until=0.0, slow_factor=1.0):
    """[(time at which ``done`` units are done, done)] of work done ``step`` units at a time: ``wait_first``
    seconds before any (a compilation), the first ``slow_until`` units ``slow_factor`` times slower."""
    t, done, out = wait_first, 0, []
    while done < total:
        n = min(step, total - done)
        slow = sum(1 for u in range(done, done + n) if u < slow_until)
        t += seconds_per_unit * (n - slow + slow_factor * slow)
        done += n
        out.append((t, done))
    return out


CASES = {
    "constant rate": dict(),
    "a 30 s compilation before the first step": dict(wait_first=30.0),
    "the first 5 % four times slower": dict(slow_until=50, slow_factor=4.0),
    "both": dict(wait_first=30.0, slow_until=50, slow_factor=4.0),
}


@pytest.mark.parametrize("case", CASES)
def test_time_left_is_within_2x_of_the_truth_after_10_percent(case):
    total = 1000
    events = schedule(total, 10, 0.01, **CASES[case])
    end = events[-1][0]
    clock = FakeClock()
    left = TimeLeft(total, clock)
    checked = 0
    for t, done in events:
        clock.now = t
        left.record(done)
        if 0.1 * total <= done < total:
            truth = end - t
            est = left.seconds_left()
            assert truth / 2 <= est <= 2 * truth, (done, est, truth)
            checked += 1
    assert checked == 90
    assert left.seconds_left() == 0.0


def test_the_old_estimate_fails_the_compilation_case():
    """The estimate from the whole elapsed time (before this issue) is 31 times too long at 10 % after a 30 s
    compilation: the case above can fail."""
    events = schedule(1000, 10, 0.01, wait_first=30.0)
    t, done = next(e for e in events if e[1] == 100)
    old = t / (done / 1000) - t
    assert old > 2 * (events[-1][0] - t)


def test_the_progress_line_prints_that_time_left():
    clock, stream = FakeClock(), io.StringIO()
    bar = Progress("reference", 1000, stream=stream, clock=clock)
    events = schedule(1000, 10, 0.01, wait_first=30.0)
    for t, done in events:
        clock.now = t
        bar.update(done)
    printed = [(float(m.group(1)), float(m.group(2)), float(m.group(3))) for m in
               re.finditer(r"([\d.]+)%\s+([\d.]+) s, ~\s*([\d.]+) s left", stream.getvalue())]
    late = [(pct, elapsed, eta) for pct, elapsed, eta in printed if 10 <= pct < 100]
    assert len(late) >= 8  # a line per 10 % on a stream that is not a terminal
    for pct, elapsed, eta in late:
        truth = events[-1][0] - elapsed
        assert truth / 2 <= eta <= 2 * truth, (pct, eta, truth)


def test_a_study_whose_workers_start_slowly_is_estimated_from_its_recent_rate():
    """10 variants of 1 s each on one worker that takes 20 s to start: after 2 variants the old estimate said
    88 s left, the truth is 8 s."""
    clock, stream = FakeClock(), io.StringIO()

    class Done:
        name, ok = "v", True

    bar = StudyProgress("sweep", 10, stream=stream, clock=clock)
    for k in range(1, 10):
        clock.now = 20.0 + k
        bar.step(Done())
        if k >= 2:
            truth = 10 - k
            assert truth / 2 <= bar.left.seconds_left() <= 2 * truth


def test_a_first_compilation_is_announced_before_it_and_not_again(tmp_path, monkeypatch):
    from models import compiling
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(compiling, "_LOADED", set())
    stream = io.StringIO()
    seen = []

    def run():  # stands for a kernel: the notice must be written before it is called
        seen.append(stream.getvalue())

    with compiling.compile_notice(run, lambda: "combination A", "reference", stream=stream):
        run()
    assert "compiling (first use of this combination" in seen[0]
    assert "kernel ready after" in stream.getvalue()
    compiling._LOADED.clear()  # a new process: the marker says the cache holds it
    stream.seek(0), stream.truncate()
    with compiling.compile_notice(run, lambda: "combination A", "reference", stream=stream):
        run()
    assert stream.getvalue() == ""
    with compiling.compile_notice(run, lambda: "combination B", "reference", stream=stream, enabled=False):
        run()
    assert stream.getvalue() == ""


def test_a_long_csv_write_has_a_progress_line_and_the_same_file(tmp_path, monkeypatch):
    import numpy as np

    from models import output
    from models.timeseries import COLUMNS, TimeSeries
    ts = TimeSeries(np.random.default_rng(1).random((20000, len(COLUMNS))))
    ts.write_csv(tmp_path / "plain.csv")
    monkeypatch.setattr(output, "LONG_WRITE_VALUES", 1000)
    stream = io.StringIO()
    output.write_series(ts, tmp_path / "timeseries.csv", stream=stream, poll=0.01)
    assert "writing timeseries.csv (20000 rows" in stream.getvalue()
    assert "100.0%" in stream.getvalue()
    assert (tmp_path / "timeseries.csv").read_bytes() == (tmp_path / "plain.csv").read_bytes()
