"""Physical parameters of the arms, in SI units, with the thesis defaults.

Every parameter class validates itself on construction and again through
``validate()`` (called by the scenario loader after YAML fields are set), and
raises a ``ValueError`` whose message names the field and what is allowed.
"""


import dataclasses
import math

from drake_flex.models.param_checks import (
    check_armature,
    check_nonnegative,
    check_positive,
)


@dataclasses.dataclass
class RigidTwoLinkParams:
    """The rigid two-link planar arm of thesis section 2.1 (eq. 2.23-2.27).

    Thesis values: m = 1 kg, l = 1 m, lc = l/2, I = m l^2 / 12 about each
    link's centre of mass. ``gravity`` is the magnitude of g along -Y
    (m/s^2); 0 is the thesis's horizontal arm.
    """

    m1: float = 1.0
    m2: float = 1.0
    l1: float = 1.0
    l2: float = 1.0
    lc1: float = 0.5
    lc2: float = 0.5
    I1: float = 1.0 / 12.0
    I2: float = 1.0 / 12.0
    gravity: float = 0.0
    # reflected rotor inertia per joint (J_m G^2) [kg m^2]: added to the
    # mass matrix's joint diagonal (drake_flex.models.motor); [] none
    armature: list[float] = dataclasses.field(default_factory=list)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        check_armature(self, 2)
        check_positive(self, "m1", "m2", "l1", "l2")
        check_nonnegative(self, "lc1", "lc2", "I1", "I2", "gravity")
        for lc, l in (("lc1", "l1"), ("lc2", "l2")):
            if getattr(self, lc) > getattr(self, l):
                raise ValueError(
                    f"RigidTwoLinkParams.{lc} must lie in [0, {l}] "
                    f"= [0, {getattr(self, l)}], got {getattr(self, lc)!r}"
                )


@dataclasses.dataclass
class BeamParams:
    """A uniform flexible link of rectangular section (SI units).

    ``mass`` = rho * width * thickness * length and EI = E * width *
    thickness^3 / 12 follow from these fields. ``damping_ratios`` empty
    selects the thesis's E2 = diag(0.2 sqrt(K_ii)); otherwise
    E2 = diag(2 zeta_i omega_i (M_dd)_ii) with one ratio (for every mode)
    or one per mode (a model refined past them gives its higher modes
    the last one: drake_flex.models.beam.damping_matrix).
    ``geometric_stiffening`` keeps the link's axial foreshortening to
    second order in its kinematics and the whole kinetic energy of it
    (drake_flex.models.chain_stiffening: the arm is then its planar
    chain): the centrifugal stiffening a fast spin brings; off, the
    thesis's model.
    """

    length: float = 1.2
    density: float = 2700.0
    youngs_modulus: float = 69.0e9
    width: float = 0.05
    # 1.356 kg / (rho * width * length): the thesis gives the mass 1.356 kg
    # and the 8.37 mm section; this thickness keeps the mass exact.
    thickness: float = 1.356 / (2700.0 * 0.05 * 1.2)
    payload_mass: float = 0.0
    payload_inertia: float = 0.0
    damping_ratios: list[float] = dataclasses.field(default_factory=list)
    geometric_stiffening: bool = False

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        check_positive(self, "length", "density", "youngs_modulus", "width",
                       "thickness")
        check_nonnegative(self, "payload_mass", "payload_inertia")
        for name, what in (("mass", "density * width * thickness * length"),
                           ("EI", "youngs_modulus * width * thickness^3 / "
                            "12")):
            try:
                value = getattr(self, name)
            except OverflowError:
                value = math.inf
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(
                    f"{type(self).__name__}.{name} = {what} must be finite "
                    f"and > 0 in floating point, got {value!r}")
        for z in self.damping_ratios:
            if not (isinstance(z, (int, float)) and math.isfinite(z)
                    and z >= 0.0):
                raise ValueError(
                    f"{type(self).__name__}.damping_ratios must be finite "
                    f"and >= 0, got {self.damping_ratios!r}")

    @property
    def mass(self) -> float:
        """m_b = rho A L [kg]."""
        return self.density * self.width * self.thickness * self.length

    @property
    def EI(self) -> float:
        """Flexural rigidity [N m^2]."""
        return self.youngs_modulus * self.width * self.thickness**3 / 12.0


def _check_alpha(obj, name: str = "alpha") -> None:
    values = getattr(obj, name)
    values = values if isinstance(values, list) else [values]
    for a in values:
        if not (isinstance(a, (int, float)) and math.isfinite(a)
                and -1.0 <= a <= 1.0):
            raise ValueError(
                f"{type(obj).__name__}.{name} must lie in [-1, 1], "
                f"got {getattr(obj, name)!r}")


@dataclasses.dataclass
class FlexibleLinkParams:
    """The single flexible link of thesis section 4.3.1 (design 3.3).

    Thesis: m = 1.356 kg, l = 1.2 m; our defaults add aluminium
    (E = 69 GPa, rho = 2700 kg/m^3), a 5 cm wide section, a hub inertia
    J_h = 0.05 kg m^2 and no payload. ``alpha`` places the redefined output
    y = theta + alpha w_e / L (default 0.7; alpha* = 0.758 without payload).
    """

    beam: BeamParams = dataclasses.field(default_factory=BeamParams)
    hub_inertia: float = 0.05
    hub_damping: float = 0.0
    gravity: float = 0.0
    # reflected rotor inertia per joint (J_m G^2) [kg m^2]: added to the
    # mass matrix's joint diagonal (drake_flex.models.motor); [] none
    armature: list[float] = dataclasses.field(default_factory=list)
    alpha: float = 0.7

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        check_armature(self, 1)
        self.beam.validate()
        check_nonnegative(self, "hub_inertia", "hub_damping", "gravity")
        _check_alpha(self)


