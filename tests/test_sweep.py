"""Sweeps: grids and seeded draws, serial = processes = Dask, resumable
after a kill, failures recorded."""

import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from pydrake.common.schema import Gaussian, Uniform
import pytest

from drake_flex.app.sweep import run_sweep
from drake_flex.app.sweep_jobs import make_jobs
from drake_flex.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]


def _base(duration: float = 0.3) -> Scenario:
    s = Scenario.for_plant("flex1", "pd")
    s.duration = duration
    return s


def test_grid_is_a_product_and_draws_follow_the_seed():
    grid = {"pd.kp[*]": [1.0, 2.0, 3.0], "pd.kd[0]": [0.5, 1.0]}
    random = {"flex1.beam.payload_mass": Uniform(0.0, 0.5),
              "disturbance.torque[0]": Gaussian(0.0, 0.1)}
    jobs = make_jobs(_base(), grid, random, samples=2, seed=5)
    assert len(jobs) == 3 * 2 * 2
    again = make_jobs(_base(), grid, random, samples=2, seed=5)
    assert [j.scenario_yaml for j in jobs] == [j.scenario_yaml for j in again]
    other = make_jobs(_base(), grid, random, samples=2, seed=6)
    assert jobs[0].params != other[0].params
    masses = [j.params["flex1.beam.payload_mass"] for j in jobs]
    assert len(set(masses)) == len(masses)
    assert all(0.0 <= m <= 0.5 for m in masses)


def _comparable(records):
    return [(r["index"], r["status"], r["params"], r["metrics"])
            for r in records]


def test_serial_processes_and_dask_give_identical_metrics(tmp_path):
    pytest.importorskip("dask.distributed")
    jobs = make_jobs(_base(), random={
        "flex1.beam.payload_mass": Uniform(0.0, 0.5)}, samples=4, seed=11)
    serial = run_sweep(jobs, "serial")
    processes = run_sweep(jobs, "processes", workers=2)
    dask = run_sweep(jobs, "dask", workers=2, out=tmp_path / "dask")
    assert _comparable(serial) == _comparable(processes) == _comparable(dask)
    finals = {r["metrics"]["final_error"][0] for r in serial}
    assert len(finals) == 4  # the payload matters: four different runs
    rows = json.loads((tmp_path / "dask" / "table.json").read_text())
    assert [r["index"] for r in rows] == [0, 1, 2, 3]
    header = (tmp_path / "dask" / "table.csv").read_text().splitlines()[0]
    assert "flex1.beam.payload_mass" in header and "final_error[0]" in header


def test_diverging_and_raising_runs_are_recorded_and_the_sweep_goes_on():
    s = Scenario.for_plant("flex1", "ct")
    s.duration = 0.2
    jobs = make_jobs(s, grid={"flex1.alpha": [0.5, 0.9],
                              "divergence.max_abs_state": [1e-6, 1e4]})
    records = run_sweep(jobs, "serial")
    status = {(r["params"]["flex1.alpha"],
               r["params"]["divergence.max_abs_state"]): r["status"]
              for r in records}
    # alpha = 0.9 is above alpha*: the law refuses its model
    assert status[(0.9, 1e-6)] == status[(0.9, 1e4)] == "error"
    assert status[(0.5, 1e-6)] == "diverged"
    assert status[(0.5, 1e4)] == "ok"
    errors = [r["error"] for r in records if r["status"] == "error"]
    assert all("alpha*" in e for e in errors)


SWEEP = """
base: table3-1
set: {duration: 3.0}
grid:
  pd.kp[*]: [400, 900, 1600]
  pd.kd[*]: [40, 60]
  disturbance.torque[0]: [0, 10]
"""


def _sweep_cmd(sweep: Path, out: Path) -> list[str]:
    return [sys.executable, str(ROOT / "scripts" / "sweep.py"), str(sweep),
            "--out", str(out), "--serial"]


def test_a_killed_sweep_resumes_with_every_run_exactly_once(tmp_path):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(SWEEP)
    out = tmp_path / "out"
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.Popen(_sweep_cmd(sweep, out), env=env,
                            stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        done = list((out / "runs").glob("*.json")) if out.exists() else []
        if len(done) >= 3:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = {p.name: p.read_text() for p in (out / "runs").glob("*.json")}
    assert 3 <= len(kept) < 12, "kill the sweep half-way"
    res = subprocess.run(_sweep_cmd(sweep, out), env=env,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert f"{len(kept)} of 12 already done" in res.stderr
    rows = json.loads((out / "table.json").read_text())
    assert sorted(r["index"] for r in rows) == list(range(12))
    for name, text in kept.items():  # finished runs were not redone
        assert (out / "runs" / name).read_text() == text
    for r in rows:  # PD: e = -tau_d / kp, every row present with its own
        if r["disturbance.torque[0]"]:
            assert r["final_error[0]"] == pytest.approx(
                -10.0 / r["pd.kp[*]"], rel=1e-3)


def test_sweep_cli_bad_input_is_one_line_exit_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: table3-1\ngrid:\n  pd.kq[*]: [1, 2]\n")
    other = tmp_path / "other.yaml"
    other.write_text(SWEEP.replace("1600", "2500"))
    first = tmp_path / "first.yaml"
    first.write_text("base: table3-1\nset: {duration: 0.2}\n")
    out = tmp_path / "out"
    assert subprocess.run(_sweep_cmd(first, out), capture_output=True,
                          timeout=300).returncode == 0
    for sweep, folder, needle in ((bad, tmp_path / "o1", "kq"),
                                  (tmp_path / "missing.yaml",
                                   tmp_path / "o2", "no such file"),
                                  (other, out, "another sweep")):
        res = subprocess.run(_sweep_cmd(sweep, folder), capture_output=True,
                             text=True, timeout=300)
        assert res.returncode == 2, res.stderr
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0], res.stderr


def test_every_shipped_sweep_file_loads():
    from drake_flex.app.sweep_jobs import load_sweep
    from drake_flex.scenario.catalog import scenario_dir

    files = sorted((scenario_dir() / "sweeps").glob("*.yaml"))
    assert len(files) >= 3
    counts = {}
    for path in files:
        config, jobs = load_sweep(path)
        counts[path.stem] = len(jobs)
        assert len({job.key for job in jobs}) == len(jobs), path.name
    assert counts["flex2_payload"] == 200
    assert counts["table4-4_gains"] == 5
