"""Speed of the contact models, on one core.

Run: ``python benchmarks/bench_contact_models.py``.  Prints, for each contact model
(``winkler`` with both mappings of the flat, ``hertz``, ``hertz-profile``, ``halfspace``):

* the time stepping of the default case (paper Fig. 7a: rounded flat 0.9 mm x 100 mm,
  50 km/h, steady start), Green's functions and steady state cached, numba compiled: best
  of 7, with the peak force;
* the same at 150 km/h;
* the periodic steady state of the default speed from scratch (Green's functions cached,
  kernel compiled): best of 3;
* for the half-space its element count.

Targets: ``hertz`` and ``hertz-profile`` as fast as ``winkler``; ``halfspace``
at most 2 s for the default case.
"""

import os

# one core: pin the process and keep BLAS/numba single-threaded
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(var, "1")
if hasattr(os, "sched_setaffinity"):
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})

import tempfile  # noqa: E402

from bench_single import best  # noqa: E402  (this folder is on sys.path when run)
from wheelrail import Model, simulate, summary  # noqa: E402
from wheelrail.solvers.fast import prepare_greens, prepare_steady  # noqa: E402
from wheelrail.solvers.steady import compute_steady_state  # noqa: E402

#: target of the half-space's time stepping of the default case [s]
TARGET_HALFSPACE_S = 2.0

SERIES = [("winkler, paper", dict(mapping="paper")), ("winkler, time-preserving", dict()),
          ("hertz", dict(model="hertz")), ("hertz-profile", dict(model="hertz-profile")),
          ("halfspace", dict(model="halfspace"))]


def main():
    with tempfile.TemporaryDirectory() as cache:
        for name, over in SERIES:
            for kmh in (50, 150):
                m = Model().replace(speed=kmh / 3.6, **over)
                g = prepare_greens(m, cache=cache)
                prepare_steady(m, g, cache=cache)
                simulate(m, greens=g, cache=cache)                  # compile
                runs = [simulate(m, greens=g, cache=cache) for _ in range(7)]
                ds = min(runs, key=lambda d: d.attrs["wall_time_s"])
                s = summary(ds)
                note = ""
                if name == "halfspace":
                    nx, ny = m.contact.halfspace_grid
                    note = (f", {nx} x {ny} = {nx * ny} elements of "
                            f"{m.contact.element_size * 1e3:g} mm")
                    if kmh == 50:
                        note += f" (target {TARGET_HALFSPACE_S:g} s)"
                print(f"{name:25s} {kmh:3d} km/h: {s['wall_time_s'] * 1e3:8.2f} ms time stepping "
                      f"({ds.attrs['stepped_steps']} of {ds.sizes['time']} steps), peak "
                      f"{s['max_force_kN']:.2f} kN{note}", flush=True)
            m = Model().replace(**over)
            g = prepare_greens(m, cache=cache)
            t, st = best(lambda m=m, g=g: compute_steady_state(m, g), 3)
            print(f"{name:25s} steady state at 50 km/h from scratch: {t * 1e3:8.1f} ms "
                  f"({st.distance:.2f} m of march)", flush=True)


if __name__ == "__main__":
    main()
