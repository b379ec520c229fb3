"""The steady start's early stop against an independent bound, and a check that it can fail.

A steady-start run (``Run.start = "steady"``, the default) steps the kernel only from just
before the flat enters the contact window and may stop once the force and the displacements
have settled back to the periodic steady state (``wheelrail.solvers.steady.SETTLE_FORCE``,
``SETTLE_DISPLACEMENT``, ``SETTLE_TIME``); the rest of its output is the periodic solution.
Its reference is the *settled static start* of ``test_steady_start``: full time stepping
from static equilibrium 25 m before the run, no steady state involved.

The bound is not a settling constant.  Before the flat enters the window the steady run is
the stored periodic solution and the static start is still marching, so their difference
there (``gap``) is what the two references disagree by on their own: the steady state's
convergence and what 25 m of run-in leave of the static start (its last bay before the flat
repeats the bay before within 1e-9 N at 50 km/h and 2e-7 N at 150 km/h, so ``gap`` is mostly
the steady state's).  Through the flat's passage the contact propagates that disagreement,
and a run that stopped early adds what was left of the deviation from the steady state when
it stopped.  The test asks that the whole output differ by at most twice ``gap`` plus the
float64 round-off of the convolution (``n_g`` terms of about P each).

Measured (run-out 2.6 m, the longest before the flat comes round again): ``gap`` 0.0028 N at
50 km/h and 0.0020 N at 150 km/h; the whole output differs by at most 0.0031 N (new flat,
50 km/h), 1.1 ``gap``.  With the default constants none of these runs stops early (the
displacement criterion, 1e-9 m, is not met within 2.6 m), so the bound also says that the
stop does not happen where it would cost more than the references disagree.

Loosened 300 times (SETTLE_FORCE 300 N and SETTLE_DISPLACEMENT 3e-7 m; the constants are
read when a run is assembled, ``SteadyState.history``), the 50 km/h runs stop about 0.7 m
after the impact and differ by 104 N (rounded) and 103 N (new): 35 000 ``gap``.  Loosening
SETTLE_FORCE alone changes nothing, since the displacement criterion then still binds.  At
150 km/h even the loosened runs do not stop within 2.6 m, so those cases cannot show a
loosened constant; the 50 km/h ones do.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

import wheelrail.solvers.steady as steady_mod
from wheelrail import FlatKind, simulate
from wheelrail.solvers.fast import prepare_greens
from wheelrail.plan.runplan import stepped_range

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_steady_start import _model, settled_static  # noqa: E402

RUN_OUT = 2.6          # m: the flat comes round again after 2 pi R = 2.83 m
KINDS = (FlatKind.ROUNDED, FlatKind.NEW)
CASES = [(k, v) for k in KINDS for v in (50, 150)]
IDS = [f"{k.value}-{v}kmh" for k, v in CASES]
LOOSER = 300.0
# README / test_steady_start: the steady start agrees with the 25 m static start to 0.005 N
GAP_MAX_N = 0.005


def _compare(kind, kmh):
    """(largest difference over the whole output, bound, gap, stepped steps) [N, N, N, -]."""
    m = _model(kind, kmh, 0.2, run_out=RUN_OUT)
    g = prepare_greens(m)
    ds = simulate(m, greens=g)
    x, F_ref = settled_static(m, g)
    np.testing.assert_allclose(ds["x"].values, x, rtol=0, atol=1e-12)
    first, _ = stepped_range(m, x)
    d = np.abs(ds["contact_force"].values - F_ref)
    gap = float(np.max(d[:first]))
    roundoff = 10 * g.g.shape[-1] * np.finfo(float).eps * m.wheel.preload
    return float(np.max(d)), 2 * gap + roundoff, gap, int(ds.attrs["stepped_steps"])


@pytest.mark.parametrize("kind, kmh", CASES, ids=IDS)
def test_steady_start_is_within_what_the_references_disagree_by(kind, kmh):
    worst, bound, gap, _ = _compare(kind, kmh)
    assert 0.0 < gap <= GAP_MAX_N
    assert worst <= bound


@pytest.mark.parametrize("kind", KINDS, ids=[k.value for k in KINDS])
def test_loosened_settling_constants_break_the_bound(kind, monkeypatch):
    _, _, _, stepped = _compare(kind, 50)
    monkeypatch.setattr(steady_mod, "SETTLE_FORCE", LOOSER * steady_mod.SETTLE_FORCE)
    monkeypatch.setattr(steady_mod, "SETTLE_DISPLACEMENT", LOOSER * steady_mod.SETTLE_DISPLACEMENT)
    worst, bound, _, stepped_loose = _compare(kind, 50)
    assert stepped_loose < stepped                       # it did stop earlier
    assert worst > 100 * bound
