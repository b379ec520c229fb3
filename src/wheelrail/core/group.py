"""Numba kernel: time stepping of several wheels on one rail (the fast model of a vehicle).

The one-wheel kernel (:mod:`wheelrail.core.stepping`) for N wheels at fixed offsets along the
rail.  Wheel i stands at x_n + rel[i] (x_n the position of the wheel with the main flat) and
feels the rail displacement that every wheel's past forces cause at its contact::

    xi_R,i(t_n) = ref_rail[p_n, i] + sum_j sum_{m >= lo_ij} W[pair_ij, ., m] dF_j,n-m
                  + (W[0, ., 0] + c_int(x_i)) F_i,n

with W[pair_ij] the moving Green's functions observed at x_i - x_j from a load
(:mod:`wheelrail.track.coupling`), read at the excitation position of wheel j's past force.
A cross term is zero at lag 0 (2.5e-14 of the load point's weight 1.25 m away, 2e-27 at
2.5 m: nothing travels faster than the rail's fastest wave) and before its first wave: its
lags run from ``group.lag_lo`` (its first wave) to ``group.lag_hi`` (the table's length:
the cross terms are not cut, docs/model.md), read from the main table (the near-field
table resolves the loaded element's own response; a neighbour stands at least 1 m away).
So a step's contacts are coupled
through the track only by their past forces.

The vehicle is one linear system (:mod:`wheelrail.wheel.vehicle`, exact first-order hold)::

    y(t_n) = ref_wheel[p_n] + C (Phi dx_{n-1} + G0 du_{n-1}) + C G1 (F_n - P)

whose current-force weights C G1 couple the wheels of a bogie within a step: their contact
equations delta_i = delta_hist,i - sum_{j != i} (C G1)_ij (F_j - P) - c_i F_i(delta_i) are
then solved together by Gauss-Seidel sweeps of the scalar solves until no force changes by
more than 1e-9 N (C G1's off-diagonal terms are some 1e-11 of the diagonal: two sweeps).
With the preload frame they are zero and each wheel is one scalar solve, as with one wheel.

The wheel profiles (the main flat on wheel ``group.main``, the others round) and the
roughness each wheel meets at its place are one record per wheel (tuples ``profs``,
``roughs``), the contact model's scratch one per wheel (``wss``).  Starts as with one wheel
(:class:`~wheelrail.core.records.GroupHistory`): static (every wheel has rolled with P),
the group's periodic steady state, or an earlier run of this kernel.
"""

import math

import numpy as np
from numba import njit

from .contact_models import contact_geometry, contact_record, contact_solve
from .stepping import (STATUS_EDGE, STATUS_NO_CONVERGENCE, STATUS_OK, STATUS_UNSTABLE,
                       segment_dot, convolve, history_at)

__all__ = ["run_group", "group_histories", "group_rails", "reference_group_rail",
           "periodic_vehicle"]

#: Gauss-Seidel sweeps of a step's coupled contacts before the step counts as not converged
MAX_SWEEPS = 50
#: a sweep that changes no force by more than this [N] ends the iteration
SWEEP_TOLERANCE = 1e-9


@njit(cache=True)
def group_histories(run, track, group, pre_force, n_steps):
    """Per wheel the table rows and split force history (:func:`wheelrail.core.stepping.
    history_at`), stacked over the wheels (first axis).

    Parameters
    ----------
    run : RunRecord
    track : GreensTrack
    group : GroupRecord
    pre_force : ndarray (n_wheels, n_pre), N
    n_steps : int
    """
    n_w = pre_force.shape[0]
    tot = pre_force.shape[1] + n_steps
    step = run.speed * run.dt
    ints = np.zeros((6, n_w, tot), dtype=np.int64)       # row, row_n, seg_id, seg_id_n
    segs = np.zeros((2, n_w, tot + 1), dtype=np.int64)   # seg_lo, seg_lo_n
    flts = np.zeros((6, n_w, tot))                        # alpha, alpha_n, Fa, Fb, Fa_n, Fb_n
    for j in range(n_w):
        (row, alpha, row_n, alpha_n, Fa, Fb, Fa_n, Fb_n, seg_id, seg_lo, seg_id_n,
         seg_lo_n) = history_at(run.x_start + group.rel[j], step, track.sleeper_spacing,
                                track.W.shape[1] - 1, track.W_near.shape[1] - 1,
                                pre_force[j], n_steps)
        ints[0, j], ints[1, j], ints[2, j], ints[3, j] = row, row_n, seg_id, seg_id_n
        segs[0, j], segs[1, j] = seg_lo, seg_lo_n
        flts[0, j], flts[1, j], flts[2, j], flts[3, j] = alpha, alpha_n, Fa, Fb
        flts[4, j], flts[5, j] = Fa_n, Fb_n
    return ints, segs, flts


