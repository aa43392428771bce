"""Analysis of the arms and their closed loops.

- ``zero_dynamics``: zero dynamics, alpha* and modal frequencies (thesis
  4.14-4.16, design 3.5);
- ``closed_loop``: a scenario's whole diagram linearised by Drake, its
  poles split into slow, fast and internal beside the reference model's,
  and the reference model's response to a run's own reference;
- ``report``: the text ``run_diagram.py --poles`` prints.
"""

from drake_flex.analysis.closed_loop import (
    ClosedLoopPoles,
    closed_loop_poles,
    linearize_closed_loop,
    reference_model_deviation,
    reference_model_response,
)
from drake_flex.models.zero_dynamics import (
    alpha_star,
    dynamic_channel_poles,
    is_minimum_phase,
    natural_frequencies,
    zero_dynamics_eigenvalues,
    zero_dynamics_matrices,
)
from drake_flex.systems.controllers.reference_model import reference_model_poles

__all__ = [
    "ClosedLoopPoles",
    "alpha_star",
    "closed_loop_poles",
    "dynamic_channel_poles",
    "is_minimum_phase",
    "linearize_closed_loop",
    "natural_frequencies",
    "reference_model_deviation",
    "reference_model_poles",
    "reference_model_response",
    "zero_dynamics_eigenvalues",
    "zero_dynamics_matrices",
]
