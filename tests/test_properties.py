"""Property-based tests (hypothesis): random parameter sets against the
parameter classes, and random command lines against the CLI's parser.

The oracle is written independently of the validators: the rules of the
parameter docstrings (masses and lengths > 0, offsets within the link,
inertias and gravity >= 0, alpha in [-1, 1]).
"""

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
import pytest

from drake_flex.app.cli import BadInput, build_parser, scenario_from_args
from drake_flex.models.params import (
    BeamParams,
    FlexibleLinkParams,
    RigidFlexibleParams,
    RigidTwoLinkParams,
)

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-10.0, max_value=10.0),
    st.sampled_from([0.0, -0.0, 1e-300, -1.0]),
)
POSITIVE = {"m1", "m2", "l1", "l2"}


def _rigid_ok(values: dict) -> str | None:
    """The name of the first field the rules reject, or None."""
    for name, v in values.items():
        if not math.isfinite(v):
            return name
    for name, v in values.items():
        if (name in POSITIVE and v <= 0) or (name not in POSITIVE and v < 0):
            return name
    for lc, l in (("lc1", "l1"), ("lc2", "l2")):
        if values[lc] > values[l]:
            return lc
    return None


@given(st.fixed_dictionaries({k: numbers for k in (
    "m1", "m2", "l1", "l2", "lc1", "lc2", "I1", "I2", "gravity")}))
def test_rigid_params_accept_exactly_the_valid_sets(values):
    bad = _rigid_ok(values)
    if bad is None:
        p = RigidTwoLinkParams(**values)
        p.validate()
        return
    with pytest.raises(ValueError) as err:
        RigidTwoLinkParams(**values)
    message = str(err.value)
    assert "\n" not in message
    # it names a field the rules reject (not necessarily the same first one)
    defaults = {k: v for k, v in RigidTwoLinkParams().__dict__.items()
                if k in values}  # the numeric fields generated here
    rejected = {n for n in values if _rigid_ok({**defaults, n: values[n]})
                == n} | {bad}
    assert any(f".{n} " in message for n in rejected), message


BEAM_POSITIVE = ("length", "density", "youngs_modulus", "width", "thickness")


@given(st.fixed_dictionaries({k: numbers for k in (
    *BEAM_POSITIVE, "payload_mass", "payload_inertia")}))
def test_beam_params_accept_exactly_the_valid_sets(values):
    ok = all(math.isfinite(v) for v in values.values()) and all(
        values[k] > 0 for k in BEAM_POSITIVE) and values["payload_mass"] \
        >= 0 and values["payload_inertia"] >= 0
    if ok:  # the derived mass and EI must be representable too
        v = values
        try:
            derived = (v["density"] * v["width"] * v["thickness"]
                       * v["length"], v["youngs_modulus"] * v["width"]
                       * v["thickness"] ** 3 / 12.0)
        except OverflowError:
            derived = (math.inf,)
        ok = all(math.isfinite(d) and d > 0 for d in derived)
    if ok:
        b = BeamParams(**values)
        assert b.mass > 0 and b.EI > 0
        return
    with pytest.raises(ValueError, match=r"BeamParams\.\w+ (= .* )?must"):
        BeamParams(**values)


@given(st.one_of(numbers, st.lists(numbers, min_size=0, max_size=3)))
def test_alpha_must_lie_in_minus_one_to_one(alpha):
    values = alpha if isinstance(alpha, list) else [alpha]
    in_range = all(math.isfinite(a) and -1 <= a <= 1 for a in values)
    if isinstance(alpha, list):
        ok = in_range and len(alpha) == 2
        make = lambda: RigidFlexibleParams(alpha=alpha)  # noqa: E731
    else:
        ok = in_range
        make = lambda: FlexibleLinkParams(alpha=alpha)  # noqa: E731
    if ok:
        make().validate()
    else:
        with pytest.raises(ValueError, match="alpha"):
            make()


FLAGS = {
    "--plant": st.sampled_from(["rigid2", "flex1", "flex2", "nope", ""]),
    "--ctrl": st.sampled_from(["pd", "ct", "loc", "dynamic",
                               "rigid-dynamic", "x"]),
    "--duration": st.sampled_from(["1", "0", "-3", "nan", "inf", "abc"]),
    "--kp": st.sampled_from(["100", "1,2", "1,2,3", "a", "-1"]),
    "--K1": st.sampled_from(["40", "0", "-5", "40,80"]),
    "--mu": st.sampled_from(["0.01", "0", "-1", "nan"]),
    "--n-modes": st.sampled_from(["1", "3", "0", "-2", "1.5"]),
    "--ic": st.sampled_from(["I", "II", "III", "IV"]),
    "--saturation": st.sampled_from(["50", "0", "-1"]),
    "--set": st.sampled_from(["pd.kp=[1,1]", "rigid2.m1=0", "nokey=1",
                              "dynamic.mu=-1", "flex2.alpha=[0,2]",
                              "n_modes=0", "duration=2", "=", "a.b"]),
    "--scenario": st.sampled_from(["table3-1", "main", "missing_one"]),
}


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(sorted(FLAGS)), max_size=5).flatmap(
    lambda flags: st.tuples(*[st.tuples(st.just(f), FLAGS[f])
                              for f in flags])))
def test_parser_gives_a_valid_scenario_or_one_line_bad_input(pairs):
    argv = [item for pair in pairs for item in pair]
    try:
        scenario = scenario_from_args(build_parser().parse_args(argv))
    except BadInput as err:
        message = str(err)
        assert message and "\n" not in message
        return
    scenario.validate()  # whatever gets through is a runnable scenario
    assert scenario.duration > 0 and scenario.n_modes >= 1