@njit(cache=True)
def group_rails(group, ints, segs, flts, Wrev, Wrev_n, kk, out):
    """The rail displacement [m] at every wheel at history step ``kk`` from all wheels' past
    forces (lags >= 1), into ``out`` (n_wheels,): the pair of wheels i and j reads the table
    of x_i - x_j over its lags ``group.lag_lo`` .. ``lag_hi`` at wheel j's past excitation
    positions (a wheel on itself: the near-field table for the first lags), and each source
    wheel's history is walked once for all the wheels it acts on (its runs of equal table
    rows are the same for every pair; only the weights differ).

    Parameters
    ----------
    group : GroupRecord
    ints, segs, flts : ndarray
        From :func:`group_histories`.
    Wrev, Wrev_n : ndarray (n_pairs, n_rows + 1, n_lags)
        The main and near-field weights of every pair, time-reversed.
    kk : int
        History step.
    out : ndarray (n_wheels,), m
    """
    n_w = group.rel.shape[0]
    n_near = Wrev_n.shape[2]
    n_g = Wrev.shape[2]
    off = n_g - 1 - kk
    for i in range(n_w):
        out[i] = 0.0
    for j in range(n_w):
        Fa, Fb = flts[2, j], flts[3, j]
        row, seg_id, seg_lo = ints[0, j], ints[2, j], segs[0, j]
        m_min, m_max = n_g, 0                    # the main table's lags of all pairs of j
        for i in range(n_w):
            p = group.pair[i, j]
            lo = max(group.lag_lo[p], 1)
            hi = min(group.lag_hi[p], n_g)
            if p == 0 and lo < n_near:           # the near field: local to the load point
                out[i] += convolve(flts[4, j], flts[5, j], ints[1, j], ints[3, j], segs[1, j],
                                   Wrev_n[p], kk, lo, min(hi, n_near))
            m_min = min(m_min, max(lo, n_near) if p == 0 else lo)
            m_max = max(m_max, hi)
        k_lo = max(kk - m_max + 1, 0)
        k_hi = kk - m_min
        if k_hi < k_lo:
            continue
        for sg in range(seg_id[k_lo], seg_id[k_hi] + 1):
            a_ = max(seg_lo[sg], k_lo)
            b_ = min(seg_lo[sg + 1], k_hi + 1)
            r = row[a_]
            for i in range(n_w):
                p = group.pair[i, j]
                ka = max(a_, kk - min(group.lag_hi[p], n_g) + 1)
                kb = min(b_, kk - (max(group.lag_lo[p], 1, n_near) if p == 0
                                   else group.lag_lo[p]) + 1)
                if ka < kb:
                    out[i] += segment_dot(Fa, Fb, Wrev[p, r], Wrev[p, r + 1], ka, kb, off)


@njit(cache=True)
def _now(track, ints, flts, j, kk, x):
    """Compliance [m/N] of wheel j's current force at its own contact (lag 0 of the
    near-field table plus the element interior at ``x``)."""
    W_near = track.W_near[0]
    interior = track.interior
    n_int = interior.shape[0] - 1
    i0 = ints[1, j, kk]
    a0 = flts[1, j, kk]
    e = (x / track.element_length) % 1.0 * n_int
    ie = int(math.floor(e))
    if ie >= n_int:
        ie = n_int - 1
    ae = e - ie
    return ((1.0 - a0) * W_near[i0, 0] + a0 * W_near[i0 + 1, 0]
            + (1.0 - ae) * interior[ie] + ae * interior[ie + 1])


