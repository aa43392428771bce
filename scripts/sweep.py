#!/usr/bin/env python3
"""Run a sweep file: one table of metrics, one row per run.

    python scripts/sweep.py diagrams/sweeps/flex2_payload.yaml --out DIR
        [--workers N] [--serial | --dask | --scheduler tcp://HOST:PORT]

Processes on all cores by default; ``--dask`` starts a LocalCluster on
127.0.0.1 and stops it at the end; ``--scheduler`` uses a running Dask
cluster. Each finished run is written under DIR/runs as it ends: rerun
with the same DIR to complete an interrupted sweep. Writes DIR/table.csv
and DIR/table.json. Exit status 0, or 2 for bad input (one line).
"""

import sys

from drake_flex.app.sweep_cli import main

if __name__ == "__main__":
    sys.exit(main())
