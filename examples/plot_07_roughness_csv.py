"""
Roughness from a CSV file
==========================

A measured rail profile comes as a CSV file of ``position,value`` lines in SI units (track
position X [m], roughness [m]); :class:`wheelrail.model.irregularities.FileRoughness` reads it
(``#`` comments and a first line of column names are allowed) and resamples it.  Here a
profile is made up and written first, as a measuring trolley would; then a round wheel runs
over it and the contact force's one-third-octave spectrum is drawn.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import wheelrail as wr
from wheelrail.model.irregularities import FileRoughness, Irregularities
from wheelrail.results.plotting import plot_force_spectrum
from wheelrail.results.spectra import force_spectrum

# a "measured" profile: corrugation of 50 mm wavelength, 10 um, on 2 um of random roughness
rng = np.random.default_rng(1)
X = np.arange(-3.0, 12.0, 1e-3)                               # m, 1 mm apart
r = 10e-6 * np.sin(2 * np.pi * X / 0.05) + 2e-6 * rng.standard_normal(X.size)
folder = Path(tempfile.mkdtemp())
path = folder / "rail.csv"
np.savetxt(path, np.column_stack([X, r]), delimiter=",", header="position_m,roughness_m",
           comments="", fmt="%.9g")
print(path.read_text().splitlines()[:3])

# %%
# A round wheel at 80 km/h over 8 m of this rail; the corrugation excites the contact at
# v / 0.05 m = 444 Hz.
irr = Irregularities(rail_roughness=[FileRoughness(path)])
model = wr.Model().replace(kind="none", irregularities=irr, speed=80 / 3.6, run_out=6.0)
ds = wr.simulate(model)
s = wr.summary(ds)
print(f"force between {s['min_force_kN']:.1f} and {s['max_force_kN']:.1f} kN "
      f"(static {s['static_force_kN']:.1f} kN)")

spec = force_spectrum(ds)
band = spec.band_level.idxmax("band")
print(f"strongest one-third-octave band: {float(band):.0f} Hz, "
      f"{float(spec.band_level.max()):.1f} dB re 1 N")

# %%
fig = plot_force_spectrum(spec, title="round wheel on a corrugated rail, 80 km/h")
plt.show()
