#!/usr/bin/env python3
"""Throughput of a sweep: the 200-run flex2 payload Monte Carlo
(diagrams/sweeps/flex2_payload.yaml), serial against all cores, in one run.

    python benchmarks/bench_sweep.py [--runs 200] [--workers N] [--dask]

Prints runs per second for each executor and the speed-up over serial,
and checks that every executor gave the same metrics. Process start-up
(spawning the workers, importing Drake) is inside the parallel figure.
"""

import argparse
import os
import time

from drake_flex.catalog import scenario_dir
from drake_flex.sweep import load_sweep, run_sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--dask", action="store_true", help="also time a Dask "
                    "LocalCluster")
    args = ap.parse_args()
    _, jobs = load_sweep(scenario_dir() / "sweeps" / "flex2_payload.yaml")
    jobs = jobs[: args.runs]
    executors = ["serial", "processes"] + (["dask"] if args.dask else [])
    print(f"{len(jobs)} runs of flex2 + ct (2 s each), {os.cpu_count()} "
          f"cores, {args.workers} workers")
    print(f"{'executor':10} {'wall [s]':>9} {'runs/s':>8} {'speed-up':>9}")
    base, reference = None, None
    for executor in executors:
        start = time.perf_counter()
        records = run_sweep(jobs, executor, args.workers)
        wall = time.perf_counter() - start
        metrics = [(r["status"], r["metrics"]) for r in records]
        reference = reference or metrics
        same = "same metrics" if metrics == reference else "METRICS DIFFER"
        base = base or wall
        print(f"{executor:10} {wall:9.1f} {len(jobs) / wall:8.2f} "
              f"{base / wall:9.2f}  {same}")


if __name__ == "__main__":
    main()
