# %% [markdown]
# # Linearise the flexible link, design an LQR, close it on the nonlinear arm
#
# The single flexible link (`FlexibleLinkPlant`, two assumed modes) is
# linearised by Drake about the target configuration; Drake's
# `LinearQuadraticRegulator` designs a state feedback on that model, which
# is then closed on the nonlinear plant and compared with the hub PD the
# package uses for flex1. The state is [theta, delta_1, delta_2, and their
# rates]: the hub angle and the two modal amplitudes.

# %%
import matplotlib.pyplot as plt
import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.controllers import LinearQuadraticRegulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Linearize,
    LogVectorOutput,
    MatrixGain,
)

from drake_flex import FlexibleLinkPlant, PdController

TARGET = 1.0  # hub angle [rad]

# %% [markdown]
# ## The linear model about the target
#
# Without gravity every configuration with zero deflection is an
# equilibrium with zero torque. The open loop's eigenvalues are the rigid
# body's double zero and the hub-free bending modes.

# %%
plant = FlexibleLinkPlant(n_modes=2)
n_x = plant.num_continuous_states()
context = plant.CreateDefaultContext()
x0 = np.zeros(n_x)
x0[0] = TARGET
context.SetContinuousState(x0)
plant.GetInputPort("actuation").FixValue(context, [0.0])
linear = Linearize(
    plant, context,
    input_port_index=plant.GetInputPort("actuation").get_index(),
    output_port_index=plant.GetOutputPort("state").get_index())
poles = np.linalg.eigvals(linear.A())
print("open-loop poles:", np.sort_complex(poles))
frequencies = np.sort(np.abs(poles[np.abs(poles) > 1e-6].imag))[::2]
print("damped bending frequencies, hub free [rad/s]:", frequencies)
assert np.allclose(linear.C(), np.eye(n_x))  # the output is the state

# %% [markdown]
# ## The regulator
#
# Weights: the hub angle's error, the modal amplitudes (so that the
# design damps the vibration, not only the hub), the rates lightly, and
# the torque.

# %%
Q = np.diag([100.0, 1e4, 1e4, 1.0, 1.0, 1.0])
R = np.array([[1.0]])
lqr = LinearQuadraticRegulator(plant, context, Q, R)  # u = -K (x - x0)
K = -lqr.D()
print("K =", np.round(K, 3))
closed = np.linalg.eigvals(linear.A() - linear.B() @ K)
print("closed-loop poles:", np.round(np.sort_complex(closed), 2))
assert np.all(closed.real < 0)

# %% [markdown]
# ## Closed on the nonlinear arm, beside the hub PD

# %%
def run(controller_for, duration=4.0):
    """Simulate the nonlinear plant under the controller that
    ``controller_for(builder, plant)`` wires; return times and states."""
    builder = DiagramBuilder()
    arm = builder.AddNamedSystem("plant", FlexibleLinkPlant(n_modes=2))
    controller_for(builder, arm)
    log = LogVectorOutput(arm.GetOutputPort("state"), builder, 0.005)
    tip = LogVectorOutput(arm.GetOutputPort("tip_angle"), builder, 0.005)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-6)
    simulator.AdvanceTo(duration)
    root = simulator.get_context()
    states = log.FindLog(root)
    return states.sample_times(), states.data(), tip.FindLog(root).data()[0]


def with_lqr(builder, arm):
    regulator = builder.AddSystem(lqr)
    builder.Connect(arm.GetOutputPort("state"), regulator.get_input_port())
    builder.Connect(regulator.get_output_port(), arm.GetInputPort("actuation"))


def with_pd(builder, arm):
    pd = builder.AddSystem(PdController(kp=5.0, kd=2.0, num_joints=1))
    target = builder.AddSystem(ConstantVectorSource([TARGET, 0.0, 0.0]))
    hub = builder.AddSystem(_hub_state(arm))
    builder.Connect(arm.GetOutputPort("state"), hub.get_input_port())
    builder.Connect(hub.get_output_port(), pd.GetInputPort("estimated_state"))
    builder.Connect(target.get_output_port(), pd.GetInputPort("reference"))
    builder.Connect(pd.GetOutputPort("actuation"),
                    arm.GetInputPort("actuation"))


def _hub_state(arm):
    """[theta, thetadot] out of the full state (a Drake MatrixGain)."""
    n = arm.num_continuous_states()
    select = np.zeros((2, n))
    select[0, 0] = select[1, n // 2] = 1.0
    return MatrixGain(select)


results = {"LQR": run(with_lqr), "hub PD (5, 2)": run(with_pd)}
for name, (t, x, tip) in results.items():
    outside = np.flatnonzero(np.abs(tip - TARGET) > 0.02 * TARGET)
    settle = t[outside[-1] + 1] if outside.size else 0.0
    print(f"{name:>14}: tip settles (2%) at {settle:.2f} s, largest modal "
          f"amplitude {1e3 * np.abs(x[1:3]).max():.1f} mm")

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 3.5))
for name, (t, x, tip) in results.items():
    axes[0].plot(t, tip, label=name)
    axes[1].plot(t, 1e3 * x[1], label=name)
axes[0].axhline(TARGET, color="k", ls="--", lw=0.8)
axes[0].set(xlabel="time [s]", ylabel="tip angle [rad]", title="tip angle")
axes[1].set(xlabel="time [s]", ylabel="delta_1 [mm]", title="first mode")
axes[0].legend()
fig.tight_layout()
