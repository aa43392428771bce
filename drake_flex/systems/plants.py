"""Drake plants: LeafSystems with continuous state that integrate a model.

State x = [q, qdot]; input port ``actuation`` (joint torques, zero when not
connected, as for MultibodyPlant); output ports ``state``,
``controlled_output`` ([y, ydot]), ``tip_position`` and ``tip_angle``, all
state-only so that a controller can close the loop without an algebraic
loop, and ``controlled_acceleration`` (ydd, a direct feedthrough of the
actuation). Each plant is a ``TemplateSystem`` (float, AutoDiffXd,
Expression), so ``Linearize`` and ``ToAutoDiffXd`` work on it.
"""

from __future__ import annotations

import copy

import numpy as np
from pydrake.symbolic import Expression, if_then_else
from pydrake.systems.framework import (
    BasicVector_,
    ContinuousStateIndex,
    InputPortIndex,
    LeafSystem_,
)

from drake_flex.models.chain_arm import ChainArmModel
from drake_flex.models.flex1 import FlexibleLinkModel
from drake_flex.models.flex2 import RigidFlexibleTwoLinkModel
from drake_flex.models.flexflex import TwoFlexibleLinkModel
from drake_flex.models.params import (
    FlexibleLinkParams,
    RigidFlexibleParams,
    RigidTwoLinkParams,
    TwoFlexibleParams,
)
from drake_flex.models.rigid2 import RigidTwoLinkModel
from drake_flex.systems.documented import template_system


def _declare_plant_ports(system, T, model) -> None:
    """Ports shared by every plant; ``model`` supplies the output maps."""
    nq, nu = model.n_q, model.n_u
    system.DeclareVectorInputPort("actuation", nu)
    system.DeclareContinuousState(nq, nq, 0)
    system.DeclareStateOutputPort("state", ContinuousStateIndex(0))
    state_only = {system.xc_ticket()}

    def _state(context):
        return context.get_continuous_state_vector().CopyToVector()

    def _controlled_output(context, output):
        output.SetFromVector(model.controlled_output(_state(context)))

    def _tip_position(context, output):
        output.SetFromVector(model.forward_kinematics(_state(context)[:nq]))

    def _tip_angle(context, output):
        output.SetFromVector(model.tip_angle(_state(context)[:nq]))

    def _controlled_acceleration(context, output):
        tau = actuation_or_zero(system, context, nu)
        output.SetFromVector(system.model_at(context).controlled_acceleration(
            _state(context), tau))

    n = model.n_links
    system.DeclareVectorOutputPort(
        "controlled_output", BasicVector_[T](2 * model.n_u),
        _controlled_output, prerequisites_of_calc=state_only,
    )
    system.DeclareVectorOutputPort(
        "tip_position", BasicVector_[T](2), _tip_position,
        prerequisites_of_calc=state_only,
    )
    system.DeclareVectorOutputPort(
        "tip_angle", BasicVector_[T](n), _tip_angle,
        prerequisites_of_calc=state_only,
    )
    # ydd depends on the actuation (direct feedthrough): the exact
    # acceleration a controller may use instead of a differentiating filter.
    # (its prerequisites declared: Drake need not trace the plant to find
    # its feedthrough, which evaluates every output on placeholder values)
    system.DeclareVectorOutputPort(
        "controlled_acceleration", BasicVector_[T](nu),
        _controlled_acceleration,
        prerequisites_of_calc={system.xc_ticket(), system.time_ticket(),
                               system.input_port_ticket(InputPortIndex(0))},
    )


def actuation_or_zero(system, context, n: int) -> np.ndarray:
    """The ``actuation`` input, or zeros when it is not connected."""
    port = system.get_input_port(0)
    if port.HasValue(context):
        return port.Eval(context)
    return np.zeros(n)


def _time_value(context) -> float:
    """The context's time as a float (a symbolic time counts as 0: both
    models have the same structure)."""
    t = context.get_time()
    if isinstance(t, float):
        return t
    if hasattr(t, "value"):  # AutoDiffXd
        return t.value()
    return float(t.Evaluate()) if not t.GetVariables().size() else 0.0


class _ModelPlant:
    """Derivatives shared by every plant: x' = [v, forward_dynamics].

    ``payload_change = (time, model)`` switches the dynamics to ``model``
    (the same arm with another payload, same mode basis) from ``time`` on;
    the state is continuous across the switch.
    """

    payload_change = None

    def model_at(self, context):
        """The model integrated at the context's time."""
        change = self.payload_change
        if change is not None and _time_value(context) >= change[0]:
            return change[1]
        return self.model

    def DoCalcTimeDerivatives(self, context, derivatives):
        x = context.get_continuous_state_vector().CopyToVector()
        change, t = self.payload_change, context.get_time()
        nq = self.model.n_q
        q, v = x[:nq], x[nq:]
        tau = actuation_or_zero(self, context, self.model.n_u)
        if change is not None and isinstance(t, Expression) and \
                t.GetVariables().size():
            # traced over time (drake_flex.compiled.backends): both models, the
            # switch an if-then-else on t
            before = self.model.forward_dynamics(q, v, tau)
            after = change[1].forward_dynamics(q, v, tau)
            qdd = np.array([if_then_else(t >= change[0], a, b)
                            for a, b in zip(after, before, strict=True)])
        else:
            qdd = self.model_at(context).forward_dynamics(q, v, tau)
        derivatives.get_mutable_vector().SetFromVector(
            np.concatenate([v, qdd])
        )


