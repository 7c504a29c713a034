"""The exudyn-rk4 cost per simulated second of a vehicle with 1, 2, 4 and 6 drives (issue 12), in one run.

    python benchmarks/bench_vehicle.py [--repeat 5] [--t-end 2] [--load-transfer]

Each vehicle is ``models.vehicle.add_vehicle`` with the base drive on every axle (Polach's dry law, creep
relaxation, rolling start at 6 m/s): one axle, one two-axle bogie, Bo'Bo' and Co'Co'. Prints the median wall
time per simulated second (integration only: ``SimulationResult.wall_time``; rounds interleaved so that
machine noise hits every case alike), the cost per drive and its ratio to n × the one-drive cost (target: at
most 1.15).
"""
import argparse
import os
import statistics

from models.vehicle import simulate_vehicle, vehicle_from_dict

CASES = {1: [1], 2: [2], 4: "Bo'Bo'", 6: "Co'Co'"}


def vehicle(arrangement, t_end, load_transfer):
    return vehicle_from_dict({
        "locomotive": {"arrangement": arrangement, "car_body_mass": 56e3, "bogie_mass": 15e3,
                       "resistance_a": 3000.0, "load_transfer": load_transfer},
        "track": {"V": 6.0, "adhesion": "polach-dry", "relaxation_length": 0.005},
        "initial": {"state": "rolling"},
        "simulation": {"t_end": t_end, "h": 1e-4, "output_dt": 5e-4}})


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--load-transfer", action="store_true", help="with the axle-load transfer (a Python pre-step)")
    args = ap.parse_args()
    cases = {n: vehicle(a, args.t_end, args.load_transfer) for n, a in CASES.items()}
    simulate_vehicle(vehicle([1], 0.01, False), "exudyn-rk4")  # warm up
    times = {n: [] for n in cases}
    for _ in range(args.repeat):
        for n, v in cases.items():
            times[n].append(simulate_vehicle(v, "exudyn-rk4").wall_time / args.t_end)
    print(f"cores: {os.cpu_count()}; exudyn-rk4, {args.t_end:g} s simulated at h = 1e-4, median of {args.repeat} "
          f"interleaved rounds{', with load transfer' if args.load_transfer else ''}")
    print(f"{'drives':>6s} {'s per sim. s':>13s} {'per drive':>10s} {'/ (n x one drive)':>18s}")
    one = statistics.median(times[1])
    for n in cases:
        m = statistics.median(times[n])
        print(f"{n:6d} {m:13.4f} {m / n:10.4f} {m / (n * one):18.3f}")


if __name__ == "__main__":
    main()
