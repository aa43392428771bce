"""The reference backend (drake_flex.compiled.backends): Drake's Simulator on
the Python systems themselves, their loggers keeping the signals."""

from __future__ import annotations

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import EventStatus

from drake_flex.base import interrupts
from drake_flex.compiled.backends.loop import (
    SimulatorLoop,
    Stop,
    over_budget,
    violation,
)


class PythonLoop(SimulatorLoop):
    """The diagram as built, integrated by Drake's Simulator (its
    SimulatorConfig applies); a monitor checks the divergence limits on
    every step, and the work budget ``max_steps`` (steps taken)."""

    backend = "python"

    def __init__(self, diagram, loggers: dict, initial_context,
                 max_steps: float = 1e9) -> None:
        self.diagram, self.loggers = diagram, loggers
        self.max_steps = max_steps
        self.simulator = Simulator(diagram)
        self.context = self.simulator.get_mutable_context()
        self.context.SetTimeStateAndParametersFrom(initial_context)
        self._stop: Stop | None = None

    def prepare(self, times, limits, names) -> None:
        super().prepare(times, limits, names)
        n = len(names)
        succeeded = EventStatus.Succeeded()
        steps = [0]

        def monitor(root_context):
            steps[0] += 1
            interrupts.check()  # a signal a library swallowed
            # every continuous state of the diagram: a controller or
            # filter state can blow up before the plant's does
            x = root_context.get_continuous_state_vector().CopyToVector()[:n]
            self.tick(root_context.get_time())
            why = violation(x, limits, names) or over_budget(
                steps[0], self.max_steps, root_context.get_time())
            if why is None:
                return succeeded
            self._stop = Stop(root_context.get_time(), why)
            # Failed/ReachedTermination must name the root Diagram
            return EventStatus.ReachedTermination(self.diagram, why)

        self.simulator.set_monitor(monitor)

    def collect(self, times: np.ndarray) -> dict:
        """The loggers' own samples (``times`` is their grid)."""
        signals = {}
        for name, logger in self.loggers.items():
            log = logger.FindLog(self.context)
            signals[name] = (log.sample_times().copy(), log.data().copy())
        return signals

    def statistics(self) -> dict:
        return {key.removeprefix("integrator_"): value for key, value in
                self.simulator.get_integrator().GetStatisticsSummary()}
