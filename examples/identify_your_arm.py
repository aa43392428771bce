# %% [markdown]
# # Identify a rotary flexible link from your own log
#
# A lab log of a rotary flexible link (a servo turning a flexible link, a
# strain gauge at its root) becomes a calibrated model in four steps:
# load the log, estimate its first mode from the data alone, fit the
# link to the deflection with the hub's measured angle as its prescribed
# motion, then fit the servo to the voltage. The log here is the one the
# package ships (`drake_flex/data/quanser_rotflex/square_wave.csv`);
# replace `LOG` and the column names with your own. A log is a CSV with
# a header row of names (or an `.npz`, or a `.mat`), evenly sampled.

# %%
import matplotlib.pyplot as plt

from drake_flex.analysis.modal_estimate import first_mode
from drake_flex.base.tables import load_table
from drake_flex.identify import clamped_modes, identify, replay
from drake_flex.scenario.catalog import load_named
from drake_flex.scenario.overrides import apply

LOG = "drake_flex/data/quanser_rotflex/square_wave.csv"
TIME, VOLTAGE, THETA, ALPHA = "t_s", "voltage_V", "theta_rad", "alpha_rad"
TRAIN, VALIDATE = (0.0, 2.5), (2.5, 5.0)  # seconds from the log's start

table = load_table(LOG, [VOLTAGE, THETA, ALPHA], TIME)
t = table.time - table.time[0]
print(f"{t.size} samples every {1e3 * (t[1] - t[0]):.1f} ms")

# %% [markdown]
# ## The first mode from the data alone
#
# One lightly damped mode between the hub angle and the deflection,
# fitted by output error: no beam theory, no servo. The model's first
# frequency will be checked against it.

# %%
mode = first_mode(t, table.columns[THETA], table.columns[ALPHA])
print(f"first mode: {mode.frequency:.3f} Hz, damping "
      f"{100 * mode.damping:.2f}% (fit {mode.fit:.1f}%)")

# %% [markdown]
# ## The link, from the hub's measured motion
#
# The scenario `rotflex_motion` plays a recorded hub angle as the hub's
# prescribed motion. Point its input section at your log, then fit the
# link's Young's modulus and damping to the deflection over the training
# window. `clamped_modes` gives the identified link's modes, hub held.

# %%
motion = apply(load_named("rotflex_motion"), {
    "input.file": LOG, "input.time_column": TIME, "input.column": [THETA]})
link = identify(motion, table, {"alpha": ALPHA},
                ["rotflex.beam.youngs_modulus", "rotflex.beam.damping_ratios"],
                TRAIN, VALIDATE)
for key, value in link.parameters.items():
    print(f"{key} = {value:.4g} +- {link.standard_errors[key]:.2g}")
print("fit [%]:", link.fit_percent)
frequency, damping = clamped_modes(link.scenario)[0]
print(f"identified first mode: {frequency:.3f} Hz "
      f"({100 * (frequency / mode.frequency - 1):+.1f}% from the data's)")

# %% [markdown]
# ## The servo, from the voltage
#
# The scenario `rotflex_replay` plays the recorded voltage open loop into
# the servo's voltage drive. With the link as identified, fit the servo's
# viscous friction and the voltage's constant offset (open loop, the hub
# integrates any bias: the offset is what keeps the replayed hub angle
# from drifting away).

# %%
voltage = apply(load_named("rotflex_replay"), {
    "input.file": LOG, "input.time_column": TIME, "input.column": [VOLTAGE],
    **link.parameters})
servo = identify(voltage, table, {"theta": THETA, "alpha": ALPHA},
                 ["actuators.motor.viscous_friction", "input.offset"],
                 TRAIN, VALIDATE)
for key, value in servo.parameters.items():
    print(f"{key} = {value:.4g} +- {servo.standard_errors[key]:.2g}")
print("fit [%]:", servo.fit_percent)

# %% [markdown]
# ## Measured against the model
#
# The held-out window is the honest check. The standard errors assume
# white residuals, so they understate the uncertainty when the model's
# own error dominates. Fit the two halves the other way round and compare
# the values (`python scripts/validation_report.py` does it for the
# shipped log).

# %%
from_motion = replay(link.scenario, t, table.signals([THETA]))
from_voltage = replay(servo.scenario, t, table.signals([VOLTAGE]))
fig, axes = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
axes[0].plot(t, table.columns[ALPHA], "k", lw=0.8, label="measured")
axes[0].plot(t, from_motion["alpha"], "C1", lw=0.8, label="from the motion")
axes[0].plot(t, from_voltage["alpha"], "C2", lw=0.8,
             label="from the voltage")
axes[0].set_ylabel("alpha [rad]")
axes[0].legend(loc="upper right", fontsize=8)
axes[1].plot(t, table.columns[THETA], "k", lw=0.8)
axes[1].plot(t, from_voltage["theta"], "C2", lw=0.8)
axes[1].set_ylabel("theta [rad]")
axes[1].set_xlabel("t [s]")
for ax in axes:
    ax.axvspan(*TRAIN, alpha=0.07, color="C0")
plt.show()

# %% [markdown]
# `link.scenario` and `servo.scenario` are scenarios: `scripts/identify.py`
# writes one as `identified.yaml`, which `run_diagram.py --scenario` runs.
