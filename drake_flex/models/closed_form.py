"""Arms whose one flexible link is the last (flex1, flex2): instances of
the planar chain (drake_flex.models.chain, through ChainArmModel) that
answer M, h, G, V_g, M^-1 b and the tip's position by the thesis's closed
forms (design 3.3, 3.4).

The closed forms are the chain's equations written out for these arms:
tests/test_chain.py checks them against the chain's own methods to 1e-10.
They are kept because they pay where Python evaluates the model (the
Python systems, Drake's Simulator, the design rule's linearisations):
``python benchmarks/bench_derivatives.py`` measured float forward
dynamics per call, closed forms against the chain, at 74 against 240 us
on flex1 with two modes (3.2x), 110 against 365 us on flex2 with two
(3.3x) and 139 against 339 us with five (2.4x). A compiled loop traces
either once, so there they only shorten the trace. They leave out
geometric stiffening, so with it on the chain's methods answer instead.
Everything else (the modal link and its K and E2, the output per flexible
link, the drawing's points, the energies) is the chain's.
"""

from __future__ import annotations

import functools

from drake_flex.models.chain import PlanarChain
from drake_flex.models.chain_arm import ChainArmModel
from drake_flex.models.flexible import FlexibleArmModel


def closed_form(method):
    """A method stating the thesis's closed form of what ChainArmModel
    computes over the chain; the chain's method answers when the arm has
    geometric stiffening."""
    generic = getattr(ChainArmModel, method.__name__)

    @functools.wraps(method)
    def answer(self, *args, **kwargs):
        if self.stiffening:
            return generic(self, *args, **kwargs)
        return method(self, *args, **kwargs)

    return answer


class ClosedFormArmModel(ChainArmModel):
    """The arm of ``chain`` (its last link flexible, the only one) with
    the output weights ``alpha``; ``link`` is that link's ModalLink, which
    the closed forms read. A subclass defines ``mass_matrix``, ``bias``,
    ``gravity``, ``gravity_potential`` and ``forward_kinematics`` with
    ``closed_form`` and sets what they need before calling this."""

    def __init__(self, chain: PlanarChain, alpha, n_modes: int) -> None:
        self.link = chain.modal[-1]
        self.modes_per_link = n_modes
        super().__init__(chain, alpha)
        if not self.stiffening and self._split != self.n_u:
            raise AssertionError("the closed forms' Schur complement needs "
                                 "the link's modal block constant")
        self.check_conditioning()

    # M^-1 b by the Schur complement on the link's constant modal block M_dd
    # (one n_u x n_u symbolic solve), and qdd from the closed forms' h and G
    solve_mass = closed_form(FlexibleArmModel.solve_mass)
    forward_dynamics = closed_form(FlexibleArmModel.forward_dynamics)

    def mode_basis(self):
        """The mode shapes the model keeps (``shapes`` of its class)."""
        return self.link.shapes
