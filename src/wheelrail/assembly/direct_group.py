"""Assembly of a vehicle of several wheels for the direct solver
(:func:`wheelrail.core.direct_group.run_direct_group`).

The finite-element track and its Newmark factor are those of the one-wheel direct assembly
(:func:`wheelrail.assembly.assemble.assemble_direct`); each wheel j has its own contact path
on it at x + rel_j (:attr:`wheelrail.model.vehicle.Vehicle.relative_offsets`), its own run,
profile and roughness as one wheel there (:func:`wheelrail.assembly.assemble.shared_records` of
:func:`wheelrail.assembly.group.wheel_models`, as the fast group's assembly), and the
vehicle is one linear system with its Newmark matrices (:func:`wheelrail.wheel.vehicle.
matrices`).  The static start: the static finite-element deflection under every wheel's
preload at its start position, the vehicle at rest in its static equilibrium (with the
bogie frame the static deviation is zero when every contact force is P).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.linalg

from ..core.records import DirectState, FETrack, GroupRecord, NewmarkWheel, OutputRecord
from ..model.parameters import Model
from ..plan.runplan import RunPlan, plan_run
from ..track.fe import TrackModel
from ..wheel import vehicle as vehicle_mod
from .assemble import carry_last_output, readout_csr
from .group import PerWheel, per_wheel_records

__all__ = ["DirectGroupAssembly", "assemble_direct_group", "continue_direct_group",
           "newmark_vehicle"]


@dataclasses.dataclass(frozen=True, eq=False)
class DirectGroupAssembly(PerWheel):
    """A vehicle's run as the direct group kernel takes it, and what labels the result.

    Attributes
    ----------
    run : RunRecord
        Of the wheel with the main flat.
    track : FETrack
        Its contact path per wheel (n_wheels, n_steps, ...).
    vehicle : NewmarkWheel
        The vehicle's Newmark matrices (:func:`newmark_vehicle`).
    group : GroupRecord
        The wheels' places, static approaches and the main wheel (no tables).
    contact : contact record
    wss : tuple
        The contact model's scratch per wheel.
    profiles, roughnesses : tuple of ProfileRecord, RoughnessRecord
        Per wheel.
    state : DirectState
        The track's and the vehicle's state, updated in place by the kernel.
    out : OutputRecord
        Per-wheel columns.
    x : ndarray (n_steps,), m
        Position of the wheel with the main flat at each step.
    geometry : FlatGeometry
        The main flat (for messages).
    first : int
        Always 0 (the kernel steps every position of ``x``).
    """

    run: tuple
    track: FETrack
    vehicle: NewmarkWheel
    group: GroupRecord
    contact: tuple
    wss: tuple
    profiles: tuple
    roughnesses: tuple
    state: DirectState
    out: OutputRecord
    x: np.ndarray
    geometry: object
    first: int = 0

    def kernel_args(self) -> tuple:
        """The records in the order :func:`~wheelrail.core.direct_group.run_direct_group`
        takes them after its steps."""
        return (self.run, self.track, self.vehicle, self.group, self.contact, self.wss,
                self.profiles, self.roughnesses, self.state, self.out)


def newmark_vehicle(model: Model, dt: float) -> NewmarkWheel:
    """The vehicle's mass and damping matrices and the inverse of its Newmark matrix
    K_V + (4/dt^2) M_V + (2/dt) C_V at the step ``dt`` [s] (invertible also where K_V is
    singular, the bogie's pitch with its wheels).

    Parameters
    ----------
    model : Model
    dt : float, s
    """
    M, C, K, _ = vehicle_mod.matrices(model.wheel, model.vehicle)
    K_eff = K + (4.0 / dt ** 2) * M + (2.0 / dt) * C
    return NewmarkWheel(M=np.ascontiguousarray(M), C=np.ascontiguousarray(C),
                        K_eff_inv=np.ascontiguousarray(np.linalg.inv(K_eff)))


def _per_wheel(model: Model, plan: RunPlan, x, roughness, spring_forces: bool, n_loads: int,
               tm: TrackModel):
    """Each wheel's records at x + rel_j (:func:`wheelrail.assembly.group.per_wheel_records`)
    and the contact paths stacked."""
    recs = per_wheel_records(model, plan, x, roughness, spring_forces, n_loads=n_loads)
    xs = [x + r for r in recs["group"].rel]
    paths = [tm.contact_path(tm.origin + xj) for xj in xs]
    path = dict(dofs=np.ascontiguousarray(np.stack([p[0] for p in paths])),
                Nw=np.ascontiguousarray(np.stack([p[1] for p in paths])),
                cint=np.ascontiguousarray(np.stack([p[2] for p in paths])),
                x=np.ascontiguousarray(np.stack(xs), dtype=float))
    return recs, path


def assemble_direct_group(model: Model, *, roughness=None, spring_forces: bool = False,
                          x=None, readout=None,
                          plan: RunPlan | None = None) -> DirectGroupAssembly:
    """The direct group kernel's inputs for a checked model of several wheels.

    The finite-element track and its Newmark factor at the run's time step, each wheel's
    contact path, the vehicle's Newmark matrices, and the static start: the static
    deflection under every wheel's preload at its start position, the vehicle at rest in
    its static equilibrium.

    Parameters
    ----------
    model : Model
    roughness : tuple (x0, dx, values), optional
        An explicit roughness of the rail [m] over track position [m]: every wheel meets it.
    spring_forces : bool
        Store the spring forces of the wheel with the main flat.
    x : ndarray, m, optional
        Positions of the wheel with the main flat (default ``plan.x``).
    readout : (D, V), optional
        Loads at fixed points of the track to record at every step
        (:func:`wheelrail.assembly.assemble.assemble_direct`).
    plan : RunPlan, optional
    """
    plan = plan_run(model) if plan is None else plan
    x = plan.x if x is None else np.asarray(x, dtype=float)
    tm = TrackModel(model.track)
    recs, path = _per_wheel(model, plan, x, roughness, spring_forces,
                            0 if readout is None else readout[0].shape[0], tm)
    dt = recs["run"].dt
    Mp, Mi, Md = tm.csr_arrays(tm.M)
    Cp, Ci, Cd = tm.csr_arrays(tm.C)
    track = FETrack(U=np.ascontiguousarray(tm.newmark_factor(dt)), M_ptr=Mp, M_ind=Mi,
                    M_dat=Md, C_ptr=Cp, C_ind=Ci, C_dat=Cd, **path, **readout_csr(readout))
    P = float(model.wheel.preload)
    f0 = tm.load_vector(tm.origin + path["x"][:, 0]).sum(axis=1) * P
    u = np.ascontiguousarray(scipy.linalg.cho_solve_banded((tm.static_factor(), False), f0))
    veh = newmark_vehicle(model, dt)
    n_v, n_w = veh.M.shape[0], model.vehicle.n_wheels
    state = DirectState(u=u, ud=np.zeros_like(u), udd=np.zeros_like(u), z=np.zeros(n_v),
                        zd=np.zeros(n_v), zdd=np.zeros(n_v), work=np.zeros((3 + n_w, len(u))))
    return DirectGroupAssembly(track=track, vehicle=veh, state=state, **recs)


def continue_direct_group(model: Model, before: DirectGroupAssembly, x, *,
                          spring_forces: bool = False,
                          plan: RunPlan | None = None) -> DirectGroupAssembly:
    """The direct group kernel's inputs to go on from the state of ``before`` with
    ``model`` (:func:`wheelrail.assembly.assemble.continue_direct` for a vehicle).

    Parameters
    ----------
    model : Model
        The model to go on with (its wheels' profiles may differ from ``before``'s).
    before : DirectGroupAssembly
        After the kernel ran to its end.
    x : ndarray (n,), m
        Positions of the wheel with the main flat, the first ``before``'s last: the kernel
        steps from 1.
    spring_forces : bool
    plan : RunPlan, optional
    """
    plan = plan_run(model) if plan is None else plan
    tm = TrackModel(model.track)
    recs, path = _per_wheel(model, plan, np.asarray(x, dtype=float), None, spring_forces,
                            before.out.track_loads.shape[1], tm)
    track = before.track._replace(**path)
    carry_last_output(recs["out"], before.out)
    return DirectGroupAssembly(track=track, vehicle=before.vehicle, state=before.state, **recs)
