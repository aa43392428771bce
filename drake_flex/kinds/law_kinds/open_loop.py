"""No feedback: the recorded command of ``input.file`` (input.kind
command) played at the actuators, joint torques or, through a voltage
drive, motor voltages (drake_flex.systems.recorded)."""

import dataclasses

from drake_flex.kinds import LawKind, LawSystems, register_law


@dataclasses.dataclass
class OpenLoopConfig:
    """No settings of its own: the ``input`` section says what is played."""

    def validate(self, arm) -> None:
        """Nothing to check here (the input section checks the table)."""


def make(cfg: OpenLoopConfig, plant, model, scenario) -> LawSystems:
    """The table's columns as the ``actuation`` output, held as asked."""
    from drake_flex.systems.recorded import recorded_input

    return LawSystems(recorded_input(scenario.input, "actuation"))


KIND = register_law(LawKind(
    name="open_loop", config=OpenLoopConfig, make=make, state="joints",
    description="no feedback: a recorded command played (input.kind "
                "command)",
    symbolic=lambda cfg: "a recorded input (input.file) is played by the "
                         "Python systems",
    feedback=False,
))
