"""The reference model Td^2 ydd + 2 xi Td yd + y = ... (thesis 3.17,
3.35) of the localization and dynamic laws."""

from __future__ import annotations

import numpy as np


def reference_model_poles(Td: float, xi: float, n: int) -> np.ndarray:
    """Roots of Td^2 s^2 + 2 xi Td s + 1, once per channel."""
    return np.tile(np.roots([Td**2, 2.0 * xi * Td, 1.0]), n)
