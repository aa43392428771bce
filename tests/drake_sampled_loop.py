"""Drake's own linearisation of a digital law's loop, for checking the
design rule's sampled loop (drake_flex.systems.controllers.design_sampled
and ct_sampled) on the refined, lightly damped beam without our
discretisation: the plant (a PlanarChainPlant of the refined model)
linearised at rest by Drake's ``Linearize``, discretised with its input
held by Drake's ``DiscreteTimeApproximation``, the law (and its
differentiating filter) as the package's discrete systems, and the
whole loop, open at the actuator inputs, linearised by ``Linearize``."""

import numpy as np
from pydrake.autodiffutils import (
    ExtractGradient,
    ExtractValue,
    InitializeAutoDiff,
)
from pydrake.systems.analysis import DiscreteTimeApproximation
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    Linearize,
    MatrixGain,
    PassThrough,
)

from drake_flex.systems.controllers import design_sampled as ds
from drake_flex.systems.controllers.ct_sampled import (
    ct_gain,
    ct_loop,
    projection,
)
from drake_flex.systems.controllers.design_loop import linear_plant
from drake_flex.systems.controllers.design_sampled import SampledLoop
from drake_flex.systems.plants import PlanarChainPlant


def discrete_plant(fine, port: str, h: float, motors=None):
    """The refined arm linearised at rest, its input held over ``h``,
    with the output ``port`` (state or controlled_output); with
    ``motors`` (one DcMotorParams per joint), the arm behind the package's
    DcMotorDrive (torque drive), its input the torque command."""
    arm = PlanarChainPlant(fine)
    if motors is None:
        plant = arm
    else:
        from drake_flex.systems.motor import add_motor_drive

        builder = DiagramBuilder()
        builder.AddSystem(arm)
        command = builder.AddSystem(PassThrough(fine.n_u))
        drive = add_motor_drive(builder, arm, motors, "torque",
                                command.get_output_port())
        builder.Connect(drive.GetOutputPort("actuation"),
                        arm.get_input_port(0))
        builder.ExportInput(command.get_input_port(), "command")
        builder.ExportOutput(arm.GetOutputPort(port), port)
        plant = builder.Build()
    context = plant.CreateDefaultContext()
    plant.get_input_port(0).FixValue(context, np.zeros(fine.n_u))
    linear = Linearize(
        plant, context, input_port_index=plant.get_input_port(0).get_index(),
        output_port_index=plant.GetOutputPort(port).get_index())
    return DiscreteTimeApproximation(linear, h)


def drake_loop(law, diff_filter, fine, h: float,
               motors=None) -> SampledLoop:
    """The loop of ``law`` (its ``diff_filter`` or None) on ``fine``
    (behind ``motors``, discrete_plant), open at every actuator input:
    d -> arm -> law -> u, as Drake linearises it (x[k+1] = A x + B d,
    u = C x)."""
    n = fine.n_u
    reads_state = law.HasInputPort("estimated_state")
    builder = DiagramBuilder()
    arm = builder.AddSystem(discrete_plant(
        fine, "state" if reads_state else "controlled_output", h, motors))
    builder.AddSystem(law)
    source = builder.AddSystem(ConstantVectorSource(np.zeros(3 * n)))
    builder.Connect(source.get_output_port(), law.GetInputPort("reference"))
    if reads_state:
        read = builder.AddSystem(MatrixGain(projection(law.model, fine)))
        builder.Connect(arm.get_output_port(), read.get_input_port())
        builder.Connect(read.get_output_port(),
                        law.GetInputPort("estimated_state"))
    else:
        builder.Connect(arm.get_output_port(),
                        law.GetInputPort("controlled_output"))
    connect_filter(builder, diff_filter, arm.get_output_port(), law)
    builder.ExportInput(arm.get_input_port(), "d")
    builder.ExportOutput(law.GetOutputPort("actuation"), "u")
    return linearised_update(builder.Build(), h)


def connect_filter(builder, diff_filter, y_and_rate, law) -> None:
    """The law's ``yddot`` from ``diff_filter`` (None: none) on the y of
    the port ``y_and_rate`` ([y, ydot])."""
    if diff_filter is None:
        return
    n = law.GetInputPort("yddot").size()
    builder.AddSystem(diff_filter)
    split = builder.AddSystem(Demultiplexer([n, n]))
    builder.Connect(y_and_rate, split.get_input_port())
    builder.Connect(split.get_output_port(0), diff_filter.GetInputPort("y"))
    builder.Connect(diff_filter.GetOutputPort("yddot_hat"),
                    law.GetInputPort("yddot"))


def linearised_update(diagram, h: float) -> SampledLoop:
    """(A, B, C) of a discrete diagram's unique periodic update at rest,
    x[k+1] = A x[k] + B d, u = C x[k], by Drake's automatic
    differentiation (Linearize takes one discrete group only; a digital
    law keeps its state and its held torque in two)."""
    ad = diagram.ToAutoDiffXd()
    context = ad.CreateDefaultContext()
    groups = [context.get_discrete_state(i).size()
              for i in range(context.num_discrete_state_groups())]
    nx, nd = sum(groups), ad.get_input_port(0).size()
    seeded = InitializeAutoDiff(np.zeros(nx + nd))
    offset = 0
    for i, size in enumerate(groups):
        context.SetDiscreteState(i, seeded[offset:offset + size, 0])
        offset += size
    ad.get_input_port(0).FixValue(context, seeded[nx:, 0])
    update = ad.EvalUniquePeriodicDiscreteUpdate(context)
    nxt = np.concatenate([update.get_vector(i).CopyToVector()
                          for i in range(len(groups))])
    AB = ExtractGradient(nxt)
    CD = ExtractGradient(ad.get_output_port(0).Eval(context))
    assert np.allclose(ExtractValue(nxt), 0.0)
    assert np.allclose(CD[:, nx:], 0.0)  # the torque is held: no feedthrough
    A, B, C = AB[:, :nx], AB[:, nx:], CD[:, :nx]
    keep = [i for i in range(nx) if not placeholder(A, B, C, i)]
    return SampledLoop(A[np.ix_(keep, keep)], B[keep], C[:, keep], h)


