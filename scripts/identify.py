#!/usr/bin/env python3
"""Fit a scenario's keys to a recorded log (drake_flex.identify)."""

import sys

from drake_flex.app.identify_cli import main

if __name__ == "__main__":
    sys.exit(main())
