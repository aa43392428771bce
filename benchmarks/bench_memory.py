#!/usr/bin/env python3
"""A run's peak memory against the estimate that admits it.

    python benchmarks/bench_memory.py [--durations 100,300]

Runs ``scripts/run_diagram.py`` (PD on rigid2, compiled and on the Python
systems, and on flex2 compiled; with and without plots; flex2's Python
systems take minutes per 100 s) in a fresh interpreter each,
at two durations, and reads the process's own peak resident memory
(benchmarks/peak_memory.py). Prints
per case the peak at each duration, the growth per logged number (8
bytes per channel and sample, channels counted as
drake_flex.app.flags.log_memory counts them), and the estimate's own
growth and start (PEAK_PER_LOGGED, BASE_MEMORY), so that the estimate is
seen to cover the run.
"""

import argparse
import os
from pathlib import Path
import subprocess
import sys
import tempfile

from drake_flex.app.flags import BASE_MEMORY, PEAK_PER_LOGGED, log_memory
from drake_flex.base import interrupts
from drake_flex.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]


def peak(args: list[str]) -> int:
    """The peak resident memory [bytes] of one run of run_diagram.py."""
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "peak_memory.py"),
         str(ROOT / "scripts" / "run_diagram.py"), *args], cwd=ROOT,
        capture_output=True, text=True, check=True,
        env=dict(os.environ, MPLBACKEND="Agg"))
    return int(proc.stdout.split("PEAK")[-1].split("STATUS")[0])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--durations", default="100,300")
    args = parser.parse_args(argv)
    short, long = (float(d) for d in args.durations.split(","))
    print(f"estimate: {BASE_MEMORY / 2**20:.0f} MiB + "
          f"{PEAK_PER_LOGGED[True]} (plots) or {PEAK_PER_LOGGED[False]} "
          "per logged number")
    print(f"{'case':34s} {'peak short':>11s} {'peak long':>10s} "
          f"{'per number':>11s} {'estimate long':>14s}")
    for plant, fast in (("rigid2", True), ("rigid2", False),
                        ("flex2", True)):
        for plots in (True, False):
            peaks = []
            for duration in (short, long):
                with tempfile.TemporaryDirectory() as tmp:
                    peaks.append(peak(
                        ["--plant", plant, "--ctrl", "pd", "--set",
                         f"duration={duration}", "--set",
                         f"fast_path={str(fast).lower()}", "--out",
                         str(Path(tmp) / "run")] +
                        ([] if plots else ["--no-plots"])))
            s = Scenario.for_plant(plant, "pd")
            s.duration = short
            low = log_memory(s, plots)
            s.duration = long
            high = log_memory(s, plots)
            numbers = (high - low) / PEAK_PER_LOGGED[plots] / 8.0
            label = (f"{plant}, {'compiled' if fast else 'Python'}, "
                     f"{'plots' if plots else 'no plots'}")
            print(f"{label:34s} {peaks[0] / 2**20:9.0f} M "
                  f"{peaks[1] / 2**20:8.0f} M "
                  f"{(peaks[1] - peaks[0]) / numbers / 8.0:11.2f} "
                  f"{high / 2**20:12.0f} M", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(interrupts.entry_point("bench_memory")(main)())
