"""Recorded signals as inputs (input section, drake_flex.base.tables,
drake_flex.systems.recorded): a digital law's logged torques replayed
open loop through a zero-order hold give back the arm's trajectory (an
independent check: the held torque is all the arm ever saw), a table
played as a reference is the hold of its samples, the shipped record
loads, and a bad file is one line, exit 2, nothing written."""

import numpy as np
from pydrake.systems.analysis import Simulator
import pytest

from drake_flex.base.tables import load_table
from drake_flex.run import run
from drake_flex.scenario import load_scenario
from drake_flex.systems.recorded import hold_trajectory, recorded_source


def write_csv(path, names, rows):
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for row in rows:
            f.write(",".join(repr(float(v)) for v in row) + "\n")


def test_a_digital_laws_torques_replayed_give_back_its_arm(tmp_path):
    """flex1 under PD sampled at 1 kHz against the same arm driven open
    loop by the torques it logged, zero-order hold: the same joint and
    modes to the integrator's accuracy. The torque held over [t_k,
    t_k+1) is the one logged at t_k+1: Drake's loggers publish at an
    instant before that instant's discrete update."""
    base = ("plant: flex1\nsimulator_config: {accuracy: 1.0e-9}\n"
            "log_period: 0.001\n")
    closed = run(load_scenario(data=base + "controller: pd\ncontrol: "
                                "{sample_period: 0.001}\nduration: 0.3\n"))
    t, tau = closed.signals["torque"]
    assert tau[0, 0] == tau[0, 1] != tau[0, 2]  # held, then updated
    write_csv(tmp_path / "tau.csv", ["t", "tau"],
              zip(t[:-1], tau[0, 1:], strict=True))
    replay = run(load_scenario(data=base + (
        "controller: open_loop\nduration: 0.29\n"
        f"input: {{file: {str(tmp_path / 'tau.csv')!r}, column: [tau], "
        "kind: command, hold: zoh}\n")))
    assert replay.metrics["backend"] == "python"
    t1, x1 = replay.signals["state"]
    t0, x0 = closed.signals["state"]
    k = t1.size
    np.testing.assert_allclose(t1, t0[:k], atol=1e-12)
    assert np.max(np.abs(x0)) > 0.1  # the arm moved
    np.testing.assert_allclose(x1, x0[:, :k], atol=1e-6)


@pytest.mark.parametrize("hold", ["zoh", "foh"])
def test_a_recorded_reference_is_the_hold_of_its_samples(hold):
    time = np.array([0.0, 0.5, 1.0, 2.0])
    values = np.array([[0.0, 1.0, -1.0, 0.5]])
    source = recorded_source(time, values, hold, "reference",
                             derivatives=2)
    sim = Simulator(source)
    context = sim.get_mutable_context()
    for t in (0.25, 0.75, 1.5):
        context.SetTime(t)
        r, rd, rdd = source.get_output_port().Eval(context)
        k = np.searchsorted(time, t) - 1
        slope = (values[0, k + 1] - values[0, k]) / (time[k + 1] - time[k])
        if hold == "zoh":
            assert (r, rd, rdd) == (values[0, k], 0.0, 0.0)
        else:
            assert r == pytest.approx(values[0, k] + slope * (t - time[k]))
            assert rd == pytest.approx(slope) and rdd == 0.0


def test_a_cubic_hold_passes_its_samples_with_continuous_acceleration():
    """hold cubic (a prescribed motion's): the samples, at rest at the
    start, its second derivative the same either side of a sample."""
    time = np.array([0.0, 0.5, 1.0, 2.0])
    values = np.array([[0.0, 1.0, -1.0, 0.5]])
    spline = hold_trajectory(time, values, "cubic")
    np.testing.assert_allclose(spline.vector_values(time), values,
                               atol=1e-12)
    assert spline.EvalDerivative(0.0, 1)[0, 0] == pytest.approx(0.0)
    for knot in time[1:-1]:
        before = spline.EvalDerivative(knot - 1e-9, 2)[0, 0]
        after = spline.EvalDerivative(knot + 1e-9, 2)[0, 0]
        assert before == pytest.approx(after, rel=1e-6, abs=1e-6)


def test_an_offset_is_added_to_what_is_played():
    """input.offset: each played column plus its offset (the table
    itself unchanged)."""
    text = ("plant: flex1\ncontroller: pd\ninput: {file: quanser_rotflex/"
            "square_wave.csv, column: [alpha_rad], time_column: t_s, "
            "offset: [0.25]}\nduration: 1.0\n")
    config = load_scenario(data=text).input
    table = config.table()
    np.testing.assert_array_equal(config.played(table),
                                  table.signals(["alpha_rad"]) + 0.25)


