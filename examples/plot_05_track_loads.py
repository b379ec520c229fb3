"""
Loads on the track and their dynamic factors
=============================================

The contact force is half of what a track engineer needs.  With ``track_loads=True`` the same
run also gives the rail-seat (pad) force, the ballast force and the displacement of the four
sleepers nearest the impact and the rail bending moment above them and between them; the
summary gives each peak beside its static value (the wheel at rest above the point) and the
dynamic factor, peak over static.
"""

import matplotlib.pyplot as plt

import wheelrail as wr

model = wr.Model()
for kmh in (50, 150):
    s = wr.summary(wr.simulate(model.replace(speed=kmh / 3.6), track_loads=True))
    print(f"{kmh} km/h: contact {s['max_force_kN']:.1f} kN; "
          f"pad {s['max_pad_force_kN']:.1f} kN (static {s['static_pad_force_kN']:.1f} kN, "
          f"factor {s['pad_force_factor']:.2f}); "
          f"ballast {s['max_ballast_force_kN']:.1f} kN (factor {s['ballast_force_factor']:.2f}); "
          f"moment {s['max_bending_moment_kNm']:.1f} kN m "
          f"(factor {s['bending_moment_factor']:.2f})")

# %%
# The pad force of each sleeper over the wheel position, at 50 km/h.  The sleepers are
# at ``sleeper_x`` [m] (x = 0 at a sleeper).
ds = wr.simulate(model, track_loads=True)
fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for i, x_s in enumerate(ds.sleeper_x.values):
    ax.plot(ds.x, ds.pad_force.isel(sleeper=i) / 1e3, label=f"sleeper at x = {x_s:.2f} m")
ax.plot(ds.x, ds.contact_force / 1e3, "k", lw=0.8, label="contact force")
ax.axvline(ds.attrs["x_impact"], color="0.5", lw=0.8)
ax.set(xlabel="wheel centre position x [m]", ylabel="force [kN]",
       xlim=(float(ds.x[0]), float(ds.x[-1])),
       title="rounded flat 0.9 mm, 50 km/h: pad forces")
ax.legend(fontsize=8)
ax.grid(True, lw=0.3)
plt.show()
