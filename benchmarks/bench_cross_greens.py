"""The cross terms of the moving Green's functions between wheels: how they converge with
the tables' duration and the track's length, and where they may be cut.

For the paper's track at 50 and 150 km/h, with the offsets of a bogie's wheelbase (2.5 m)
and of half of it (1.25 m, inside the deflection basin), it prints the compliance of a constant moving load at each offset, relative to the load
point's, summed over the tables' first 10, 20, 40 (the default greens_duration), 80 and
120 ms, on tracks of 70 (the paper's) and 110 bays, and the times after which the rest of
the table changes it by less than 1 % and 0.3 % of the load point's compliance
(:func:`wheelrail.track.coupling.cut_time`).  It also states how many bays a table over a
20 m offset needs (the track-length check).  Run: ``python benchmarks/bench_cross_greens.py``
(about a minute; the tables are kept in a temporary cache).
"""

import sys
import tempfile
import time

import numpy as np

from wheelrail import Track
from wheelrail.errors import ParameterError
from wheelrail.track.coupling import cumulative_compliance, cut_time, moving_load_compliance
from wheelrail.track.greens import moving_greens

OFFSETS = [0.0, -2.5, 2.5, -1.25, 1.25]
TIMES = (0.01, 0.02, 0.04, 0.08, 0.12)


def main() -> int:
    cache = tempfile.mkdtemp(prefix="wheelrail-cross-")
    for kmh in (50, 150):
        v = kmh / 3.6
        for n_bays in (70, 110):
            t0 = time.perf_counter()
            try:
                mg = moving_greens(Track(n_bays=n_bays), [v], 2e-5, max(TIMES), 16, cache=cache,
                                   offsets=OFFSETS)[0]
            except ParameterError as exc:
                print(f"{kmh:3d} km/h, {n_bays} bays: {exc}")
                continue
            took = time.perf_counter() - t0
            w0 = np.mean([moving_load_compliance(mg, x, 0) for x in mg.x0])
            print(f"{kmh:3d} km/h, {n_bays} bays ({took:.1f} s): compliance at the offset / the "
                  f"load point's, over the first ... ms; cut at 1 % and 0.3 %")
            for o, d in enumerate(OFFSETS[1:], start=1):
                c = np.mean([cumulative_compliance(mg, x, o) for x in mg.x0], axis=0) / w0
                sums = "  ".join(f"{T * 1e3:4.0f}: {c[int(round(T / mg.dt))]:+.5f}" for T in TIMES)
                cuts = [cut_time(mg, o, r) * 1e3 for r in (1e-2, 3e-3)]
                print(f"   d = {d:+5.2f} m  {sums}   cut {cuts[0]:4.1f} / {cuts[1]:4.1f} ms")
    try:
        moving_greens(Track(), [150 / 3.6], 2e-5, 0.04, 16, cache=cache, offsets=[0.0, -20.0])
    except ParameterError as exc:
        print(f"a 20 m offset on the paper's 70 bays: {exc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
