"""Physical parameters of the arms, in SI units, with the thesis defaults.

Every parameter class validates itself on construction and again through
``validate()`` (called by the scenario loader after YAML fields are set), and
raises a ``ValueError`` whose message names the field and what is allowed.
"""


import dataclasses
import math


def _check_finite(obj: object, name: str) -> float:
    value = getattr(obj, name)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(
            f"{type(obj).__name__}.{name} must be a number, got {value!r}"
        )
    if not math.isfinite(value):
        raise ValueError(
            f"{type(obj).__name__}.{name} must be finite, got {value!r}"
        )
    return float(value)


def check_positive(obj: object, *names: str) -> None:
    """Raise ValueError unless each named field is a finite number > 0."""
    for name in names:
        if _check_finite(obj, name) <= 0.0:
            raise ValueError(
                f"{type(obj).__name__}.{name} must be > 0, "
                f"got {getattr(obj, name)!r}"
            )


def check_nonnegative(obj: object, *names: str) -> None:
    """Raise ValueError unless each named field is a finite number >= 0."""
    for name in names:
        if _check_finite(obj, name) < 0.0:
            raise ValueError(
                f"{type(obj).__name__}.{name} must be >= 0, "
                f"got {getattr(obj, name)!r}"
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

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        check_positive(self, "m1", "m2", "l1", "l2")
        check_nonnegative(self, "lc1", "lc2", "I1", "I2", "gravity")
        for lc, l in (("lc1", "l1"), ("lc2", "l2")):
            if getattr(self, lc) > getattr(self, l):
                raise ValueError(
                    f"RigidTwoLinkParams.{lc} must lie in [0, {l}] "
                    f"= [0, {getattr(self, l)}], got {getattr(self, lc)!r}"
                )