@njit(cache=True)
def _push(flts, i, kk, dF):
    """Wheel i's force deviation ``dF`` [N] of history step ``kk``, split for the main and
    the near-field table's interpolation between rows."""
    flts[2, i, kk] = (1.0 - flts[0, i, kk]) * dF
    flts[3, i, kk] = flts[0, i, kk] * dF
    flts[4, i, kk] = (1.0 - flts[1, i, kk]) * dF
    flts[5, i, kk] = flts[1, i, kk] * dF


@njit(cache=True)
def _propagate(Phi, G0, C, state, u_prev, tmp, y):
    """tmp = Phi x_(n-1) + G0 u_(n-1) (the state before the current inputs) and its outputs
    y = C tmp [m]: the vehicle's part of a step that the past gives."""
    n_x, n_w = G0.shape
    for q in range(n_x):
        t = 0.0
        for j in range(n_w):
            t += G0[q, j] * u_prev[j]
        for r in range(n_x):
            t += Phi[q, r] * state[r]
        tmp[q] = t
    for i in range(n_w):
        acc = 0.0
        for q in range(n_x):
            acc += C[i, q] * tmp[q]
        y[i] = acc


@njit(cache=True)
def _advance(tmp, G1, u, state):
    """state = tmp + G1 u: the state after the current inputs u [N],
    x_n = Phi x_(n-1) + G0 u_(n-1) + G1 u_n (tmp from :func:`_propagate`)."""
    n_x, n_w = G1.shape
    for q in range(n_x):
        t = tmp[q]
        for j in range(n_w):
            t += G1[q, j] * u[j]
        state[q] = t


@njit(cache=True)
def _solve_contacts(contact, wss, coupled, CG1, d_own, c_own, F, P, Fn, dl, nc):
    """The contact equations of a step: each wheel's scalar solve, in Gauss-Seidel sweeps
    when the vehicle couples them (the other wheels' current forces through C G1, starting
    from their last step's ``F``), until no force changes by more than SWEEP_TOLERANCE.

    Writes each wheel's force ``Fn`` [N], approach ``dl`` [m] and elements in contact ``nc``;
    returns (status, the wheel that failed or -1).
    """
    n_w = d_own.shape[0]
    for sweep in range(MAX_SWEEPS):
        change = 0.0
        for i in range(n_w):
            dh = d_own[i]
            if coupled:
                for j in range(n_w):
                    if j != i:
                        dh -= CG1[i, j] * ((Fn[j] if j < i or sweep > 0 else F[j]) - P)
            f, delta, n_c = contact_solve(contact, wss[i], dh, c_own[i])
            if sweep > 0:
                change = max(change, abs(f - Fn[i]))
            Fn[i], dl[i], nc[i] = f, delta, n_c
            if n_c < 0:
                return (STATUS_UNSTABLE if not c_own[i] > 0.0 else STATUS_NO_CONVERGENCE), i
        if not coupled or (sweep > 0 and change <= SWEEP_TOLERANCE):
            return STATUS_OK, -1
    return STATUS_NO_CONVERGENCE, 0


