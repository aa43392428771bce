"""No hang and no endless run: a loop too stiff for its work budget stops
at once (exit 3, the rate and the estimate in its reason), every
integrator holds ``max_steps``, input that cannot be honoured is refused
in one line, and a compiler that builds nothing is passed over."""

import json

from conftest import run_cli
import numpy as np
import pytest

from drake_flex.compiled.backends import fastest_rate, too_stiff


def test_the_fastest_rate_is_the_jacobians_spectral_radius():
    """x' = A x with eigenvalues -3 and +-40i: rate 40; and too_stiff's
    estimate is rate * duration / 3.3 steps."""
    A = np.array([[-3.0, 0.0, 0.0], [0.0, 0.0, 40.0], [0.0, -40.0, 0.0]])

    def f(t, x):
        return A @ x

    def inf(t, x):
        return np.full(3, np.inf)

    rate = fastest_rate(f, 0.0, np.array([1.0, 2.0, 3.0]))
    assert rate == pytest.approx(40.0, rel=1e-6)
    assert too_stiff(f, 0.0, np.ones(3), 10.0, 1000.0) is None
    why = too_stiff(f, 0.0, np.ones(3), 10.0, 100.0)
    assert "rate 40 1/s" in why and "121 steps" in why
    assert "rate inf" in too_stiff(inf, 0.0, np.ones(3), 1.0, 1e9)


@pytest.mark.parametrize("args,rate", [
    # a beam of E = 1e308 Pa: bending modes near 1e151 rad/s
    (["--plant", "flex2", "--set", "flex2.beam.youngs_modulus=1e308"],
     1e150),
    # a differentiating filter of 1e-12 s
    (["--plant", "flex2", "--ctrl", "dynamic", "--acceleration", "filter",
      "--set", "dynamic.filter_mu=1e-12"], 1e11),
    # a prefilter of 1e-100 s
    (["--plant", "rigid2", "--ctrl", "ct", "--set",
      "reference.prefilter.T=1e-100"], 1e99),
])
def test_a_loop_too_stiff_for_its_budget_stops_at_once(tmp_path, args,
                                                       rate):
    out = tmp_path / "out"
    done = run_cli(*args, "--duration", "1", "--no-plots", "--out",
                   str(out))
    assert done.returncode == 3, done.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["diverged_at"] == 0.0 and not m["stable"]
    assert "too stiff for an explicit method" in m["reason"]
    found = float(m["reason"].split("(rate ")[1].split(" ")[0])
    assert found > rate
    assert m["integrator"]["num_derivative_evaluations"] == 0


@pytest.mark.parametrize("setting,scheme", [
    ("fast_path_integrator=drake", "native"),  # Drake's RK3 on the C
    ("fast_path=false", "python"),  # Drake's RK3 on the Python systems
])
def test_every_integrator_holds_the_work_budget(tmp_path, setting, scheme):
    out = tmp_path / "out"
    done = run_cli("--plant", "flex1", "--ctrl", "ct", "--duration", "2",
                   "--set", setting, "--set", "max_steps=1000",
                   "--no-plots", "--out", str(out))
    assert done.returncode == 3, done.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["backend"] == scheme
    assert "needed more than max_steps = 1e+03 steps" in m["reason"]
    assert 0 < m["diverged_at"] < 2
    assert 1000 <= m["integrator"]["num_steps_taken"] <= 1002


def test_a_prefilter_whose_square_underflows_is_refused(tmp_path):
    done = run_cli("--plant", "rigid2", "--ctrl", "ct", "--set",
                   "reference.prefilter.T=1e-200", "--out",
                   str(tmp_path / "out"))
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "run_diagram.py: error: reference.prefilter.T must be at least "
        "1e-154 s (the prefilter divides by T^2), got 1e-200"]
    assert not (tmp_path / "out").exists()


def test_a_huge_scenario_is_refused_before_it_is_parsed(tmp_path):
    """A 2.5-million-entry gain list (5 MB) took 161 s and 1.7 GB to be
    refused; the size is checked first."""
    scenario = tmp_path / "big.yaml"
    scenario.write_text("pd:\n  kp: [" + ",".join(["1"] * 2_500_000) + "]\n")
    done = run_cli("--scenario", str(scenario), "--out",
                   str(tmp_path / "out"), timeout=30)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1
    assert "4883 kB of YAML is more than the 256 kB" in done.stderr


def test_a_compiler_that_builds_nothing_is_passed_over(tmp_path):
    """CC=true "succeeds" without writing the library: the run goes on
    on the casadi backend and says why."""
    out = tmp_path / "out"
    done = run_cli("--duration", "1", "--no-plots", "--out", str(out),
                   env={"CC": "true",
                        "DRAKE_FLEX_CACHE": str(tmp_path / "cache")})
    assert done.returncode == 0, done.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["backend"] == "casadi"
    assert "true exited 0 but wrote no library" in m["fast_path_fallback"]


