"""The parts of a planar chain (drake_flex.models.chain): rigid and
flexible links, hubs, and a link's moments of mass in its own frame."""

from __future__ import annotations

import dataclasses

import numpy as np

from drake_flex.params import BeamParams


@dataclasses.dataclass
class RigidLink:
    """A rigid link: length, mass, centre of mass (from its joint) and
    inertia about the centre of mass (SI)."""

    length: float
    mass: float
    com: float
    inertia: float


@dataclasses.dataclass
class FlexibleLink:
    """An Euler-Bernoulli link by ``n_modes`` assumed modes; ``beam``'s
    payload fields are ignored (the chain sets the load it carries)."""

    beam: BeamParams
    n_modes: int = 2


@dataclasses.dataclass
class Hub:
    """The body at a joint: mass (at the joint) and inertia (turning with
    the link it drives)."""

    mass: float = 0.0
    inertia: float = 0.0


@dataclasses.dataclass(frozen=True)
class Moments:
    """A link's mass in its own frame: m, S_x, I_0 (about the joint), and
    for a flexible link S_v, W, N and its modal columns."""

    m: float
    Sx: float
    I0: float
    Sv: np.ndarray | None = None
    W: np.ndarray | None = None
    N: np.ndarray | None = None
    columns: slice | None = None


def leggauss01(n: int) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w
