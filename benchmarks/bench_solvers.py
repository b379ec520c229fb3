"""Benchmark: the fast solver against the direct (verification) solver on the default case.

Run with ``python benchmarks/bench_solvers.py [--repeat N]``.  Both solvers run once before
timing, so the Green's functions are in the disk cache (``$WHEELRAIL_CACHE``) and the numba
kernels are compiled; then each is timed ``N`` times (default 3) and the best time is
printed, the whole call and the time-stepping part (``wall_time_s``), with the ratio
direct / fast.
"""

from __future__ import annotations

import argparse
import time

__all__ = ["bench", "main"]


def _best(fn, repeat):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        elapsed = time.perf_counter() - t0
        if elapsed < best:
            best, out = elapsed, result
    return best, out


def bench(repeat: int = 3) -> dict:
    """Time both solvers on the default model.

    Parameters
    ----------
    repeat : int, -
        Timed runs per solver (the best is kept).

    Returns
    -------
    dict
        ``fast_s``, ``direct_s`` [s]: best total time of one call; ``fast_stepping_s``,
        ``direct_stepping_s`` [s]: the time-stepping part of that call; ``ratio``: direct /
        fast (total); ``n_steps``; peak forces ``fast_peak_kN``, ``direct_peak_kN``.
    """
    from wheelrail import Model, simulate
    from wheelrail.solvers.direct import simulate_direct

    model = Model()
    simulate(model)            # Green's functions into the cache, kernels compiled
    simulate_direct(model)     # kernel compiled
    t_fast, ds_f = _best(lambda: simulate(model), repeat)
    t_direct, ds_d = _best(lambda: simulate_direct(model), repeat)
    return dict(
        fast_s=t_fast, direct_s=t_direct,
        fast_stepping_s=float(ds_f.attrs["wall_time_s"]),
        direct_stepping_s=float(ds_d.attrs["wall_time_s"]),
        ratio=t_direct / t_fast,
        n_steps=int(ds_f.sizes["time"]),
        fast_peak_kN=float(ds_f["contact_force"].max()) / 1e3,
        direct_peak_kN=float(ds_d["contact_force"].max()) / 1e3,
    )


def main(argv=None) -> int:
    """Print the benchmark figures."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=3, help="timed runs per solver (best kept)")
    args = p.parse_args(argv)
    r = bench(args.repeat)
    print(f"default case, {r['n_steps']} time steps, best of {args.repeat}")
    print(f"  fast solver    {r['fast_s']:8.3f} s   (time stepping {r['fast_stepping_s']:.3f} s, "
          f"peak {r['fast_peak_kN']:.2f} kN)")
    print(f"  direct solver  {r['direct_s']:8.3f} s   (time stepping {r['direct_stepping_s']:.3f} s, "
          f"peak {r['direct_peak_kN']:.2f} kN)")
    print(f"  ratio direct / fast: {r['ratio']:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
