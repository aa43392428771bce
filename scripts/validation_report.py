#!/usr/bin/env python3
"""The rotary flexible link identified from its measured record and
checked against it: docs/validation.md and its figure."""

import sys

from drake_flex.app.validation_text import main

if __name__ == "__main__":
    sys.exit(main())
