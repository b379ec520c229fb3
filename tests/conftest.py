"""Shared fixtures: a Green's-function cache for the test session, the paper's cases."""

import os
from pathlib import Path

import pytest

# One cache for the whole session (and for xdist workers): every Green's function table is
# computed once.  Cache files carry their own key and checksum, so a stale one is recomputed.
os.environ.setdefault("WHEELRAIL_CACHE", str(Path(__file__).resolve().parent.parent / ".wheelrail-cache"))
os.environ.setdefault("MPLBACKEND", "Agg")

import wheelrail  # noqa: E402


def coarse_model() -> "wheelrail.Model":
    """A cheap model for studies and figures: short run-in, short Green's functions, few
    tabulated positions (2 per element), at the default time step."""
    from wheelrail.plan.checks import max_time_step

    dt = min(2e-5, max_time_step(wheelrail.Model()))
    return wheelrail.Model(run=wheelrail.Run(time_step=dt, greens_duration=0.02, n_positions=16,
                                             run_in=1.0, run_out=0.2))


@pytest.fixture(scope="module")
def isolated_greens_cache(tmp_path_factory):
    """A Green's-function cache of the test module's own, outside the session's."""
    path = tmp_path_factory.mktemp("greens-cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("WHEELRAIL_CACHE", str(path))
        yield path


class HeavyWorkStarted(AssertionError):
    """Raised by :func:`no_heavy_work` where a run would start its heavy work."""


def _refuse(what):
    def refuse(*args, **kwargs):
        raise HeavyWorkStarted(f"heavy work started: {what}")
    return refuse


def refuse_heavy_work(monkeypatch) -> type:
    """Make every entry to a run's heavy work raise :class:`HeavyWorkStarted`: the track's
    Newmark factorisation (the Green's functions and the direct solver), the Green's-function
    tables, and the time-stepping kernels of both solvers and of the steady state.  A check
    that must refuse an input "before any work" is then shown to do so by its logic, not by a
    wall-clock limit that a busy machine can break."""
    from wheelrail.solvers import direct, fast, steady
    from wheelrail.track import fe, greens, point_tables

    monkeypatch.setattr(fe.TrackModel, "newmark_factor", _refuse("TrackModel.newmark_factor"))
    for mod in (greens, point_tables):
        monkeypatch.setattr(mod, "compute_tables", _refuse("compute_tables"))
    for mod in (fast, steady):
        monkeypatch.setattr(mod, "run_fast", _refuse("run_fast"))
    monkeypatch.setattr(direct, "run_direct", _refuse("run_direct"))
    return HeavyWorkStarted


@pytest.fixture
def no_heavy_work(monkeypatch):
    """:func:`refuse_heavy_work` for the whole test; gives the exception it raises."""
    return refuse_heavy_work(monkeypatch)


@pytest.fixture(scope="session")
def default_model():
    return wheelrail.Model()


@pytest.fixture(scope="session")
def fig7_results():
    """The paper's Figure 7 cases: rounded flat 0.9 mm x 100 mm, impact position 0.2, with the
    paper's settings (``Model.paper()``)."""
    out = {}
    for v in (50, 150):
        out[v] = wheelrail.simulate(wheelrail.Model.paper(speed=v / 3.6), spring_forces=True)
    return out
