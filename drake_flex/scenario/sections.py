"""The sections of a scenario every arm and law shares: reference, initial
condition, disturbance, saturation, actuators, digital control, design, model
error, payload change and the divergence limits. Per-joint vectors
(``per_joint``) hold the two-joint defaults; an arm with n joints takes
the first n."""

import dataclasses
import math
import sys

import numpy as np

from drake_flex.base.checks import (
    check_choice,
    check_modes,
    check_positive,
    check_vector,
    per_joint,
)
from drake_flex.models.beam import MAX_MODES
from drake_flex.models.motor import DcMotorParams
from drake_flex.systems.motor import DRIVES

RIGID_TARGET = [-math.pi, math.pi / 2]  # thesis chapter 3's step target
REFERENCES = ("step", "sine", "spin_up")  # reference.kind


@dataclasses.dataclass
class PrefilterConfig:
    """The second-order trajectory calculus (3.14) between r and the law."""

    enabled: bool = False
    T: float = 0.5
    d: float = 0.9


@dataclasses.dataclass
class ShaperConfig:
    """An input shaper on the step (drake_flex.models.shaping): ``kind`` none,
    zv, zvd or ei, designed for the mode of ``frequency`` [rad/s] and
    ``damping`` (null: the closed loop's first flexible mode, linearised
    by Drake about the target); ``tolerance`` is EI's residual at the
    design frequency."""

    kind: str = "none"
    frequency: float | None = None
    damping: float | None = None
    tolerance: float = 0.05

    def validate(self, reference_kind: str) -> None:
        """ValueError naming the first invalid field."""
        from drake_flex.models.shaping import KINDS

        check_choice("reference.shaper.kind", self.kind, KINDS)
        if self.kind == "none":
            return
        if reference_kind != "step":
            raise ValueError("reference.shaper shapes a step; the "
                             f"reference is {reference_kind!r}")
        if self.frequency is not None:
            check_positive("reference.shaper.frequency", self.frequency)
        if self.damping is not None and not 0.0 <= self.damping < 1.0:
            raise ValueError("reference.shaper.damping must be in [0, 1), "
                             f"got {self.damping!r}")
        if not 0.0 < self.tolerance < 1.0:
            raise ValueError("reference.shaper.tolerance must be in (0, 1),"
                             f" got {self.tolerance!r}")


@dataclasses.dataclass
class ReferenceConfig:
    """``step`` to ``target``; ``sine``: r = amplitude sin(frequency t);
    ``spin_up``: joint 1 spun up to ``spin_rate`` [rad/s] in ``spin_time``
    [s] by Kane, Ryan and Banerjee's profile (drake_flex.systems.blocks.
    SpinUpReference), the other joints held at 0."""

    kind: str = "step"
    target: list[float] = per_joint(*RIGID_TARGET)
    amplitude: list[float] = per_joint(1.0, 1.0)
    frequency: list[float] = per_joint(1.0, 1.0)
    spin_rate: float = 6.0
    spin_time: float = 15.0
    prefilter: PrefilterConfig = dataclasses.field(
        default_factory=PrefilterConfig
    )
    shaper: ShaperConfig = dataclasses.field(default_factory=ShaperConfig)

    def validate(self, n: int) -> None:
        """ValueError naming the first invalid field (n joints)."""
        check_choice("reference.kind", self.kind, REFERENCES)
        for name in ("target", "amplitude", "frequency"):
            check_vector(f"reference.{name}", getattr(self, name), n)
        for name in ("T", "d"):
            check_positive(f"reference.prefilter.{name}",
                           getattr(self.prefilter, name))
        if self.prefilter.T ** 2 < sys.float_info.min:  # (3.14): 1/T^2
            raise ValueError("reference.prefilter.T must be at least "
                             "1e-154 s (the prefilter divides by T^2), "
                             f"got {self.prefilter.T!r}")
        check_positive("reference.spin_time", self.spin_time)
        self.shaper.validate(self.kind)
        if not math.isfinite(self.spin_rate):
            raise ValueError("reference.spin_rate must be finite, got "
                             f"{self.spin_rate!r}")


@dataclasses.dataclass
class InitialCondition:
    """Initial joint positions q and velocities v (rad, rad/s)."""

    q: list[float] = per_joint(-math.pi / 2, 0.0)  # the thesis's set I
    v: list[float] = per_joint(0.0, 0.0)


@dataclasses.dataclass
class DisturbanceConfig:
    """A constant joint torque (N m) switched on at ``start_time`` (s)."""

    torque: list[float] = per_joint(0.0, 0.0)
    start_time: float = 0.0


@dataclasses.dataclass
class ControlConfig:
    """The law as a digital controller: null ``sample_period`` is the
    continuous law; a period h [s] samples its inputs and holds its
    torque every h s from t = 0 (its state carried by the exact
    zero-order-hold discretisation, drake_flex.systems.sampling), the
    torque applied ``delay_periods`` samples late (0, or 1 for a
    computation delay of one period). The law's filter runs at the same
    period."""

    sample_period: float | None = None
    delay_periods: int = 0

    def validate(self) -> None:
        """ValueError naming the first invalid field."""
        from drake_flex.systems.sampling import check_sampling

        check_sampling("control", self.sample_period, self.delay_periods)

    def law_arguments(self) -> dict:
        """The sampling arguments of a law's constructor."""
        return {"sample_period": self.sample_period,
                "delay_periods": self.delay_periods}


