#!/usr/bin/env python3
"""Throughput of a sweep: the 200-run flex2 payload Monte Carlo
(diagrams/sweeps/flex2_payload.yaml), serial against all cores, in one run.

    python benchmarks/bench_sweep.py [--runs 200] [--workers N] [--dask]

Prints runs per second for each executor and the speed-up over serial,
and checks that every executor gave the same metrics. Process start-up
(spawning the workers, importing Drake) is inside the parallel figure.
Every run of this sweep has its own payload; the runs differ only in
their numbers, so they share one native module (its numbers are a
parameter vector): each executor starts from an empty module cache and
each process compiles it once inside its figure. A last serial run with
the casadi backend (no compiler: CasADi and CVODES) is the peer.
"""

import argparse
import dataclasses
import os
import tempfile
import time

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from drake_flex.app.sweep import run_sweep
from drake_flex.app.sweep_jobs import load_sweep
from drake_flex.scenario import Scenario
from drake_flex.scenario.catalog import scenario_dir

# the entries that say who integrated a run, not what it gave
WHO = ("backend", "backend_choice", "fast_path_fallback", "integrator")


def _largest_difference(a: list, b: list) -> tuple[float, dict]:
    """Largest relative difference between two runs' numeric metrics, and
    how many runs differ in each other entry (status, a settling time
    found by one run and not the other, ...)."""
    worst, other = 0.0, {}
    for (status_a, ma), (status_b, mb) in zip(a, b, strict=True):
        ma, mb = ({k: v for k, v in m.items() if k not in WHO}
                  for m in (ma, mb))
        if status_a != status_b or ma.keys() != mb.keys():
            other["status or keys"] = other.get("status or keys", 0) + 1
            continue
        for key, value in ma.items():
            x = np.ravel(np.asarray(value, dtype=object))
            y = np.ravel(np.asarray(mb[key], dtype=object))
            for u, v in zip(x, y, strict=True):
                numbers = all(isinstance(w, (int, float)) and
                              not isinstance(w, bool) for w in (u, v))
                if numbers and u != v:
                    worst = max(worst, abs(u - v) / max(abs(u), 1e-12))
                elif not numbers and u != v:
                    other[key] = other.get(key, 0) + 1
    return worst, other


def _casadi(job) -> str:
    """The job's scenario on the casadi backend (no compiler)."""
    scenario = yaml_load_typed(schema=Scenario, data=job.scenario_yaml)
    scenario.fast_path_backend = "casadi"
    return yaml_dump_typed(scenario, schema=Scenario)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--dask", action="store_true", help="also time a Dask "
                    "LocalCluster")
    args = ap.parse_args()
    _, jobs = load_sweep(scenario_dir() / "sweeps" / "flex2_payload.yaml")
    jobs = jobs[: args.runs]
    executors = ["serial", "processes"] + (["dask"] if args.dask else []) \
        + ["serial (casadi backend)"]
    print(f"{len(jobs)} runs of flex2 + ct (2 s each), {os.cpu_count()} "
          f"cores, {args.workers} workers")
    print(f"{'executor':10} {'wall [s]':>9} {'runs/s':>8} {'speed-up':>9}")
    base, reference = None, None
    for executor in executors:
        run_jobs = jobs
        if "casadi" in executor:
            run_jobs = [dataclasses.replace(j, scenario_yaml=_casadi(j))
                        for j in jobs]
        with tempfile.TemporaryDirectory() as cache:
            os.environ["DRAKE_FLEX_CACHE"] = cache  # workers inherit it
            start = time.perf_counter()
            records = run_sweep(run_jobs, executor.split()[0], args.workers)
            wall = time.perf_counter() - start
        del os.environ["DRAKE_FLEX_CACHE"]
        metrics = [(r["status"], {k: v for k, v in r["metrics"].items()
                                  if k not in ("backend", "integrator")})
                   for r in records]
        reference = reference or metrics
        if metrics == reference:
            same = "same metrics"
        else:  # another backend: the same to round-off, not bit for bit
            worst, other = _largest_difference(reference, metrics)
            same = f"metrics within {worst:.1e} (relative) of the first"
            if other:
                same += "; differing in " + ", ".join(
                    f"{key} ({n} runs)" for key, n in other.items())
        base = base or wall
        print(f"{executor:10} {wall:9.1f} {len(jobs) / wall:8.2f} "
              f"{base / wall:9.2f}  {same}")


if __name__ == "__main__":
    main()
