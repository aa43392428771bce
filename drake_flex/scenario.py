"""The scenario: everything one run needs, as plain dataclasses.

The shape follows Drake's ``examples/hardware_sim``: a ``Scenario`` holds a
``SimulatorConfig`` and is loadable with ``yaml_load_typed``. Each plant and
each controller has its own typed section; ``plant`` and ``controller``
select which ones a run uses, so a file or a ``--set`` override can name any
field (``pd.kp``, ``rigid2.m2``, ``simulator_config.accuracy``).
"""


import dataclasses
import math
from pathlib import Path

from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig
import yaml

from drake_flex.params import (
    FlexibleLinkParams,
    RigidFlexibleParams,
    RigidTwoLinkParams,
)

PLANTS = ("rigid2", "flex1", "flex2")
NUM_JOINTS = {"rigid2": 2, "flex1": 1, "flex2": 2}
# laws implemented per plant (the flexible-arm laws are still to come)
AVAILABLE = {"rigid2": ("pd", "ct", "loc", "dynamic"),
             "flex1": ("pd", "ct", "dynamic", "rigid-dynamic"),
             "flex2": ("pd", "ct", "dynamic", "rigid-dynamic")}
CONTROLLERS = ("pd", "ct", "loc", "dynamic", "rigid-dynamic")

# Thesis chapter 3 initial conditions (design section 4); set I is default.
INITIAL_CONDITIONS = {
    "I": [-math.pi / 2, 0.0],
    "II": [-math.pi / 2 + math.pi / 18, math.pi / 18],
    "III": [0.0, 0.0],
}
RIGID_TARGET = [-math.pi, math.pi / 2]


def thesis_ct_gains(T: float) -> tuple[float, float]:
    """Computed-torque gains of thesis section 3.2.1 for a prefilter time
    constant T: the loop ten times faster, lambda = 10/T, xi = 0.7,
    (Kp, Kd) = (lambda^2, 2 xi lambda)."""
    lam = 10.0 / T
    return lam**2, 2.0 * 0.7 * lam


def _list(*values: float):
    return dataclasses.field(default_factory=lambda: list(values))


@dataclasses.dataclass
class PdConfig:
    """Joint PD (3.2): per-joint gains, optional gravity compensation (3.9)."""

    kp: list[float] = _list(100.0, 100.0)
    kd: list[float] = _list(20.0, 20.0)
    gravity_compensation: bool = False


@dataclasses.dataclass
class ComputedTorqueConfig:
    """Computed torque (3.10-3.12); default: thesis design (b), T = 0.5."""

    kp: list[float] = _list(400.0, 400.0)
    kd: list[float] = _list(28.0, 28.0)


@dataclasses.dataclass
class LocalizationConfig:
    """Localization (3.17-3.22). ``K`` are the thesis's gain pairs (K1, K2),
    read as per-joint gains after the accordance matrix: k = D(q) diag(K).
    The differentiating filter uses the thesis's mu = 0.2, d = 3."""

    K: list[float] = _list(100.0, 200.0)
    Td: float = 1.0
    xi: float = 1.0
    accordance: str = "mass_matrix"
    filter_mu: float = 0.2
    filter_d: float = 3.0


@dataclasses.dataclass
class DynamicConfig:
    """Dynamic control (3.33-3.35) with the reference model
    Td^2 xdd + 2 xi Td xd + x = b1 rd + b0 r (thesis: 1, 1, 2, 1).

    Null fields follow the design rule (drake_flex.controllers.design):
    ``mu`` null is the thesis's 0.01, lowered on flexible arms so that the
    fast loop's lag 2 mu / sqrt(K1) stays within 2 ms Td; ``D1`` null is
    2 sqrt(K1); ``K0`` null is M_jj(nominal_q), the joints' rigid-body
    inertia (= B^-1 for the rigid arm). ``acceleration`` is ``filter`` (a
    differentiating filter on y; ``filter_mu`` null is mu / (2 sqrt(max
    K1)) on the rigid arm and, on flexible arms, the slowest filter that
    keeps the loop on the 12-mode model stable within a gain margin of
    1.5) or ``exact`` (the plant's ``controlled_acceleration`` port).
    ``D0`` > 0 gives (4.48)'s finite disturbance sensitivity instead of
    the integral action of D0 = 0. ``gravity_compensation`` adds the
    model's g(y) to the law where the arm has gravity (else the fast loop's
    lag leaves tau_f d(K0^-1 g)/dt in the slow motion).
    """

    K1: list[float] = _list(40.0, 40.0)
    mu: float | None = None
    D1: list[float] | None = None
    D0: list[float] = _list(0.0, 0.0)
    K0: list[list[float]] | None = None
    nominal_q: list[float] | None = None
    Td: float = 1.0
    xi: float = 1.0
    b1: float = 2.0
    b0: float = 1.0
    acceleration: str = "filter"
    filter_mu: float | None = None
    filter_d: float = 1.0
    # add the model's g(y) to u = K0 v when the arm has gravity
    gravity_compensation: bool = True

    def rigid_design_mu(self) -> tuple[float, float]:
        """(mu, filter_mu) of a design on the rigid model (thesis 4.4):
        mu null is 0.01, filter_mu null is mu / (2 sqrt(max K1))."""
        mu = 0.01 if self.mu is None else self.mu
        fm = (mu / (2.0 * math.sqrt(max(self.K1))) if self.filter_mu is None
              else self.filter_mu)
        return mu, fm


