"""Cost of the sampled current loop's pre-run check (``models.steady_state_sampled.check_current_loop``), which
runs before every FOC run: uncached (a new parameter set) and cached (the same set again), medians of 5, after
one warm-up call that loads the compiled kernel. Usage: python benchmarks/bench_current_loop_check.py"""
import platform
import statistics
import time

from models.parameters import load_config
from models import steady_state_sampled as sss


def median_time(fn, rounds=5):
    times = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    p = load_config("runs/foc.toml")
    sss.check_current_loop(p)  # warm-up: the kernel compiled or loaded
    def uncached():
        sss._LOOP.clear()
        sss.check_current_loop(p)
    print(f"{platform.node()} {time.strftime('%Y-%m-%d')}, runs/foc.toml:")
    print(f"  check, uncached: {median_time(uncached):.3f} s")
    print(f"  check, cached:   {1e6 * median_time(lambda: sss.check_current_loop(p)):.0f} us")
    bad = load_config("runs/foc.toml", ["supply.T_s=0.01", "supply.alpha_c=50"])
    def refusal():
        sss._LOOP.clear()
        try:
            sss.check_current_loop(bad)
        except ValueError:
            pass
    print(f"  refusal of T_s = 0.01 s, alpha_c = 50 (with the search for the allowed range): "
          f"{median_time(refusal, 3):.2f} s")


if __name__ == "__main__":
    main()
