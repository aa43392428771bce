"""The metrics' own numerics against the libraries they stand in for."""

import numpy as np
import pytest
from scipy.ndimage import uniform_filter1d

from drake_flex.metrics import moving_average


@pytest.mark.parametrize("window", [1, 2, 7, 8, 99, 150])
def test_moving_average_is_scipys_uniform_filter(window):
    """residual_vibration's average over one period: scipy's
    uniform_filter1d with mode nearest, odd and even windows, and windows
    longer than the signal."""
    rng = np.random.default_rng(window)
    w = np.cumsum(rng.standard_normal((3, 120)), axis=1) * 1e-2
    np.testing.assert_allclose(
        moving_average(w, window),
        uniform_filter1d(w, window, axis=-1, mode="nearest"),
        rtol=0, atol=1e-14)
