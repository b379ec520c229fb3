"""
Contact models side by side
============================

The paper's contact is a Winkler bedding on the reduced wheel R/2.  ``Contact.model`` runs
the same wheel, track and flat with the contact models of the field: one Hertz spring excited
by the rigid wheel's centre trajectory (``hertz``), the same spring excited by the flat's depth
(``hertz-profile``) and a non-Hertzian contact of elastic half-spaces (``halfspace``).
"""

import matplotlib.pyplot as plt

import wheelrail as wr

base = wr.Model().replace(speed=100 / 3.6)
results = {}
for name in ("winkler", "hertz", "hertz-profile", "halfspace"):
    results[name] = ds = wr.simulate(base.replace(model=name))
    s = wr.summary(ds)
    extra = (f", peak pressure {s['max_peak_pressure_MPa']:.0f} MPa"
             if "max_peak_pressure_MPa" in s else "")
    print(f"{name:14s} peak {s['max_force_kN']:6.1f} kN, lowest {s['min_force_kN']:6.1f} kN{extra}")

# %%
fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for name, ds in results.items():
    ax.plot(ds.x, ds.contact_force / 1e3, label=name)
x_imp = results["winkler"].attrs["x_impact"]
ax.set(xlabel="wheel centre position x [m]", ylabel="contact force [kN]",
       xlim=(x_imp - 0.15, x_imp + 0.3), title="rounded flat 0.9 mm, 100 km/h")
ax.legend()
ax.grid(True, lw=0.3)
plt.show()
