"""Assembly of a vehicle of several wheels: one model per wheel, the pairs' tables, the
vehicle's records (the group kernel, :func:`wheelrail.core.group.run_group`).

Each wheel j runs as its own one-wheel model (:func:`wheel_models`): the wheel with the main
flat is the model itself, every other wheel is round and meets only the rail's
irregularities; wheel j stands at x + rel_j (:attr:`wheelrail.model.vehicle.Vehicle.
relative_offsets`), so its run, profile and roughness are those of the one-wheel assembly
(:func:`wheelrail.assembly.assemble.shared_records`) at those positions.  The track's tables hold
one moving Green's function per distinct distance between two wheels
(:func:`wheelrail.track.coupling.pair_offsets`), the vehicle is its exact discretisation
(:func:`wheelrail.wheel.vehicle.discretise`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..core.contact import contact_workspace
from ..core.records import (GreensTrack, GroupHistory, GroupRecord, OutputRecord,
                            VehicleRecord)
from ..memo import PerObjectCache
from ..model.flats import Flat, FlatKind
from ..model.parameters import Model
from ..plan.runplan import RunPlan, plan_run
from ..track.coupling import pair_offsets
from ..track.greens import MovingGreens
from ..wheel import vehicle as vehicle_mod
from .assemble import foh_weights, shared_records, check_greens

__all__ = ["GroupAssembly", "PerWheel", "per_wheel_records", "wheel_models", "group_offsets",
           "assemble_group",
           "group_track", "static_group_history", "FIRST_WAVE"]

#: a cross term's lags start where its weights first exceed this share of the largest weight
#: of the load point (nothing arrives before the rail's fastest wave)
FIRST_WAVE = 1e-12


def group_offsets(model: Model) -> list:
    """The offsets [m] of the track's table for the model's vehicle: 0, then the distinct
    distances between two wheels (:func:`wheelrail.track.coupling.pair_offsets`)."""
    return [float(d) for d in pair_offsets(model.vehicle.offsets)[0]]


def wheel_models(model: Model) -> list:
    """One model per wheel: the model itself for the wheel with the main flat, for every
    other wheel the model's round wheel (no flat, no further flats, no wheel roughness or
    out-of-roundness) on the same rail.

    Parameters
    ----------
    model : Model
    """
    main = model.vehicle.flat_wheel - 1
    irr = model.irregularities
    rail_only = dataclasses.replace(irr, wheel_roughness=(), extra_flats=(),
                                    out_of_roundness=None)
    other = model.replace(flat=Flat(kind=FlatKind.NONE), irregularities=rail_only)
    return [model if j == main else other for j in range(model.vehicle.n_wheels)]


class PerWheel:
    """What the assemblies of several wheels (fast and direct) give of the main wheel: its
    profile and its roughness, for the messages and the results."""

    @property
    def profile(self):
        """The main wheel's profile."""
        return self.profiles[self.group.main]

    @property
    def roughness(self):
        """The roughness the main wheel meets."""
        return self.roughnesses[self.group.main]


@dataclasses.dataclass(frozen=True, eq=False)
class GroupAssembly(PerWheel):
    """A vehicle's run as the group kernel takes it, and what labels the result.

    Attributes
    ----------
    run : RunRecord
        Of the wheel with the main flat.
    track : GreensTrack
    vehicle : VehicleRecord
    group : GroupRecord
    contact : contact record
    wss : tuple
        The contact model's scratch per wheel.
    profiles, roughnesses : tuple of ProfileRecord, RoughnessRecord
        Per wheel.
    state : GroupHistory
    out : OutputRecord
        Per-wheel columns over all of ``x``.
    x : ndarray (n_steps,), m
        Position of the wheel with the main flat at each step.
    geometry : FlatGeometry
        The main flat (for messages).
    first : int
        Index in ``x`` of the kernel's step 0.
    """

    run: tuple
    track: GreensTrack
    vehicle: VehicleRecord
    group: GroupRecord
    contact: tuple
    wss: tuple
    profiles: tuple
    roughnesses: tuple
    state: GroupHistory
    out: OutputRecord
    x: np.ndarray
    geometry: object
    first: int = 0

    def kernel_args(self) -> tuple:
        """The records in the order :func:`~wheelrail.core.group.run_group` takes them."""
        return (self.run, self.track, self.vehicle, self.group, self.contact, self.wss,
                self.profiles, self.roughnesses, self.state, self.kernel_out())

    def kernel_out(self) -> OutputRecord:
        """The output record of the kernel's steps: ``out`` from step ``first`` on."""
        o, f = self.out, self.first
        if not f:
            return o

        def tail(a):
            return a[f:] if a.shape[0] else a
        return o._replace(force=o.force[f:], xi_wheel=o.xi_wheel[f:], xi_rail=o.xi_rail[f:],
                          contact_length=o.contact_length[f:], springs=tail(o.springs),
                          track_loads=tail(o.track_loads), contact_area=tail(o.contact_area),
                          peak_pressure=tail(o.peak_pressure))