@dataclasses.dataclass
class PrefilterConfig:
    """The second-order trajectory calculus (3.14) between r and the law."""

    enabled: bool = False
    T: float = 0.5
    d: float = 0.9


@dataclasses.dataclass
class ReferenceConfig:
    """``step`` to ``target``, or ``sine``: r = amplitude sin(frequency t)."""

    kind: str = "step"
    target: list[float] = dataclasses.field(
        default_factory=lambda: list(RIGID_TARGET)
    )
    amplitude: list[float] = _list(1.0, 1.0)
    frequency: list[float] = _list(1.0, 1.0)
    prefilter: PrefilterConfig = dataclasses.field(
        default_factory=PrefilterConfig
    )


@dataclasses.dataclass
class InitialCondition:
    """Initial joint positions q and velocities v (rad, rad/s)."""

    q: list[float] = dataclasses.field(
        default_factory=lambda: list(INITIAL_CONDITIONS["I"])
    )
    v: list[float] = _list(0.0, 0.0)


@dataclasses.dataclass
class DisturbanceConfig:
    """A constant joint torque (N m) switched on at ``start_time`` (s)."""

    torque: list[float] = _list(0.0, 0.0)
    start_time: float = 0.0


@dataclasses.dataclass
class SaturationConfig:
    """Actuator limits |tau_i| <= limit_i (N m), off by default."""

    enabled: bool = False
    limit: list[float] = _list(50.0, 50.0)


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


@dataclasses.dataclass
class PayloadChangeConfig:
    """The flexible link's payload becomes ``mass`` (kg) and ``inertia``
    (kg m^2) at ``time`` (s); null time = no change. The mode basis stays
    the nominal payload's, the state is continuous (no impact modelled) and
    the controllers keep the nominal model."""

    time: float | None = None
    mass: float = 0.0
    inertia: float = 0.0


@dataclasses.dataclass
class DivergenceConfig:
    """A run stops as diverged when a plant state exceeds
    ``max_abs_state`` or any other continuous state (controllers, filters;
    their fast transients are legitimately large) exceeds
    ``max_abs_internal_state``, or a state is not finite."""

    max_abs_state: float = 1.0e4
    max_abs_internal_state: float = 1.0e6


MIN_ACCURACY = 100.0 * 2.220446049250313e-16  # 100 eps, scipy's rtol floor
MAX_STEPS = 1e9  # duration / max_step_size: a run that long is a mistake


def _default_simulator_config() -> SimulatorConfig:
    return SimulatorConfig(
        integration_scheme="runge_kutta3",
        accuracy=1.0e-6,
        max_step_size=0.01,
    )


