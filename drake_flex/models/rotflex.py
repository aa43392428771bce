"""The lab rotary flexible link (``rotflex``): a geared servo turning one
Euler-Bernoulli link clamped at its hub, a strain gauge at the link's
root, from the figures published for the device (the measured record's
README, drake_flex/data/quanser_rotflex/).

The servo is drake_flex.models.motor's ``DcMotorParams`` at its defaults
(the SRV02's: G = 70, Kt = Ke = 7.68e-3, R = 2.6 Ohm, eta = 0.9 x 0.69,
the equivalent inertia at the load 2.1e-3 kg m^2 as its rotor's J_m G^2,
0.02 N m s/rad of viscous friction at the load), so the hub's own inertia
is 0. The link: 0.42 m and 0.065 kg of stainless steel, 2.16 cm wide
(density 7900 kg/m^3, its thickness from its mass), with the Young's
modulus that gives the published first clamped frequency, 3 Hz:
EI = (2 pi 3)^2 rho A l^4 / 1.8751^4 (an effective modulus: the link's
exact section is not known, identification fits it); 0.75% damping in
every mode (a one-mode fit of the record gives 0.5-1%).

The deflection angle a lab reads, alpha, is the root gauge's strain
calibrated to the tip's angle from the hub's line in the first mode
(drake_flex.models.sensing.gauge_angle_matrix): w(l) / l while the link
bends in its first mode.
"""


import dataclasses
import math

from drake_flex.models.params import BeamParams, FlexibleLinkParams

LENGTH, MASS, WIDTH, DENSITY = 0.42, 0.065, 0.0216, 7900.0
CLAMPED_HZ = 3.0  # the published first clamped frequency
BETA1 = 1.875104068711961  # cos(b) cosh(b) = -1, the clamped-free root
DAMPING = 0.0075
# the linear model published with the record (its README): x = [theta,
# alpha, theta', alpha'], input the servo's voltage [V]
PUBLISHED_A = [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0],
               [0.0, 623.7468, -39.8205, 0.0], [0.0, -964.8452, 40.3205, 0.0]]
PUBLISHED_B = [0.0, 0.0, 61.6326, -61.6326]


def published_motion_model() -> tuple[list, list]:
    """The published model with its hub angle prescribed: its two rows,
    theta'' = A21 alpha + A22 theta' + B2 V and alpha'' = A31 alpha +
    A32 theta' + B3 V with B3 = -B2, add up to alpha'' = (A21 + A31)
    alpha + (A22 + A32) theta' - theta''. (A, B) of x = [alpha, alpha'],
    input [theta', theta'']."""
    A, B = PUBLISHED_A, PUBLISHED_B
    if B[3] != -B[2]:
        raise ValueError("the published rows do not share their input")
    return ([[0.0, 1.0], [A[2][1] + A[3][1], 0.0]],
            [[0.0, 0.0], [A[2][2] + A[3][2], -1.0]])


def rotflex_beam(damping_ratios=(DAMPING,)) -> BeamParams:
    """The link of the module doc."""
    thickness = MASS / (DENSITY * WIDTH * LENGTH)
    rho_A = MASS / LENGTH
    EI = (2.0 * math.pi * CLAMPED_HZ)**2 * rho_A * LENGTH**4 / BETA1**4
    E = EI / (WIDTH * thickness**3 / 12.0)
    return BeamParams(length=LENGTH, density=DENSITY, youngs_modulus=E,
                      width=WIDTH, thickness=thickness,
                      damping_ratios=list(damping_ratios))


@dataclasses.dataclass
class RotflexParams(FlexibleLinkParams):
    """The rotary flexible link's arm (module doc): the link clamped at a
    hub whose inertia is the servo's (``actuators``), no gravity (the
    link turns in a horizontal plane); ``alpha`` of the redefined output
    as flex1's."""

    beam: BeamParams = dataclasses.field(default_factory=rotflex_beam)
    hub_inertia: float = 0.0


__all__ = ["PUBLISHED_A", "PUBLISHED_B", "RotflexParams",
           "published_motion_model", "rotflex_beam"]