@njit(cache=True)
def run_group(run, track, vehicle, group, contact, wss, profs, roughs, hist, out):
    """Integrate the contact forces of all wheels over ``run.n_steps`` steps.

    Parameters
    ----------
    run : RunRecord
        As :func:`wheelrail.core.stepping.run_fast`'s; ``x_start`` and ``x_impact`` are
        those of the wheel with the main flat (``static_approach`` is per wheel in
        ``group``).
    track : GreensTrack
        Its tables for every pair (``group.pair``).
    vehicle : VehicleRecord
    group : GroupRecord
    contact : contact record
        The contact model (the same for every wheel).
    wss : tuple of workspaces
        The contact model's scratch per wheel (:func:`wheelrail.core.contact.
        contact_workspace` of each wheel's profile).
    profs : tuple of ProfileRecord
        Each wheel's profile (the main flat on wheel ``group.main``).
    roughs : tuple of RoughnessRecord
        The roughness each wheel meets, over its own position [m].
    hist : GroupHistory
    out : OutputRecord
        Per-wheel columns; ``springs`` of the main wheel; ``xi_wheel0`` (n_wheels,) and
        ``state`` (n + n_wheels,) written at the end.

    Returns
    -------
    status : int
        As :func:`wheelrail.core.stepping.run_fast`'s.
    step : int
        Step at which the run stopped.
    wheel : int
        The wheel whose contact stopped it (-1: none).
    """
    n_steps, dt, v, x_start, P = run.n_steps, run.dt, run.speed, run.x_start, run.preload
    force_limit, x_impact = run.force_limit, run.x_impact
    n_w = group.rel.shape[0]
    Phi, G0, G1, Cv, CG1 = vehicle.Phi, vehicle.G0, vehicle.G1, vehicle.C, vehicle.CG1
    n_x = Phi.shape[0]
    n_pre = hist.pre_force.shape[1]
    ref_force, ref_input, ref_rail, ref_wheel = (hist.ref_force, hist.ref_input, hist.ref_rail,
                                                 hist.ref_wheel)
    n_ref = ref_force.shape[0]
    ints, segs, flts = group_histories(run, track, group, hist.pre_force, n_steps)
    Wrev, Wrev_n = group.Wrev, group.Wrev_near
    store_springs = out.springs.shape[0] == n_steps
    state = hist.state.copy()
    u_prev = hist.inputs.copy()
    tmp = np.zeros(n_x)
    wk = np.zeros((9, n_w))                   # per-wheel scratch of a step
    y_dev, acc, conv, c_own, w_own, d_own, Fn, dl, du = (wk[0], wk[1], wk[2], wk[3], wk[4],
                                                         wk[5], wk[6], wk[7], wk[8])
    F = np.full(n_w, P)
    nc = np.zeros(n_w, dtype=np.int64)
    xi_w0 = hist.xi_wheel0.copy()
    static_w0 = not math.isfinite(xi_w0[0])
    settle = hist.settle_force > 0.0
    quiet = 0
    status = STATUS_OK
    n_done = n_steps
    bad = -1
    for n in range(n_steps):
        kk = n_pre + n
        ph = (hist.phase0 + n) % n_ref
        # --- the vehicle's state propagated with the previous inputs
        _propagate(Phi, G0, Cv, state, u_prev, tmp, y_dev)
        # --- each wheel's rail from the past forces, its geometry
        group_rails(group, ints, segs, flts, Wrev, Wrev_n, kk, conv)
        for i in range(n_w):
            x = x_start + group.rel[i] + n * v * dt
            acc[i] = ref_rail[ph, i] + conv[i]
            w_c = _now(track, ints, flts, i, kk, x)
            if n == 0 and static_w0:
                xi_w0[i] = group.static_approach[i] + acc[i] + w_c * P
            y_hist = ref_wheel[ph, i] + y_dev[i]
            d_own[i] = xi_w0[i] - y_hist + CG1[i, i] * P - acc[i]
            c_own[i] = CG1[i, i] + w_c
            w_own[i] = w_c
            bound = d_own[i]
            if vehicle.coupled:
                for j in range(n_w):
                    if j != i:
                        bound += abs(CG1[i, j]) * force_limit
            phi = (x - x_impact) * profs[i].angle_rate
            contact_geometry(contact, wss[i], phi, x, bound, profs[i], roughs[i])
        # --- the contact equations (together when the vehicle couples them)
        status, bad = _solve_contacts(contact, wss, vehicle.coupled, CG1, d_own, c_own, F, P,
                                      Fn, dl, nc)
        if bad >= 0:
            n_done = n
            break
        for i in range(n_w):
            if not (Fn[i] <= force_limit) or not math.isfinite(dl[i]):
                status, bad = STATUS_UNSTABLE, i
                break
        if bad >= 0:
            n_done = n
            break
        # --- store, advance the vehicle
        for i in range(n_w):
            F[i] = Fn[i]
            du[i] = Fn[i] - P - ref_input[ph, i]
        _advance(tmp, G1, du, state)
        dev = 0.0
        for i in range(n_w):
            u_prev[i] = du[i]
            dF = Fn[i] - ref_force[ph, i]
            _push(flts, i, kk, dF)
            cw = 0.0
            for j in range(n_w):
                cw += CG1[i, j] * (Fn[j] - P)
            y_hist = ref_wheel[ph, i] + y_dev[i]
            out.force[n, i] = Fn[i]
            out.xi_wheel[n, i] = xi_w0[i] - y_hist - cw
            out.xi_rail[n, i] = acc[i] + w_own[i] * Fn[i]
            if contact_record(contact, wss[i], n, dl[i], nc[i], out,
                              store_springs and i == group.main, i):
                status, bad = STATUS_EDGE, i
            if settle:
                cwd = 0.0
                for j in range(n_w):
                    cwd += CG1[i, j] * du[j]
                dev = max(dev, abs(dF) / hist.settle_force,
                          abs(y_dev[i] + cwd) / hist.settle_disp,
                          abs(conv[i] + w_own[i] * dF) / hist.settle_disp)
        if bad >= 0:
            n_done = n
            break
        # --- back at the reference: the rest of the run is the reference itself
        if settle and n >= hist.settle_after:
            quiet = quiet + 1 if dev <= 1.0 else 0
            if quiet >= hist.settle_steps:
                n_done = n + 1
                break
    out.xi_wheel0[:] = xi_w0
    out.state[:n_x] = state
    out.state[n_x:] = u_prev
    return status, n_done, bad


