"""The front door, run as a user runs it (a subprocess)."""

import json
from pathlib import Path
import shutil

import numpy as np
import pytest

EXPECTED = {"metrics.json", "log.npz", "log.csv", "outputs.png",
            "errors.png", "torques.png", "tip_position.png", "diagram.dot"}


def test_pd_run_writes_the_contract_outputs(cli, tmp_path):
    out = tmp_path / "pd"
    res = cli("--plant", "rigid2", "--ctrl", "pd", "--duration", "3",
              "--out", str(out), "--disturbance", "10", "--kp", "100",
              "--kd", "20", "--mat")
    assert res.returncode == 0, res.stderr
    names = {p.name for p in out.iterdir()}
    assert EXPECTED | {"log.mat"} <= names
    if shutil.which("dot"):
        assert {"diagram.svg", "diagram.png"} <= names
    m = json.loads((out / "metrics.json").read_text())
    for key in ("plant", "ctrl", "stable", "t_final", "settling_time",
                "final_error", "tip_error", "max_abs_torque"):
        assert key in m
    assert m["plant"] == "rigid2" and m["ctrl"] == "pd" and m["stable"]
    assert m["t_final"] == pytest.approx(3.0)
    assert m["final_error"][0] == pytest.approx(-0.1, rel=1e-4)
    log = np.load(out / "log.npz")
    assert log["state"].shape[0] == 4
    from scipy.io import loadmat

    mat = loadmat(out / "log.mat")  # the same arrays for MATLAB
    np.testing.assert_array_equal(mat["state"], log["state"])
    np.testing.assert_array_equal(mat["state_t"].ravel(), log["state_t"])
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time"
    assert {"q1", "q2", "qdot1", "qdot2", "tau1", "tau2", "r1"} <= set(header)
    assert "rigid2 + pd: stable" in res.stdout
    # no temporary file left; the one hidden file is the run's marker
    assert [p.name for p in out.iterdir() if p.name.startswith(".")] == [
        ".drake_flex_run.json"]
    assert (out / "scenario.yaml").is_file()
    dot = (out / "diagram.dot").read_text()  # the loop, not its loggers
    assert "VectorLogSink" not in dot and "PdController" in dot
    assert dot.startswith("// log sinks left out: ") and "log_state" in dot


def test_ct_run_with_saturation_and_initial_condition(cli, tmp_path):
    out = tmp_path / "ct"
    res = cli("--ctrl", "ct", "--T", "0.125", "--ic", "III", "--saturation",
              "--duration", "2", "--out", str(out), "--no-plots")
    assert res.returncode == 0, res.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert max(m["max_abs_torque"]) <= 50.0 + 1e-9
    assert not (out / "outputs.png").exists()
    assert not (out / "log.mat").exists()  # written when asked (--mat)


def test_scenario_file_and_overrides(cli, tmp_path):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(
        "controller: pd\nduration: 1.5\npd: {kp: [400, 400], kd: [40, 40]}\n"
        "disturbance: {torque: [10, 0]}\n")
    out = tmp_path / "out"
    res = cli("--scenario", str(scenario), "--set", "duration=4",
              "--out", str(out), "--no-plots")
    assert res.returncode == 0, res.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["t_final"] == pytest.approx(4.0)
    assert m["final_error"][0] == pytest.approx(-10 / 400, rel=1e-4)
    # the summary and metrics.json name the scenario the run came from
    assert res.stdout.startswith("s (rigid2 + pd): stable")
    assert m["scenario"] == "s"


def test_diverged_run_exits_3_and_keeps_its_logs(cli, tmp_path):
    out = tmp_path / "div"
    res = cli("--ctrl", "pd", "--kp", "900", "--kd", "60", "--out", str(out),
              "--set", "fast_path_integrator=drake",
              "--set", "simulator_config.integration_scheme=explicit_euler",
              "--set", "simulator_config.use_error_control=false",
              "--set", "simulator_config.max_step_size=0.05",
              "--set", "log_period=0.05")
    assert res.returncode == 3, res.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["stable"] is False and m["diverged_at"] > 0 and m["reason"]
    assert (out / "outputs.png").exists() and (out / "log.npz").exists()
    assert "diverged at" in res.stdout


