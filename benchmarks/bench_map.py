"""Benchmark: the speed-by-depth study of ``wheelrail figure map``, Green's functions included.

19 speeds (20-200 km/h, step 10) x 19 depths (0.2-2.0 mm, step 0.1) x 40 impact positions x
2 flat types (new, and rounded at 1.76 times the new flat's length l0 of its depth) = 28,880
runs, with an empty temporary Green's-function cache, on all cores, steady start.

Run::

    .venv/bin/python benchmarks/bench_map.py              # the full study
    .venv/bin/python benchmarks/bench_map.py --positions 4 --speeds 40:160:40 --depths 0.5:2:0.5
    .venv/bin/python benchmarks/bench_map.py --out /tmp/map.nc   # then: wheelrail figure map --from /tmp/map.nc

Prints the whole process's wall time from its start (imports included; target: 2 minutes on
the 2-core development machine), the imports, the study's own time, its Green's functions
(one integration for all speeds), its runs (the steady states computed in the workers before
them, one per speed), and the time per run.
"""

from __future__ import annotations

import time

T_START = time.perf_counter()

import argparse  # noqa: E402
import os  # noqa: E402
import tempfile  # noqa: E402

__all__ = ["main", "TARGET_S"]

#: target total time [s] of the full study on the 2-core development machine
TARGET_S = 120.0


def _values(text: str, what: str) -> list:
    from wheelrail.cli.values import parse_values

    return parse_values(text, what)


def main(argv=None) -> int:
    from wheelrail import Model
    from wheelrail.figures import FIG9_LENGTH_RATIO, fig9_model
    from wheelrail.studies import sweep
    from wheelrail.model.units import KMH, MM

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--positions", type=int, default=40, help="impact positions (default 40)")
    p.add_argument("--speeds", default="20:200:10", help="speeds [km/h] (default 20:200:10)")
    p.add_argument("--depths", default="0.2:2.0:0.1", help="flat depths [mm] (default 0.2:2.0:0.1)")
    p.add_argument("--start", default="steady", choices=("steady", "static"),
                   help="how the runs start (default steady)")
    p.add_argument("--out", default=None, help="keep the study in this NetCDF file")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    args = p.parse_args(argv)

    speeds = [v * KMH for v in _values(args.speeds, "--speeds")]
    depths = [d * MM for d in _values(args.depths, "--depths")]
    model = fig9_model(Model().replace(start=args.start), depths)
    workers = args.workers or len(os.sched_getaffinity(0))
    with tempfile.TemporaryDirectory(prefix="wheelrail-bench-cache-") as cache:
        if args.out and os.path.exists(args.out):
            os.unlink(args.out)          # a benchmark never reads a finished study
        t0 = time.perf_counter()
        ds = sweep(model, speeds=speeds, positions=args.positions, flats=("new", "rounded"),
                   depths=depths, length_ratio=FIG9_LENGTH_RATIO, workers=workers,
                   out=args.out, progress=not args.quiet, cache=cache)
        t1 = time.perf_counter()
    total = t1 - T_START
    n = int(ds.attrs["n_runs"])
    g = float(ds.attrs["greens_time_s"])
    runs = float(ds.attrs["runs_time_s"])
    full = (len(speeds), len(depths), args.positions) == (19, 19, 40)
    print(f"bench_map: {n} runs ({ds.sizes['speed']} speeds x {ds.sizes['depth']} depths x "
          f"{ds.sizes['position']} positions x {ds.sizes['flat']} flat types, rounded "
          f"l = {FIG9_LENGTH_RATIO:g} l0), {args.start} start, {workers} worker(s), backend "
          f"{ds.attrs.get('backend')}")
    target = (f"target {TARGET_S:.0f} s" if full else
              f"target {TARGET_S:.0f} s at full size, 28880 runs")
    print(f"  total, whole process {total:8.1f} s   ({target})")
    print(f"    imports, set-up    {t0 - T_START:8.1f} s")
    print(f"    study              {t1 - t0:8.1f} s")
    print(f"      Green's functions{g:8.1f} s   (one integration, {ds.sizes['speed']} speeds)")
    what = "steady states first, one per speed" if args.start == "steady" else "full runs"
    print(f"      runs             {runs:8.1f} s   ({what})")
    print(f"      the rest         {t1 - t0 - g - runs:8.1f} s   (grid, checks, output)")
    print(f"  per run, wall        {1e3 * total / n:8.2f} ms  (total / runs)")
    print(f"  per run, core        {1e3 * runs * workers / n:8.2f} ms  (runs time x workers / runs)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
