"""Cost of the checks a run passes before any heavy work: ``check_model`` on the default
case (validation, the run plan, the track-end check, memory and time estimates) and the
track-end check alone (``wheelrail.track.ends.check_ends``, uncached).

A refused input costs this much; the unit tests show that no heavy work starts before the
refusal (``tests/conftest.py:refuse_heavy_work``), these are the seconds.  Targets: under
50 ms for the end check, under 0.5 s for the whole check.  Run:
``python benchmarks/bench_checks.py``.
"""

import sys
import time

import wheelrail as wr
from wheelrail.plan.checks import check_model
from wheelrail.track import ends

#: targets [s]: the track-end check alone, the whole check of a model
TARGET_ENDS_S, TARGET_CHECK_S = 0.05, 0.5


def best_of(fn, repeats: int = 5) -> float:
    """Shortest wall time [s] of ``repeats`` calls of ``fn``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> int:
    model = wr.Model().replace(speed=138 / 3.6)
    check_model(model)                                  # imports and first-use caches

    def end_check():
        ends._end_waves.cache_clear()
        ends.check_ends(model.track, model.run.speed, model.run.greens_duration)

    t_ends = best_of(end_check)
    t_check = best_of(lambda: check_model(wr.Model().replace(speed=139 / 3.6)))
    print(f"track-end check, uncached  {t_ends * 1e3:7.1f} ms (target {TARGET_ENDS_S * 1e3:.0f} ms)")
    print(f"check_model, default case  {t_check * 1e3:7.1f} ms (target {TARGET_CHECK_S * 1e3:.0f} ms)")
    return 0 if t_ends < TARGET_ENDS_S and t_check < TARGET_CHECK_S else 1


if __name__ == "__main__":
    sys.exit(main())
