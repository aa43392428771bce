"""The spin-up benchmark of Kane, Ryan and Banerjee (1987),
diagrams/spin_up_kane.yaml: a 10 m beam whose hub follows a prescribed
spin-up to 6 rad/s, above the link's first frequency (3.8 rad/s)."""

import numpy as np
from segment_chain import prescribed_spin_up

from drake_flex.run import run
from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import resolve


def _scenario(duration: float):
    s = load_scenario(filename=str(resolve("spin_up_kane")))
    s.duration = duration
    return s


def test_with_stiffening_the_tip_follows_the_exact_chain():
    """The tip's transverse deflection dips to about -0.57 m near t = 7 s.
    The bar chain converges as 1/N^2 (10 segments -0.5798 m, 20 -0.5752),
    so its limit is w_20 + (w_20 - w_10) / 3; ours (4 modes, the chain's
    stiffening) is within 1% of that limit's peak, within 2% of the
    10-segment chain's, and the hub follows the profile exactly."""
    result = run(_scenario(9.0))
    assert result.metrics["stable"] and result.fast_path
    t, x = result.signals["state"]
    tip = result.signals["tip_position"][1]
    th = x[0]
    w = -np.sin(th) * tip[0] + np.cos(th) * tip[1]
    peaks = {}
    for n in (10, 20):
        times, w_chain = prescribed_spin_up(result.scenario.flex1, n, 6.0,
                                            15.0, 9.0)
        peaks[n] = np.min(w_chain)
        assert abs(t[np.argmin(w)] - times[np.argmin(w_chain)]) < 0.3
    limit = peaks[20] + (peaks[20] - peaks[10]) / 3.0
    assert abs(np.min(w) / limit - 1.0) < 0.01
    assert abs(np.min(w) / peaks[10] - 1.0) < 0.02
    assert np.max(np.abs(result.signals["reference"][1][0] - th)) < 1e-6


def test_without_stiffening_the_spin_up_diverges():
    s = _scenario(14.0)
    s.flex1.beam.geometric_stiffening = False
    result = run(s)
    assert result.diverged and not result.metrics["stable"]
    assert 5.0 < result.metrics["diverged_at"] < 14.0
    assert "divergence limit" in result.metrics["reason"]
