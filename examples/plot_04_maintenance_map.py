"""
A maintenance map: how deep may a flat be at a line speed?
===========================================================

A study over speed and flat depth gives, per flat type, the highest contact force over the
impact positions as contours; the contour line of a force limit separates the flats that may
stay in service from those to be removed.  :func:`wheelrail.figures.study_plots.plot_study_map`
draws it (``wheelrail figure map --limit 250`` on the command line).
"""

import os

import matplotlib.pyplot as plt
import numpy as np

import wheelrail as wr
from wheelrail.figures.study_plots import plot_study_map

QUICK = os.environ.get("WHEELRAIL_EXAMPLES_QUICK") == "1"
speeds_kmh = np.array([40, 160]) if QUICK else np.arange(40, 201, 40)
depths_mm = np.array([0.4, 1.6]) if QUICK else np.arange(0.4, 2.01, 0.4)
LIMIT = 250e3                                        # N, the force a flat may cause

# a new flat 2 mm deep has its corners 30 mm either side of its centre on the reduced wheel:
# the contact window (half-length, m) must reach beyond them (the command line widens it itself)
model = wr.Model().replace(half_window=0.04)
study = wr.sweep(model, speeds=speeds_kmh / 3.6, depths=depths_mm / 1e3,
                 positions=2 if QUICK else 4, flats=("new", "rounded"), length_ratio=1.76,
                 workers=1, progress=False)

# %%
# The highest force over the positions, per flat, depth and speed, and the deepest flat
# below the limit at each speed.
env = wr.envelopes(study)
for flat in env.flat.values:
    peak = env.max_force.sel(flat=flat)              # (depth, speed)
    for speed in env.speed.values:
        ok = env.depth.values[peak.sel(speed=speed).values < LIMIT]
        deepest = f"{ok.max() * 1e3:.1f} mm" if ok.size else "none of these depths"
        print(f"{flat:8s} {speed * 3.6:4.0f} km/h: deepest flat below "
              f"{LIMIT / 1e3:.0f} kN: {deepest}")

# %%
drawn = plot_study_map(study, limit=LIMIT)     # .figure, and the map's forces as .data
plt.show()
