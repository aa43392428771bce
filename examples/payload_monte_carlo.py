# %% [markdown]
# # A payload Monte Carlo sweep
#
# How much does an unknown payload cost a model-based law? flex2 under
# computed torque on the redefined output (thesis table 4-2's set-up): the
# plant carries a payload drawn at random while the controller's model
# keeps the nominal 0.251 kg (`model_error.payload_mass_scale`, the
# plant's payload over the model's). The sweep machinery draws the
# scenarios in the parent from a seed, so the same seed gives the same
# table on one process, on all cores or on a Dask cluster.

# %%
import tempfile

import matplotlib.pyplot as plt
import numpy as np
from pydrake.common.schema import Uniform

from drake_flex.app.sweep import make_jobs, run_sweep
from drake_flex.scenario import load_scenario
from drake_flex.scenario.catalog import resolve

SAMPLES = 24  # raise it for a real study: runs take well under a second

base = load_scenario(str(resolve("table4-2")))
base.duration = 10.0
jobs = make_jobs(
    base,
    random={"model_error.payload_mass_scale": Uniform(min=0.5, max=2.0)},
    samples=SAMPLES, seed=3)
print(len(jobs), "runs; the first sets", jobs[0].params)

# %% [markdown]
# ## Run it
#
# Each finished run is stored under `out/runs/` as it ends, so an
# interrupted sweep resumes; the table is `out/table.csv`. `"serial"`
# runs here; `"processes"` uses every core (its workers are spawned, so
# run it from a notebook or under `if __name__ == "__main__":` in a
# script), `"dask"` a cluster: the table is the same.

# %%
out = tempfile.mkdtemp(prefix="payload_sweep_")
records = run_sweep(jobs, "serial", out=out)
ok = [r for r in records if r["status"] == "ok"]
print(f"{len(ok)} of {len(records)} runs ok; table in {out}/table.csv")
scale = np.array([r["params"]["model_error.payload_mass_scale"] for r in ok])
final = np.array([np.abs(r["metrics"]["final_error"]).max() for r in ok])
tip = np.array([np.abs(r["metrics"]["tip_error"]).max() for r in ok])
torque = np.array([max(r["metrics"]["max_abs_torque"]) for r in ok])

# %% [markdown]
# ## What the payload error does
#
# With the exact model (scale 1) computed torque follows its prefilter
# exactly; a wrong payload leaves an error that grows with the mismatch.

# %%
order = np.argsort(scale)
fig, axes = plt.subplots(1, 3, figsize=(13, 3.5))
axes[0].semilogy(scale[order], final[order], "o-")
axes[0].set(xlabel="plant payload / model payload",
            ylabel="max |r - y| at t_final [rad]", title="output error")
axes[1].semilogy(scale[order], tip[order], "o-")
axes[1].set(xlabel="plant payload / model payload",
            ylabel="max |r - tip| [rad]", title="tip error")
axes[2].plot(scale[order], torque[order], "o-")
axes[2].set(xlabel="plant payload / model payload",
            ylabel="peak |tau| [N m]", title="peak torque")
fig.tight_layout()
worst = int(np.argmax(final))
print(f"worst run: scale {scale[worst]:.2f}, final error {final[worst]:.2e} "
      f"rad; nearest the nominal: scale "
      f"{scale[np.argmin(np.abs(scale - 1))]:.2f}, "
      f"{final[np.argmin(np.abs(scale - 1))]:.2e} rad")
