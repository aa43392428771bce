"""Arms as planar chains (drake_flex.models.chain): the shipped arms with
their parameters, and De Luca and Siciliano's two-flexible-link arm."""

from __future__ import annotations

import copy
import dataclasses

from drake_flex.models.chain import FlexibleLink, Hub, PlanarChain, RigidLink
from drake_flex.models.params import (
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


def varied(chain: PlanarChain, n_modes: int | None = None,
           damping_ratio: float | None = None) -> PlanarChain:
    """``chain`` with ``n_modes`` per flexible link (their clamped-mass
    shapes) or every flexible link's modes damped by ``damping_ratio``;
    the rest as it is."""
    links = []
    for link in chain.links:
        if isinstance(link, FlexibleLink):
            beam = copy.deepcopy(link.beam)
            if damping_ratio is not None:
                beam.damping_ratios = [float(damping_ratio)]
            link = FlexibleLink(beam, link.n_modes if n_modes is None
                                else int(n_modes))
        links.append(dataclasses.replace(link))
    shapes = None if n_modes is not None else [
        m.shapes if m is not None else None for m in chain.modal]
    return PlanarChain(links, copy.deepcopy(chain.hubs), chain.payload_mass,
                       chain.payload_inertia, chain.g, chain.E1.copy(),
                       chain.nodes, shapes)