@pytest.fixture
def read_only(tmp_path):
    """A folder no file can be written in: a read-only bind mount where
    this process may mount (root), else a folder of mode 0555."""
    import os
    import subprocess

    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o555)
        yield folder
        folder.chmod(0o755)
        return
    mounted = subprocess.run(
        f"mount --bind {folder} {folder} && "
        f"mount -o remount,bind,ro {folder}", shell=True,
        capture_output=True).returncode == 0
    if not mounted:
        subprocess.run(["umount", str(folder)], capture_output=True)
        pytest.skip("no read-only mount here, and root writes any folder")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], capture_output=True)


@pytest.mark.parametrize("script,args", [
    ("run_diagram.py", ["--duration", "0.5"]),
    ("sweep.py", ["diagrams/sweeps/flex2_payload.yaml"]),
    ("reproduce_thesis.py", ["--tables", "3-1"]),
    ("zero_dynamics.py", []),
])
def test_an_out_that_cannot_be_written_is_one_line(read_only, script, args):
    import subprocess
    import sys

    from conftest import ROOT

    done = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / script), *args, "--out",
         str(read_only / "out")], capture_output=True, text=True,
        cwd=ROOT, timeout=300)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(
        f"{script}: error: --out {read_only / 'out'} is not writable: ")
    assert list(read_only.iterdir()) == []


def test_dask_asked_for_where_it_is_missing_is_one_line(tmp_path):
    """A dask package that cannot be imported (shadowed on PYTHONPATH):
    the reproduction and a sweep refuse --dask in one line, exit 2."""
    import os
    import subprocess
    import sys

    from conftest import ROOT

    shadow = tmp_path / "shadow" / "dask"
    shadow.mkdir(parents=True)
    (shadow / "__init__.py").write_text(
        "raise ImportError('No module named dask')\n")
    env = dict(os.environ, PYTHONPATH=str(shadow.parent))
    for script, args in (
            ("reproduce_thesis.py", ["--tables", "3-1"]),
            ("sweep.py", ["diagrams/sweeps/flex2_payload.yaml"])):
        done = subprocess.run(
            [sys.executable, str(ROOT / "scripts" / script), *args,
             "--dask", "--out", str(tmp_path / script)], cwd=ROOT, env=env,
            capture_output=True, text=True, timeout=300)
        assert done.returncode == 2, (script, done.stderr)
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and "dask" in lines[0], lines
        assert not (tmp_path / script).exists()


def test_the_memory_estimate_covers_what_a_long_run_takes(tmp_path):
    """The check that refuses a run too long for the machine estimates
    its peak memory (drake_flex.app.flags.log_memory). Two runs of one
    scenario, 10 s and 110 s logged every 1 ms with their plots: the
    estimate covers the longer run's peak and grows at least as fast as
    the measured peak does (the logs, their copies, matplotlib's)."""
    import json
    import os
    from pathlib import Path
    import subprocess
    import sys

    from drake_flex.app.flags import log_memory
    from drake_flex.scenario import Scenario

    root = Path(__file__).resolve().parents[1]
    peaks, estimates, seen = [], [], []
    for duration in (10.0, 110.0):
        # the child's own high-water mark (benchmarks/peak_memory.py): its
        # ru_maxrss would be this worker's, carried over through fork
        proc = subprocess.run(
            [sys.executable, str(root / "benchmarks" / "peak_memory.py"),
             str(root / "scripts" / "run_diagram.py"), "--plant", "rigid2",
             "--ctrl", "pd", "--set", f"duration={duration}", "--out",
             str(tmp_path / f"run{duration:g}")], capture_output=True,
            text=True, env=dict(os.environ, MPLBACKEND="Agg"), timeout=300)
        assert proc.returncode == 0, proc.stderr
        peak, status = proc.stdout.split("PEAK")[-1].split("STATUS")
        peaks.append(int(peak))
        metrics = json.loads(
            (tmp_path / f"run{duration:g}" / "metrics.json").read_text())
        seen.append((duration, peaks[-1], status.strip(),
                     metrics.get("backend")))
        s = Scenario.for_plant("rigid2", "pd")
        s.duration = duration
        estimates.append(log_memory(s, plots=True))
    assert peaks[1] <= estimates[1], (estimates, seen)
    assert peaks[1] - peaks[0] <= estimates[1] - estimates[0], (estimates,
                                                                 seen)


def test_a_childs_peak_is_its_own_not_its_parents(tmp_path):
    """benchmarks/peak_memory.py reports the peak of the script it runs,
    however large the process that started it: a parent holding 300 MB
    starts a script that allocates 40 MB, whose peak stays far below the
    parent's (ru_maxrss, carried over through fork and exec, would give
    the parent's 300 MB and more)."""
    from pathlib import Path
    import subprocess
    import sys

    import numpy as np

    root = Path(__file__).resolve().parents[1]
    script = tmp_path / "forty.py"
    script.write_text("import numpy as np\nx = np.ones(5 * 2**20)\n")
    held = np.ones(300 * 2**20 // 8)
    proc = subprocess.run(
        [sys.executable, str(root / "benchmarks" / "peak_memory.py"),
         str(script)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    peak = int(proc.stdout.split("PEAK")[-1].split("STATUS")[0])
    assert 40 * 2**20 < peak < held.nbytes / 2, peak
