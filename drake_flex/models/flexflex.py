"""Two flexible links (``flexflex``), q = [theta1, theta2, delta1,
delta2]: the planar chain (drake_flex.models.chain) of two Euler-Bernoulli
links by assumed modes, hubs at both joints and a payload at the tip; De
Luca and Siciliano's arm by default."""

from __future__ import annotations

import copy

from drake_flex.models.chain import FlexibleLink, Hub, PlanarChain
from drake_flex.models.chain_arm import ChainArmModel
from drake_flex.models.params import TwoFlexibleParams


class TwoFlexibleLinkModel(ChainArmModel):
    """Model of the two-flexible-link arm; ``n_modes`` per link;
    ``shapes`` a mode basis per link to keep (a payload change)."""

    def __init__(self, params: TwoFlexibleParams | None = None,
                 n_modes: int = 2, shapes=None) -> None:
        self.params = params if params is not None else TwoFlexibleParams()
        self.params.validate()
        p = self.params
        chain = PlanarChain(
            [FlexibleLink(p.beam1, n_modes), FlexibleLink(p.beam2, n_modes)],
            [Hub(0.0, p.hub_inertia), Hub(p.elbow_mass, p.elbow_inertia)],
            p.beam2.payload_mass, p.beam2.payload_inertia, p.gravity,
            p.hub_damping, shapes=shapes)
        super().__init__(chain, p.alpha)
        self.modes_per_link = n_modes
        self.check_conditioning()

    @property
    def payload(self) -> tuple[float, float]:
        return self.params.beam2.payload_mass, \
            self.params.beam2.payload_inertia

    def params_with(self, payload=None, damping_ratio=None):
        params = copy.deepcopy(self.params)
        if payload is not None:
            params.beam2.payload_mass, params.beam2.payload_inertia = \
                map(float, payload)
        if damping_ratio is not None:
            for beam in (params.beam1, params.beam2):
                beam.damping_ratios = [float(damping_ratio)]
        return params
