"""The periodic steady state of the round wheel and its cache.

A round wheel rolling at constant speed on the discretely supported track settles into a
response that repeats with every sleeper bay: the sleeper-passing response.  Before a flat
enters the contact window the force of a run is that response, the same for every impact
position, flat type and depth of a speed.  The steady start therefore

1. computes the steady state once per model and speed (:func:`compute_steady_state`):
   on the time grid t_n = n dt_v with a whole number N of steps per bay
   (:attr:`wheelrail.plan.runplan.RunPlan.dt`, dt_v <= Run.time_step), positions x_n = n L/N,
   the fast kernel marches the round wheel from static equilibrium above a sleeper, bay by
   bay, until the force of the last bay repeats the one before within
   :data:`STEADY_TOLERANCE` (max over the bay of |F_n - F_{n-N}|);  that last bay is the
   periodic force F_ss (phase p = n mod N).  Its displacements from the past steps follow
   exactly: the rail's by the kernel's convolution over the periodic history
   (:func:`wheelrail.core.stepping.reference_rail`), the wheel's by the periodic solution of
   its state-space recursion (:func:`wheelrail.core.stepping.periodic_wheel`).  One more bay
   of the kernel with this periodic history checks the state (``consistency``: how far its
   force lies from F_ss; the march goes on until that too is within the tolerance, since
   the wheel's state forgets the start more slowly than the force shows) and gives the
   displacements and contact lengths a run is filled with;
2. starts each run from it (:class:`wheelrail.solvers.start.SteadyStart`): track and wheel are
   linear, so their displacements are the steady state's plus the convolution of the
   deviation F - F_ss, which is zero until the first flat enters the contact window.  The
   kernel steps from ``ENTRY_MARGIN`` steps before that (the plan's stepped span,
   :attr:`wheelrail.plan.runplan.RunPlan.stepped`) and stops once, after the last flat
   has left the window, |F - F_ss| <= :data:`SETTLE_FORCE` and the wheel's and rail's
   displacement deviations <= :data:`SETTLE_DISPLACEMENT` have held for
   :data:`SETTLE_TIME`, or at the end of the run-out.  The rest of the stretch the user
   asked for is the periodic solution.

The steady state is cached beside the Green's functions (``steady-<hash>.npz`` in
:func:`wheelrail.track.storage.cache_dir`, with its key and a checksum, never unpickled), keyed by
the Green's functions it was computed with (their key and a checksum of their arrays), the
wheel, the contact and the tolerance; in a process it is kept for as long as its table of
Green's functions lives, so the runs of a study share it.

A model whose combined roughness is not empty has no steady state periodic over a bay: it
starts from static equilibrium (:attr:`wheelrail.plan.runplan.RunPlan.start`).
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..assembly.assemble import (Assembly, assemble_fast, check_greens, compile_note,
                                 fast_track_wheel, static_history)
from ..plan.checks import plausibility, raise_for_status
from ..plan.runplan import ENTRY_MARGIN, RunPlan, plan_run
from ..core.jit import ensure_compiled
from ..core.records import HistoryRecord
from ..core.stepping import periodic_wheel, reference_rail, run_fast
from ..errors import NumericalInstabilityError
from ..memo import PerObjectCache
from ..model.flats import Flat, FlatKind
from ..track.greens import MovingGreens
from ..track.storage import cache_dir, load_checked, save_checked
from ..model.irregularities import Irregularities
from ..model.parameters import Model, Start

__all__ = ["SteadyState", "compute_steady_state", "steady_state", "steady_key",
           "round_model", "remember", "write_steady", "read_steady", "STEADY_SCHEMA",
           "STEADY_TOLERANCE", "SETTLE_FORCE", "SETTLE_DISPLACEMENT", "SETTLE_TIME",
           "ENTRY_MARGIN", "MAX_BAYS"]

#: bump when the computation or the layout changes, so that old cache files are not used
#: (2: the per-wheel arrays over (phase, wheel); 3: groups of wheels, their static positions)
STEADY_SCHEMA = 3
#: convergence of the steady state [N]: the force of the last bay of the march repeats the
#: bay before within this at every step (1e-7 of the paper's preload)
STEADY_TOLERANCE = 0.01
#: bays the march may take to converge (a track and wheel without damping never settle)
MAX_BAYS = 400
#: a run has settled back to the steady state when |F - F_ss| <= SETTLE_FORCE [N] ...
SETTLE_FORCE = 1.0
#: ... and the wheel's and the rail's displacement at the contact differ from the steady
#: state's by at most SETTLE_DISPLACEMENT [m] (1e-9 m moves the contact force by ~1.5 N) ...
SETTLE_DISPLACEMENT = 1e-9
#: ... at every step over SETTLE_TIME [s]
SETTLE_TIME = 1e-3

_ARRAYS = ("force", "contact_force", "wheel_displacement", "rail_displacement",
           "contact_length", "rail_history", "wheel_history", "scalars")
#: arrays of one bay that only some contact models have (empty in the file otherwise)
_AREA_ARRAYS = ("contact_area", "peak_pressure")
#: each wheel's static position (several wheels; empty for one)
_GROUP_ARRAYS = ("wheel_positions",)


@dataclass(frozen=True, eq=False)
class SteadyState:
    """The periodic steady state of the round wheel at one speed, per phase of a bay.

    Phase p is the wheel centre at x = p L_S / N (mod L_S) from a sleeper.  The arrays are
    per wheel, (N, n_wheels) as the kernels' outputs (one wheel: column 0).

    Attributes
    ----------
    speed : float, m/s
    dt : float, s
        Time step dt_v = L_S / (v N).
    steps_per_bay : int
        N.
    sleeper_spacing : float, m
    force : ndarray (N, n_wheels), N
        The periodic force F_ss: the last bay of the march.
    contact_force : ndarray (N, n_wheels), N
        The kernel's force over one bay started from the periodic history (F_ss within
        ``consistency``); a run's output outside its stepped part.
    wheel_displacement, rail_displacement : ndarray (N, n_wheels), m
        At the contact point, downward, of that bay.
    contact_length : ndarray (N, n_wheels), m
    rail_history, wheel_history : ndarray (N, n_wheels), m
        Displacements at phase p due to the steps before it (the kernel's reference).
    xi_wheel0 : float, m
        Static wheel position xi_W0 (the static equilibrium above a sleeper, where the march
        starts).
    residual : float, N
        max |F_n - F_{n-N}| over the last bay of the march (<= the tolerance).
    consistency : float, N
        max |contact_force - force|.
    distance : float, m
        Travel of the march.
    compute_time : float, s
        Time the computation took (0 for a state read from the cache).
    key : dict
        What it was computed for (:func:`steady_key`).
    contact_area, peak_pressure : ndarray (N, n_wheels) or None, m2 and Pa
        Contact area and peak pressure of that bay (the half-space contact model).
    wheel_positions : ndarray (n_wheels,) or None, m
        Several wheels: each wheel's static position xi_W0 (``xi_wheel0`` is the main
        wheel's); None for one wheel.
    """

    speed: float
    dt: float
    steps_per_bay: int
    sleeper_spacing: float
    force: np.ndarray
    contact_force: np.ndarray
    wheel_displacement: np.ndarray
    rail_displacement: np.ndarray
    contact_length: np.ndarray
    rail_history: np.ndarray
    wheel_history: np.ndarray
    xi_wheel0: float
    residual: float
    consistency: float
    distance: float
    compute_time: float
    key: dict
    contact_area: np.ndarray | None = None
    peak_pressure: np.ndarray | None = None
    wheel_positions: np.ndarray | None = None

    @property
    def mean_force(self) -> float:
        """Mean contact force over a bay [N] (of the first wheel)."""
        return float(np.mean(self.contact_force[:, 0]))

    def phases(self, x) -> np.ndarray:
        """Phase index of the wheel-centre positions ``x`` [m] on the grid k L_S / N."""
        k = np.rint(np.asarray(x, dtype=float) * (self.steps_per_bay / self.sleeper_spacing))
        return np.mod(k.astype(np.int64), self.steps_per_bay)

    def history(self, phase0: int, settle_after: int = 0, settle: bool = True) -> HistoryRecord:
        """The kernel's history record of a run whose step 0 is at phase ``phase0``.

        Parameters
        ----------
        phase0 : int
        settle_after : int
            First kernel step at which the run may stop early (after the last flat).
        settle : bool
            Whether it may stop early at all.
        """
        force = self.force[:, 0]                     # the kernel's one wheel
        return HistoryRecord(
            pre_force=np.zeros(0), wheel_state=np.zeros(4), wheel_input=0.0,
            ref_force=force, ref_input=force - self.key["preload"],
            ref_rail=self.rail_history[:, 0], ref_wheel=self.wheel_history[:, 0],
            phase0=int(phase0) % self.steps_per_bay, xi_wheel0=float(self.xi_wheel0),
            settle_force=SETTLE_FORCE if settle else -1.0, settle_disp=SETTLE_DISPLACEMENT,
            settle_steps=max(1, int(round(SETTLE_TIME / self.dt))),
            settle_after=int(settle_after))

    def attrs(self) -> dict:
        """What a result records about the steady state it started from (SI units)."""
        return dict(steady_steps_per_bay=int(self.steps_per_bay),
                    steady_tolerance_N=float(self.key["tolerance"]),
                    steady_residual_N=float(self.residual),
                    steady_consistency_N=float(self.consistency),
                    steady_mean_force_N=self.mean_force,
                    steady_distance_m=float(self.distance),
                    steady_time_s=float(self.compute_time))


# ----------------------------------------------------------------------------- key, cache
def _table_checksum(greens: MovingGreens) -> str:
    h = hashlib.sha256()
    for a in (greens.g, greens.g_near, greens.interior):
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


#: the checksum of each live table of Green's functions
_CHECKSUMS = PerObjectCache(1)


def _checksum(greens: MovingGreens) -> str:
    """:func:`_table_checksum` of ``greens``, computed once per table."""
    held = _CHECKSUMS.of(greens)
    if "sha256" not in held:
        held.put("sha256", _table_checksum(greens))
    return held["sha256"]


def steady_key(model: Model, greens: MovingGreens, tolerance: float = STEADY_TOLERANCE, *,
               plan: RunPlan | None = None) -> dict:
    """What a steady state depends on: its schema, the kernels' sources, the Green's functions
    (key and a checksum of their arrays), the wheel, the contact, the steps per bay and the
    tolerance (and the vehicle of several wheels).

    Parameters
    ----------
    model : Model
        The round wheel's model (:func:`round_model`).
    greens : MovingGreens
    tolerance : float, N
    plan : RunPlan, optional
        Its plan (default :func:`wheelrail.plan.runplan.plan_run` of ``model``).
    """
    plan = plan_run(model) if plan is None else plan
    key = dict(schema=STEADY_SCHEMA, kernels=_kernels_hash(), greens=greens.key,
               greens_checksum=_checksum(greens),
               wheel=asdict(model.wheel), contact=asdict(model.contact),
               steps_per_bay=plan.steps_per_bay, tolerance=float(tolerance),
               preload=float(model.wheel.preload))
    if not model.vehicle.is_single:                   # one wheel: the key it always had
        key["vehicle"] = model.vehicle.to_dict()
        key["n_wheels"] = model.vehicle.n_wheels
    return key


@functools.lru_cache(maxsize=1)
def _kernels_hash() -> str:
    """A hash of the numba kernels' sources (:func:`wheelrail.kernel_cache.sources_hash`):
    a state cached by other kernels is computed again."""
    from .. import core
    from ..kernel_cache import sources_hash

    return sources_hash(Path(core.__file__).parent)[:16]


def _hash(key: dict) -> str:
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:32]


def write_steady(st: SteadyState, path) -> None:
    """Write ``st`` to an ``.npz`` file (atomically), with its key and a checksum.

    Parameters
    ----------
    st : SteadyState
    path : str or Path
    """
    arrays = {n: getattr(st, n) for n in _ARRAYS[:-1]}
    arrays["scalars"] = np.array([st.speed, st.dt, st.steps_per_bay, st.sleeper_spacing,
                                  st.xi_wheel0, st.residual, st.consistency, st.distance])
    for n in _AREA_ARRAYS:
        arrays[n] = np.zeros(0) if getattr(st, n) is None else getattr(st, n)
    arrays["wheel_positions"] = (np.zeros(0) if st.wheel_positions is None
                                 else np.asarray(st.wheel_positions, dtype=float))
    save_checked(path, st.key, {n: arrays[n] for n in _ARRAYS + _AREA_ARRAYS + _GROUP_ARRAYS})


def read_steady(path, key: dict | None = None) -> SteadyState | None:
    """Read a steady state written by :func:`write_steady`; None if damaged or not for ``key``.

    Parameters
    ----------
    path : str or Path
    key : dict, optional
    """
    loaded = load_checked(path, _ARRAYS + _AREA_ARRAYS + _GROUP_ARRAYS, key)
    if loaded is None:
        return None
    stored, arrays = loaded
    try:
        sc = arrays["scalars"]
        n = int(stored["steps_per_bay"])
        n_w = int(stored.get("n_wheels", 1))
        wp = arrays["wheel_positions"]
        if (sc.shape != (8,) or int(sc[2]) != n
                or any(arrays[a].shape != (n, n_w) for a in _ARRAYS[:-1])
                or any(arrays[a].shape not in ((0,), (n, n_w)) for a in _AREA_ARRAYS)
                or wp.shape != ((0,) if n_w == 1 and "n_wheels" not in stored else (n_w,))
                or not all(np.all(np.isfinite(arrays[a]))
                           for a in _ARRAYS + _AREA_ARRAYS + _GROUP_ARRAYS)):
            return None
    except Exception:
        return None
    area = {a: arrays[a] if arrays[a].shape[0] else None for a in _AREA_ARRAYS}
    area["wheel_positions"] = wp if wp.shape[0] else None
    return SteadyState(float(sc[0]), float(sc[1]), n, float(sc[3]),
                       *(arrays[a] for a in _ARRAYS[:-1]), float(sc[4]), float(sc[5]),
                       float(sc[6]), float(sc[7]), 0.0, stored, **area)


# ----------------------------------------------------------------------------- computation
def round_model(model: Model) -> Model:
    """``model`` with a round wheel, no irregularities and the steady start."""
    return model.replace(flat=Flat(kind=FlatKind.NONE), irregularities=Irregularities(),
                         start=Start.STEADY)


def _reference(rm: Model, asm: Assembly, F: np.ndarray, xi_w0: float, key: dict,
               distance: float, residual: float) -> SteadyState:
    """The steady state of the periodic force F (one bay): its reference tables."""
    n = len(F)
    P = float(rm.wheel.preload)
    track, wheel = asm.track, asm.wheel
    run0 = asm.run._replace(x_start=0.0, n_steps=n)
    rail_hist, rail_now = np.empty(n), np.empty(n)
    reference_rail(run0, track, F, rail_hist, rail_now)
    u = F - P
    wheel_hist = np.empty(n)
    x_rest = periodic_wheel(wheel, u, np.zeros(4), wheel_hist)
    x_per = np.linalg.solve(np.eye(4) - np.linalg.matrix_power(wheel.Phi, n), x_rest)
    periodic_wheel(wheel, u, x_per, wheel_hist)
    L = rm.track.sleeper_spacing
    Fw = F[:, np.newaxis]                             # (phase, wheel): one wheel
    return SteadyState(float(rm.run.speed), float(asm.run.dt), n, float(L), Fw, Fw, Fw, Fw,
                       Fw, rail_hist[:, np.newaxis], wheel_hist[:, np.newaxis], xi_w0,
                       residual, math.inf, distance, 0.0, key)


def _sweep(asm: Assembly, st: SteadyState, contact) -> SteadyState:
    """One bay of the kernel from the periodic history of ``st``: ``st`` with the bay's
    force, displacements and contact lengths, and its consistency."""
    n = st.steps_per_bay
    out = asm.out._replace(force=np.zeros((n, 1)), xi_wheel=np.zeros((n, 1)),
                           xi_rail=np.zeros((n, 1)), contact_length=np.zeros((n, 1)),
                           xi_wheel0=np.zeros(1), state=np.zeros(5))
    run = asm.run._replace(x_start=0.0, n_steps=n)
    status, step = run_fast(run, asm.track, asm.wheel, asm.contact, asm.profile,
                            asm.roughness, st.history(0, settle=False), out)
    raise_for_status(status, step, asm.x, run.dt, run.force_limit, contact, asm.geometry,
                     "steady-state computation")
    area = {a: getattr(out, a).copy() if getattr(out, a).shape[0] else None
            for a in _AREA_ARRAYS}
    return SteadyState(st.speed, st.dt, n, st.sleeper_spacing, st.force, out.force,
                       out.xi_wheel, out.xi_rail, out.contact_length, st.rail_history,
                       st.wheel_history, st.xi_wheel0, st.residual,
                       float(np.max(np.abs(out.force - st.force))), st.distance, 0.0, st.key,
                       **area)


#: a track or wheel value this many times its default (or below 1/this) is named as a
#: likely cause when the steady start does not settle
_FAR_FROM_DEFAULT = 10.0


def likely_causes(model: Model) -> str:
    """The track and wheel values that most likely keep the round wheel's response from
    settling, with the fix: a damping of 0 (nothing takes the energy out) and values more
    than 10 times (or under a tenth of) their default; "" when none stands out.

    Parameters
    ----------
    model : Model
    """
    import dataclasses

    zero, far = [], []
    for section in ("track", "wheel"):
        sec = getattr(model, section)
        for f in dataclasses.fields(sec):
            md, v, d = f.metadata, getattr(sec, f.name), f.default
            if "unit" not in md or not isinstance(d, (int, float)) or not d > 0:
                continue
            name = f"{type(sec).__name__}.{f.name} = {v:g} {md['unit']}"
            if "damping" in f.name and v == 0:
                zero.append(f"{name} (no damping; default {d:g})")
            elif v > _FAR_FROM_DEFAULT * d or v < d / _FAR_FROM_DEFAULT:
                far.append((abs(math.log(v / d)) if v > 0 else math.inf,
                            f"{name} ({v / d:.3g} x the default {d:g})"))
    named = zero + [t for _, t in sorted(far, reverse=True)]
    if not named:
        return ""
    fix = []
    if zero:
        fix.append("give the track some damping")
    if far:
        fix.append("check the unit and bring the value(s) towards the default")
    return f"likely cause: {'; '.join(named)}: {' and '.join(fix)}"


def compute_steady_state(model: Model, greens: MovingGreens, *,
                         tolerance: float = STEADY_TOLERANCE,
                         plan: RunPlan | None = None) -> SteadyState:
    """The periodic steady state of the round wheel of ``model`` (see the module docstring).

    The march goes on bay by bay until the last bay repeats the one before within
    ``tolerance`` at every step and the kernel started from the periodic history of that
    bay reproduces its force within ``tolerance`` (``consistency``; the second criterion
    is the stricter one: it also holds the wheel's slowly forgotten state to the periodic
    one).

    Parameters
    ----------
    model : Model
        A checked model; its flat and irregularities do not enter.
    greens : MovingGreens
        The track's Green's functions at the steady grid's step
        (:attr:`wheelrail.plan.runplan.RunPlan.dt`).
    tolerance : float, N
    plan : RunPlan, optional
        A steady start's plan of the run: only its time step, steps per bay and impact
        position are read, which the round wheel shares (default: the plan of
        :func:`round_model` of ``model``).

    Raises
    ------
    NumericalInstabilityError
        The march diverged or did not settle within MAX_BAYS bays.
    """
    try:
        return _compute_steady_state(model, greens, tolerance, plan)
    except NumericalInstabilityError as exc:
        slips = plausibility(model)
        if not slips or "unit slips" in str(exc):
            raise
        raise NumericalInstabilityError(
            f"{exc}; but first: the model has values far outside the usual, most likely unit "
            f"slips: {'; '.join(str(w) for w in slips)}; correct them") from None


def steady_setup(model: Model, greens: MovingGreens, tolerance: float, plan) -> tuple:
    """Where a march (one wheel or a group) starts: the round ``model``, its steady ``plan``
    (the given one if a steady start's), ``greens`` checked, the key with ``tolerance`` [N]."""
    rm = round_model(model)
    if plan is None or not plan.steady:
        plan = plan_run(rm)
    check_greens(rm, greens, plan)
    return rm, plan, steady_key(rm, greens, tolerance, plan=plan)


def _compute_steady_state(model: Model, greens: MovingGreens, tolerance: float,
                          plan: RunPlan | None) -> SteadyState:
    """The march of :func:`compute_steady_state`."""
    t0 = time.perf_counter()
    rm, plan, key = steady_setup(model, greens, tolerance, plan)
    n = plan.steps_per_bay
    L = rm.track.sleeper_spacing
    P = float(rm.wheel.preload)
    track, _ = fast_track_wheel(rm, greens)
    n_g = track.W.shape[2]
    asm = assemble_fast(rm, greens, x=np.arange(n) * (L / n),
                        history=static_history(n_g, P), plan=plan)
    args = asm.kernel_args()
    ensure_compiled(run_fast, args, compile_note)
    hist = asm.state
    past = np.full(n_g, P)
    prev = None
    residual, rate = math.inf, 0.5
    xi_w0 = math.nan
    check_at = 1
    st = None
    for b in range(MAX_BAYS):
        out = asm.out._replace(force=np.zeros((n, 1)), xi_wheel=np.zeros((n, 1)),
                               xi_rail=np.zeros((n, 1)), contact_length=np.zeros((n, 1)),
                               state=np.zeros(5))
        run = asm.run._replace(x_start=b * L)
        status, step = run_fast(run, asm.track, asm.wheel, asm.contact, asm.profile,
                                asm.roughness, hist, out)
        raise_for_status(status, step, asm.x + b * L, run.dt, run.force_limit, rm.contact,
                         asm.geometry, "steady-state computation", preload=P)
        F = out.force[:, 0]                           # the one wheel
        if b == 0:
            xi_w0 = float(out.xi_wheel0[0])
        if prev is not None:
            res = float(np.max(np.abs(F - prev)))
            if math.isfinite(residual) and residual > 0:
                rate = min(max(res / residual, 0.05), 0.95)
            residual = res
            if residual <= tolerance and b >= check_at:
                st = _sweep(asm, _reference(rm, asm, F, xi_w0, key, (b + 1) * L, residual),
                            rm.contact)
                if st.consistency <= tolerance:
                    break
                more = math.log(tolerance / st.consistency) / math.log(rate)
                check_at = b + max(1, int(math.ceil(more)))
                st = None
        prev = F
        past = np.concatenate([past, F])[-n_g:]
        hist = hist._replace(pre_force=past, wheel_state=out.state[:4].copy(),
                             wheel_input=float(out.state[4]), xi_wheel0=xi_w0)
    else:
        slips = plausibility(rm)
        causes = None if slips else likely_causes(rm)
        if slips:
            # a static start of such a model runs, and its result is nonsense (a rail that
            # sinks by centimetres): the values are what to change, not the start
            advice = (f"the model has values far outside the usual, most likely unit slips: "
                      f"{'; '.join(str(w) for w in slips)}; correct them first (a static start "
                      f"would run the same implausible track)")
        elif causes:
            advice = (f"{causes}; or start from static equilibrium (Run.start = \"static\", "
                      f"--start static)")
        else:
            advice = ("start from static equilibrium (Run.start = \"static\", --start static) "
                      "or check the damping of track and wheel")
        raise NumericalInstabilityError(
            f"the round wheel's response did not settle into a periodic steady state "
            f"within {MAX_BAYS} sleeper bays (the last bay repeats the one before within "
            f"{residual:.3g} N, tolerance {tolerance:g} N); {advice}")
    return SteadyState(st.speed, st.dt, n, st.sleeper_spacing, st.force, st.contact_force,
                       st.wheel_displacement, st.rail_displacement, st.contact_length,
                       st.rail_history, st.wheel_history, st.xi_wheel0, st.residual,
                       st.consistency, st.distance, time.perf_counter() - t0, key,
                       st.contact_area, st.peak_pressure)


#: per table of Green's functions, the steady states of its last 8 keys
_MEMO = PerObjectCache(8)


def remember(greens: MovingGreens, steady: SteadyState) -> None:
    """Keep ``steady`` in memory with ``greens`` (as :func:`steady_state` does with what it
    computes), e.g. a state that another process computed for the same table.

    Parameters
    ----------
    greens : MovingGreens
    steady : SteadyState
        Its key must name ``greens`` (key and checksum); otherwise it is not kept.
    """
    if steady.key.get("greens") != greens.key:
        return
    if steady.key.get("greens_checksum") != _checksum(greens):
        return
    _MEMO.of(greens).put(json.dumps(steady.key, sort_keys=True), steady)


def steady_state(model: Model, greens: MovingGreens, cache=True, *,
                 plan: RunPlan | None = None, compute=None) -> SteadyState:
    """The steady state of ``model`` with ``greens``: remembered, cached or computed.

    Remembered in this process for as long as ``greens`` lives; on disk in the cache folder
    beside the Green's functions.

    Parameters
    ----------
    model : Model
    greens : MovingGreens
    cache : bool or path
        As for :func:`wheelrail.track.greens.moving_greens` (True: :func:`~wheelrail.track.storage.cache_dir`).
    plan : RunPlan, optional
        A steady start's plan of the run (:func:`wheelrail.plan.runplan.plan_run`): only its
        time step, steps per bay and impact position are read, which the round wheel
        shares (default: the plan of :func:`round_model` of ``model``).
    compute : callable, optional
        What computes a state that is neither remembered nor cached:
        ``compute(model, greens, tolerance=, plan=)``, default :func:`compute_steady_state`
        (a vehicle's: :func:`wheelrail.solvers.steady_group.steady_for` passes its own).
    """
    rm = round_model(model)
    if plan is None or not plan.steady:
        plan = plan_run(rm)
    key = steady_key(rm, greens, plan=plan)
    text = json.dumps(key, sort_keys=True)
    per_table = _MEMO.of(greens)
    st = per_table.get(text)
    if st is not None:
        return st
    path = None
    if cache:
        folder = cache_dir() if cache is True else Path(cache)
        path = folder / f"steady-{_hash(key)}.npz"
        st = read_steady(path, key)
    if st is None:
        if compute is None and not rm.vehicle.is_single:
            raise ValueError("a vehicle's steady state is computed by wheelrail.solvers."
                             "steady_group (steady_for)")
        st = (compute or compute_steady_state)(rm, greens, tolerance=STEADY_TOLERANCE, plan=plan)
        if path is not None:
            try:
                write_steady(st, path)
            except OSError:
                pass
    return per_table.put(text, st)
