# %% [markdown]
# # Your own flex2 loop in a DiagramBuilder
#
# The rigid + flexible two-link arm (`RigidFlexibleTwoLinkPlant`: a rigid
# first link, an Euler-Bernoulli second link by assumed modes), the
# thesis's two-time-scale dynamic controller designed by the package's
# rule on the plant's own model, and the differentiating filter that
# estimates the output's acceleration, wired by hand with Drake's
# `DiagramBuilder` and logged with Drake's loggers. The output is the
# redefined y = q + alpha w(l) / l, which keeps the zero dynamics stable.

# %%
import matplotlib.pyplot as plt
import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
)

from drake_flex import (
    DifferentiatingFilter,
    DynamicController,
    RigidFlexibleTwoLinkPlant,
    simulate,
)

# %% [markdown]
# ## The plant and its model
#
# `plant.model` is the plain-numpy model the plant integrates; the
# controller designs itself on it (or on a deliberately wrong one).

# %%
plant = RigidFlexibleTwoLinkPlant(n_modes=2)
model = plant.model
print("state:", 2 * model.n_q, "entries; joints:", model.n_u)
print("mass matrix at rest:\n", model.mass_matrix(np.zeros(model.n_q)))

# %% [markdown]
# ## The controller and its filter
#
# `DynamicController(K1, model=...)` fills mu, D1, D0 and K0 by the design
# rule (`docs/controllers.md`). By default the law runs integrated once and
# reads y and ydot only; here it is the thesis's realization
# (`acceleration="filter"`), and `design.filter_mu` is the time constant of
# the filter that must feed it the acceleration of y.

# %%
builder = DiagramBuilder()
builder.AddNamedSystem("plant", plant)
controller = builder.AddNamedSystem(
    "controller", DynamicController(K1=100.0, model=model,
                                    acceleration="filter"))
design = controller.design
print(f"mu = {design.mu}, D1 = {design.D1}, filter_mu = "
      f"{design.filter_mu:.3g} s")
print("K0 =\n", design.K0)
estimator = builder.AddNamedSystem(
    "filter", DifferentiatingFilter(model.n_u, mu=design.filter_mu))
y_only = builder.AddSystem(Demultiplexer([model.n_u, model.n_u]))
# the reference is [r, rdot, rddot] for both joints: a step to 1 rad
target = builder.AddSystem(ConstantVectorSource([1, 1, 0, 0, 0, 0]))

y = plant.GetOutputPort("controlled_output")
builder.Connect(y, y_only.get_input_port())
builder.Connect(y_only.get_output_port(0), estimator.GetInputPort("y"))
builder.Connect(estimator.GetOutputPort("yddot_hat"),
                controller.GetInputPort("yddot"))
builder.Connect(y, controller.GetInputPort("controlled_output"))
builder.Connect(target.get_output_port(), controller.GetInputPort("reference"))
builder.Connect(controller.GetOutputPort("actuation"),
                plant.GetInputPort("actuation"))
logs = {
    "y": LogVectorOutput(y, builder, 0.01),
    "state": LogVectorOutput(plant.GetOutputPort("state"), builder, 0.01),
    "torque": LogVectorOutput(controller.GetOutputPort("actuation"),
                              builder, 0.01),
}
diagram = builder.Build()

# %% [markdown]
# ## Run it
#
# `simulate` runs the closed diagram on the compiled loop under Drake's
# Simulator (the filter makes the Python systems slow: Drake's explicit
# integrators would take steps shorter than `filter_mu`).

# %%
DURATION = 4.0
result = simulate(diagram, DURATION, loggers=logs)
print(result.backend, result.statistics)
t, y_values = result.signals["y"]
_, x = result.signals["state"]
_, tau = result.signals["torque"]
reference_model = 1 - np.exp(-t) * (1 + t)  # (s + 1)^2, Td = xi = 1
print("largest distance from the reference model after 0.5 s:",
      np.abs(y_values[:2, t > 0.5] - reference_model[t > 0.5]).max())

# %%
fig, axes = plt.subplots(1, 3, figsize=(13, 3.5))
for i in range(2):
    axes[0].plot(t, y_values[i], label=f"y{i + 1}")
axes[0].plot(t, reference_model, "k--", label="reference model")
axes[0].set(xlabel="time [s]", ylabel="output [rad]", title="outputs")
axes[1].plot(t, 1e3 * x[2:model.n_q].T)
axes[1].set(xlabel="time [s]", ylabel="modal amplitude [mm]",
            title="deflection modes")
axes[2].plot(t, tau.T)
axes[2].set(xlabel="time [s]", ylabel="torque [N m]", title="torques")
axes[0].legend()
fig.tight_layout()

# %% [markdown]
# ## A Meshcat recording
#
# `drake_flex.systems.visualization.record` replays the logged states into
# Meshcat's recording; `StaticHtml()` is a self-contained page, shown
# inline where the notebook runs in a browser (Meshcat needs a local
# port: where none may be opened the cell says so).

# %%
from IPython.display import HTML, display  # noqa: E402

from drake_flex.systems.visualization import record, start_meshcat  # noqa: E402

try:
    meshcat = start_meshcat()
except RuntimeError as err:
    print("no Meshcat here:", str(err).splitlines()[0])
else:
    record(meshcat, model, t, x)
    page = meshcat.StaticHtml().replace('"', "&quot;")
    display(HTML(f'<div><iframe srcdoc="{page}" width="100%" height="400">'
                 "</iframe></div>"))