def _flex2_beam() -> BeamParams:
    # Link 2 of thesis ref. [55]: stainless steel, 5 cm x 0.9 mm, 0.6 m,
    # payload M_l = 0.251 kg, J_l = 0.11e-4 kg m^2 (design 3.4).
    return BeamParams(length=0.6, density=7981.0, youngs_modulus=194.0e9,
                      width=0.05, thickness=0.9e-3, payload_mass=0.251,
                      payload_inertia=0.11e-4)


@dataclasses.dataclass
class RigidFlexibleParams:
    """Rigid link 1 + flexible link 2, thesis section 4.3.2 (design 3.4).

    Link 1: a uniform aluminium bar, l1 = 0.20 m, m1 = 0.236 kg; at the
    elbow a mass M1 = 1 kg and an inertia J1 = 0.11e-3 kg m^2 that rotates
    with link 2; hub inertia J_h = 3.8e-5 kg m^2. ``alpha`` is per link
    (link 1 is rigid, so its entry has no effect); default 0.45 on link 2.
    """

    l1: float = 0.20
    m1: float = 0.236
    elbow_mass: float = 1.0
    elbow_inertia: float = 0.11e-3
    hub_inertia: float = 3.8e-5
    beam: BeamParams = dataclasses.field(default_factory=_flex2_beam)
    hub_damping: list[float] = dataclasses.field(
        default_factory=lambda: [0.0, 0.0])
    gravity: float = 0.0
    # reflected rotor inertia per joint (J_m G^2) [kg m^2]: added to the
    # mass matrix's joint diagonal (drake_flex.models.motor); [] none
    armature: list[float] = dataclasses.field(default_factory=list)
    alpha: list[float] = dataclasses.field(
        default_factory=lambda: [0.0, 0.45])

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        check_armature(self, 2)
        check_positive(self, "l1", "m1")
        check_nonnegative(self, "elbow_mass", "elbow_inertia",
                          "hub_inertia", "gravity")
        self.beam.validate()
        _check_per_link(self)


def _check_per_link(obj) -> None:
    """A two-link arm's hub_damping (2 values >= 0) and alpha (2 entries
    in [-1, 1])."""
    name = type(obj).__name__
    if len(obj.hub_damping) != 2 or any(
            not (math.isfinite(e) and e >= 0) for e in obj.hub_damping):
        raise ValueError(f"{name}.hub_damping must be 2 values >= 0, got "
                         f"{obj.hub_damping!r}")
    if len(obj.alpha) != 2:
        raise ValueError(f"{name}.alpha must have 2 entries (one per "
                         f"link), got {obj.alpha!r}")
    _check_alpha(obj)


def deluca_siciliano_beam(damping_ratios=()) -> BeamParams:
    """A link of De Luca and Siciliano's arm (1991): rho A = 0.2 kg/m,
    l = 0.5 m, EI = 1 N m^2 (a 2 cm wide aluminium-density section with
    E chosen to give that EI); ``damping_ratios`` as BeamParams' (empty:
    the thesis's E2)."""
    width, density, length = 0.02, 2700.0, 0.5
    thickness = 0.2 / (density * width)
    return BeamParams(length=length, density=density,
                      youngs_modulus=1.0 / (width * thickness**3 / 12.0),
                      width=width, thickness=thickness,
                      damping_ratios=list(damping_ratios))


def _deluca_siciliano_tip() -> BeamParams:
    beam = deluca_siciliano_beam()
    beam.payload_mass, beam.payload_inertia = 0.1, 0.0005
    return beam


@dataclasses.dataclass
class TwoFlexibleParams:
    """Two flexible links (the ``flexflex`` arm), De Luca and Siciliano's
    parameters: links of 0.1 kg and 0.5 m with EI = 1 N m^2, hub inertia
    0.1 kg m^2, a second hub of 1 kg and 0.1 kg m^2 at the elbow, and a
    payload of 0.1 kg and 0.0005 kg m^2 (``beam2``'s payload fields).
    ``beam1`` carries the elbow, link 2 and the payload (its clamped-mass
    load follows from them), so its own payload fields must be 0.
    ``alpha`` places y_i = theta_i + alpha_i w_i(l_i) / l_i per link."""

    beam1: BeamParams = dataclasses.field(
        default_factory=deluca_siciliano_beam)
    beam2: BeamParams = dataclasses.field(
        default_factory=_deluca_siciliano_tip)
    hub_inertia: float = 0.1
    elbow_mass: float = 1.0
    elbow_inertia: float = 0.1
    hub_damping: list[float] = dataclasses.field(
        default_factory=lambda: [0.0, 0.0])
    gravity: float = 0.0
    # reflected rotor inertia per joint (J_m G^2) [kg m^2]: added to the
    # mass matrix's joint diagonal (drake_flex.models.motor); [] none
    armature: list[float] = dataclasses.field(default_factory=list)
    alpha: list[float] = dataclasses.field(
        default_factory=lambda: [0.4, 0.4])

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        check_armature(self, 2)
        self.beam1.validate()
        self.beam2.validate()
        if self.beam1.payload_mass or self.beam1.payload_inertia:
            raise ValueError(
                "TwoFlexibleParams.beam1's payload fields must be 0: link "
                "1 carries the rest of the arm; the payload is beam2's")
        check_nonnegative(self, "hub_inertia", "elbow_mass",
                          "elbow_inertia", "gravity")
        _check_per_link(self)
