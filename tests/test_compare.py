"""The comparison report: every law on an arm under the three conditions
through the sweep machinery, one table and one figure per arm."""

import json
import subprocess
import sys

from conftest import ROOT
import pytest

from drake_flex.app import compare


def test_the_jobs_cover_every_law_and_condition():
    jobs = compare.comparison_jobs(("flex1",), ["pd", "lqr"], 2.0)
    assert [(j.params["law"], j.params["condition"]) for j in jobs] == [
        (law, c) for law in ("pd", "lqr") for c in compare.CONDITIONS]
    laws = compare.laws_for("flex2")
    assert {"pd", "ct", "dynamic", "lqr", "lqg"} <= set(laws)
    assert "loc" not in laws  # localization runs on rigid2 only


def test_the_report_writes_a_table_and_a_figure(tmp_path):
    import matplotlib.image

    out = tmp_path / "comparison"
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "compare_laws.py"),
         "--defaults", "--arms", "flex1", "--laws", "pd,lqr", "--duration",
         "2", "--workers", "1", "--out", str(out)],
        capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    text = (out / "comparison.md").read_text()
    rows = [line for line in text.splitlines()
            if line.startswith(("| pd |", "| lqr |"))]
    assert len(rows) == 6
    image = matplotlib.image.imread(out / "comparison_flex1.png")[..., :3]
    assert image.std() > 0.05
    # the payload error reaches only a law with a model: PD is unchanged
    table = {(r["index"]): r for r in json.loads(
        (out / "table.json").read_text())}
    assert table[0]["final_error[0]"] == pytest.approx(
        table[2]["final_error[0]"], rel=1e-12)
    assert table[3]["final_error[0]"] != table[5]["final_error[0]"]


@pytest.mark.parametrize("args,words", [
    (["--arms", "rigid2"], "not a flexible arm"),
    (["--laws", "bogus"], "not a law"),
    (["--defaults", "--duration", "0"], "--duration must be"),
    (["--duration", "5"], "--duration is for --defaults"),
    (["--target", "flex1=0"], "--target must be ARM=S"),
    (["--target", "rigid2=2"], "--target must be ARM=S"),
])
def test_bad_input_is_one_line(tmp_path, args, words):
    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "compare_laws.py"), *args,
         "--out", str(tmp_path / "out")], capture_output=True, text=True,
        timeout=300)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and words in \
        done.stderr
    assert not (tmp_path / "out").exists()
