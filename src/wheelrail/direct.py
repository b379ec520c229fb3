"""The direct solver: time integration of the finite-element track, the wheel and the contact.

An independent check of the fast solver (:mod:`wheelrail.solver`).  It solves the same model
(the finite-element track of :mod:`wheelrail.track`, the 2-DOF wheel of
:mod:`wheelrail.wheel` below a fixed suspension top, the Winkler bedding of
:mod:`wheelrail.contact` on the reduced wheel with the flat of :mod:`wheelrail.flats`, the
further flats and the combined roughness table of :mod:`wheelrail.roughness`) but
shares none of the fast solver's approximations: there are no Green's functions, so nothing
is tabulated over excitation positions, interpolated, truncated in time or convolved.  The
moving contact force is applied to the track model directly, at the model position
``origin + x(t)`` through the element shape functions, and the element-interior compliance is
evaluated with the exact formula at every step (the fast solver interpolates a sampled copy).

Scheme: Newmark average acceleration for track and wheel together at the time step
``Run.time_step``, with the contact force converged within each step (see
:mod:`wheelrail.core.direct` for the equations).  The run starts from static equilibrium
under the preload P: the static finite-element deflection under P at the start position, the
wheel at rest in its static equilibrium, F_0 = P.  (The fast solver starts from a history of
constant force P at train speed, the quasi-static moving-load state; after the run-in the two
starts are equivalent, see ``docs/accuracy.md``.)
"""

from __future__ import annotations

import time

import numpy as np
import scipy.linalg

from .core.direct import run_direct
from .errors import NumericalInstabilityError, ParameterError
from .flats import flat_geometry
from .parameters import Model, Wheel
from .results import make_dataset
from .assembly import (FORCE_LIMIT_FACTOR, check_model, excitation_arrays, raise_for_status,
                       run_positions, start_approach)
from .track import TrackModel, shape_functions

__all__ = ["simulate_direct", "wheel_matrices", "contact_path"]

#: number of chunks a run is split into for ``progress`` reports
_N_CHUNKS = 20
#: bays of track that must stay between the contact window and either end of the model
_END_MARGIN_BAYS = 5


def wheel_matrices(wheel: Wheel):
    """Mass, damping and stiffness matrices of the 2-DOF wheel, DOFs (u_M, u_m) upward.

    The equations of :mod:`wheelrail.wheel`::

        M_W u_M'' + c_S u_M' + k_S u_M + c_W (u_M' - u_m') + k_W (u_M - u_m) = 0
        m_W u_m'' + c_W (u_m' - u_M') + k_W (u_m - u_M)                     = F - P

    Returns
    -------
    M : ndarray, shape (2, 2), kg
    C : ndarray, shape (2, 2), N s/m
    K : ndarray, shape (2, 2), N/m
    """
    kS, cS = wheel.suspension_stiffness, wheel.suspension_damping
    kW, cW = wheel.stiffness, wheel.damping
    M = np.diag([wheel.mass, wheel.contact_mass])
    C = np.array([[cS + cW, -cW], [-cW, cW]])
    K = np.array([[kS + kW, -kW], [-kW, kW]])
    return M, C, K


def contact_path(tm: TrackModel, x):
    """Element DOFs, shape functions and interior compliance along the contact path.

    The same quantities as :meth:`TrackModel.load_vector` and
    :meth:`TrackModel.interior_compliance`, for many positions without the dense
    (n_dof, n) load matrix.

    Parameters
    ----------
    tm : TrackModel
    x : ndarray, shape (n,), m
        Model positions of the contact point.

    Returns
    -------
    dofs : ndarray, shape (n, 4), int
        Global DOFs (w1, theta1, w2, theta2) of the element holding each position.
    Nw : ndarray, shape (n, 4), -
        Deflection shape functions there (load vector entries of a unit point load).
    cint : ndarray, shape (n,), m/N
        Element-interior compliance there.
    """
    x = np.asarray(x, dtype=float)
    e, xi = tm.locate(x)
    Nw = shape_functions(xi, tm.le, tm.phi)[0]
    dofs = tm.element_dofs(e)
    cint = tm.interior_compliance(x)
    return (np.ascontiguousarray(dofs, dtype=np.int64), np.ascontiguousarray(Nw),
            np.ascontiguousarray(cint, dtype=float))


def _csr(A):
    A = A.tocsr()
    A.sort_indices()
    return (np.ascontiguousarray(A.indptr, dtype=np.int64),
            np.ascontiguousarray(A.indices, dtype=np.int64),
            np.ascontiguousarray(A.data, dtype=float))


