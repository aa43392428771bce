"""The tests' own flexible link: Drake's MultibodyPlant with the link as N
rigid segments joined by revolute joints with torsional springs
(k = EI / h, h = L / N), the hub a body on an actuated revolute joint at
the origin and the payload a body at the tip. A geometrically exact
(nonlinear) chain, independent of the assumed-modes model: it converges
to the beam as N grows, foreshortening and centrifugal stiffening
included."""

import copy

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    RevoluteJoint,
    RevoluteSpring,
    RotationalInertia,
    SpatialInertia,
)
from pydrake.systems.analysis import (
    ApplySimulatorConfig,
    Simulator,
    SimulatorConfig,
)
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from drake_flex.models.params import (
    FlexibleLinkParams,
    RigidFlexibleParams,
    TwoFlexibleParams,
)

ROOT_FACTOR = 2.0


def _rod(m: float, h: float) -> SpatialInertia:
    """A uniform rod of mass m along x from 0 to h, about its start."""
    return SpatialInertia.MakeFromCentralInertia(
        m, [h / 2, 0.0, 0.0], RotationalInertia(0.0, m * h**2 / 12,
                                                m * h**2 / 12))


def _hub(plant, name: str, parent, inertia: float):
    """A body of rotational inertia ``inertia`` on an actuated revolute
    joint at ``parent``; returns its frame."""
    hub = plant.AddRigidBody(name, SpatialInertia.MakeFromCentralInertia(
        1e-9, [0.0, 0.0, 0.0], RotationalInertia(inertia, inertia, inertia)))
    joint = plant.AddJoint(RevoluteJoint(f"{name}_joint", parent,
                                         hub.body_frame(), [0, 0, 1]))
    plant.AddJointActuator(f"{name}_motor", joint)
    return hub.body_frame()


def _add_beam(plant, parent, beam, N: int, prefix: str = ""):
    """The flexible link clamped to ``parent``: N bars and springs, the
    payload welded at the tip; returns the tip's frame."""
    h = beam.length / N
    for i in range(N):
        body = plant.AddRigidBody(f"{prefix}segment{i}",
                                  _rod(beam.mass / N, h))
        revolute = plant.AddJoint(RevoluteJoint(
            f"{prefix}bend{i}", parent, body.body_frame(), [0, 0, 1]))
        # EI / h between segments; the clamped root's spring spans half a
        # segment (the bar-chain's usual lumping), 2 EI / h
        k = (ROOT_FACTOR if i == 0 else 1.0) * beam.EI / h
        plant.AddForceElement(RevoluteSpring(revolute, 0.0, k))
        parent = plant.AddFrame(FixedOffsetFrame(
            f"{prefix}end{i}", body.body_frame(),
            RigidTransform([h, 0.0, 0.0])))
    _weld_payload(plant, parent, beam.payload_mass, beam.payload_inertia)
    return parent


def _weld_payload(plant, frame, mass: float, inertia: float) -> None:
    """The tip's payload, a body welded at ``frame`` (none when both are
    zero)."""
    if mass > 0 or inertia > 0:
        J = max(inertia, 1e-12)
        payload = plant.AddRigidBody(
            "payload", SpatialInertia.MakeFromCentralInertia(
                max(mass, 1e-12), [0.0, 0.0, 0.0],
                RotationalInertia(J, J, J)))
        plant.WeldFrames(frame, payload.body_frame())


def _weld_point_mass(plant, name: str, frame, mass: float) -> None:
    """A point mass welded at ``frame``'s origin."""
    body = plant.AddRigidBody(name, SpatialInertia.MakeFromCentralInertia(
        mass, [0.0, 0.0, 0.0], RotationalInertia(0, 0, 0)))
    plant.WeldFrames(frame, body.body_frame())


def _finalized(plant) -> MultibodyPlant:
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    return plant


def segment_chain(params: FlexibleLinkParams, N: int) -> MultibodyPlant:
    """flex1 as a finalized continuous MultibodyPlant: position 0 is the
    hub angle (actuated), 1..N the segments' relative angles."""
    plant = MultibodyPlant(0.0)
    hub = _hub(plant, "hub", plant.world_frame(), params.hub_inertia)
    _add_beam(plant, hub, params.beam, N)
    return _finalized(plant)


def segment_chain_flex2(params: RigidFlexibleParams,
                        N: int) -> MultibodyPlant:
    """flex2 likewise: the base hub, the rigid link 1 (a rod of m1, l1)
    carrying the elbow mass at l1, joint 2 at the elbow with the elbow
    inertia on its child, then the flexible link 2."""
    plant = MultibodyPlant(0.0)
    hub = _hub(plant, "hub", plant.world_frame(), params.hub_inertia)
    link1 = plant.AddRigidBody("link1", _rod(params.m1, params.l1))
    plant.WeldFrames(hub, link1.body_frame())
    elbow = plant.AddFrame(FixedOffsetFrame(
        "elbow", link1.body_frame(), RigidTransform([params.l1, 0.0, 0.0])))
    _weld_point_mass(plant, "elbow_mass", elbow, params.elbow_mass)
    hub2 = _hub(plant, "elbow_hub", elbow, params.elbow_inertia)
    _add_beam(plant, hub2, params.beam, N)
    return _finalized(plant)


def segment_chain_flexflex(params: TwoFlexibleParams,
                           N: int) -> MultibodyPlant:
    """The two-flexible-link arm: the base hub, link 1 as N segments, the
    second hub's mass welded at its tip and its inertia on joint 2's
    child, then link 2 as N segments with the payload."""
    plant = MultibodyPlant(0.0)
    hub = _hub(plant, "hub", plant.world_frame(), params.hub_inertia)
    tip = _add_beam(plant, hub, params.beam1, N, prefix="link1_")
    _weld_point_mass(plant, "elbow_mass", tip, params.elbow_mass)
    hub2 = _hub(plant, "elbow_hub", tip, params.elbow_inertia)
    _add_beam(plant, hub2, params.beam2, N)
    return _finalized(plant)


