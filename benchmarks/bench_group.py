"""Speed of a vehicle of several wheels against one wheel, on one core.

Run: ``python benchmarks/bench_group.py [--repeat N]``.  Prints, for the default case (paper
Fig. 7a: rounded flat 0.9 mm x 100 mm, 50 km/h) and at 150 km/h, both starts, the time
stepping (``attrs["wall_time_s"]``, best of N calls alternating between the vehicles;
Green's functions and steady states cached, numba compiled) of

* one wheel (the paper's model);
* two wheels 2.56 m apart, suspension tops held (``Vehicle(axles=2)``);
* the same on a bogie frame (``--vehicle bogie``);
* a four-axle car (``--vehicle car``: two bogies 19 m apart, on a track of 85 bays);

and each one's ratio to the one wheel.  Targets (issue 19): two wheels at most 3 times one
wheel, a four-axle car at most 8 times.
"""

import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(var, "1")
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})

import argparse  # noqa: E402
import tempfile  # noqa: E402

from wheelrail import Model, Vehicle, simulate  # noqa: E402
from wheelrail.solvers.fast import prepare_greens  # noqa: E402

#: the ratios the issue asks for: (wheels, at most this many times one wheel)
TARGETS = {2: 3.0, 4: 8.0}

VEHICLES = {
    "one wheel": Vehicle(),
    "two wheels, held": Vehicle(axles=2),
    "bogie": Vehicle(axles=2, frame="bogie"),
    "car": Vehicle(axles=4, frame="bogie"),
}


def main(repeat: int = 31):
    with tempfile.TemporaryDirectory() as cache:
        for kmh in (50, 150):
            for start in ("steady", "static"):
                cases = {}
                for name, v in VEHICLES.items():
                    m = Model().replace(speed=kmh / 3.6, start=start, vehicle=v, n_bays=85)
                    g = prepare_greens(m, cache=cache)
                    simulate(m, greens=g, cache=cache)          # compile, steady state
                    cases[name] = (m, g, [])
                for _ in range(repeat):                       # alternating: a fair share
                    for m, g, times in cases.values():
                        times.append(simulate(m, greens=g, cache=cache).attrs["wall_time_s"])
                one = min(cases["one wheel"][2])
                print(f"{kmh} km/h, {start} start:")
                for name, (m, _, times) in cases.items():
                    t = min(times)
                    n = m.vehicle.n_wheels
                    target = f" (target <= {TARGETS[n]:g})" if n in TARGETS else ""
                    print(f"  {name:18s} {t * 1e3:8.2f} ms  x {t / one:5.2f}{target}")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=31, help="calls per case (best of them)")
    main(p.parse_args().repeat)
