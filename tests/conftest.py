"""Shared test helpers."""

import os
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run_cli(*args: str, cwd: Path | None = None, env: dict | None = None,
            timeout: float = 600) -> subprocess.CompletedProcess:
    """Run scripts/run_diagram.py as a user would, capturing its output
    (``env``: variables set on top of this process's)."""
    env = dict(os.environ, MPLBACKEND="Agg", **(env or {}))
    return subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "run_diagram.py"), *args],
        capture_output=True, text=True, cwd=cwd or ROOT, env=env,
        timeout=timeout,
    )


@pytest.fixture
def cli():
    return run_cli
