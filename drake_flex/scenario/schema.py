"""The scenario: everything one run needs, as plain dataclasses.

The shape follows Drake's ``examples/hardware_sim``: a ``Scenario`` holds a
``SimulatorConfig`` and is loadable with ``yaml_load_typed``. Each plant
kind and each law kind (drake_flex.kinds) has its own typed section, named
after it; ``plant`` and ``controller`` select which ones a run uses, so a
file or a ``--set`` override can name any field (``pd.kp``, ``rigid2.m2``,
``simulator_config.accuracy``). Files and overrides are applied by one
engine (drake_flex.scenario.overrides).

A kind module must not import this module at its top level: the schema is
built from the registry when this module is first imported.
"""

import dataclasses
import math

from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from drake_flex import kinds
from drake_flex.base import checks
from drake_flex.base.checks import check_choice, check_vector
from drake_flex.compiled.backends import BACKENDS, INTEGRATORS
from drake_flex.models.beam import MAX_MODES
from drake_flex.scenario.input_section import InputConfig
from drake_flex.scenario.sections import (
    RIGID_TARGET,
    ActuatorsConfig,
    ControlConfig,
    DesignConfig,
    DisturbanceConfig,
    DivergenceConfig,
    InitialCondition,
    ModelErrorConfig,
    PayloadChangeConfig,
    ReferenceConfig,
    SaturationConfig,
)
from drake_flex.scenario.sensors_section import SensorsConfig

__all__ = ["DEFAULT_LAW", "DEFAULT_PLANT", "RIGID_TARGET", "Scenario",
           "load_scenario"]

DEFAULT_PLANT, DEFAULT_LAW = "rigid2", "pd"  # the schema's defaults

MIN_ACCURACY = 100.0 * 2.220446049250313e-16  # 100 eps, scipy's rtol floor
MAX_STEPS = 1e9  # duration / max_step_size: a run that long is a mistake


def _default_simulator_config() -> SimulatorConfig:
    return SimulatorConfig(
        integration_scheme="runge_kutta3",
        accuracy=1.0e-6,
        max_step_size=0.01,
    )


def _field(factory):
    return dataclasses.field(default_factory=factory)


