"""Cost of the loads on the track: a run with them against the same run without.

Run: ``python benchmarks/bench_track_loads.py``.  One core; Green's functions, point tables
and steady states cached, numba compiled.  For the paper's Figure 7 cases (rounded flat
0.9 mm x 100 mm at 50 and 150 km/h, steady start) and the 50 km/h case with the static start,
the best of 9 alternating calls of ``simulate`` with and without ``track_loads=True`` (the
four sleepers nearest the impact and seven rail points: 26 load histories) prints

* the whole call with and without, and their ratio (target: at most 2);
* the time stepping and the track-load post-process of the run with them.

It also prints the one-off costs: the point tables from scratch (one integration with the
moving Green's functions) and the steady state's influence lines.
"""

import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(var, "1")
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})

import tempfile  # noqa: E402
import time  # noqa: E402

from wheelrail import Model, simulate, summary  # noqa: E402
from wheelrail.track import loads as tl  # noqa: E402
from wheelrail.track import point_tables  # noqa: E402
from wheelrail.plan.timeline import run_time_step  # noqa: E402

#: a run with track loads may take at most this many times the run without
TARGET_RATIO = 2.0


def main():
    with tempfile.TemporaryDirectory() as cache:
        m0 = Model()
        kinds = point_tables.table_kinds(tl.TrackLoads().resolve(m0)[1], m0.track.sleeper_spacing)
        t0 = time.perf_counter()
        point_tables.prepare_tables(m0, kinds, run_time_step(m0), cache=cache)
        print(f"point tables and moving Green's functions from scratch: "
              f"{time.perf_counter() - t0:.2f} s (one integration)")
        worst = 0.0
        for kmh, start in ((50, "steady"), (150, "steady"), (50, "static")):
            m = m0.replace(speed=kmh / 3.6, start=start)
            simulate(m, cache=cache)
            t0 = time.perf_counter()
            simulate(m, cache=cache, track_loads=True)        # tables, influence lines
            first = time.perf_counter() - t0
            best_with = best_without = float("inf")
            ds_with = None
            for _ in range(9):
                t0 = time.perf_counter()
                ds = simulate(m, cache=cache, track_loads=True)
                t_with = time.perf_counter() - t0
                t0 = time.perf_counter()
                simulate(m, cache=cache)
                best_without = min(best_without, time.perf_counter() - t0)
                if t_with < best_with:
                    best_with, ds_with = t_with, ds
            ratio = best_with / best_without
            worst = max(worst, ratio)
            s = summary(ds_with)
            print(f"{kmh:3d} km/h, {start:6s} start: whole call {best_without * 1e3:6.2f} ms "
                  f"without, {best_with * 1e3:6.2f} ms with track loads (ratio {ratio:.2f}, "
                  f"target <= {TARGET_RATIO:g}); time stepping "
                  f"{ds_with.attrs['wall_time_s'] * 1e3:.2f} ms, track loads "
                  f"{ds_with.attrs['track_loads_time_s'] * 1e3:.2f} ms; first call with them "
                  f"{first * 1e3:.0f} ms; pad force {s['max_pad_force_kN']:.1f} kN "
                  f"(factor {s['pad_force_factor']:.2f})")
        print(f"largest ratio: {worst:.2f} ({'meets' if worst <= TARGET_RATIO else 'misses'} "
              f"the target of {TARGET_RATIO:g})")


if __name__ == "__main__":
    main()
