"""Benchmark: the full Figure 6 study at the default model, Green's functions included.

19 speeds (20-200 km/h, step 10) x 40 impact positions x 2 flat types (rounded 0.9 mm x 100 mm,
new 0.9 mm) = 1520 runs, with an empty temporary Green's-function cache, on all cores.

Run::

    .venv/bin/python benchmarks/bench_fig6.py            # the full study
    .venv/bin/python benchmarks/bench_fig6.py --positions 4 --out /tmp/fig6.nc
    .venv/bin/python benchmarks/bench_fig6.py --start static   # the full runs from rest

Prints the whole process's wall time from its start (imports included; target: 8 s on the
2-core development machine with the steady start, 60 s before it), the study's own, the
Green's-function time, the time of the runs (with the steady states computed in the worker
processes before them, one per speed), per run, and ``--breakdown`` where the time goes in
core-seconds: the study's stages repeated one after the other in this process (Green's
functions of the 19 speeds, the 19 steady states, the 1520 runs split into their time
stepping and the rest, writing the study to NetCDF).
"""

from __future__ import annotations

import time

T_START = time.perf_counter()

import argparse  # noqa: E402
import os  # noqa: E402
import tempfile  # noqa: E402

__all__ = ["main", "breakdown", "TARGET_S"]

#: target total time [s] of the full study on the 2-core development machine
TARGET_S = 8.0


def breakdown(model, speeds, positions: int) -> dict:
    """Core-seconds of the study's stages, run one after the other in this process."""
    import numpy as np

    from wheelrail.plan.timeline import run_time_step
    from wheelrail.track.greens import moving_greens
    from wheelrail.results.dataset import force_extrema
    from wheelrail.solvers import fast as solver
    from wheelrail.solvers.steady import steady_state

    out = {}
    r = model.run
    with tempfile.TemporaryDirectory() as cache:
        c0 = time.process_time()
        mgs = moving_greens(model.track, list(speeds), r.time_step, r.greens_duration,
                            r.n_positions, cache=cache,
                            sample_dts=[run_time_step(model.replace(speed=v)) for v in speeds])
        c1 = time.process_time()
        states = [steady_state(model.replace(speed=v), g, cache=False) for v, g in zip(speeds, mgs)]
        c2 = time.process_time()
        kernel = [0.0]
        real = solver.run_fast

        def timed(*args):
            t = time.process_time()
            res = real(*args)
            kernel[0] += time.process_time() - t
            return res

        solver.run_fast = timed
        try:
            n = 0
            for v, g in zip(speeds, mgs):
                models = [model.replace(speed=v, kind=k, impact_position=i / positions)
                          for k in ("rounded", "new") for i in range(positions)]
                for F, x in solver.contact_forces(models, g):
                    force_extrema(F[:, 0], x)
                    n += 1
        finally:
            solver.run_fast = real
        c3 = time.process_time()
        arr = np.zeros((2, 1, len(speeds), positions))
        import xarray as xr
        xr.Dataset({"max_force": (("flat", "depth", "speed", "position"), arr)}).to_netcdf(
            os.path.join(cache, "s.nc"))
        c4 = time.process_time()
    out.update(greens=c1 - c0, steady=c2 - c1, runs=c3 - c2, kernel=kernel[0], io=c4 - c3,
               n_runs=n, steady_s=[s.compute_time for s in states])
    return out


def main(argv=None) -> int:
    import numpy as np

    from wheelrail import Model
    from wheelrail.figures import FIG6_SPEEDS, fig6_study

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--positions", type=int, default=40, help="impact positions (default 40)")
    p.add_argument("--start", default="steady", choices=("steady", "static"),
                   help="how the runs start (default steady)")
    p.add_argument("--out", default=None, help="keep the study in this NetCDF file")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--breakdown", action="store_true",
                   help="then repeat the stages one by one in this process (core-seconds)")
    args = p.parse_args(argv)

    model = Model.paper().replace(start=args.start)      # the paper's Figure 6
    workers = args.workers or len(os.sched_getaffinity(0))
    with tempfile.TemporaryDirectory(prefix="wheelrail-bench-cache-") as cache:
        if args.out and os.path.exists(args.out):
            os.unlink(args.out)          # a benchmark never reads a finished study
        t0 = time.perf_counter()
        ds = fig6_study(model, speeds=FIG6_SPEEDS, positions=args.positions, workers=workers,
                        save=args.out, progress=not args.quiet, cache=cache)
        t1 = time.perf_counter()
    total = t1 - T_START
    n = int(ds.attrs["n_runs"])
    g = float(ds.attrs["greens_time_s"])
    runs = float(ds.attrs["runs_time_s"])
    print(f"bench_fig6: {n} runs ({ds.sizes['speed']} speeds x {ds.sizes['position']} positions x "
          f"{ds.sizes['flat']} flat types), {args.start} start, {workers} worker(s), backend "
          f"{ds.attrs.get('backend')}")
    print(f"  total, whole process {total:8.1f} s   (target {TARGET_S:.0f} s with the steady start)")
    print(f"    imports, set-up    {t0 - T_START:8.1f} s")
    print(f"    study              {t1 - t0:8.1f} s")
    print(f"      Green's functions{g:8.1f} s   (one integration, {ds.sizes['speed']} speeds)")
    what = "steady states first, one per speed" if args.start == "steady" else "full runs"
    print(f"      runs             {runs:8.1f} s   ({what})")
    print(f"  per run, wall        {1e3 * total / n:8.1f} ms  (total / runs)")
    print(f"  per run, core        {1e3 * runs * workers / n:8.1f} ms  (runs time x workers / runs)")
    if args.start == "static":
        r = model.run
        steps = sum(int(np.ceil((r.run_in + r.run_out) / (v * r.time_step))) + 1 for v in FIG6_SPEEDS)
        steps *= ds.sizes["flat"] * ds.sizes["position"]
        print(f"  per time step        {1e6 * runs * workers / steps:8.2f} us  ({steps} steps in all)")
    if args.breakdown:
        b = breakdown(model, FIG6_SPEEDS, args.positions)
        print("  where the time goes, core-seconds, stage by stage in this process:")
        print(f"    Green's functions  {b['greens']:8.2f} s   (19 speeds, one Newmark integration)")
        print(f"    steady states      {b['steady']:8.2f} s   ({len(b['steady_s'])}, "
              f"{1e3 * min(b['steady_s']):.0f}-{1e3 * max(b['steady_s']):.0f} ms each)")
        print(f"    runs               {b['runs']:8.2f} s   ({b['n_runs']} runs: time stepping "
              f"{b['kernel']:.2f} s, the rest {b['runs'] - b['kernel']:.2f} s)")
        print(f"    NetCDF output      {b['io']:8.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
