"""Time to sample a long random rail roughness: ISO 3095 over 100 m (about 35 000 cosines)
at 500 000 points, summed by FFT (``wheelrail.model.irregularities.rail_roughness``).

The direct sum of the cosines takes about 25 s per 10 000 points, twenty minutes for these;
the target is under 30 s on one core.  That the FFT gives the exact sum is a unit test
(``tests/test_trust_answers.py``).  Run: ``python benchmarks/bench_roughness.py``.
"""

import sys
import time

import numpy as np

from wheelrail.model.irregularities import Irregularities, SpectrumRoughness, rail_roughness

#: the target for 500 000 points [s]
TARGET_S = 30.0


def main() -> int:
    irr = Irregularities(rail_roughness=[SpectrumRoughness(name="iso3095", seed=7)])
    X = np.linspace(-30.0, 170.0, 500_000)
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        rail_roughness(irr, X)
        times.append(time.perf_counter() - t0)
    best = min(times)
    print(f"rail roughness, 500 000 points over 200 m: {best:.2f} s best of 3 "
          f"(target {TARGET_S:.0f} s)")
    return 0 if best < TARGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
