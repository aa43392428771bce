"""Arms as planar chains (drake_flex.models.chain): the shipped arms with
their parameters, and De Luca and Siciliano's two-flexible-link arm."""

from __future__ import annotations

from drake_flex.models.chain import FlexibleLink, Hub, PlanarChain, RigidLink
from drake_flex.params import (
    FlexibleLinkParams,
    RigidFlexibleParams,
    RigidTwoLinkParams,
    deluca_siciliano_beam,
)


def rigid2_chain(p: RigidTwoLinkParams | None = None) -> PlanarChain:
    """The rigid two-link arm (thesis 2.23-2.27)."""
    p = p or RigidTwoLinkParams()
    return PlanarChain([RigidLink(p.l1, p.m1, p.lc1, p.I1),
                        RigidLink(p.l2, p.m2, p.lc2, p.I2)],
                       gravity=p.gravity)


def flex1_chain(p: FlexibleLinkParams | None = None,
                n_modes: int = 2, shapes=None) -> PlanarChain:
    """The single flexible link on its hub (design 3.3); ``shapes`` its
    mode basis to keep (None: the clamped-mass shapes)."""
    p = p or FlexibleLinkParams()
    return PlanarChain([FlexibleLink(p.beam, n_modes)],
                       [Hub(0.0, p.hub_inertia)], p.beam.payload_mass,
                       p.beam.payload_inertia, p.gravity, p.hub_damping,
                       shapes=None if shapes is None else [shapes])


def flex2_chain(p: RigidFlexibleParams | None = None,
                n_modes: int = 2, shapes=None) -> PlanarChain:
    """Rigid link 1 (a uniform bar) and flexible link 2 (design 3.4); the
    elbow's mass and inertia are joint 2's hub; ``shapes`` link 2's mode
    basis to keep (None: the clamped-mass shapes)."""
    p = p or RigidFlexibleParams()
    return PlanarChain(
        [RigidLink(p.l1, p.m1, p.l1 / 2.0, p.m1 * p.l1**2 / 12.0),
         FlexibleLink(p.beam, n_modes)],
        [Hub(0.0, p.hub_inertia), Hub(p.elbow_mass, p.elbow_inertia)],
        p.beam.payload_mass, p.beam.payload_inertia, p.gravity,
        p.hub_damping, shapes=None if shapes is None else [None, shapes])


def deluca_siciliano(n_modes: int = 2, gravity: float = 0.0,
                     damping_ratios=(), nodes: int = 40) -> PlanarChain:
    """Their two-flexible-link arm: link masses 0.1 kg, hub inertias
    0.1 kg m^2, a 1 kg second hub, a 0.1 kg payload of 0.0005 kg m^2."""
    beam = deluca_siciliano_beam(damping_ratios)
    return PlanarChain(
        [FlexibleLink(beam, n_modes), FlexibleLink(beam, n_modes)],
        [Hub(0.0, 0.1), Hub(1.0, 0.1)], 0.1, 0.0005, gravity,
        nodes=nodes)