@template_system("RigidTwoLinkPlant_", __name__)
def RigidTwoLinkPlant_(T):
    """Rigid two-link arm, thesis (2.27): D qdd + C qd + g = tau."""

    class Impl(_ModelPlant, LeafSystem_[T]):
        def _construct(
            self,
            params: RigidTwoLinkParams | None = None,
            converter=None,
        ):
            LeafSystem_[T].__init__(self, converter=converter)
            self.params = copy.deepcopy(params or RigidTwoLinkParams())
            self.model = RigidTwoLinkModel(self.params)
            _declare_plant_ports(self, T, self.model)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.params, converter=converter)

    return Impl


def _define_flexible_plant(name: str, Model, Params, doc: str):
    """A TemplateSystem plant around a flexible model class.

    ``model`` may be passed instead of params to share a model object
    (its beam modes are computed once) with scalar conversions;
    ``payload_change = (time, model.with_payload(mass, inertia))`` makes the
    payload change mid-run.
    """

    def instantiate(T):
        class Impl(_ModelPlant, LeafSystem_[T]):
            def _construct(self, params=None, n_modes: int = 2, model=None,
                           payload_change=None, converter=None):
                LeafSystem_[T].__init__(self, converter=converter)
                if model is None:
                    model = Model(copy.deepcopy(params or Params()),
                                  n_modes)
                self.model, self.params = model, model.params
                self.payload_change = payload_change
                self.n_modes = model.n_modes
                _declare_plant_ports(self, T, self.model)

            def _construct_copy(self, other, converter=None):
                Impl._construct(self, model=other.model,
                                payload_change=other.payload_change,
                                converter=converter)

        return Impl

    instantiate.__name__ = name
    instantiate.__doc__ = doc + """

    Args:
        params: the arm's parameters (null: the thesis's).
        n_modes: assumed modes of the flexible link.
        model: a model object to share instead of params (scalar
            conversion shares the beam's modes so).
        payload_change: (time, model with the new payload), or None.
    """
    return template_system(name, __name__)(instantiate)


FlexibleLinkPlant_ = _define_flexible_plant(
    "FlexibleLinkPlant_", FlexibleLinkModel, FlexibleLinkParams,
    "Single flexible link (design 3.3), x = [theta, delta, thd, deltad].",
)

RigidFlexibleTwoLinkPlant_ = _define_flexible_plant(
    "RigidFlexibleTwoLinkPlant_", RigidFlexibleTwoLinkModel,
    RigidFlexibleParams,
    "Rigid link 1 + flexible link 2 (design 3.4), "
    "x = [q1, q2, delta, q1d, q2d, deltad].",
)

TwoFlexibleLinkPlant_ = _define_flexible_plant(
    "TwoFlexibleLinkPlant_", TwoFlexibleLinkModel, TwoFlexibleParams,
    "Two flexible links (a planar chain, drake_flex.models.chain), "
    "x = [theta1, theta2, delta1, delta2, thetadots, deltadots]; "
    "``n_modes`` per link.",
)


@template_system("PlanarChainPlant_", __name__)
def PlanarChainPlant_(T):
    """Any planar chain of rigid and flexible links as a plant: ``model``
    a ``ChainArmModel`` of its ``PlanarChain`` (drake_flex.models.chain),
    x = [joints, each flexible link's modes, their rates]; the ports of
    every plant. A shipped arm's own plant adds its parameters and payload
    changes; this one integrates the chain it is given.

    Args:
        model: the arm's model; scalar conversion shares it.
    """

    class Impl(_ModelPlant, LeafSystem_[T]):
        def _construct(self, model, converter=None):
            if not isinstance(model, ChainArmModel):
                raise TypeError(
                    f"PlanarChainPlant takes a ChainArmModel (for a chain: "
                    f"ChainArmModel(chain, alpha)), got "
                    f"{type(model).__name__}")
            LeafSystem_[T].__init__(self, converter=converter)
            self.model, self.params = model, model.params
            self.n_modes = model.n_modes
            _declare_plant_ports(self, T, model)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other.model, converter=converter)

    return Impl


# the float systems, each instantiated on first use: an instantiation
# costs pydrake an inspection of the call stack, so a run pays only for
# the arm it builds
_FLOAT = ("RigidTwoLinkPlant", "FlexibleLinkPlant",
          "RigidFlexibleTwoLinkPlant", "TwoFlexibleLinkPlant",
          "PlanarChainPlant")


def __getattr__(name: str):
    if name not in _FLOAT:
        raise AttributeError(
            f"module 'drake_flex.systems.plants' has no attribute {name!r}")
    value = globals()[f"{name}_"][None]
    globals()[name] = value
    return value