@dataclasses.dataclass
class ScenarioBase:
    """One run's sections every arm and law shares (``Scenario`` adds one
    section per registered kind)."""

    plant: str = DEFAULT_PLANT
    controller: str = DEFAULT_LAW
    duration: float = 10.0
    log_period: float = 1.0e-3
    n_modes: int = 2
    reference: ReferenceConfig = _field(ReferenceConfig)
    initial_condition: InitialCondition = _field(InitialCondition)
    disturbance: DisturbanceConfig = _field(DisturbanceConfig)
    saturation: SaturationConfig = _field(SaturationConfig)
    actuators: ActuatorsConfig = _field(ActuatorsConfig)
    control: ControlConfig = _field(ControlConfig)
    design: DesignConfig = _field(DesignConfig)
    sensors: SensorsConfig = _field(SensorsConfig)
    input: InputConfig = _field(InputConfig)
    model_error: ModelErrorConfig = _field(ModelErrorConfig)
    payload_change: PayloadChangeConfig = _field(PayloadChangeConfig)
    divergence: DivergenceConfig = _field(DivergenceConfig)
    simulator_config: SimulatorConfig = _field(_default_simulator_config)
    # compile the closed loop (drake_flex.compiled.backends; same trajectories
    # to the integrator's accuracy, 97-633x faster than the Python systems in
    # benchmarks/bench.py);
    # runs with Meshcat drawing or a payload change use the Python systems
    fast_path: bool = True
    # who runs the compiled loop (drake_flex.compiled.backends): native,
    # generated C built by the machine's C compiler; casadi, the expressions in
    # CasADi with SUNDIALS' CVODES, no compiler needed; auto: casadi where
    # no compiler builds native, or where the loop is stiff for dopri5
    # and clean of rounding (drake_flex.compiled.backends.choice), else native
    fast_path_backend: str = "auto"
    # who integrates it: for native, dopri5 (the loop itself in C, scipy's
    # RK45 method, rtol = atol = simulator_config.accuracy, steps up to
    # simulator_config.max_step_size; Drake's Simulator steps its updates)
    # or drake (the Simulator's integrator per simulator_config); for
    # casadi, cvodes; auto: the backend's first
    fast_path_integrator: str = "auto"
    # the work budget of a compiled loop: dopri5 makes at most this many
    # step attempts in the run, CVODES at most this many steps between two
    # logged samples; then the run stops as diverged, saying so (the
    # stiffest shipped run, flex2 + dynamic at K1 = 400, takes 1.0e8 on
    # dopri5, about 45 s; 1e9 is several minutes of C)
    max_steps: float = 1.0e9

    def plant_kind(self) -> kinds.PlantKind:
        """The selected arm's kind (ValueError for an unknown name)."""
        return kinds.plant(self.plant)

    def law_kind(self) -> kinds.LawKind:
        """The selected law's kind (ValueError for an unknown name)."""
        if self.controller not in kinds.laws():
            kind, extra = kinds.resolve_law(self.controller)
            raise ValueError(
                f"controller {self.controller!r} is an alias: set "
                f"controller={kind.name} with " + ", ".join(
                    f"{kind.name}.{k}={v}" for k, v in extra.items())
                + " (a scenario file, --set and for_plant do so)")
        return kinds.law(self.controller)

    def plant_params(self):
        """The parameter section of the selected plant."""
        return getattr(self, self.plant_kind().name)

    def law_config(self):
        """The config section of the selected law."""
        return getattr(self, self.law_kind().name)

    def law_label(self) -> str:
        """The run's controller name (``rigid-dynamic`` for the dynamic
        law's rigid design)."""
        return self.law_kind().run_label(self.law_config())

    def num_joints(self) -> int:
        """Number of actuated joints of the selected plant."""
        return self.plant_kind().num_joints

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        arm, law = self.plant_kind(), self.law_kind()
        if not law.supports(arm.name):
            available = [k for k, v in kinds.laws().items()
                         if v.supports(arm.name)]
            raise ValueError(
                f"controller {self.controller!r} is not available for plant "
                f"{self.plant!r}; available: {', '.join(available)}")
        for name in ("duration", "log_period"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be > 0 s, got {value!r}")
        check_choice("fast_path_backend", self.fast_path_backend, BACKENDS)
        backend = self.fast_path_backend
        allowed = ["auto"] + [i for b, names in INTEGRATORS.items()
                              if backend in ("auto", b) for i in names]
        check_choice(f"fast_path_integrator (backend {backend})",
                     self.fast_path_integrator, allowed)
        checks.check_modes("n_modes", self.n_modes, MAX_MODES)
        self.plant_params().validate()
        if arm.flexible:
            checks.check_damping_counts(arm.name, self.plant_params(),
                                        self.n_modes)
        law.config.validate(self.law_config(), arm)
        self._validate_sections(arm)
        self._validate_simulator()

    def _validate_sections(self, arm: kinds.PlantKind) -> None:
        n = arm.num_joints
        self.reference.validate(n)
        check_vector("initial_condition.q", self.initial_condition.q, n)
        check_vector("initial_condition.v", self.initial_condition.v, n)
        check_vector("disturbance.torque", self.disturbance.torque, n)
        if not self.disturbance.start_time >= 0.0:
            raise ValueError("disturbance.start_time must be >= 0 s, "
                             f"got {self.disturbance.start_time!r}")
        check_vector("saturation.limit", self.saturation.limit, n,
                     positive=True)
        self.model_error.validate()
        self.payload_change.validate(arm.flexible, [
            k for k, v in kinds.plants().items() if v.flexible])
        self.actuators.validate(arm.num_joints)
        self.control.validate()
        self.design.validate()
        self.sensors.validate(self.law_kind().name,
                              self.control.sample_period)
        self.input.validate(n, self.law_kind().name, self.duration)
        for name in ("max_abs_state", "max_abs_internal_state"):
            if not getattr(self.divergence, name) > 0.0:
                raise ValueError(
                    f"divergence.{name} must be > 0, "
                    f"got {getattr(self.divergence, name)!r}")

    def _validate_simulator(self) -> None:
        sc = self.simulator_config
        check_choice("simulator_config.integration_scheme",
                     sc.integration_scheme, GetIntegrationSchemes())
        if self.fast_path and self.fast_path_integrator != "drake" and (
                sc.integration_scheme != "runge_kutta3"
                or not sc.use_error_control):
            raise ValueError(
                "simulator_config.integration_scheme and use_error_control "
                "choose Drake's integrator: set fast_path_integrator=drake "
                "with them (dopri5 and cvodes always control their error)"
            )
        if not (math.isfinite(sc.accuracy) and sc.accuracy > 0.0):
            raise ValueError(
                f"simulator_config.accuracy must be > 0, got {sc.accuracy!r}"
            )
        if not (math.isfinite(self.max_steps) and self.max_steps >= 1):
            raise ValueError(f"max_steps must be >= 1, got "
                             f"{self.max_steps!r}")
        if sc.accuracy < MIN_ACCURACY:
            raise ValueError(
                f"simulator_config.accuracy must be >= {MIN_ACCURACY:.3g} "
                "(100 machine epsilons, the floor scipy also applies: a "
                f"tighter one cannot be honoured), got {sc.accuracy!r}")
        if not (math.isfinite(sc.max_step_size) and sc.max_step_size > 0):
            raise ValueError(
                "simulator_config.max_step_size must be > 0, "
                f"got {sc.max_step_size!r}"
            )
        if self.duration / sc.max_step_size > MAX_STEPS:
            raise ValueError(
                "simulator_config.max_step_size must allow the run in at "
                f"most {MAX_STEPS:.0e} steps (duration / max_step_size = "
                f"{self.duration / sc.max_step_size:.3g}), got "
                f"{sc.max_step_size!r}")

    @classmethod
    def for_plant(cls, plant: str = DEFAULT_PLANT,
                  controller: str = DEFAULT_LAW) -> "ScenarioBase":
        """The defaults for an arm and a law (or an alias of one): the
        dataclasses' defaults (the thesis's chapter 3 set-up for rigid2)
        cut to the arm's joints, then the arm's ``defaults`` and every
        law's ``defaults`` for it (the flexible arms: y from 0 to 1 rad,
        chapter 4's gains)."""
        from drake_flex.scenario.overrides import apply, set_value

        arm = kinds.plant(plant)
        s = cls(plant=arm.name)
        _fit_per_joint(s, arm.num_joints)
        s = apply(s, arm.defaults)
        for law in kinds.laws().values():
            s = apply(s, {f"{law.name}.{k}": v for k, v in
                          law.defaults.get(arm.name, {}).items()})
        return set_value(s, "controller", controller)


def _fit_per_joint(obj, n: int) -> None:
    """Cut (or extend by the last entry) every per-joint vector of ``obj``
    and its sections to ``n`` entries, in place."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if f.metadata.get("per_joint") and isinstance(value, list):
            setattr(obj, f.name, (value + value[-1:] * n)[:n])
        elif dataclasses.is_dataclass(value):
            _fit_per_joint(value, n)


def _make_schema() -> type:
    sections = [(k.name, k.params, _field(k.params))
                for k in kinds.plants().values()]
    sections += [(k.name, k.config, _field(k.config))
                 for k in kinds.laws().values()]
    return dataclasses.make_dataclass(
        "Scenario", sections, bases=(ScenarioBase,),
        namespace={"__module__": __name__,
                   "__doc__": "One run: the shared sections (ScenarioBase) "
                   "and one section per registered plant and law kind."})


Scenario = _make_schema()


def load_scenario(
    filename: str | None = None, data: str | None = None
) -> Scenario:
    """Load a Scenario from a YAML file or string: the defaults of its
    ``plant`` and ``controller`` (Scenario.for_plant), then each of its
    fields through the override engine (drake_flex.scenario.overrides), then
    validated. Raises ValueError with a one-line message naming the first
    unknown or invalid field."""
    from drake_flex.scenario.overrides import apply, leaves
    from drake_flex.scenario.yaml_text import parse_mapping, read_text

    text = read_text(filename) if filename else (data or "{}")
    tree = parse_mapping(text, "a scenario")
    plant = tree.pop("plant", DEFAULT_PLANT)
    controller = tree.pop("controller", DEFAULT_LAW)
    for name, value in (("plant", plant), ("controller", controller)):
        if not isinstance(value, str):
            raise ValueError(f"{name} must be a name, got {value!r:.40}")
    scenario = apply(Scenario.for_plant(plant, controller),
                     dict(leaves(tree)))
    scenario.validate()
    return scenario
