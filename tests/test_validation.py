"""The rotary flexible link against its measured record
(drake_flex.app.validation, docs/validation.md): the identified model
predicts each held-out half at least as well as the published linear
model on the same window, for alpha (from the servo angle as prescribed
hub motion, and from the voltage) and for theta (from the voltage, with
its drift's offset fitted, beside the published model with its own); its
first frequency is within 3% of the data-only estimate; the data-only
estimator recovers a known mode; the committed report is the study's."""

import re

import numpy as np
import pytest

from drake_flex.analysis.modal_estimate import first_mode
from drake_flex.analysis.replay_fit import linear_replay
from drake_flex.app.validation import record
from drake_flex.app.validation_text import DOCS, write_report


def test_the_report_holds_and_is_the_committed_one(tmp_path):
    """One study (it takes tens of seconds), written as
    scripts/validation_report.py writes it: each split's identified first
    frequency within 3% of the data-only estimate; on each held-out half
    the identified model at least as good as the published one, for
    alpha from the prescribed motion, and for theta and alpha from the
    voltage (beside the published model as published and with its own
    offset fitted); docs/validation.md is what the study gives now (its
    run time aside: regenerate it with python
    scripts/validation_report.py)."""
    found = write_report(tmp_path)
    data = found.data_mode.frequency
    for split in found.splits:
        frequency, _ = split.modes[0]
        assert abs(frequency - data) <= 0.03 * data, split.train
        motion = split.fits["motion"]
        assert motion["identified"]["validate"]["alpha"] >= \
            motion["published"]["validate"]["alpha"], split.train
        voltage = split.fits["voltage"]
        ours = voltage["identified"]["validate"]
        for theirs in ("published", "published, its offset fitted"):
            for signal in ("theta", "alpha"):
                assert ours[signal] >= voltage[theirs]["validate"][signal], \
                    (split.train, theirs, signal)
    strip = re.compile(r"in \d+ s\.")
    committed = (DOCS / "validation.md").read_text()
    written = (tmp_path / "validation.md").read_text()
    assert strip.sub("", committed) == strip.sub("", written)
    assert (tmp_path / "images" / "validation.png").stat().st_size > 0


def test_the_data_only_estimate_recovers_a_known_mode():
    """alpha made from the record's hub angle by a known mode (3.2 Hz,
    1.5% damping, the clamped beam's numerator -1.4 s^2), with 1 mrad of
    noise: its frequency back to 0.2% and its damping to 10%."""
    table = record()
    t = table.time - table.time[0]
    theta = table.columns["theta_rad"]
    w, zeta = 2 * np.pi * 3.2, 0.015
    A = [[0.0, 1.0], [-w * w, -2 * zeta * w]]
    B = [[0.0], [1.0]]
    # -1.4 s^2 / (s^2 + 2 zeta w s + w^2) = -1.4 (1 - (2 zeta w s + w^2)
    # / (...)): y = -1.4 theta + 1.4 (w^2 z + 2 zeta w z')
    z = linear_replay(A, B, np.eye(2), t, theta[None, :], hold="foh")
    alpha = -1.4 * theta + 1.4 * (w * w * z[0] + 2 * zeta * w * z[1])
    noisy = alpha + 1e-3 * np.random.default_rng(3).standard_normal(t.size)
    mode = first_mode(t, theta, noisy)
    assert mode.frequency == pytest.approx(3.2, rel=2e-3)
    assert mode.damping == pytest.approx(zeta, rel=0.1)
    assert mode.b[0] == pytest.approx(-1.4, rel=0.02)
