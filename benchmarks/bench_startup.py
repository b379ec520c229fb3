"""Start-up time of the command line: ``wheelrail --version`` and ``wheelrail run --help``.

The package imports its API on first use, so these start without numba, xarray, scipy,
matplotlib or Dask (``tests/test_architecture.py`` checks which modules load).  Target: the
best of 5 runs of ``--version`` under 0.3 s.  Run on a quiet machine: ``python
benchmarks/bench_startup.py``.
"""

import subprocess
import sys
import time

#: the target for ``wheelrail --version`` [s], best of the repeats
TARGET_S = 0.3


def best_of(cmd, repeats: int = 5) -> float:
    """Shortest wall time [s] of ``repeats`` runs of ``cmd``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> int:
    version = best_of([sys.executable, "-m", "wheelrail", "--version"])
    helptext = best_of([sys.executable, "-m", "wheelrail", "run", "--help"])
    print(f"wheelrail --version   {version * 1e3:7.1f} ms (target {TARGET_S * 1e3:.0f} ms)")
    print(f"wheelrail run --help  {helptext * 1e3:7.1f} ms")
    return 0 if version < TARGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
