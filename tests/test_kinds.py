"""The registry of kinds: a law added from outside the package in one
module (tests/plugins/toy_lqr_law.py, an entry point of the group
drake_flex.kinds) runs through the command line, the fast path and a
sweep; the registry is the only table of names."""

import json
import os
from pathlib import Path
import subprocess
import sys

import pytest

from drake_flex import kinds
from drake_flex.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def plugin_env(tmp_path_factory):
    """An environment whose Python finds the toy law as an installed
    package's entry point (a dist-info folder on PYTHONPATH)."""
    site = tmp_path_factory.mktemp("site")
    info = site / "toy_lqr-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-lqr\n"
                                   "Version: 0.1\n")
    (info / "entry_points.txt").write_text(
        "[drake_flex.kinds]\nlqr = toy_lqr_law\n")
    path = os.pathsep.join([str(site), str(ROOT / "tests" / "plugins"),
                            os.environ.get("PYTHONPATH", "")])
    return dict(os.environ, PYTHONPATH=path, MPLBACKEND="Agg")


def _cli(args, env, cwd):
    return subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "run_diagram.py"), *args],
        capture_output=True, text=True, env=env, cwd=cwd, timeout=300)


def test_the_shipped_kinds_are_registered_once():
    assert set(kinds.plants()) == {"rigid2", "flex1", "flex2", "flexflex",
                                   "rotflex"}
    assert set(kinds.laws()) >= {"pd", "ct", "loc", "dynamic"}
    assert "rigid-dynamic" in kinds.law_names()
    fields = Scenario.__dataclass_fields__
    for name in (*kinds.plants(), *kinds.laws()):
        assert name in fields  # one scenario section per kind
    with pytest.raises(ValueError, match="registered already"):
        kinds.register_law(kinds.LawKind(
            name="pd", config=object, make=None, description=""))


def test_a_toy_law_runs_through_cli_fast_path_and_sweep(plugin_env,
                                                        tmp_path):
    # on flex1 about y = 0.3 rad, from rest
    common = ["--plant", "flex1", "--ctrl", "toy_lqr", "--duration", "3",
              "--no-plots", "--set", "reference.target=[0.3]",
              "--set", "toy_lqr.q=400"]
    fast = _cli([*common, "--out", "fast"], plugin_env, tmp_path)
    assert fast.returncode == 0, fast.stderr
    slow = _cli([*common, "--out", "slow", "--set", "fast_path=false"],
                plugin_env, tmp_path)
    assert slow.returncode == 0, slow.stderr
    m_fast = json.loads((tmp_path / "fast" / "metrics.json").read_text())
    m_slow = json.loads((tmp_path / "slow" / "metrics.json").read_text())
    assert m_fast["fast_path"] and not m_slow["fast_path"]
    assert m_fast["ctrl"] == "toy_lqr" and m_fast["stable"]
    # the LQR holds the target (no integral action, no disturbance)
    assert abs(m_fast["final_error"][0]) < 1e-3
    assert abs(m_fast["final_error"][0] - m_slow["final_error"][0]) < 1e-6
    sweep = tmp_path / "lqr_sweep.yaml"
    sweep.write_text("base: {}\nset: {{'toy_lqr.q': 400.0}}\ngrid: "
                     "{{'toy_lqr.r': [1.0, 4.0]}}\n".format(
                         tmp_path / "fast" / "scenario.yaml"))
    res = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "sweep.py"), str(sweep),
         "--out", str(tmp_path / "sweep"), "--serial"],
        capture_output=True, text=True, env=plugin_env, cwd=tmp_path,
        timeout=300)
    assert res.returncode == 0, res.stderr
    rows = json.loads((tmp_path / "sweep" / "table.json").read_text())
    assert [r["status"] for r in rows] == ["ok", "ok"]
    # a heavier torque weight is a slower loop: a later settling
    ts = [r["settling_time[0]"] for r in rows]
    assert ts[1] > ts[0]


def test_without_the_plugin_the_law_is_unknown(tmp_path):
    res = _cli(["--plant", "flex1", "--ctrl", "toy_lqr"],
               dict(os.environ), tmp_path)
    assert res.returncode == 2
    assert "invalid choice: 'toy_lqr'" in res.stderr
