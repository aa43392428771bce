"""The fair comparison (drake_flex.app.fair, scripts/compare_laws.py):
each law tuned by its speed knob reaches the common settling time within
5%, the search brackets and bisects, the Pareto front keeps only the
points nothing beats, and the published comparison reports only laws
that reached their target."""

import math
from pathlib import Path
import re
import subprocess
import sys

import pytest

from drake_flex.app import fair

ROOT = Path(__file__).resolve().parents[1]


def _drive(target, settling_of):
    steps = fair.search(target)
    s = next(steps)
    tried = []
    while True:
        tried.append(s)
        try:
            s = steps.send(settling_of(s))
        except StopIteration as done:
            return done.value, tried


def test_the_search_brackets_then_bisects_in_log_speed():
    (s, reached), tried = _drive(2.5, lambda s: 4.0 / s)
    assert reached and abs(4.0 / s - 2.5) <= fair.TOLERANCE * 2.5
    assert tried[:2] == [1.0, 2.0]  # too slow at 1: twice as fast
    assert len(tried) == len(set(tried))  # no speed is run twice


def test_a_law_that_never_settles_is_reported_as_not_reached():
    (s, reached), tried = _drive(2.5, lambda s: math.inf)
    assert not reached and len(tried) <= fair.MAX_RUNS


def test_the_front_keeps_the_points_nothing_beats():
    points = [(1.0, 5.0), (2.0, 3.0), (2.5, 4.0), (3.0, 1.0), (4.0, 1.0),
              (math.inf, 0.1)]
    assert fair.front(points) == [0, 1, 3]


@pytest.mark.parametrize("law", ["pd", "ct", "dynamic", "lqr"])
def test_each_law_is_tuned_to_the_common_settling_time(law):
    tuning = fair.tune("flex1", law)
    target = fair.TARGETS["flex1"]
    assert tuning.reached
    assert abs(fair.settling(tuning.metrics) - target) <= 0.05 * target
    assert tuning.metrics["stable"]


def test_the_script_tunes_and_writes_the_fronts(tmp_path):
    out = tmp_path / "fair"
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "compare_laws.py"),
         "--arms", "flex1", "--laws", "pd", "--out", str(out)],
        capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    text = (out / "comparison.md").read_text()
    assert "| pd | nominal |" in text and "| pd | payload error |" in text
    assert (out / "comparison_flex1.png").stat().st_size > 10_000
    assert _reported(text) and all(ok for ok in _reported(text).values())


def _reported(text: str) -> dict:
    """law -> whether its tuned t_s is within 5% of its arm's target, for
    every law the report's tuning tables say reached it."""
    found = {}
    target = None
    for line in text.splitlines():
        head = re.match(r"## (\w+): t_s = ([\d.]+) s", line)
        if head:
            target = float(head.group(2))
            arm = head.group(1)
            continue
        row = re.match(r"\| ([\w+]+) \| [\d.e+-]+ \| ([\d.]+) \| \d+ \| yes",
                       line)
        if row and target is not None:
            t_s = float(row.group(2))
            found[f"{arm}/{row.group(1)}"] = \
                abs(t_s - target) <= 0.05 * target
    return found


def test_the_published_comparison_reports_laws_within_5_percent():
    text = (ROOT / "docs" / "comparison.md").read_text()
    reported = _reported(text)
    assert {"flex1/nmpc", "flex1/lqr+ekf", "flex1/pd"} <= set(reported)
    assert all(reported.values()), reported
