"""The shipped scenario files (diagrams/), --list, and the payload that
changes mid-run."""

import json

import numpy as np
import pytest

from drake_flex import kinds
from drake_flex.diagram import make_plant
from drake_flex.models import beam
from drake_flex.scenario import Scenario, load_scenario
from drake_flex.scenario.catalog import (
    listing,
    resolve,
    scenario_dir,
    scenario_names,
)
from drake_flex.thesis.reproduce import (
    base_scenario_name,
    chapter3_rows,
    scenario_for,
)


def test_every_shipped_scenario_loads_and_validates():
    names = scenario_names()
    assert len(names) >= 20
    for name in names:
        s = load_scenario(filename=str(scenario_dir() / f"{name}.yaml"))
        assert s.controller in kinds.laws() or s.controller == "rigid-dynamic"


def test_each_thesis_table_has_its_scenario_and_rows_start_from_it():
    rows = chapter3_rows()
    for row in rows:
        path = resolve(base_scenario_name(row))
        base = load_scenario(filename=str(path))
        s = scenario_for(row)
        assert (s.plant, s.controller) == (base.plant, base.controller)
        assert s.initial_condition == base.initial_condition
    tables = {f"table{r.table}" for r in rows if r.table[0].isdigit()
              and "-" in r.table}
    assert tables <= set(scenario_names())


def test_list_prints_one_line_per_scenario(cli):
    res = cli("--list")
    assert res.returncode == 0, res.stderr
    lines = res.stdout.strip().splitlines()
    assert len(lines) == len(scenario_names()) == len(listing())
    assert all(len(line.split(None, 1)) == 2 for line in lines)
    assert any(line.startswith("table3-1 ") for line in lines)


def test_shipped_scenario_runs_by_name_from_any_folder(cli, tmp_path):
    out = tmp_path / "t31"
    res = cli("--scenario", "table3-1", "--set", "duration=2",
              "--set", "pd.kp=[400,400]", "--set", "pd.kd=[40,40]",
              "--set", "disturbance.torque=[10,0]", "--out", str(out),
              "--no-plots", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    m = json.loads((out / "metrics.json").read_text())
    # PD steady error -tau_d / kp on joint 1 (thesis table 3-1)
    assert m["final_error"][0] == pytest.approx(-10.0 / 400.0, rel=1e-3)


def test_same_basis_payload_terms_agree_with_the_frequency_equation():
    """A heavier payload in the nominal basis (a Ritz model) gives natural
    frequencies at or just above the clamped-mass frequency equation's."""
    s = Scenario.for_plant("flex1", "pd")
    model = make_plant(s).model
    Mp, Jp = 0.5, 1e-3
    heavy = model.with_payload(Mp, Jp)
    exact = beam.modal_link(model.link.length, model.link.mass,
                            model.link.EI, 2, Mp, Jp).omega
    # clamped at the hub: the elastic block alone
    w2 = np.linalg.eigvals(np.linalg.solve(heavy.link.M_dd, heavy.K))
    ritz = np.sort(np.sqrt(w2.real))
    assert ritz[0] >= exact[0] * (1 - 1e-9)
    assert ritz[0] == pytest.approx(exact[0], rel=0.02)
    # the same payload in its own basis is the model itself
    same = model.with_payload(model.params.beam.payload_mass,
                              model.params.beam.payload_inertia)
    q = np.array([0.3, 0.01, -0.002])
    np.testing.assert_array_equal(same.mass_matrix(q), model.mass_matrix(q))


def test_payload_change_switches_the_plant_at_its_time():
    s = load_scenario(filename=str(resolve("flex2_payload_pickup")))
    plant = make_plant(s)
    ctx = plant.CreateDefaultContext()
    nq = plant.model.n_q
    x = np.zeros(2 * nq)
    x[:4], x[nq:nq + 2] = [0.1, 0.2, 1e-3, -1e-4], [0.5, -0.3]
    ctx.SetContinuousState(x)
    plant.get_input_port(0).FixValue(ctx, [0.1, 0.05])
    before = plant.EvalTimeDerivatives(ctx).CopyToVector()
    ctx.SetTime(s.payload_change.time)
    after = plant.EvalTimeDerivatives(ctx).CopyToVector()
    heavy = plant.model.with_payload(0.5, 2e-5)
    expected = heavy.forward_dynamics(x[:nq], x[nq:], np.array([0.1, 0.05]))
    np.testing.assert_allclose(after[nq:], expected, rtol=1e-12)
    assert np.max(np.abs(after - before)) > 1e-3
    # heavier payload, same torque: the joints accelerate less
    assert abs(after[nq]) < abs(before[nq])


def test_payload_is_only_for_flexible_plants():
    s = Scenario()
    s.payload_change.time = 1.0
    with pytest.raises(ValueError, match="payload_change"):
        s.validate()
    s = Scenario.for_plant("flex2", "dynamic")
    s.payload_change.time = -1.0
    with pytest.raises(ValueError, match="payload_change.time"):
        s.validate()