def simulate_direct(model: Model | None = None, *, spring_forces: bool = False, roughness=None,
                    progress=None):
    """Run one simulation by direct time integration (the verification solver).

    Parameters
    ----------
    model : Model, optional
        The model; default the paper's Figure 7(a) case.  ``Run.greens_duration`` and
        ``Run.n_positions`` do not enter (there are no Green's functions).
    spring_forces : bool
        Also return the force in each contact spring, ``spring_force`` (time, x_prime) [N].
    roughness : tuple (x0, dx, values), optional
        Combined roughness table [m] over track positions [m], added to the model's
        ``irregularities``, as in :func:`wheelrail.solver.simulate`.  The roughness reaches
        the bedding through the same table and interpolation as in the fast solver.
    progress : callable, optional
        Called as ``progress(done, total)`` (steps) during the time stepping.

    Returns
    -------
    xarray.Dataset
        The same variables as :func:`wheelrail.solver.simulate` over the same ``time`` [s]
        and ``x`` [m] samples: ``contact_force`` [N], ``wheel_displacement`` and
        ``rail_displacement`` [m] at the contact point (downward), ``contact_length`` [m]
        (and ``spring_force`` [N]); ``attrs["solver"] = "direct"``, ``greens_time_s = 0``,
        ``setup_time_s`` (assembly and factorisation) and ``wall_time_s`` (time stepping).

    Raises
    ------
    ParameterError
        A parameter, the time step or the contact window is outside its valid range
        (checked before any heavy work, :func:`wheelrail.assembly.check_model`), the run
        leaves the track model, or the contact reaches the edge of the contact window.
    NumericalInstabilityError
        The contact force diverged.
    """
    model = Model() if model is None else model
    check_model(model)
    run, w, ct, tr = model.run, model.wheel, model.contact, model.track
    L = tr.sleeper_spacing
    dt = run.time_step
    x_impact, x = run_positions(model)
    n_steps = len(x)

    t0 = time.perf_counter()
    tm = TrackModel(tr)
    margin = _END_MARGIN_BAYS * L + ct.half_window
    lo, hi = tm.origin + x[0], tm.origin + x[-1]
    if lo < margin or hi > tm.length - margin:
        raise ParameterError(
            f"the run from x = {x[0]:.4g} m to {x[-1]:.4g} m leaves the track model (origin "
            f"{tm.origin:g} m, length {tm.length:g} m, {_END_MARGIN_BAYS} bays kept free at "
            f"either end); shorten Run.run_in / Run.run_out or use more bays (Track.n_bays = "
            f"{tr.n_bays})")
    bw = tm.bandwidth
    a0, a1 = 4.0 / dt ** 2, 2.0 / dt
    U = scipy.linalg.cholesky_banded(tm.banded(tm.K + a0 * tm.M + a1 * tm.C, bw))
    Mp, Mi, Md = _csr(tm.M)
    Cp, Ci, Cd = _csr(tm.C)
    dofs, Nw, cint = contact_path(tm, tm.origin + x)

    Mw, Cw, Kw = wheel_matrices(w)
    Kw_inv = np.ascontiguousarray(np.linalg.inv(Kw + a0 * Mw + a1 * Cw))

    # static equilibrium under P at the start position
    P = w.preload
    f0 = tm.load_vector([tm.origin + x[0]])[:, 0] * P
    Ks = scipy.linalg.cholesky_banded(tm.banded(tm.K, bw))
    u = np.ascontiguousarray(scipy.linalg.cho_solve_banded((Ks, False), f0))
    ud = np.zeros_like(u)
    udd = np.zeros_like(u)
    z, zd, zdd = np.zeros(2), np.zeros(2), np.zeros(2)
    xi_r0 = float(Nw[0] @ u[dofs[0]] + cint[0] * P)
    rough, r_x0, r_dx, extra = excitation_arrays(model, x[0], x[-1], roughness)
    delta_p = start_approach(model, x[0], rough, r_x0, r_dx)
    xi_w0 = delta_p + xi_r0

    geom = flat_geometry(model.flat, w.radius)
    xp = np.ascontiguousarray(ct.positions)
    kdx = ct.bedding_stiffness * ct.spring_spacing
    force_limit = FORCE_LIMIT_FACTOR * P
    F = np.zeros(n_steps)
    xiw = np.zeros(n_steps)
    xir = np.zeros(n_steps)
    clen = np.zeros(n_steps)
    springs = np.zeros((n_steps if spring_forces else 0, len(xp)))
    work = np.zeros((4, len(u)))
    setup = time.perf_counter() - t0

    t1 = time.perf_counter()
    bounds = np.linspace(0, n_steps, min(_N_CHUNKS, n_steps) + 1).astype(int)
    status, step = 0, n_steps
    for n0, n1 in zip(bounds[:-1], bounds[1:]):
        status, step = run_direct(
            int(n0), int(n1), dt, U, Mp, Mi, Md, Cp, Ci, Cd, dofs, Nw, cint, x,
            Mw, Cw, Kw_inv, xi_w0, P,
            xp, geom.radius, geom.code, geom.depth, geom.half_angle, w.radius, x_impact,
            *extra, rough, r_x0, r_dx,
            kdx, force_limit, u, ud, udd, z, zd, zdd, work,
            F, xiw, xir, clen, springs)
        if status != 0:
            break
        if progress is not None:
            progress(int(n1), n_steps)
    wall = time.perf_counter() - t1
    raise_for_status(status, step, x, dt, force_limit, ct, geom, "direct time integration")
    if not (np.all(np.isfinite(F)) and np.all(np.isfinite(xiw)) and np.all(np.isfinite(xir))):
        raise NumericalInstabilityError(
            f"the direct time integration produced non-finite values; reduce the time step "
            f"(Run.time_step = {dt:g} s), e.g. to {dt / 2:.2g} s")
    ds = make_dataset(model, x, dt, F, xiw, xir, clen, xp, springs if spring_forces else None,
                      greens_time=0.0, wall_time=wall, x_impact=x_impact, static_wheel=xi_w0)
    ds.attrs["solver"] = "direct"
    ds.attrs["setup_time_s"] = float(setup)
    return ds