def placeholder(A, B, C, i: int) -> bool:
    """State i is a placeholder (the one-entry group a sampled system
    without state, or without held outputs, keeps): kept as it is, read
    by nothing, moved by nothing."""
    e = np.eye(A.shape[0])[i]
    return bool(np.array_equal(A[i], e) and np.array_equal(A[:, i], e)
                and not B[i].any() and not C[:, i].any())


def rule_loop(law, fine, h: float, acceleration: str, lag=None):
    """The loop the rule judged, with its one-period delay (and the
    actuators' ``lag``): the dynamic law's (``acceleration`` none or
    filter) or computed torque's (``acceleration`` empty)."""
    if acceleration:
        return ds.sampled_loop(law.design, fine, h, 1,
                               plant=linear_plant(fine, None),
                               acceleration=acceleration, lag=lag)
    K = ct_gain(type(law)(law.model, kp=law.kp, kd=law.kd, _checked=True))
    return ct_loop(K, fine, projection(law.model, fine), h, 1, lag=lag)


def nonzero_poles(loop) -> np.ndarray:
    p = loop.poles()
    return np.sort_complex(p[np.abs(p) > 1e-9])


def drake_observed_loop(law, diff_filter, fine, h: float, observer,
                        motors=None) -> SampledLoop:
    """The loop of drake_loop with the law reading the package's Sensors
    (exact: no quantiser, no noise) on the arm through ``observer`` (an
    OutputObserver on the law's model, sampled at h), open at every
    actuator input. The arm is discrete, so it receives the torque the
    law held a period before (the rule's one-period delay); the observer
    reads the torque the arm received over the last period, through
    Drake's ZeroOrderHold (read before its update, it holds the law's
    torque of the sample before). Linearised by central
    differences of the diagram's update (the observer has no symbolic
    form): the loop is affine but for the observer's model, whose second
    order terms cancel."""
    from pydrake.systems.primitives import ZeroOrderHold

    from drake_flex.systems.sensors import Sensors

    n = fine.n_u
    builder = DiagramBuilder()
    arm = builder.AddSystem(discrete_plant(fine, "state", h, motors))
    sensors = builder.AddSystem(Sensors(fine, 0, 0.0, h))
    builder.AddSystem(observer)
    builder.AddSystem(law)
    held = builder.AddSystem(ZeroOrderHold(h, n))
    source = builder.AddSystem(ConstantVectorSource(np.zeros(3 * n)))
    builder.Connect(source.get_output_port(), law.GetInputPort("reference"))
    builder.Connect(arm.get_output_port(), sensors.get_input_port())
    builder.Connect(sensors.get_output_port(),
                    observer.GetInputPort("measurement"))
    builder.Connect(law.GetOutputPort("actuation"), held.get_input_port())
    builder.Connect(held.get_output_port(), observer.GetInputPort(
        "actuation"))
    if law.HasInputPort("estimated_state"):
        builder.Connect(observer.GetOutputPort("estimated_state"),
                        law.GetInputPort("estimated_state"))
    else:
        builder.Connect(observer.GetOutputPort("controlled_output"),
                        law.GetInputPort("controlled_output"))
    connect_filter(builder, diff_filter,
                   observer.GetOutputPort("controlled_output"), law)
    builder.ExportInput(arm.get_input_port(), "d")
    builder.ExportOutput(law.GetOutputPort("actuation"), "u")
    return differenced_update(builder.Build(), h)


def differenced_update(diagram, h: float, eps: float = 1e-6) -> SampledLoop:
    """linearised_update by central differences of the float diagram's
    update at rest (step ``eps``)."""
    context = diagram.CreateDefaultContext()
    groups = [context.get_discrete_state(i).size()
              for i in range(context.num_discrete_state_groups())]
    nx, nd = sum(groups), diagram.get_input_port(0).size()

    def evaluate(s):
        offset = 0
        for i, size in enumerate(groups):
            context.SetDiscreteState(i, s[offset:offset + size])
            offset += size
        diagram.get_input_port(0).FixValue(context, s[nx:])
        update = diagram.EvalUniquePeriodicDiscreteUpdate(context)
        return np.concatenate(
            [update.get_vector(i).CopyToVector() for i in range(len(groups))]
            + [diagram.get_output_port(0).Eval(context)])

    J = np.empty((nx + nd, nx + nd))
    for j in range(nx + nd):
        step = np.zeros(nx + nd)
        step[j] = eps
        J[:, j] = (evaluate(step) - evaluate(-step)) / (2.0 * eps)
    assert np.allclose(evaluate(np.zeros(nx + nd)), 0.0, atol=1e-12)
    A, B, C = J[:nx, :nx], J[:nx, nx:], J[nx:, :nx]
    assert np.allclose(J[nx:, nx:], 0.0)  # the torque is held
    keep = [i for i in range(nx) if not placeholder(A, B, C, i)]
    return SampledLoop(A[np.ix_(keep, keep)], B[keep], C[:, keep], h)
