"""The parts of a planar chain (drake_flex.models.chain): rigid and
flexible links, hubs, and a link's moments of mass in its own frame."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

from drake_flex.models.params import BeamParams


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
    for a flexible link S_v, W, N and its modal columns (and, stiffened,
    its drake_flex.models.chain_stiffening.Foreshortening)."""

    m: float
    Sx: float
    I0: float
    Sv: np.ndarray | None = None
    W: np.ndarray | None = None
    N: np.ndarray | None = None
    columns: slice | None = None
    stiff: object = None  # a stiffened link's Foreshortening


@functools.lru_cache(maxsize=16)
def leggauss01(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [0, 1] (kept per n, read-only:
    every chain asks for the same)."""
    x, w = np.polynomial.legendre.leggauss(n)
    nodes, weights = 0.5 * (x + 1.0), 0.5 * w
    nodes.flags.writeable = weights.flags.writeable = False
    return nodes, weights


def carried_load(links, hubs, i: int, payload_mass: float,
                 payload_inertia: float) -> tuple[float, float]:
    """Mass beyond link i and its inertia about link i's tip, the arm
    stretched out (the clamped-mass shapes' load)."""
    mass, inertia, x = 0.0, 0.0, 0.0  # x: distance from the tip
    for j in range(i + 1, len(links)):
        hub = hubs[j]
        mass += hub.mass
        inertia += hub.inertia + hub.mass * x * x
        link = links[j]
        if isinstance(link, RigidLink):
            c = x + link.com
            mass += link.mass
            inertia += link.inertia + link.mass * c * c
            x += link.length
        else:
            m, L = link.beam.mass, link.beam.length
            mass += m
            inertia += m * (L * L / 3.0 + x * L + x * x)
            x += L
    mass += payload_mass
    inertia += payload_inertia + payload_mass * x * x
    return mass, inertia


def cross_z(r):
    """z x r for a planar vector r."""
    return np.array([-r[1], r[0]])
