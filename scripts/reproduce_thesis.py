#!/usr/bin/env python3
"""Reproduce the thesis's tables; write report.md and report.json.

    python scripts/reproduce_thesis.py [--out results/thesis]
        [--tables 3-1,3-10,tracking] [--workers N] [--dask]

The rows run through drake_flex.app.sweep: each finished run is kept under
OUT/runs, so an interrupted reproduction rerun with the same --out resumes.
"""

import argparse
import os
from pathlib import Path
import sys
import time

from drake_flex.app.run_folder import unwritable
from drake_flex.base import interrupts
from drake_flex.base.errors import excerpt
from drake_flex.thesis.reproduce import chapter3_rows, run_rows, write_report


@interrupts.entry_point("reproduce_thesis.py")
def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results/thesis", help="output folder")
    p.add_argument("--tables", help="comma-separated subset, e.g. "
                   "3-1,4-4,5-2,tracking (default: all)")
    p.add_argument("--workers", type=int, help="processes (default: all "
                   "cores)")
    p.add_argument("--dask", action="store_true", help="run on a Dask "
                   "LocalCluster on 127.0.0.1 instead of processes")
    args = p.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        print(f"reproduce_thesis.py: error: --workers must be >= 1, got "
              f"{args.workers}", file=sys.stderr)
        return 2
    if args.tables is not None and not args.tables.strip(","):
        print("reproduce_thesis.py: error: --tables is empty: name tables "
              "such as 3-1,4-4 (or leave it out for all)", file=sys.stderr)
        return 2
    if args.dask:
        try:
            import dask.distributed  # noqa: F401
        except ImportError:
            print("reproduce_thesis.py: error: --dask needs "
                  "dask.distributed: pip install 'dask[distributed]'",
                  file=sys.stderr)
            return 2
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        print(f"reproduce_thesis.py: error: --out {out} is a file, not a "
              "folder", file=sys.stderr)
        return 2
    why = unwritable(out, f"--out {excerpt(out)}")
    if why is not None:
        print(f"reproduce_thesis.py: error: {why}", file=sys.stderr)
        return 2
    tables = set(args.tables.split(",")) if args.tables else None
    rows = chapter3_rows(tables)
    if not rows:
        print(f"reproduce_thesis.py: error: no rows match --tables "
              f"{args.tables}", file=sys.stderr)
        return 2
    start = time.monotonic()
    try:
        records = run_rows(rows, args.workers,
                           "dask" if args.dask else "processes",
                           Path(args.out))
    except KeyboardInterrupt as err:
        kept = len(list((Path(args.out) / "runs").glob("*.json")))
        print(f"\nreproduce_thesis.py: interrupted: {kept} of {len(rows)} "
              f"runs kept in {args.out}/runs; the same command completes "
              "the rest", file=sys.stderr, flush=True)
        # a pool would wait for its running runs
        os._exit(interrupts.exit_code(err))
    write_report(records, Path(args.out), time.monotonic() - start)
    print(f"wrote {args.out}/report.md and report.json "
          f"({len(records)} runs, {time.monotonic() - start:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
