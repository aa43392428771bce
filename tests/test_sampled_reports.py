"""What the design rules report at 1 kHz and 500 Hz on flex2 and flexflex
(the dynamic law integrated once and with its differentiating filter,
computed torque), checked against Drake's own linearisation of the
sampled loop on the beam refined to 12 modes at the 0.5% floor
(tests/drake_sampled_loop.py: Drake's Linearize and
DiscreteTimeApproximation of the arm, the package's discrete law, the
loop linearised by Drake's automatic differentiation).

In a diagram where the arm is itself discrete, every state updates from
the values before the sample, so the arm's held torque is the one the
law computed a period earlier: the law built with no delay there is the
rule's loop with its one-period computation delay."""

import numpy as np
import pytest

from drake_flex.diagram import make_law, make_plant
from drake_flex.scenario import load_scenario
from drake_flex.systems.controllers import design_sampled as ds
from drake_flex.systems.controllers.design_loop import refined, with_damping
from tests.drake_sampled_loop import drake_loop, nonzero_poles, rule_loop

FLOOR = 0.005


def scenario(arm: str, law: str, h: float, delay: int, extra: str = ""):
    kind, _, acceleration = law.partition("-")
    text = (f"plant: {arm}\ncontroller: {kind}\ncontrol: {{sample_period: "
            f"{h!r}, delay_periods: {delay}}}\n")
    if kind == "dynamic":
        text += f"dynamic: {{acceleration: {acceleration}{extra}}}\n"
    return load_scenario(data=text)


@pytest.mark.parametrize("rate", [1000.0, 500.0])
@pytest.mark.parametrize("law", ["dynamic-none", "dynamic-filter", "ct"])
@pytest.mark.parametrize("arm", ["flex2", "flexflex"])
def test_the_rules_report_is_drakes_sampled_loop(arm, law, rate):
    h = 1.0 / rate
    acceleration = law.partition("-")[2]
    given = scenario(arm, law, h, 1)
    ours = make_law(given, make_plant(given)).controller
    found = ours.design.sampled
    assert found.period == h and found.damping_floor == FLOOR
    if not found.realised:
        assert found.report and "\n" not in found.report
        assert f"{h:g} s (delay 1)" in found.report
    # the same design, built anew by the scenario at delay 0
    extra = ""
    if acceleration:
        extra = f", mu: {ours.design.mu!r}"
        if acceleration == "filter":
            extra += f", filter_mu: {ours.design.filter_mu!r}"
    again = scenario(arm, law, h, 0, extra)
    systems = make_law(again, make_plant(again))
    fine = with_damping(refined(ours.model), FLOOR)
    drake = drake_loop(systems.controller, systems.filter, fine, h)
    mine = rule_loop(ours, fine, h, acceleration)
    np.testing.assert_allclose(nonzero_poles(drake), nonzero_poles(mine),
                               atol=1e-6)
    if found.margins is None:  # the rule: unstable
        assert drake.spectral_radius() > 1.0
        assert "unstable" in found.report
        return
    assert drake.spectral_radius() < 1.0
    theirs = ds.margins(drake)
    np.testing.assert_allclose(theirs.gain_db, found.margins.gain_db,
                               atol=1e-3)
    np.testing.assert_allclose(theirs.phase_deg, found.margins.phase_deg,
                               atol=1e-3)
    assert found.realised == theirs.meets(ds.GAIN_MARGIN_DB,
                                          ds.PHASE_MARGIN_DEG)
    if not found.realised:
        worst = (f"{np.min(theirs.gain_db):.1f} dB and "
                 f"{np.min(theirs.phase_deg):.1f} deg")
        assert worst in found.report