#: per table of Green's functions, the group's track record and lag limits per vehicle
_GROUP_TRACK = PerObjectCache(8)


def group_track(model: Model, greens: MovingGreens):
    """The track record of every pair of the model's wheels, the pair matrix and the lags
    each pair is summed over (remembered for as long as ``greens`` lives).

    Parameters
    ----------
    model : Model
    greens : MovingGreens
        Computed with the vehicle's offsets (:func:`group_offsets`).

    Returns
    -------
    track : GreensTrack
    pair : ndarray (n_wheels, n_wheels), int64
    lag_lo, lag_hi : ndarray (n_pairs,), int64
    reversed : (ndarray, ndarray)
        The main and near-field weights time-reversed (GroupRecord.Wrev, Wrev_near).
    """
    per_table = _GROUP_TRACK.of(greens)
    key = tuple(model.vehicle.offsets)
    if key in per_table:
        return per_table[key]
    offsets, pair = pair_offsets(model.vehicle.offsets)
    index = {float(d): k for k, d in enumerate(greens.offsets)}
    missing = [float(d) for d in offsets if float(d) not in index]
    if missing:
        raise ValueError(f"the table of Green's functions has no offsets {missing} m "
                         f"(it has {list(greens.offsets)}); compute it with the vehicle's "
                         f"offsets (wheelrail.assembly.group.group_offsets)")
    rows = [index[float(d)] for d in offsets]
    n_g = greens.g.shape[2]
    W = np.stack([foh_weights(greens.g[r], greens.dt, n_g) for r in rows])
    W_near = np.stack([foh_weights(greens.g_near[r], greens.dt, greens.g_near.shape[2] - 1)
                       for r in rows])
    track = GreensTrack(W=np.ascontiguousarray(W), W_near=np.ascontiguousarray(W_near),
                        interior=np.ascontiguousarray(np.append(greens.interior,
                                                                greens.interior[0])),
                        element_length=float(greens.element_length),
                        sleeper_spacing=float(greens.sleeper_spacing))
    peak = max(np.abs(W[0]).max(), np.abs(W_near[0]).max())
    lo = np.ones(len(rows), dtype=np.int64)
    # every pair over the whole table: the 40-ms sums of the cross terms still wander by 1e-3
    # of the load point's compliance (wheelrail.track.coupling.cut_time), and cutting a car's
    # far terms after 5-30 ms moved its forces by 25-1100 N (docs/model.md)
    hi = np.full(len(rows), n_g, dtype=np.int64)

    def first_lag(w):
        nz = np.nonzero(np.abs(w).max(axis=0) > FIRST_WAVE * peak)[0]
        return int(nz[0]) if nz.size else n_g

    for p in range(1, len(rows)):
        first = min(first_lag(W_near[p]), first_lag(W[p]))
        lo[p] = max(1, int(first))
    rev = (np.ascontiguousarray(W[:, :, ::-1]), np.ascontiguousarray(W_near[:, :, ::-1]))
    return per_table.put(key, (track, np.ascontiguousarray(pair, dtype=np.int64), lo, hi, rev))


def vehicle_record(model: Model, dt: float) -> VehicleRecord:
    """The vehicle's discretisation at the step ``dt`` [s] (:func:`wheelrail.wheel.vehicle.
    discretise`).

    Parameters
    ----------
    model : Model
    dt : float, s
    """
    Phi, G0, G1, C = vehicle_mod.discretise(model.wheel, model.vehicle, dt)
    CG1 = C @ G1
    off = CG1 - np.diag(np.diag(CG1))
    return VehicleRecord(Phi=np.ascontiguousarray(Phi), G0=np.ascontiguousarray(G0),
                         G1=np.ascontiguousarray(G1), C=np.ascontiguousarray(C),
                         CG1=np.ascontiguousarray(CG1), coupled=bool(np.any(off != 0.0)))


def static_group_history(n_wheels: int, n_states: int, n_pre: int, preload: float,
                         ) -> GroupHistory:
    """The static start of a vehicle: every wheel has rolled with the force P [N] for
    ``n_pre`` steps, the vehicle at rest in its static equilibrium.

    Parameters
    ----------
    n_wheels, n_states, n_pre : int
    preload : float, N
    """
    z = np.zeros((1, n_wheels))
    return GroupHistory(pre_force=np.full((n_wheels, int(n_pre)), float(preload)),
                        state=np.zeros(n_states), inputs=np.zeros(n_wheels), ref_force=z,
                        ref_input=z.copy(), ref_rail=z.copy(), ref_wheel=z.copy(), phase0=0,
                        xi_wheel0=np.full(n_wheels, math.nan), settle_force=-1.0,
                        settle_disp=-1.0, settle_steps=0, settle_after=0)


