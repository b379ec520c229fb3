"""
A speed study: the impact force over train speed
=================================================

How does the impact of a flat grow with speed, and from which speed does the wheel lose
contact before the impact?  :func:`wheelrail.sweep` runs one simulation per combination of
flat type, speed and impact position (the flat can hit anywhere in a sleeper bay) and
:func:`wheelrail.envelopes` reduces the positions to the highest and lowest force per speed:
the paper's Figure 6, here on a coarser grid.
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import wheelrail as wr

QUICK = os.environ.get("WHEELRAIL_EXAMPLES_QUICK") == "1"      # the test suite's small grid
speeds_kmh = np.arange(20, 201, 90 if QUICK else 20)
positions = 2 if QUICK else 8

model = wr.Model()
study = wr.sweep(model, speeds=speeds_kmh / 3.6, positions=positions,
                 flats=("new", "rounded"), workers=1, progress=False)
print(study)

# %%
# The envelopes over the impact positions: ``max_force`` is the highest maximum,
# ``min_force`` the lowest minimum, ``loss_of_contact`` whether any position lost contact.
env = wr.envelopes(study)
for flat in env.flat.values:
    e = env.sel(flat=flat).isel(depth=0)
    lost = e.speed.values[e.loss_of_contact.values] * 3.6
    first = f"{lost[0]:.0f} km/h" if lost.size else "none of these speeds"
    print(f"{flat:8s} highest force {float(e.max_force.max()) / 1e3:6.1f} kN, "
          f"first speed with loss of contact: {first}")

# %%
# Highest and lowest force over speed, per flat type.
fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for flat, style in zip(env.flat.values, ("-", "--")):
    e = env.sel(flat=flat).isel(depth=0)
    ax.plot(e.speed * 3.6, e.max_force / 1e3, "k" + style, label=f"{flat}: maximum")
    ax.plot(e.speed * 3.6, e.min_force / 1e3, "C0" + style, label=f"{flat}: minimum")
ax.axhline(model.wheel.preload / 1e3, color="0.6", lw=0.8, label="static load P")
ax.set(xlabel="train speed [km/h]", ylabel="contact force [kN]",
       title=f"flat 0.9 mm deep, {positions} impact positions per bay")
ax.legend(fontsize=8)
ax.grid(True, lw=0.3)
plt.show()
