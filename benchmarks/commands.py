#!/usr/bin/env python3
"""Whole-command timings: what a user feels, startup, parsing and output included.

Runs each stplace command several times (output discarded) and prints the best and
median wall time and the peak resident memory of the process (from wait4, as GNU
`time -v` reports it), against issue 6's targets where it sets one.

    benchmarks/commands.py build/stplace [--repeat N] [--year]

--year adds the one-year, 10 s, 16-replication problem (50 million steps): an
`evaluate`, and an `optimize` of 200 evaluations that keeps every history in memory.
"""
import argparse
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PROBLEM = os.path.join(ROOT, "problems", "sso500_imager.json")
YEAR = ["--set", "simulation.duration_s=31536000", "--set", "simulation.step_s=10",
        "--set", "simulation.replications=16"]


def run_once(argv):
    start = time.perf_counter()
    with open(os.devnull, "wb") as null:
        p = subprocess.Popen(argv, stdout=null, stderr=null)
        _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"failed: {' '.join(argv)}")
    return wall, usage.ru_maxrss / 1024.0  # KiB -> MiB


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("stplace")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--year", action="store_true")
    a = ap.parse_args()
    cases = [
        ("evaluate, default problem (1 day, 10 s, 16 reps)", ["evaluate", PROBLEM], None),
        ("evaluate, 1 day at 1 s, 16 reps, 3 trackers", ["evaluate", PROBLEM, "--set", "simulation.step_s=1"], 0.090),
        ("map 5 deg, 1 day at 2 s, 8 reps",
         ["map", PROBLEM, "--grid-deg", "5", "--set", "simulation.step_s=2", "--set", "simulation.replications=8"], 0.25),
        ("map 1 deg, default problem", ["map", PROBLEM, "--grid-deg", "1"], None),
        ("optimize, default problem (2000 evaluations)", ["optimize", PROBLEM], None),
    ]
    if a.year:
        cases += [("evaluate, 1 year at 10 s, 16 reps (50.5 M steps)", ["evaluate", PROBLEM] + YEAR, None),
                  ("optimize 200 evaluations, 1 year at 10 s, 16 reps", ["optimize", PROBLEM, "--max-evals", "200"] + YEAR, None)]
    print(f"{'command':55s} {'best s':>8s} {'median s':>9s} {'peak MiB':>9s}  target")
    for name, args, target in cases:
        repeat = 1 if "optimize" in args[0] or "year" in name else a.repeat
        runs = [run_once([a.stplace] + args) for _ in range(repeat)]
        walls = [w for w, _ in runs]
        peak = max(m for _, m in runs)
        verdict = ""
        if target is not None:
            verdict = f"< {target:g} s: {'met' if min(walls) < target else 'NOT met'}"
        print(f"{name:55s} {min(walls):8.3f} {statistics.median(walls):9.3f} {peak:9.1f}  {verdict}", flush=True)


if __name__ == "__main__":
    main()
