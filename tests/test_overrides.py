"""The one override engine (drake_flex.scenario.overrides): the same rules for a
scenario file, ``--set``, the command line's flags and a sweep."""

import pytest

from drake_flex.app.cli import build_parser, scenario_from_args
from drake_flex.app.sweep_jobs import make_jobs
from drake_flex.scenario import Scenario, load_scenario
from drake_flex.scenario.overrides import set_value


def test_fields_indices_broadcast_and_casts():
    s = Scenario.for_plant("rigid2", "pd")
    s = set_value(s, "pd.kp[*]", 400)
    s = set_value(s, "disturbance.torque[0]", 10)
    s = set_value(s, "rigid2.m2", 2)
    s = set_value(s, "saturation.enabled", 1)
    s = set_value(s, "pd.kd", 7)  # a number for a vector: every joint
    s = set_value(s, "n_modes", 3.0)  # integral: the integer field takes it
    s = set_value(s, "simulator_config.accuracy", 1e-8)
    assert s.pd.kp == [400.0, 400.0] and s.disturbance.torque == [10.0, 0.0]
    assert s.rigid2.m2 == 2.0 and s.saturation.enabled is True
    assert s.pd.kd == [7.0, 7.0] and s.n_modes == 3
    assert s.simulator_config.accuracy == 1e-8
    s = set_value(s, "dynamic.D1", 3)  # null per-joint vector: n entries
    assert s.dynamic.D1 == [3.0, 3.0]


@pytest.mark.parametrize("key, value, match", [
    ("pd.kq", 1.5, "no field 'kq'"),
    ("pdx.kp", 1.5, "the scenario has no field"),
    ("pd.kp[5]", 1.5, "out of range"),
    ("n_modes", 1.5, "n_modes"),
    ("controller", "lqq", "controller must be one of"),
    ("pd.kp", "fast", "pd.kp"),
    ("pd..kp", 1, "not a dotted key"),
])
def test_bad_keys_and_values_name_the_key(key, value, match):
    with pytest.raises(ValueError, match=match):
        set_value(Scenario.for_plant("rigid2", "pd"), key, value)


def test_an_alias_sets_its_law_and_field():
    s = set_value(Scenario.for_plant("flex1", "pd"), "controller",
                  "rigid-dynamic")
    assert s.controller == "dynamic" and s.dynamic.design == "rigid"
    assert s.law_label() == "rigid-dynamic"


def test_file_set_flag_and_sweep_follow_the_same_rule():
    from_file = load_scenario(data="plant: flex2\npd: {kp: 400}\n")
    args = build_parser().parse_args(["--plant", "flex2", "--set",
                                      "pd.kp=400"])
    from_set = scenario_from_args(args)
    args = build_parser().parse_args(["--plant", "flex2", "--kp", "400"])
    from_flag = scenario_from_args(args)
    job = make_jobs(Scenario.for_plant("flex2", "pd"),
                    grid={"pd.kp": [400.0]})[0]
    from_sweep = load_scenario(data=job.scenario_yaml)
    for s in (from_file, from_set, from_flag, from_sweep):
        assert s.pd.kp == [400.0, 400.0]


def test_a_file_reads_yaml_1_2_numbers_and_refuses_repeated_keys():
    s = load_scenario(data="log_period: 1e-3\nduration: 2\n")
    assert s.log_period == 1e-3 and s.duration == 2.0
    with pytest.raises(ValueError, match="appears twice"):
        load_scenario(data="duration: 2\nduration: 3\n")
    with pytest.raises(ValueError, match="mapping"):
        load_scenario(data="- a\n- b\n")