@dataclasses.dataclass
class DesignConfig:
    """What a design rule at a sample period must survive:
    ``damping_floor``, the modal damping ratio of every mode of the beam
    refined to 12 modes on which the sampled loop must keep its margins
    (metal links: 0.005-0.02)."""

    damping_floor: float = 0.005

    def validate(self) -> None:
        """ValueError unless 0 <= damping_floor < 1."""
        if not 0.0 <= self.damping_floor < 1.0:
            raise ValueError("design.damping_floor must be a modal damping "
                             f"ratio in [0, 1), got {self.damping_floor!r}")


@dataclasses.dataclass
class SaturationConfig:
    """Actuator limits |tau_i| <= limit_i (N m), off by default."""

    enabled: bool = False
    limit: list[float] = per_joint(50.0, 50.0)


@dataclasses.dataclass
class ModelErrorConfig:
    """A deliberately wrong model in the model-based controllers (ct,
    dynamic): the flexible link's payload mass and inertia as the
    controller believes them, as factors of the plant's (1 = exact), and
    ``n_modes``, the modes of the controller's model (null: the plant's),
    to study a design on a truncated model (spillover)."""

    payload_mass_scale: float = 1.0
    payload_inertia_scale: float = 1.0
    n_modes: int | None = None

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        for name in ("payload_mass_scale", "payload_inertia_scale"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"model_error.{name} must be >= 0, got "
                                 f"{value!r}")
        check_modes("model_error.n_modes", self.n_modes, MAX_MODES,
                    allow_none=True)

    def model_for(self, model):
        """``model`` itself, or the copy with this payload error or these
        modes (a rigid arm's model is itself)."""
        if not model.flexible_links or (
                self.payload_mass_scale == 1.0
                and self.payload_inertia_scale == 1.0
                and self.n_modes in (None, model.modes_per_link)):
            return model
        mass, inertia = model.payload
        params = model.params_with(payload=(
            mass * self.payload_mass_scale,
            inertia * self.payload_inertia_scale))
        n_modes = model.modes_per_link if self.n_modes is None \
            else self.n_modes
        return type(model)(params, n_modes)


@dataclasses.dataclass
class PayloadChangeConfig:
    """The flexible link's payload becomes ``mass`` (kg) and ``inertia``
    (kg m^2) at ``time`` (s); null time = no change. The mode basis stays
    the nominal payload's, the state is continuous (no impact modelled) and
    the controllers keep the nominal model."""

    time: float | None = None
    mass: float = 0.0
    inertia: float = 0.0

    def validate(self, flexible: bool, arms: list[str]) -> None:
        """Raise ValueError naming the first invalid field (``flexible``:
        the arm has a payload; ``arms``: those that do)."""
        if self.time is None:
            return
        if not flexible:
            raise ValueError("payload_change is for the flexible plants "
                             f"({', '.join(arms)})")
        for name, low in (("time", "0 s"), ("mass", "0"), ("inertia", "0")):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"payload_change.{name} must be >= {low}, "
                                 f"got {value!r}")


ACTUATORS = ("ideal", "dc_motor")  # actuators.kind


@dataclasses.dataclass
class ActuatorsConfig:
    """What turns the law's output into joint torque: ``ideal`` (the
    torque acts, as in the thesis) or ``dc_motor`` (every joint a DC
    motor and gear, ``motor``, drake_flex.models.motor: its voltage limit,
    back-EMF and friction act, and its rotor's inertia J_m G^2 joins the
    arm's mass matrix, which the model-based laws then design on).
    ``drive``: ``torque`` (a current-mode amplifier realises the law's
    torque) or ``voltage`` (the law's output is the voltage). ``motors``:
    one motor per joint, in the joints' order (a scenario file's list),
    instead of ``motor`` on every joint."""

    kind: str = "ideal"
    drive: str = "torque"
    motor: DcMotorParams = dataclasses.field(default_factory=DcMotorParams)
    motors: list[DcMotorParams] = dataclasses.field(default_factory=list)

    def validate(self, n: int) -> None:
        """Raise ValueError naming the first invalid field (``n``: the
        arm's joints)."""
        check_choice("actuators.kind", self.kind, ACTUATORS)
        check_choice("actuators.drive", self.drive, DRIVES)
        self.motor.validate()
        if self.motors and len(self.motors) != n:
            raise ValueError(f"actuators.motors must list one motor per "
                             f"joint ({n}) or none, got {len(self.motors)}")
        for motor in self.motors:
            motor.validate()

    def per_joint(self, n: int) -> list[DcMotorParams]:
        """The motor of each of the n joints."""
        return list(self.motors) if self.motors else [self.motor] * n

    def lags(self, n: int) -> list[float] | None:
        """Each joint's torque lag L / R [s] behind the current-mode drive
        (the design rules' actuator_lag); None: ideal, or volts in."""
        if self.kind != "dc_motor" or self.drive != "torque":
            return None
        return [m.electrical_time_constant for m in self.per_joint(n)]

    def with_rotors(self, params, n: int):
        """An arm's parameters with each motor's rotor inertia J_m G^2 on
        its joint's ``armature`` (themselves with ideal actuators)."""
        if self.kind != "dc_motor":
            return params
        armature = np.zeros(n) + np.asarray(params.armature or 0.0, float)
        reflected = [m.reflected_inertia for m in self.per_joint(n)]
        return dataclasses.replace(params, armature=(
            armature + np.asarray(reflected)).tolist())


@dataclasses.dataclass
class DivergenceConfig:
    """A run stops as diverged when a plant state exceeds
    ``max_abs_state`` or any other continuous state (controllers, filters;
    their fast transients are legitimately large) exceeds
    ``max_abs_internal_state``, or a state is not finite."""

    max_abs_state: float = 1.0e4
    max_abs_internal_state: float = 1.0e6
