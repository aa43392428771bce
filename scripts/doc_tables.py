#!/usr/bin/env python3
"""Rewrite the docs' generated tables from the code: the command line's
flags and the kinds (docs/cli.md), the shipped scenarios
(docs/scenarios.md) and every scenario key (docs/scenario_keys.md).

    python scripts/doc_tables.py
"""

from pathlib import Path
import sys

from drake_flex.app.doc_tables import rewrite


def main() -> int:
    docs = Path(__file__).resolve().parents[1] / "docs"
    for page in rewrite(docs):
        print(f"rewrote docs/{page}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