def test_the_shipped_record_loads():
    table = load_table(
        load_scenario(data="plant: flex1\n"
                      "input: {file: quanser_rotflex/square_wave.csv, "
                      "column: [theta_ref_rad], time_column: t_s}\n"
                      "duration: 4.0\n").input.path(),
        ["voltage_V", "theta_ref_rad", "theta_rad", "alpha_rad"], "t_s")
    assert table.time.size == 2500
    np.testing.assert_allclose(np.diff(table.time), 0.002, atol=1e-9)
    assert np.max(np.abs(table.columns["theta_ref_rad"])) == \
        pytest.approx(np.radians(30.0), rel=1e-6)


def bad_files(tmp_path):
    """(file, what its error names)."""
    write_csv(tmp_path / "nan.csv", ["t", "u"], [(0, 0), (1, float("nan"))])
    write_csv(tmp_path / "back.csv", ["t", "u"], [(0, 0), (2, 1), (1, 2)])
    write_csv(tmp_path / "other.csv", ["t", "v"], [(0, 0), (1, 1)])
    np.savez(tmp_path / "short.npz", t=np.arange(3.0), u=np.zeros(2))
    (tmp_path / "secret.csv").write_text("root:x:0:0:root:/root:/bin/bash\n"
                                         "1,2\n")
    return [("nan.csv", "not finite"), ("back.csv", "strictly increasing"),
            ("other.csv", "no column 'u'"), ("short.npz", "2 values for 3"),
            ("secret.csv", "named columns"), ("none.csv", "no such file"),
            ("table.xlsx", "format")]


def test_a_bad_file_is_one_line_exit_2_and_nothing_written(cli, tmp_path):
    for name, what in bad_files(tmp_path):
        scenario = tmp_path / "s.yaml"
        scenario.write_text(
            "plant: flex1\ncontroller: pd\nduration: 0.5\n"
            f"input: {{file: {str(tmp_path / name)!r}, column: [u]}}\n")
        out = tmp_path / "never"
        res = cli("--scenario", str(scenario), "--out", str(out))
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 2 and len(lines) == 1, (name, res.stderr)
        assert what in lines[0] and "Traceback" not in res.stderr, lines
        assert "root:x" not in res.stderr  # the file's content: never
        assert not out.exists()


@pytest.mark.parametrize("text, what", [
    ("controller: open_loop\n", "set input.file"),
    ("controller: pd\ninput: {file: quanser_rotflex/square_wave.csv, "
     "column: [alpha_rad], time_column: t_s}\nduration: 6.0\n",
     "past the record's end"),
    ("controller: pd\ninput: {file: quanser_rotflex/square_wave.csv, "
     "column: [alpha_rad], time_column: t_s, kind: command}\n"
     "duration: 1.0\n", "controller open_loop"),
    ("controller: pd\ninput: {file: quanser_rotflex/square_wave.csv, "
     "column: [a, b]}\n", "input.column must name 1"),
    ("controller: pd\ninput: {file: quanser_rotflex/square_wave.csv, "
     "column: [alpha_rad], hold: spline}\nduration: 1.0\n", "input.hold"),
    ("controller: open_loop\ninput: {file: quanser_rotflex/square_wave.csv,"
     " column: [theta_rad], time_column: t_s, kind: motion}\n"
     "duration: 1.0\n", "needs input.hold cubic"),
    ("controller: pd\ninput: {file: quanser_rotflex/square_wave.csv, "
     "column: [alpha_rad], time_column: t_s, offset: [0.1, 0.2]}\n"
     "duration: 1.0\n", "input.offset must be empty or 1"),
])
def test_bad_input_settings_are_refused_in_one_line(text, what):
    with pytest.raises(ValueError, match=what) as err:
        load_scenario(data="plant: flex1\n" + text)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("suffix", [".csv", ".npz", ".mat"])
def test_each_format_gives_the_same_table(tmp_path, suffix):
    t, u = np.linspace(0.0, 1.0, 11), np.sin(np.arange(11.0))
    path = tmp_path / f"log{suffix}"
    if suffix == ".csv":
        write_csv(path, ["t", "u"], zip(t, u, strict=True))
    elif suffix == ".npz":
        np.savez(path, t=t, u=u)
    else:
        from scipy.io import savemat

        savemat(path, {"t": t[:, None], "u": u[None, :]})
    table = load_table(path, ["u"], "t")
    np.testing.assert_array_equal(table.time, t)
    np.testing.assert_array_equal(table.columns["u"], u)
