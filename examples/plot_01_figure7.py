"""
The paper's Figure 7: one impact of a rounded flat
===================================================

A rounded wheel flat 0.9 mm deep and 100 mm long hits the rail at 50 and 150 km/h, the wheel
centre 0.2 sleeper bays after a sleeper when the flat's centre is at the bottom: the case of
Figure 7 of Pieringer, Kropp and Nielsen.  ``Model.paper()`` is the paper's model exactly
(its mapping of the flat onto the reduced wheel, ``Flat.mapping = "paper"``), so the peaks
compare with the paper's 207 kN and 192 kN; the default ``Model()`` lets the flat pass the
contact in its true time, which matters at speed.
"""

import matplotlib.pyplot as plt

import wheelrail as wr

model = wr.Model.paper()                            # the paper's settings exactly

# %%
# In Jupyter, and here, a model shows its parameters as a table: each field with the
# paper's symbol, its value and unit (SI) and its valid range.
model  # noqa: B018  (the cell's last expression is displayed)

# %%
# One simulation per speed.  The first one in a fresh environment compiles the kernels
# and integrates the track's Green's functions (cached on disk for the next run).
results = {}
for kmh in (50, 150):
    ds = wr.simulate(model.replace(speed=kmh / 3.6))
    results[kmh] = ds
    s = wr.summary(ds)
    print(f"{kmh:3d} km/h: peak {s['max_force_kN']:.1f} kN at x = {s['x_max_force_m']:.3f} m, "
          f"lowest {s['min_force_kN']:.1f} kN, loss of contact: {s['loss_of_contact']}")

# %%
# A result's accessor shows its summary, the peak in kN first (the Dataset itself shows as
# xarray shows it).
results[50].wheelrail  # noqa: B018  (the cell's last expression is displayed)

# %%
# The result is an xarray Dataset over time, with the wheel position ``x`` [m] as a
# coordinate; ``ds.wheelrail.plot`` draws the displacements and the force over x, as the
# paper's figure does.
fig, axes = plt.subplots(2, 2, figsize=(10, 6), sharex="col", layout="constrained")
for col, (kmh, ds) in enumerate(results.items()):
    ds.wheelrail.plot(axes=axes[:, col], title=f"{kmh} km/h")
plt.show()