def _bad_inputs(tmp_path: Path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    bad_yaml = tmp_path / "bad.yaml"
    bad_yaml.write_text("pd: {kq: 3}\n")
    broken = tmp_path / "broken.yaml"
    broken.write_text("pd: {kp: [1, 2\n")
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe\x00\x81garbage")
    return [
        (["--set", "flex1.beam.length=0", "--plant", "flex1"], "length"),
        (["--set", "dynamic.mu=0", "--ctrl", "dynamic"], "mu"),
        (["--set", "flex2.alpha=[0,1.5]", "--plant", "flex2"], "alpha"),
        (["--n-modes", "0", "--plant", "flex2"], "n_modes"),
        (["--set", "flex2.beam.payload_mass=-1", "--plant", "flex2"],
         "payload_mass"),
        (["--scenario", str(tmp_path)], "--scenario"),
        (["--scenario", str(broken)], "--scenario"),
        (["--scenario", str(binary)], "--scenario"),
        (["--scenario", "no_such_shipped_scenario"], "--list"),
        (["--html", str(blocker / "rec.html")], "--html"),
        (["--plant", "nope"], "--plant"),
        (["--ctrl", "nope"], "--ctrl"),
        (["--duration", "-1"], "--duration"),
        (["--duration", "abc"], "--duration"),
        (["--out", str(blocker / "sub")], "--out"),
        (["--set", "pd.kq=3"], "kq"),
        (["--set", "rigid2.m1=-2"], "m1"),
        (["--kp", "1,2,3"], "--kp"),
        (["--scenario", str(tmp_path / "missing.yaml")], "--scenario"),
        (["--scenario", str(bad_yaml)], "kq"),
        (["--saturation", "-5"], "--saturation"),
        (["--set", "fast_path_integrator=lsoda"], "fast_path_integrator"),
        (["--set", "simulator_config.integration_scheme=radau3"],
         "fast_path_integrator=drake"),
    ]


def test_bad_input_exits_2_with_one_line_and_writes_nothing(cli, tmp_path):
    for args, needle in _bad_inputs(tmp_path):
        out = tmp_path / "never"
        extra = [] if "--out" in args else ["--out", str(out)]
        res = cli(*args, *extra)
        assert res.returncode == 2, (args, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1, (args, res.stderr)
        assert "Traceback" not in res.stderr
        assert needle in lines[0], (args, lines[0])
        assert not out.exists(), args
        assert res.stdout == ""


@pytest.mark.parametrize("plant", ["flex1", "flex2"])
def test_flexible_plant_with_hub_pd_runs_end_to_end(cli, tmp_path, plant):
    out = tmp_path / plant
    res = cli("--plant", plant, "--ctrl", "pd", "--duration", "6",
              "--out", str(out))
    assert res.returncode == 0, res.stderr
    names = {p.name for p in out.iterdir()}
    assert EXPECTED | {"deflection.png"} <= names
    m = json.loads((out / "metrics.json").read_text())
    n = 1 if plant == "flex1" else 2
    assert m["stable"] and len(m["final_error"]) == n
    assert max(abs(e) for e in m["tip_error"]) < 1e-2
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert "delta1dot" in header and "tip_x" in header


def test_flexible_plant_refuses_laws_not_yet_available(cli, tmp_path):
    res = cli("--plant", "flex2", "--ctrl", "loc", "--out",
              str(tmp_path / "x"))
    assert res.returncode == 2
    assert "not available for plant 'flex2'" in res.stderr
    res = cli("--plant", "flex1", "--n-modes", "0", "--out",
              str(tmp_path / "x"))
    assert res.returncode == 2 and "n_modes" in res.stderr


def test_help_imports_neither_matplotlib_nor_meshcat():
    import subprocess
    import sys

    code = ("import sys\nfrom drake_flex.app.cli import main\n"
            "try:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('matplotlib', "
            "'drake_flex.systems.visualization', "
            "'drake_flex.app.plotting') if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().splitlines()[-1] == "[]"