@njit(cache=True)
def reference_group_rail(run, track, group, force, out_hist):
    """Rail displacement at each wheel of a periodic group force from its past steps, per
    phase (:func:`wheelrail.core.stepping.reference_rail` for a group).

    ``force[p, j]`` [N] is wheel j's force at phase p (the run's x at x_start + p v dt),
    repeating every n_ref = len(force) steps; ``out_hist[p, i]`` [m] is written with the
    rail displacement at wheel i from the lags >= 1 of every wheel's periodic history, with
    the tables, rows and splitting of :func:`run_group`.

    Parameters
    ----------
    run : RunRecord
    track : GreensTrack
    group : GroupRecord
    force : ndarray (n_ref, n_wheels), N
    out_hist : ndarray (n_ref, n_wheels), m
    """
    n_ref, n_w = force.shape
    n_g = track.W.shape[2]
    n_pre = ((n_g + n_ref - 1) // n_ref) * n_ref
    pre = np.empty((n_w, n_pre))
    for j in range(n_w):
        for k in range(n_pre):
            pre[j, k] = force[k % n_ref, j]
    ints, segs, flts = group_histories(run, track, group, pre, n_ref)
    for j in range(n_w):
        for p in range(n_ref):
            _push(flts, j, n_pre + p, force[p, j])
    conv = np.zeros(n_w)
    for p in range(n_ref):
        group_rails(group, ints, segs, flts, group.Wrev, group.Wrev_near, n_pre + p, conv)
        out_hist[p] = conv


@njit(cache=True)
def periodic_vehicle(vehicle, u, x_start, out_hist):
    """The vehicle's response to the periodic inputs ``u`` (n_ref, n_wheels) [N] over one
    period from the state ``x_start`` at phase n_ref - 1 (:func:`wheelrail.core.stepping.
    periodic_wheel` for the vehicle): ``out_hist[p, i]`` [m] is written with
    C_i (Phi x_{p-1} + G0 u_{p-1}); returns the state at the period's end.

    Parameters
    ----------
    vehicle : VehicleRecord
    u : ndarray (n_ref, n_wheels), N
    x_start : ndarray (n,)
    out_hist : ndarray (n_ref, n_wheels), m
    """
    Phi, G0, G1, C = vehicle.Phi, vehicle.G0, vehicle.G1, vehicle.C
    n = Phi.shape[0]
    n_ref = u.shape[0]
    x = x_start.copy()
    tmp = np.empty(n)
    for p in range(n_ref):
        pp = p - 1 if p > 0 else n_ref - 1
        _propagate(Phi, G0, C, x, u[pp], tmp, out_hist[p])
        _advance(tmp, G1, u[p], x)
    return x
