"""Speed of one simulation and of the Green's-function precalculation, on one core.

Run: ``python benchmarks/bench_single.py`` (or ``make bench``).  Prints

* the time stepping of the default case (paper Fig. 7a: rounded flat 0.9 mm x 100 mm,
  50 km/h) with the Green's functions cached and numba compiled: best of 7;
* the same at 150 km/h;
* the precalculation of the track's moving Green's functions for one speed, from scratch
  (empty cache): best of 3;
* loading them from the cache.

Targets (issue 2): <= 0.1 s per simulation, <= 10 s for the precalculation.
"""

import os

# one core: pin the process and keep BLAS/numba single-threaded
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(var, "1")
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})

import tempfile  # noqa: E402
import time  # noqa: E402

from wheelrail import Model, simulate, summary  # noqa: E402
from wheelrail.solver import prepare_greens  # noqa: E402


def best(fn, n):
    """Shortest of ``n`` calls and what that call returned (so that its figures belong to it)."""
    runs = []
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        runs.append((time.perf_counter() - t0, out))
    return min(runs, key=lambda r: r[0])


def main():
    with tempfile.TemporaryDirectory() as cache:
        for kmh in (50, 150):
            m = Model().replace(speed=kmh / 3.6)
            g = prepare_greens(m, cache=cache)
            simulate(m, greens=g)                       # compile
            t, ds = best(lambda: simulate(m, greens=g), 7)
            s = summary(ds)
            print(f"simulation {kmh:3d} km/h: {t * 1e3:7.1f} ms total, {s['wall_time_s'] * 1e3:7.1f} ms "
                  f"time stepping ({ds.sizes['time']} steps), peak {s['max_force_kN']:.1f} kN")
        m = Model()
        t, _ = best(lambda: prepare_greens(m, cache=False), 3)
        r = m.run
        print(f"Green's functions, one speed, from scratch: {t:6.2f} s "
              f"({r.n_positions} positions x {int(round(r.greens_duration / r.time_step))} steps, "
              f"{m.track.n_bays} bays x {m.track.elements_per_bay} elements)")
        t, _ = best(lambda: prepare_greens(m, cache=cache), 5)
        print(f"Green's functions from the cache:           {t * 1e3:6.1f} ms")


if __name__ == "__main__":
    main()
