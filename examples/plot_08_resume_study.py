"""
A study interrupted and resumed
================================

With ``out=FILE.nc`` a study appends every finished batch of runs to a file beside the
result as it goes.  If it is interrupted (Ctrl-C, a killed process, a lost worker), the same
call again resumes from what is stored, after checking every record's checksum; a finished
study is read back from ``out`` and not computed again.  Here the interruption is made on
purpose: the progress callback raises ``KeyboardInterrupt`` after 10 runs.
"""

import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import wheelrail as wr

out = Path(tempfile.mkdtemp()) / "speeds.nc"
grid = dict(speeds=np.array([40, 80, 120, 160]) / 3.6, positions=4, flats=("new", "rounded"))
model = wr.Model()


def stop_after_10_runs(done, total):
    if done >= 10:
        print(f"  {done} of {total} runs done: interrupting")
        raise KeyboardInterrupt


try:
    wr.sweep(model, **grid, out=out, workers=1, progress=stop_after_10_runs)
except KeyboardInterrupt:
    print("interrupted; beside the result:", sorted(p.name for p in out.parent.iterdir()))

# %%
# The same call again: the finished runs are read back, only the rest is computed.
counts = []
t0 = time.perf_counter()
study = wr.sweep(model, **grid, out=out, workers=1,
                 progress=lambda done, total: counts.append(done))
print(f"the count went on from {counts[0] - 1} to {counts[-1]} runs, "
      f"finished in {time.perf_counter() - t0:.2f} s; in the folder:",
      sorted(p.name for p in out.parent.iterdir()))

# %%
# And once more: the finished study is read from ``out``, nothing is computed.
t0 = time.perf_counter()
again = wr.sweep(model, **grid, out=out, workers=1, progress=False)
print(f"read back in {time.perf_counter() - t0:.2f} s, "
      f"the same numbers: {bool((again.max_force == study.max_force).all())}")
# %%
# The highest force over the impact positions [kN], per flat and speed [km/h]:
env = wr.envelopes(study).squeeze()
print((env.max_force / 1e3).assign_coords(speed=env.speed * 3.6).round(1).to_pandas())

# %%
# The study drawn: the highest and lowest force over the impact positions, over speed.
fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
for flat in env.flat.values:
    e = env.sel(flat=flat)
    ax.fill_between(e.speed * 3.6, e.max_force_lowest / 1e3, e.max_force / 1e3, alpha=0.3)
    ax.plot(e.speed * 3.6, e.max_force / 1e3, "o-", label=f"{flat}: highest maximum")
ax.set(xlabel="train speed [km/h]", ylabel="contact force [kN]",
       title="the resumed study: maximum force over the impact positions")
ax.legend(fontsize=8)
ax.grid(True, lw=0.3)
plt.show()