@dataclasses.dataclass
class Scenario:
    """One run: plant, controller, reference, disturbance, simulator."""

    plant: str = "rigid2"
    controller: str = "pd"
    duration: float = 10.0
    log_period: float = 1.0e-3
    rigid2: RigidTwoLinkParams = dataclasses.field(
        default_factory=RigidTwoLinkParams
    )
    flex1: FlexibleLinkParams = dataclasses.field(
        default_factory=FlexibleLinkParams
    )
    flex2: RigidFlexibleParams = dataclasses.field(
        default_factory=RigidFlexibleParams
    )
    n_modes: int = 2
    pd: PdConfig = dataclasses.field(default_factory=PdConfig)
    ct: ComputedTorqueConfig = dataclasses.field(
        default_factory=ComputedTorqueConfig
    )
    loc: LocalizationConfig = dataclasses.field(
        default_factory=LocalizationConfig
    )
    dynamic: DynamicConfig = dataclasses.field(default_factory=DynamicConfig)
    reference: ReferenceConfig = dataclasses.field(
        default_factory=ReferenceConfig
    )
    initial_condition: InitialCondition = dataclasses.field(
        default_factory=InitialCondition
    )
    disturbance: DisturbanceConfig = dataclasses.field(
        default_factory=DisturbanceConfig
    )
    saturation: SaturationConfig = dataclasses.field(
        default_factory=SaturationConfig
    )
    model_error: ModelErrorConfig = dataclasses.field(
        default_factory=ModelErrorConfig
    )
    payload_change: PayloadChangeConfig = dataclasses.field(
        default_factory=PayloadChangeConfig
    )
    divergence: DivergenceConfig = dataclasses.field(
        default_factory=DivergenceConfig
    )
    simulator_config: SimulatorConfig = dataclasses.field(
        default_factory=_default_simulator_config
    )
    # compile the closed loop (drake_flex.fastpath; same trajectories to
    # the integrator's accuracy, 97-633x faster than the Python systems in
    # benchmarks/bench.py);
    # runs with Meshcat drawing or a payload change use the Python systems
    fast_path: bool = True
    # native: generated C built by the machine's compiler (falls back to
    # symbolic without one); symbolic: Drake's SymbolicVectorSystem
    fast_path_backend: str = "native"
    # who integrates the native loop: dopri5, the loop itself in C
    # (scipy's RK45 method, rtol = atol = simulator_config.accuracy, steps
    # up to simulator_config.max_step_size; Drake's Simulator steps its
    # updates), or drake, the Simulator's integrator per simulator_config
    fast_path_integrator: str = "dopri5"
    # the work budget of the loop integrating itself (dopri5): at most this
    # many step attempts, then the run stops as diverged, saying so (the
    # stiffest shipped run, flex2 + dynamic at K1 = 400, takes 1.0e8, about
    # 45 s; 1e9 is several minutes of C)
    max_steps: float = 1.0e9

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        if self.plant not in PLANTS:
            raise ValueError(
                f"plant must be one of {', '.join(PLANTS)}, "
                f"got {self.plant!r}"
            )
        if self.controller not in CONTROLLERS:
            raise ValueError(
                f"controller must be one of {', '.join(CONTROLLERS)}, "
                f"got {self.controller!r}"
            )
        for name in ("duration", "log_period"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be > 0 s, got {value!r}")
        if self.fast_path_backend not in ("native", "symbolic"):
            raise ValueError(
                f"fast_path_backend must be native or symbolic, got "
                f"{self.fast_path_backend!r}"
            )
        if self.fast_path_integrator not in ("dopri5", "drake"):
            raise ValueError(
                f"fast_path_integrator must be dopri5 or drake, got "
                f"{self.fast_path_integrator!r}"
            )
        sc = self.simulator_config
        schemes = GetIntegrationSchemes()
        if sc.integration_scheme not in schemes:
            raise ValueError(
                "simulator_config.integration_scheme must be one of "
                f"{', '.join(schemes)}, got {sc.integration_scheme!r}")
        if self.fast_path and self.fast_path_integrator == "dopri5" and (
                sc.integration_scheme != "runge_kutta3"
                or not sc.use_error_control):
            raise ValueError(
                "simulator_config.integration_scheme and use_error_control "
                "choose Drake's integrator: set fast_path_integrator=drake "
                "with them (dopri5, the default, always controls its error)"
            )
        if self.controller not in AVAILABLE[self.plant]:
            raise ValueError(
                f"controller {self.controller!r} is not available for plant "
                f"{self.plant!r} yet; available: "
                f"{', '.join(AVAILABLE[self.plant])}"
            )
        if isinstance(self.n_modes, bool) or not isinstance(
                self.n_modes, int) or self.n_modes < 1:
            raise ValueError(f"n_modes must be an integer >= 1, got "
                             f"{self.n_modes!r}")
        if self.plant != "rigid2" and self.pd.gravity_compensation:
            raise ValueError("pd.gravity_compensation is available for "
                             "rigid2 only")
        self.plant_params().validate()
        n = self.num_joints()
        ref = self.reference
        if ref.kind not in ("step", "sine"):
            raise ValueError(
                f"reference.kind must be step or sine, got {ref.kind!r}"
            )
        _check_vector("reference.target", ref.target, n)
        _check_vector("reference.amplitude", ref.amplitude, n)
        _check_vector("reference.frequency", ref.frequency, n)
        for name in ("T", "d"):
            value = getattr(ref.prefilter, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(
                    f"reference.prefilter.{name} must be > 0, got {value!r}"
                )
        _check_vector("initial_condition.q", self.initial_condition.q, n)
        _check_vector("initial_condition.v", self.initial_condition.v, n)
        _check_vector("disturbance.torque", self.disturbance.torque, n)
        if not self.disturbance.start_time >= 0.0:
            raise ValueError(
                "disturbance.start_time must be >= 0 s, "
                f"got {self.disturbance.start_time!r}"
            )
        _check_vector(
            "saturation.limit", self.saturation.limit, n, positive=True
        )
        for name, gains in (("pd", self.pd), ("ct", self.ct)):
            _check_vector(f"{name}.kp", gains.kp, n, nonnegative=True)
            _check_vector(f"{name}.kd", gains.kd, n, nonnegative=True)
        self._validate_loc(n)
        self._validate_dynamic(n)
        for name in ("payload_mass_scale", "payload_inertia_scale"):
            value = getattr(self.model_error, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"model_error.{name} must be >= 0, got "
                                 f"{value!r}")
        k = self.model_error.n_modes
        if k is not None and (isinstance(k, bool) or not isinstance(k, int)
                              or k < 1):
            raise ValueError(f"model_error.n_modes must be an integer >= 1 "
                             f"or null, got {k!r}")
        change = self.payload_change
        if change.time is not None:
            if self.plant == "rigid2":
                raise ValueError("payload_change is for the flexible plants "
                                 "(flex1, flex2)")
            if not (math.isfinite(change.time) and change.time >= 0.0):
                raise ValueError("payload_change.time must be >= 0 s, got "
                                 f"{change.time!r}")
            for name in ("mass", "inertia"):
                value = getattr(change, name)
                if not (math.isfinite(value) and value >= 0.0):
                    raise ValueError(f"payload_change.{name} must be >= 0, "
                                     f"got {value!r}")
        for name in ("max_abs_state", "max_abs_internal_state"):
            if not getattr(self.divergence, name) > 0.0:
                raise ValueError(
                    f"divergence.{name} must be > 0, "
                    f"got {getattr(self.divergence, name)!r}"
                )
        sc = self.simulator_config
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

    def _validate_loc(self, n: int) -> None:
        loc = self.loc
        _check_vector("loc.K", loc.K, n, nonnegative=True)
        for name in ("Td", "xi", "filter_mu", "filter_d"):
            _check_positive(f"loc.{name}", getattr(loc, name))
        if loc.accordance not in ("mass_matrix", "identity"):
            raise ValueError("loc.accordance must be mass_matrix or "
                             f"identity, got {loc.accordance!r}")

    def _validate_dynamic(self, n: int) -> None:
        dyn = self.dynamic
        _check_vector("dynamic.K1", dyn.K1, n, positive=True)
        _check_vector("dynamic.D0", dyn.D0, n, nonnegative=True)
        if dyn.D1 is not None:
            _check_vector("dynamic.D1", dyn.D1, n, positive=True)
        if dyn.K0 is not None:
            if len(dyn.K0) != n:
                raise ValueError(f"dynamic.K0 must be {n} rows of {n}, "
                                 f"got {len(dyn.K0)} rows")
            for row in dyn.K0:
                _check_vector("dynamic.K0 rows", row, n)
        if dyn.nominal_q is not None:
            _check_vector("dynamic.nominal_q", dyn.nominal_q, n)
        for name in ("Td", "xi", "filter_d"):
            _check_positive(f"dynamic.{name}", getattr(dyn, name))
        if dyn.mu is not None:
            _check_positive("dynamic.mu", dyn.mu)
        for name in ("b1", "b0"):
            if not math.isfinite(getattr(dyn, name)):
                raise ValueError(f"dynamic.{name} must be finite")
        if dyn.filter_mu is not None:
            _check_positive("dynamic.filter_mu", dyn.filter_mu)
        if dyn.acceleration not in ("filter", "exact"):
            raise ValueError("dynamic.acceleration must be filter or exact, "
                             f"got {dyn.acceleration!r}")

    def plant_params(self):
        """The parameter section of the selected plant."""
        return getattr(self, self.plant)

    def num_joints(self) -> int:
        """Number of actuated joints of the selected plant."""
        return NUM_JOINTS[self.plant]

    @classmethod
    def for_plant(cls, plant: str = "rigid2",
                  controller: str = "pd") -> "Scenario":
        """The defaults for a plant: the thesis's chapter 3 set-up for
        rigid2; for the flexible arms y from 0 to 1 rad (chapter 4) and a
        hub PD tuned to about 2.7 rad/s, damping ratio near 0.5-0.7."""
        s = cls(plant=plant, controller=controller)
        if plant not in NUM_JOINTS or plant == "rigid2":
            return s
        n = NUM_JOINTS[plant]
        s.reference.target = [1.0] * n
        s.reference.amplitude = [1.0] * n
        s.reference.frequency = [0.1] * n  # chapter 4 tracks sin(0.1 t)
        s.initial_condition.q = [0.0] * n
        s.initial_condition.v = [0.0] * n
        s.disturbance.torque = [0.0] * n
        s.saturation.limit = [50.0] * n
        gains = {"flex1": ([5.0], [2.0]), "flex2": ([2.0, 2.0], [1.0, 1.0])}
        s.pd.kp, s.pd.kd = (list(g) for g in gains[plant])
        # chapter 4: computed torque (Kp, Kd) = (100, 100), dynamic K1 = 100
        s.ct.kp, s.ct.kd = [100.0] * n, [100.0] * n
        s.dynamic.K1 = [100.0] * n
        s.dynamic.D0 = [0.0] * n
        s.loc.K = [s.loc.K[0]] * n
        return s


def _check_positive(name: str, value) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be > 0, got {value!r}")


def _check_vector(
    name: str,
    values,
    n: int,
    positive: bool = False,
    nonnegative: bool = False,
) -> None:
    if len(values) != n:
        raise ValueError(
            f"{name} must have {n} entries (one per joint), got {len(values)}"
        )
    for v in values:
        if not math.isfinite(v):
            raise ValueError(f"{name} entries must be finite, got {values}")
        if positive and v <= 0.0:
            raise ValueError(f"{name} entries must be > 0, got {values}")
        if nonnegative and v < 0.0:
            raise ValueError(f"{name} entries must be >= 0, got {values}")


class _UniqueKeyLoader(yaml.SafeLoader):
    """PyYAML's safe loader refusing a mapping that repeats a key (Drake's
    loader keeps the last one silently)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise ValueError(
                    f"the key {str(key)[:20]!r} appears twice (line "
                    f"{key_node.start_mark.line + 1})")
            seen.add(key)
        return super().construct_mapping(node, deep)


def refuse_duplicate_keys(text: str) -> None:
    """ValueError naming the first repeated key of ``text`` (YAML)."""
    for tag in ("!Uniform", "!Gaussian", "!UniformDiscrete", "!Deterministic",
                "!UniformVector", "!GaussianVector"):
        _UniqueKeyLoader.add_constructor(
            tag, lambda loader, node: loader.construct_mapping(node))
    try:
        yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 (safe)
    except yaml.YAMLError:
        return  # Drake's own parser reports syntax errors


def load_scenario(
    filename: str | None = None, data: str | None = None
) -> Scenario:
    """Load a Scenario from a YAML file or string, with defaults retained.

    Unknown keys raise (Drake's yaml_load_typed); values are validated.
    """
    kwargs = {"filename": filename} if filename else {"data": data or "{}"}
    refuse_duplicate_keys(Path(filename).read_text(encoding="utf-8")
                           if filename else (data or "{}"))
    # read plant and controller first, then load onto that plant's defaults
    first = yaml_load_typed(
        schema=Scenario, retain_map_defaults=True, **kwargs
    )
    scenario = yaml_load_typed(
        schema=Scenario, retain_map_defaults=True,
        defaults=Scenario.for_plant(first.plant, first.controller), **kwargs
    )
    scenario.validate()
    return scenario
