"""
A pad-stiffness study with ``vary``
====================================

Any numerical field of the wheel, the track, the contact or the run can be a further
dimension of a study: ``vary={"track.pad_stiffness": [...]}`` (SI units, N/m here).  The
track's Green's functions are computed once per pad stiffness and shared by every speed and
position.  Here: the rounded flat at 100 km/h on pads from soft to stiff.
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import wheelrail as wr

QUICK = os.environ.get("WHEELRAIL_EXAMPLES_QUICK") == "1"
pads = np.array([60e6, 240e6] if QUICK else [60e6, 90e6, 120e6, 180e6, 240e6, 360e6])   # N/m

model = wr.Model()
study = wr.sweep(model, speeds=100 / 3.6, positions=2 if QUICK else 4,
                 vary={"track.pad_stiffness": pads}, workers=1, progress=False)

# %%
# The varied field is a dimension named by its key; select it like any other.
env = wr.envelopes(study).squeeze()
for k_p in pads:
    e = env.sel({"track.pad_stiffness": k_p})
    print(f"k_P = {k_p / 1e6:5.0f} MN/m: highest force {float(e.max_force) / 1e3:6.1f} kN, "
          f"lowest {float(e.min_force) / 1e3:6.1f} kN")

# %%
fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
ax.plot(pads / 1e6, env.max_force / 1e3, "ko-", label="highest maximum over the positions")
ax.plot(pads / 1e6, env.max_force_lowest / 1e3, "k^--", label="lowest maximum")
ax.set(xlabel="rail pad stiffness k_P [MN/m]", ylabel="contact force [kN]",
       title="rounded flat 0.9 mm, 100 km/h")
ax.legend(fontsize=8)
ax.grid(True, lw=0.3)
plt.show()