def segment_chain_of(chain, N: int) -> MultibodyPlant:
    """Any PlanarChain (drake_flex.models.chain) likewise: per joint the
    hub's mass welded at the joint and its inertia on the joint's child,
    then the link, a rigid body or N segments; the payload welded at the
    last tip."""
    from drake_flex.models.chain_parts import RigidLink

    plant = MultibodyPlant(0.0)
    frame = plant.world_frame()
    for i, (link, hub) in enumerate(zip(chain.links, chain.hubs,
                                        strict=True)):
        if hub.mass > 0:
            _weld_point_mass(plant, f"hub{i}_mass", frame, hub.mass)
        frame = _hub(plant, f"hub{i}", frame, hub.inertia)
        if isinstance(link, RigidLink):
            J = link.inertia
            body = plant.AddRigidBody(
                f"link{i}", SpatialInertia.MakeFromCentralInertia(
                    link.mass, [link.com, 0.0, 0.0],
                    RotationalInertia(J, J, J)))
            plant.WeldFrames(frame, body.body_frame())
            frame = plant.AddFrame(FixedOffsetFrame(
                f"link{i}_end", body.body_frame(),
                RigidTransform([link.length, 0.0, 0.0])))
        else:
            bare = copy.deepcopy(link.beam)  # the chain places the load
            bare.payload_mass = bare.payload_inertia = 0.0
            frame = _add_beam(plant, frame, bare, N, prefix=f"link{i}_")
    _weld_payload(plant, frame, chain.payload_mass, chain.payload_inertia)
    return _finalized(plant)


def free_frequencies(plant: MultibodyPlant) -> np.ndarray:
    """Natural frequencies at rest [rad/s], the hub free (rigid mode
    dropped): sqrt of eig(M^-1 K) with K the springs' stiffness."""
    context = plant.CreateDefaultContext()
    M = plant.CalcMassMatrix(context)
    n = plant.num_positions()
    K = np.zeros((n, n))
    h = 1e-6
    for j in range(n):  # the springs' generalized forces are linear
        q = np.zeros(n)
        q[j] = h
        plant.SetPositions(context, q)
        K[:, j] = -plant.CalcGeneralizedForces(
            context, _spring_forces(plant, context)) / h
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    free = plant.num_actuators()  # each free joint: a zero frequency
    assert np.all(np.abs(lam[:free]) < 1e-6 * lam[free])
    return np.sqrt(lam[free:])


def _spring_forces(plant, context):
    from pydrake.multibody.tree import MultibodyForces

    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(context, forces)
    return forces


def tip_in_hub_frame(plant: MultibodyPlant, context) -> np.ndarray:
    """The tip's position in the hub's frame (x along the undeformed
    link, y transverse)."""
    N = 0
    while plant.HasBodyNamed(f"segment{N}"):
        N += 1
    end = plant.GetFrameByName(f"end{N - 1}")
    return plant.CalcPointsPositions(
        context, end, [0.0, 0.0, 0.0],
        plant.GetBodyByName("hub").body_frame()).ravel()[:2]


class _PrescribedHub(LeafSystem):
    """tau = J (rdd + 40 (rd - thd) + 400 (r - th)) on a hub of inertia J
    much larger than the link's: the hub follows r whatever the link
    does (the link's reaction is J times smaller than the hub's own
    dynamics)."""

    def __init__(self, J: float, nx: int) -> None:
        super().__init__()
        self.J = J
        self.DeclareVectorInputPort("state", nx)
        self.DeclareVectorInputPort("reference", 3)
        self.DeclareVectorOutputPort("tau", 1, self._calc)

    def _calc(self, context, output) -> None:
        x = self.get_input_port(0).Eval(context)
        r = self.get_input_port(1).Eval(context)
        nq = x.size // 2
        output.SetFromVector([self.J * (r[2] + 40.0 * (r[1] - x[nq])
                                        + 400.0 * (r[0] - x[0]))])


def prescribed_spin_up(params: FlexibleLinkParams, N: int, rate: float,
                       ramp_time: float, t_end: float, dt: float = 0.05):
    """(times, the tip's transverse deflection in the hub frame) of the
    chain whose hub follows Kane's spin-up profile."""
    from drake_flex.systems.blocks import SpinUpReference

    params = copy.deepcopy(params)
    params.hub_inertia = 1e6
    plant = segment_chain(params, N)
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    reference = builder.AddSystem(SpinUpReference(rate, ramp_time, 1))
    hub = builder.AddSystem(_PrescribedHub(params.hub_inertia,
                                           plant.num_multibody_states()))
    builder.Connect(plant.get_state_output_port(), hub.get_input_port(0))
    builder.Connect(reference.get_output_port(), hub.get_input_port(1))
    builder.Connect(hub.get_output_port(), plant.get_actuation_input_port())
    simulator = Simulator(builder.Build())
    ApplySimulatorConfig(SimulatorConfig(
        integration_scheme="runge_kutta5", accuracy=1e-6,
        max_step_size=1e-2), simulator)
    context = plant.GetMyContextFromRoot(simulator.get_mutable_context())
    times = np.arange(0.0, t_end + dt / 2, dt)
    w = []
    for t in times:
        simulator.AdvanceTo(t)
        w.append(tip_in_hub_frame(plant, context)[1])
    return times, np.array(w)
