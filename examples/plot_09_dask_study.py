"""
A study on a Dask cluster
==========================

``wheelrail.sweep(..., client=client)`` runs a study on a Dask distributed cluster (or
``scheduler="tcp://HOST:PORT"``, ``wheelrail sweep --scheduler`` on the command line): the
Green's functions of each speed are scattered once to the workers and the tasks refer to
them.  The numbers are bit-identical to a local run.  Here the cluster is a small local one
in this process; on a real cluster the client connects to its scheduler instead.
"""

import matplotlib.pyplot as plt
import numpy as np
from dask.distributed import Client, LocalCluster

import wheelrail as wr

model = wr.Model()
grid = dict(speeds=np.array([60, 120, 180]) / 3.6, positions=4, flats=("new",))

with LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                  dashboard_address=None) as cluster, Client(cluster) as client:
    print(client)
    on_dask = wr.sweep(model, **grid, client=client, progress=False)

local = wr.sweep(model, **grid, workers=1, progress=False)
print("bit-identical to the local run:", bool((on_dask.max_force == local.max_force).all()))

# %%
# Maximum force of every impact position over speed.
fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
peak = on_dask.max_force.sel(flat="new").isel(depth=0)
for i, pos in enumerate(peak.position.values):
    ax.plot(peak.speed * 3.6, peak.isel(position=i) / 1e3, "o-", label=f"position {pos:.2f} L_S")
ax.set(xlabel="train speed [km/h]", ylabel="maximum contact force [kN]",
       title="new flat 0.9 mm, run on Dask")
ax.legend(fontsize=8)
ax.grid(True, lw=0.3)
plt.show()
