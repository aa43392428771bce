"""Ruff keeps the style honest (settings in pyproject.toml)."""

from pathlib import Path
import shutil
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_is_clean():
    ruff = Path(sys.executable).with_name("ruff")
    exe = str(ruff) if ruff.exists() else shutil.which("ruff")
    if exe is None:
        pytest.skip("ruff is not installed (pip install -e '.[test]')")
    folders = ["drake_flex", "scripts", "tests", "benchmarks", "examples"]
    res = subprocess.run([exe, "check", *folders], cwd=ROOT,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_modules_stay_small():
    """One job per module: none of the package over 300 lines."""
    long = {str(p.relative_to(ROOT)): n for p in (ROOT / "drake_flex").rglob(
        "*.py") if (n := len(p.read_text().splitlines())) > 300}
    assert not long, long
