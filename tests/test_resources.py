"""The size of a run is estimated and checked before any heavy work.

The estimate is checked against what a run really takes (the growth of the process's peak
resident memory, measured in a subprocess) and the refusals against their messages: the
estimate, the limit and what to change.
"""

import math
import os
import re
import subprocess
import sys

import pytest

from wheelrail import Limits, Model, ParameterError, simulate, simulate_direct
from wheelrail.plan.checks import check_model
from wheelrail.plan.resources import estimate


def test_step_counts_follow_from_the_run_settings():
    m = Model()
    r = m.run
    e = estimate(m)
    assert e.n_steps == math.ceil((r.run_in + r.run_out) / (r.speed * r.time_step)) + 1
    assert e.n_lags == round(r.greens_duration / r.time_step) + 1


_RSS = """
import sys, threading, time
from wheelrail import Model, simulate
from wheelrail.plan.resources import estimate
from wheelrail.solvers.fast import prepare_greens

def rss():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096

small = Model().replace(kind="none", run_in=0.3, run_out=0.1)
simulate(small, spring_forces=True)            # compile, load the Green's functions
m = Model().replace(kind="none", run_out=float(sys.argv[1]))
g = prepare_greens(m)
base, peak, done = rss(), [0], threading.Event()

def sample():
    while not done.is_set():
        peak[0] = max(peak[0], rss())
        time.sleep(0.002)

t = threading.Thread(target=sample)
t.start()
ds = simulate(m, greens=g, spring_forces=True)
peak[0] = max(peak[0], rss())
done.set()
t.join()
print(peak[0] - base, estimate(m, spring_forces=True).memory)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_memory_estimate_matches_the_measured_peak():
    """A 42 m run with spring forces (151,201 steps x 501 springs, about 0.6 GiB): the
    estimate lies within 25 % of the growth of the resident memory while it runs (sampled
    every 2 ms; glibc's mmap threshold fixed so that large arrays come from fresh pages)."""
    env = dict(os.environ, MALLOC_MMAP_THRESHOLD_="131072")
    out = subprocess.run([sys.executable, "-c", _RSS, "40"], capture_output=True, text=True,
                         check=True, timeout=300, env=env).stdout.split()
    measured, estimated = float(out[0]), float(out[1])
    assert estimated == pytest.approx(measured, rel=0.25)


def _steps(m):
    r = m.run
    return (r.run_in + r.run_out) / (r.speed * r.time_step), r.greens_duration / r.time_step


def test_oversized_memory_is_refused_at_once(no_heavy_work):
    """dt = 1 ns: 1.66e8 steps.  The estimate stated must at least hold the five output
    histories of 8-byte floats (force, wheel, rail, contact length, position), a bound from
    the inputs alone, and exceed the limit it names."""
    m = Model().replace(time_step=1e-9)
    n_steps, _ = _steps(m)
    with pytest.raises(ParameterError, match=r"needs about ([\d.e+]+) GiB of memory, more "
                                             r"than the limit of ([\d.e+]+) GiB") as exc:
        simulate(m, cache=False)
    need, limit = (float(v) for v in re.search(r"about ([\d.e+]+) GiB.*limit of ([\d.e+]+) GiB",
                                               str(exc.value)).groups())
    assert need * 2 ** 30 >= 5 * 8 * n_steps and need > limit
    msg = str(exc.value)
    assert f"{math.ceil(n_steps) + 1} time steps" in msg and "Run.time_step" in msg
    assert "raise the limit" in msg and "--max-memory" in msg


def test_oversized_time_is_refused_at_once(no_heavy_work):
    """dt = 0.1 us: 1.66e6 steps, each convolving 4e5 lags of the Green's functions.  The
    stated time must at least be that many multiply-adds at 1e10 per second (a bound no core
    beats, 66 s), and exceed the 120 s limit."""
    m = Model().replace(time_step=1e-7)
    n_steps, n_lags = _steps(m)
    with pytest.raises(ParameterError, match=r"would take about ([\d.e+]+) s on one core, more "
                                             r"than the limit of 120 s") as exc:
        simulate(m, cache=False)
    stated = float(re.search(r"about ([\d.e+]+) s", str(exc.value)).group(1))
    assert stated >= n_steps * n_lags * 1e-10 and stated > 120
    assert "--max-time" in str(exc.value)


def test_spring_forces_count_and_the_advice_names_them():
    m = Model().replace(kind="none", speed=15 / 3.6, run_out=98.0)   # 1.2 million steps
    check_model(m)                                                    # without springs
    with pytest.raises(ParameterError, match=r"do not store the spring forces"):
        check_model(m, spring_forces=True)
    with pytest.raises(ParameterError, match=r"GiB of memory"):
        simulate_direct(m.replace(n_bays=400), spring_forces=True)


def test_a_larger_limit_lets_a_run_through():
    m = Model().replace(time_step=1e-7)
    with pytest.raises(ParameterError):
        check_model(m)
    check_model(m, Limits(seconds=1e4))


def test_default_limits():
    lim = Limits()
    assert 0 < lim.memory <= 4 * 2 ** 30
    assert lim.seconds == 120.0
