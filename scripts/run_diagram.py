#!/usr/bin/env python3
"""Front door: simulate an arm under a controller (docs/cli.md)."""

import sys

from drake_flex.app.cli import main

if __name__ == "__main__":
    sys.exit(main())
