"""Speed of one simulation, of its steady state and of the Green's functions, on one core.

Run: ``python benchmarks/bench_single.py`` (or ``make bench``).  Prints

* the time stepping of the default case (paper Fig. 7a: rounded flat 0.9 mm x 100 mm,
  50 km/h), Green's functions and steady state cached, numba compiled: best of 7, for the
  steady start (the default) and the static start (2 m run-in from static equilibrium);
* the same at 150 km/h;
* the whole call of ``simulate`` (checks, assembly, filling the output from the steady
  state, the Dataset) for the default case;
* the periodic steady state of the default speed, from scratch (Green's functions cached):
  best of 3;
* the track's moving Green's functions for one speed, from scratch (empty cache): best of 3;
* loading them from the cache.

Targets: at most 3 ms of time stepping for the default case (before the steady
start about 36 ms), <= 10 s for the Green's functions.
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
from wheelrail.solvers.fast import prepare_greens, prepare_steady  # noqa: E402
from wheelrail.solvers.steady import compute_steady_state  # noqa: E402

#: target of the default case's time stepping [s] (steady start, everything cached)
TARGET_STEPPING_S = 3e-3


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
            for start in ("steady", "static"):
                m = Model().replace(speed=kmh / 3.6, start=start)
                g = prepare_greens(m, cache=cache)
                if start == "steady":
                    prepare_steady(m, g, cache=cache)
                simulate(m, greens=g, cache=cache)                  # compile, steady state
                runs = [simulate(m, greens=g, cache=cache) for _ in range(7)]
                ds = min(runs, key=lambda d: d.attrs["wall_time_s"])
                s = summary(ds)
                stepped = ds.attrs.get("stepped_steps", ds.sizes["time"])
                note = (f" (target {TARGET_STEPPING_S * 1e3:.0f} ms)"
                        if kmh == 50 and start == "steady" else "")
                print(f"simulation {kmh:3d} km/h, {start:6s} start: {s['wall_time_s'] * 1e3:6.2f} ms "
                      f"time stepping ({stepped} of {ds.sizes['time']} steps stepped){note}, "
                      f"peak {s['max_force_kN']:.2f} kN")
        m = Model()
        g = prepare_greens(m, cache=cache)
        t, ds = best(lambda: simulate(m, greens=g, cache=cache), 7)
        print(f"simulate(), default case, whole call:     {t * 1e3:6.2f} ms (checks, assembly, "
              f"stepping, filling from the steady state, Dataset)")
        t, st = best(lambda: compute_steady_state(m, g), 3)
        print(f"steady state, default speed, from scratch: {t * 1e3:6.1f} ms "
              f"({st.steps_per_bay} steps per bay, {st.distance:.2f} m of march, "
              f"periodic within {st.residual:.2g} N, consistent within {st.consistency:.2g} N)")
        t, _ = best(lambda: prepare_greens(m, cache=False), 3)
        r = m.run
        print(f"Green's functions, one speed, from scratch: {t:6.2f} s "
              f"({r.n_positions} positions x {int(round(r.greens_duration / r.time_step))} steps, "
              f"{m.track.n_bays} bays x {m.track.elements_per_bay} elements)")
        t, _ = best(lambda: prepare_greens(m, cache=cache), 5)
        print(f"Green's functions from the cache:           {t * 1e3:6.1f} ms")


if __name__ == "__main__":
    main()