def assemble_group(model: Model, greens: MovingGreens, *, roughness=None,
                   spring_forces: bool = False, history: GroupHistory | None = None,
                   contour: bool = False, first: int = 0, x=None,
                   plan: RunPlan | None = None) -> GroupAssembly:
    """The group kernel's inputs for a checked model of several wheels.

    Parameters
    ----------
    model : Model
    greens : MovingGreens
        With the vehicle's offsets (:func:`group_offsets`).
    roughness : tuple (x0, dx, values), optional
        An explicit roughness of the rail [m] over track position [m]: every wheel meets it.
    spring_forces : bool
        Store the spring forces of the wheel with the main flat.
    history : GroupHistory, optional
        Where the kernel starts from (default the static start).
    contour : bool
        Read a rounded main flat's profile from its contour table.
    first : int
        The kernel steps ``x[first:]`` only.
    x : ndarray, m, optional
        Positions of the wheel with the main flat (default ``plan.x``).
    plan : RunPlan, optional
    """
    plan = plan_run(model) if plan is None else plan
    check_greens(model, greens, plan)
    track, pair, lo, hi, (Wrev, Wrev_n) = group_track(model, greens)
    veh = vehicle_record(model, plan.dt)
    xs = plan.x if x is None else np.asarray(x, dtype=float)
    recs = per_wheel_records(model, plan, xs, roughness, spring_forces, contour=contour,
                             n_states=veh.Phi.shape[0])
    n_steps, n_w = len(xs), model.vehicle.n_wheels
    group = recs.pop("group")._replace(pair=pair, lag_lo=lo, lag_hi=hi, Wrev=Wrev,
                                        Wrev_near=Wrev_n)
    if history is None:
        history = static_group_history(n_w, veh.Phi.shape[0], track.W.shape[2],
                                       model.wheel.preload)
    if first:
        recs["run"] = recs["run"]._replace(n_steps=int(n_steps - first),
                                           x_start=float(xs[first]) if first < n_steps else 0.0)
    return GroupAssembly(track=track, vehicle=veh, group=group, state=history,
                         first=int(first), **recs)


def per_wheel_records(model: Model, plan: RunPlan, x, roughness, spring_forces: bool, *,
                      contour: bool = False, n_loads: int = 0, n_states: int = 0) -> dict:
    """What both kernels of several wheels take per wheel: each wheel's one-wheel records
    at its positions x + rel_j (:func:`~wheelrail.assembly.assemble.shared_records` of
    :func:`wheel_models`), the outputs with one column per wheel, and the group's places.

    Parameters
    ----------
    model : Model
    plan : RunPlan
    x : ndarray (n_steps,), m
        Positions of the wheel with the main flat.
    roughness : tuple (x0, dx, values), optional
        The rail's explicit roughness, met by every wheel.
    spring_forces : bool
        Store the main wheel's spring forces.
    contour : bool
        The main flat's contour table (the steady start's profile).
    n_loads : int
        Track loads per step of the outputs (the direct kernel's readout).
    n_states : int
        The vehicle's states in the fast kernel's final state output (0: none).

    Returns
    -------
    dict
        ``run`` (the main wheel's), ``group`` (GroupRecord: places, static approaches,
        the main wheel; no tables), ``contact``, ``wss``, ``profiles``, ``roughnesses``,
        ``out``, ``x``, ``geometry``.
    """
    v = model.vehicle
    main = v.flat_wheel - 1
    rel = np.asarray(v.relative_offsets, dtype=float)
    shared = [shared_records(m, plan, roughness, spring_forces and j == main, x=x + rel[j],
                             contour=contour and j == main,
                             n_loads=n_loads if j == main else 0)
              for j, m in enumerate(wheel_models(model))]
    own, n_w = shared[main], v.n_wheels
    o = own["out"]

    def cols(a):
        return np.zeros((a.shape[0], n_w))
    out = o._replace(force=cols(o.force), xi_wheel=cols(o.xi_wheel), xi_rail=cols(o.xi_rail),
                     contact_length=cols(o.contact_length), contact_area=cols(o.contact_area),
                     peak_pressure=cols(o.peak_pressure), xi_wheel0=np.zeros(n_w),
                     state=np.zeros(n_states + n_w) if n_states else o.state)
    none = np.zeros((0, 0, 0))
    group = GroupRecord(rel=rel, pair=np.zeros((n_w, n_w), dtype=np.int64),
                        lag_lo=np.ones(1, dtype=np.int64), lag_hi=np.ones(1, dtype=np.int64),
                        static_approach=np.array([s["run"].static_approach for s in shared]),
                        main=int(main), Wrev=none, Wrev_near=none)
    profiles = tuple(s["profile"] for s in shared)
    contact = own["contact"]
    return dict(run=own["run"], group=group, contact=contact,
                wss=tuple(contact_workspace(contact, p) for p in profiles), profiles=profiles,
                roughnesses=tuple(s["roughness"] for s in shared), out=out, x=own["x"],
                geometry=own["geometry"])
