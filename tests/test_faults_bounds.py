"""Faults of the second round, each a case that failed before: errors
that echoed a 100,000-character value, a traceback for an integer key of
1e400, a traceback for --html into a missing folder, and a refused sweep
that left its lock in the user's folder. Every error is one line of at
most about 200 characters that names what is wrong and what is allowed,
exit 2, nothing written."""

import os
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
RUN = ROOT / "scripts" / "run_diagram.py"
SWEEP = ROOT / "scripts" / "sweep.py"
LONG = "x" * 100_000
BOUND = 200 + len("run_diagram.py: error: ")


def _cli(*args, cwd=None, script=RUN):
    return subprocess.run([sys.executable, str(script), *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, MPLBACKEND="Agg"))


def _one_bounded_line(res):
    assert res.returncode == 2, res.stderr[-500:]
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, lines[:5]
    assert len(lines[0]) <= BOUND, len(lines[0])
    return lines[0]


@pytest.mark.parametrize("flag", ["--scenario", "--out", "--html"])
def test_a_huge_value_is_named_not_echoed(tmp_path, flag):
    value = LONG if flag == "--scenario" else str(tmp_path / LONG)
    args = [flag, value, "--duration", "0.1"]
    if flag != "--out":
        args += ["--out", str(tmp_path / "o")]
    line = _one_bounded_line(_cli(*args, cwd=tmp_path))
    assert flag in line
    assert not (tmp_path / "o").exists()


def test_an_integer_key_out_of_range_is_refused_in_one_line(tmp_path):
    line = _one_bounded_line(_cli("--plant", "flex1", "--set",
                                  "n_modes=1e400", "--out",
                                  str(tmp_path / "o")))
    assert "n_modes" in line and "int" in line
    assert not (tmp_path / "o").exists()


def test_html_into_a_missing_folder_makes_it_as_out_does(tmp_path):
    html = tmp_path / "no" / "such" / "r.html"
    res = _cli("--duration", "0.1", "--no-plots", "--html", str(html),
               "--out", str(tmp_path / "o"))
    assert res.returncode == 0 and "Traceback" not in res.stderr, \
        res.stderr[-500:]
    assert html.is_file()


def test_html_under_a_file_is_refused_before_the_run(tmp_path):
    (tmp_path / "plain").write_text("a file, not a folder\n")
    line = _one_bounded_line(_cli("--duration", "0.1", "--html",
                                  str(tmp_path / "plain" / "r.html"),
                                  "--out", str(tmp_path / "o")))
    assert "--html" in line
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("planted", ["table.csv", "runs"])
def test_a_refused_sweep_leaves_the_users_folder_as_it_was(tmp_path,
                                                            planted):
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: main\nset: {duration: 0.1}\ngrid:\n"
                     "  dynamic.K1: [100, 200]\n")
    out = tmp_path / "mine"
    out.mkdir()
    if planted == "runs":
        (out / "runs").mkdir()
        (out / "runs" / "00003.json").write_text("{}")
    else:
        (out / planted).write_text("my own table\n")
    before = sorted(p.relative_to(out) for p in out.rglob("*"))
    res = _cli(str(sweep), "--out", str(out), script=SWEEP)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "not this sweep's" in res.stderr
    assert sorted(p.relative_to(out) for p in out.rglob("*")) == before


def test_a_sweep_never_follows_a_planted_lock_link(tmp_path):
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base: main\nset: {duration: 0.05}\ngrid:\n"
                     "  dynamic.K1: [100]\n")
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("keep me\n")
    (out / ".sweep.lock").symlink_to(victim)
    res = _cli(str(sweep), "--out", str(out), script=SWEEP)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert ".sweep.lock" in res.stderr
    assert victim.read_text() == "keep me\n"


@pytest.mark.parametrize("args", [
    ["--plant", "flex2", "--n-modes", "200"],
    ["--plant", "flex2", "--ctrl", "dynamic", "--set",
     "model_error.n_modes=1e6"],
])
def test_a_model_past_the_beams_range_is_refused_at_once(tmp_path, args):
    # 200 modes took minutes to build, 1e6 was a traceback
    line = _one_bounded_line(_cli(*args, "--out", str(tmp_path / "o")))
    assert "must be at most 50" in line
    assert not (tmp_path / "o").exists()


def test_an_unstable_result_exits_0_with_its_verdict_first(tmp_path):
    import json

    res = _cli("--plant", "flex1", "--ctrl", "dynamic", "--n-modes", "4",
               "--set", "flex1.beam.damping_ratios=[0.01]", "--no-plots",
               "--out", str(tmp_path / "o"))
    assert res.returncode == 0, res.stderr[-500:]
    first = res.stdout.splitlines()[0]
    assert first.startswith("flex1 + dynamic: UNSTABLE, t_final = 10.000")
    metrics = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert metrics["stable"] is False and "diverged_at" not in metrics
    assert any("needs a modal damping ratio" in w
               for w in metrics["warnings"])


@pytest.mark.parametrize("value", ["reference.target=[1e308,1e308]",
                                   "flex2.gravity=1e308"])
def test_poles_at_an_overflowing_value_is_one_line(tmp_path, value):
    """--poles at a value whose numbers overflow the model (it printed
    numpy's warnings before its error: three lines)."""
    line = _one_bounded_line(_cli("--plant", "flex2", "--ctrl", "dynamic",
                                  "--poles", "--set", value, cwd=tmp_path))
    assert "overflow" in line and "use physical magnitudes" in line


@pytest.mark.parametrize("value, what", [
    ("lqg.noise_period=1e-9", "lqg.noise_period must be in [1e-06, 1]"),
    ("lqg.strain_std=1e308", "lqg.strain_std must be in [0, 0.01]"),
    ("lqg.process_noise=1e300", "no steady-state Kalman filter"),
])
def test_lqg_sensors_beyond_any_sensor_are_refused(tmp_path, value, what):
    """Sensor noise sampled at 1e-9 s, or a gauge's noise of 1e308, ran
    the Python systems for minutes, and a process noise of 1e300 was
    Drake's Riccati traceback (exit 1); now each is refused in one
    line."""
    line = _one_bounded_line(_cli("--plant", "flex1", "--ctrl", "lqg",
                                  "--set", value, cwd=tmp_path))
    assert what in line
