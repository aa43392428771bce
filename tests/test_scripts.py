"""The analysis scripts run as documented."""

import os
from pathlib import Path
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]


def test_zero_dynamics_script_prints_alpha_star_and_plots(tmp_path):
    res = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "zero_dynamics.py"),
         "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )
    assert res.returncode == 0, res.stderr
    rows = [line.split() for line in res.stdout.splitlines()
            if line.startswith(("flex1", "flex2"))]
    assert len(rows) == 20  # 2 plants x payload or not x 1-5 modes
    table = {(r[0], r[1], int(r[2])): float(r[3]) for r in rows}
    assert abs(table[("flex2", "True", 2)] - 0.935) < 5e-3
    assert abs(table[("flex1", "False", 2)] - 0.758) < 5e-3
    assert (tmp_path / "zero_dynamics.png").stat().st_size > 10_000
