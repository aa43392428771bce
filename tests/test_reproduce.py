"""scripts/reproduce_thesis.py on a subset: the report holds the thesis's
numbers beside ours, on two worker processes."""

import json
import math
import os
from pathlib import Path
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]


def test_reproduce_tables_3_1_3_7_and_4_1(tmp_path):
    out = tmp_path / "thesis"
    res = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "reproduce_thesis.py"),
         "--out", str(out), "--tables", "3-1,3-7,4-1", "--workers", "2"],
        capture_output=True, text=True, cwd=tmp_path, timeout=600,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )
    assert res.returncode == 0, res.stderr
    assert "17/17" in res.stderr  # progress counted every run
    records = json.loads((out / "report.json").read_text())
    assert len(records) == 17
    for rec in records:
        assert rec["thesis"] and rec["ours"]["stable"]
    pd = [r for r in records if r["ctrl"] == "pd" and r["tau_d"]]
    for r in pd:  # the first-principles rows agree with the thesis
        assert abs(r["ours"]["final_error"][0] - r["thesis"]["er"][0]) \
            <= 0.1 * abs(r["thesis"]["er"][0])
    text = (out / "report.md").read_text()
    assert "## Table 3-1" in text and "## Table 3-7" in text
    assert "## Table 4-1" in text
    flex = [r for r in records if r["plant"] == "flex1"]
    assert len(flex) == 3 and all(r["ours"]["stable"] for r in flex)
    assert "Where and why ours differ" in text
    _same_as_recorded(records)


RECORDED = ROOT / "tests" / "data" / "thesis_records.json"


def _identity(rec: dict) -> tuple:
    return (rec["table"], rec["ctrl"], rec["ic"], rec["plant"],
            json.dumps(rec["gains"]), rec["tau_d"], rec["reference"])


def _close(a, b, path: str) -> None:
    if isinstance(a, dict):
        for key in a:
            if key not in ("integrator", "backend", "fast_path", "versions"):
                _close(a[key], b[key], f"{path}.{key}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and not (math.isnan(a) and math.isnan(b)):
        assert abs(a - b) <= 1e-9 * max(1.0, abs(a)), (path, a, b)
    else:
        assert a == b, (path, a, b)


def _same_as_recorded(records: list[dict]) -> None:
    """The runs give the metrics recorded by the reproduction (all 103
    runs, ``tests/data/thesis_records.json``) to 1e-9: a change of the
    package's shape changes no result. A change that is meant to change
    results rewrites that file from a full ``reproduce_thesis.py`` run."""
    recorded = {_identity(r): r for r in json.loads(RECORDED.read_text())}
    assert len(recorded) == 103
    for rec in records:
        old = recorded[_identity(rec)]
        _close(old["ours"], rec["ours"], "/".join(map(str, _identity(rec))))
        _close(old["predicted"], rec["predicted"], "predicted")


def test_reproduce_rejects_unknown_tables(tmp_path):
    res = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "reproduce_thesis.py"),
         "--out", str(tmp_path / "x"), "--tables", "9-9"],
        capture_output=True, text=True, cwd=tmp_path,
    )
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()
