"""Numba kernel: time stepping of the fast Green's-function model (paper eqs 16-20).

At step n (t_n = n dt, wheel centre at x_n = x_start + v t_n)::

    xi_W(t_n) = xi_W0 - int F(tau) g_W(t_n - tau) dtau                      (17)
    xi_R(t_n) = int F(tau) g_R,v^{v tau}(t_n - tau) dtau + c_int(x_n) F_n    (18)
    F_n       = F(xi_W - xi_R; geometry at x_n)                             (19)

with F the contact model's force as a monotone function of the approach on the current
geometry (:mod:`wheelrail.core.contact`: the paper's bedding
F = sum_j k dx' max(0, xi_W - xi_R + r(x_n + x'_j) - z_W(x_n, x'_j)), a Hertz spring or the
elastic half-space; the model is the type of the ``contact`` record).

Both convolutions assume F linear between samples (first-order hold).  The wheel's is
evaluated exactly and recursively with its state-space discretisation; the track's as a sum
over the tabulated moving Green's functions with weights W[i, m] (m = lag in steps, i = table
row of the excitation position of the past force, linear interpolation between rows); the
near field (lags below n_near, the first 2 ms) comes from a table with four times as many
positions, where the response is local to the loaded element (:mod:`wheelrail.track.greens`).  The
current force enters both with a small weight (W[:, 0], the wheel's C G1 and the element
interior compliance), so every step solves the scalar monotone equation
delta = delta_hist - c F(delta) for F_n (:func:`wheelrail.core.contact.contact_solve`,
exactly for the bedding and the half-space): no lag between force and displacement.

Where the run starts from is the history record (:class:`~wheelrail.core.records.HistoryRecord`).
Because track and wheel are linear, the force is split into a periodic reference and its
deviation, F = F_ref + dF; the displacements are the reference's (tabulated per phase:
``ref_rail``, ``ref_wheel``) plus the convolutions of dF::

    xi_R(t_n) = ref_rail[p_n] + sum_{m >= 1} W[., m] dF_{n-m} + (W[., 0] + c_int) F_n
    y_W(t_n)  = ref_wheel[p_n] + C (Phi dx_{n-1} + G0 du_{n-1}) + C G1 (F_n - P)

with dx, du the wheel's state and input deviations.  The force before step 0 that enters
the convolution is ``pre_force`` (its last n_pre steps).

* Static start: no reference (one phase, all zero) and n_g steps of ``pre_force`` = P: the
  wheel has rolled with the constant force P before t = 0, which with xi_W0 chosen so that
  F_0 = P is the static equilibrium of eq. (16).
* Steady start: the reference is the periodic steady state of the round wheel
  (:mod:`wheelrail.solvers.steady`) and dF = 0 before step 0 (no ``pre_force``): the convolution runs
  only over the steps since the start.  The run stops once |dF| and the displacement
  deviations have stayed below ``settle_force`` and ``settle_disp`` for ``settle_steps``
  steps after ``settle_after``.
* Any earlier run of this kernel: its last forces as ``pre_force`` and its final wheel state
  (``out.state``) continue it exactly.

z_W is the profile of the wheel with all its flats: the flat of ``kind`` at the angle 0 and
the further flats of the ``extra_*`` arrays at their angles (maximum of the single-flat
profiles, :func:`wheelrail.core.profile.extra_flats_below`); r is the combined roughness
table of rail and wheel over track position (:mod:`wheelrail.model.irregularities`).
"""

import math

import numpy as np
from numba import njit

from .contact_models import contact_geometry, contact_record, contact_solve, contact_workspace

__all__ = ["run_fast", "reference_rail", "periodic_wheel", "convolve", "segment_dot", "history_at", "STATUS_OK",
           "STATUS_UNSTABLE", "STATUS_EDGE", "STATUS_NO_CONVERGENCE"]

STATUS_OK = 0
STATUS_UNSTABLE = 1
STATUS_EDGE = 2
STATUS_NO_CONVERGENCE = 3


@njit(cache=True, fastmath=True)
def segment_dot(Fa, Fb, Wa, Wb, k0, k1, off):
    """sum_{k0 <= k < k1} Fa[k] Wa[k + off] + Fb[k] Wb[k + off] (contiguous, vectorised).

    Parameters
    ----------
    Fa, Fb : ndarray, N
        The split force history.
    Wa, Wb : ndarray, m/N
        Two rows of time-reversed weights.
    k0, k1 : int
        The history steps summed.
    off : int
        Offset of a step's weight in the rows.
    """
    a = Fa[k0:k1]
    b = Fb[k0:k1]
    wa = Wa[k0 + off:k1 + off]
    wb = Wb[k0 + off:k1 + off]
    acc = 0.0
    for k in range(a.shape[0]):   # slices first: the loop vectorises (about 5x faster)
        acc += a[k] * wa[k] + b[k] * wb[k]
    return acc


@njit(cache=True)
def _table_rows(x_start, step, n_pre, sleeper_spacing, n_rows, row, alpha):
    """Table interval ``row[k]`` and interpolation weight ``alpha[k]`` of every step k.

    Step k (k = 0 is n_pre steps before t = 0) excites the rail at x_start + (k - n_pre) step,
    between the table positions row[k] and row[k] + 1 of a bay with n_rows positions.
    """
    for k in range(row.shape[0]):
        x = x_start + (k - n_pre) * step
        sfrac = (x / sleeper_spacing) % 1.0 * n_rows
        i = int(math.floor(sfrac))
        if i >= n_rows:
            i = n_rows - 1
        row[k] = i
        alpha[k] = sfrac - i


@njit(cache=True)
def _segments(row, seg_id, seg_lo):
    """Runs of consecutive steps in the same table interval: seg_id[k], start seg_lo[s]."""
    n_seg = 1
    seg_lo[0] = 0
    seg_id[0] = 0
    for k in range(1, row.shape[0]):
        if row[k] != row[k - 1]:
            seg_lo[n_seg] = k
            n_seg += 1
        seg_id[k] = n_seg - 1
    seg_lo[n_seg] = row.shape[0]


@njit(cache=True)
def convolve(Fa, Fb, row, seg_id, seg_lo, Wrev, kk, m_lo, m_hi):
    """sum over lags m_lo <= m < m_hi of Fa[kk-m] W[row, m] + Fb[kk-m] W[row+1, m].

    ``Wrev`` holds the weights time-reversed, W[i, m] = Wrev[i, L - 1 - m]; each run of
    past steps in one table interval is one contiguous dot product.

    Parameters
    ----------
    Fa, Fb : ndarray (n_hist,), N
        The force history split for the rows' interpolation, (1 - alpha) F and alpha F.
    row : ndarray (n_hist,), int64
        Table interval of each history step.
    seg_id, seg_lo : ndarray, int64
        The runs of equal rows (:func:`_segments`).
    Wrev : ndarray (n_rows + 1, L), m/N
    kk : int
        The current history step.
    m_lo, m_hi : int
        The lags summed.
    """
    k_lo = max(kk - m_hi + 1, 0)
    k_hi = kk - m_lo
    acc = 0.0
    if k_hi < k_lo:
        return acc
    off = Wrev.shape[1] - 1 - kk
    for sg in range(seg_id[k_lo], seg_id[k_hi] + 1):
        a_ = max(seg_lo[sg], k_lo)
        b_ = min(seg_lo[sg + 1], k_hi + 1)
        i = row[a_]
        acc += segment_dot(Fa, Fb, Wrev[i], Wrev[i + 1], a_, b_, off)
    return acc


@njit(cache=True)
def _history_arrays(run, track, pre_force, n_steps):
    """Table rows and the split force history of the main and the near-field table."""
    return history_at(run.x_start, run.speed * run.dt, track.sleeper_spacing,
                      track.W.shape[1] - 1, track.W_near.shape[1] - 1, pre_force, n_steps)


@njit(cache=True)
def history_at(x_start, step, sleeper_spacing, n_rows, n_rows_near, pre_force, n_steps):
    """Table rows and the split force history of one load moving from ``x_start`` [m] by
    ``step`` [m] per step over tables of ``n_rows`` and ``n_rows_near`` positions per bay,
    with ``pre_force`` [N] before step 0 (:func:`run_fast`; a wheel of
    :func:`wheelrail.core.group.run_group`).

    Parameters
    ----------
    x_start : float, m
    step : float, m
    sleeper_spacing : float, m
    n_rows, n_rows_near : int
    pre_force : ndarray (n_pre,), N
    n_steps : int
    """
    n_pre = pre_force.shape[0]
    tot = n_pre + n_steps
    row = np.zeros(tot, dtype=np.int64)
    alpha = np.zeros(tot)
    row_n = np.zeros(tot, dtype=np.int64)
    alpha_n = np.zeros(tot)
    _table_rows(x_start, step, n_pre, sleeper_spacing, n_rows, row, alpha)
    _table_rows(x_start, step, n_pre, sleeper_spacing, n_rows_near, row_n, alpha_n)
    Fa = np.zeros(tot)
    Fb = np.zeros(tot)
    Fa_n = np.zeros(tot)
    Fb_n = np.zeros(tot)
    for k in range(n_pre):
        Fa[k] = (1.0 - alpha[k]) * pre_force[k]
        Fb[k] = alpha[k] * pre_force[k]
        Fa_n[k] = (1.0 - alpha_n[k]) * pre_force[k]
        Fb_n[k] = alpha_n[k] * pre_force[k]
    seg_id = np.zeros(tot, dtype=np.int64)
    seg_lo = np.zeros(tot + 1, dtype=np.int64)
    seg_id_n = np.zeros(tot, dtype=np.int64)
    seg_lo_n = np.zeros(tot + 1, dtype=np.int64)
    _segments(row, seg_id, seg_lo)
    _segments(row_n, seg_id_n, seg_lo_n)
    return row, alpha, row_n, alpha_n, Fa, Fb, Fa_n, Fb_n, seg_id, seg_lo, seg_id_n, seg_lo_n


@njit(cache=True)
def reference_rail(run, track, force, out_hist, out_now):
    """Rail displacement of a periodic force from its past steps, per phase (eq. 18).

    The force ``force[p]`` [N] acts at the wheel-centre position x_start + p v dt of phase p
    and repeats every n_ref = len(force) steps (a whole sleeper bay).  ``out_hist[p]`` [m]
    is the kernel's sum over the lags 1 .. n_g - 1 at phase p, with the same tables, rows
    and splitting as :func:`run_fast`, over the periodic history; ``out_now[p]`` [m/N] the
    weight of the current force there (W[., 0] plus the element-interior compliance).
    ``run`` (RunRecord) gives the positions and time step, ``run.n_steps`` is not used;
    ``track`` (GreensTrack) the tabulated Green's functions.
    """
    n_ref = force.shape[0]
    n_g = track.W.shape[2]
    n_near = track.W_near.shape[2]
    n_int = track.interior.shape[0] - 1
    n_pre = ((n_g + n_ref - 1) // n_ref) * n_ref
    pre = np.empty(n_pre)
    for k in range(n_pre):
        pre[k] = force[k % n_ref]
    # the n_pre steps of history (a whole number of periods) end at phase n_ref - 1
    (row, alpha, row_n, alpha_n, Fa, Fb, Fa_n, Fb_n, seg_id, seg_lo, seg_id_n,
     seg_lo_n) = _history_arrays(run, track, pre, n_ref)
    for p in range(n_ref):
        kk = n_pre + p
        Fa[kk] = (1.0 - alpha[kk]) * force[p]
        Fb[kk] = alpha[kk] * force[p]
        Fa_n[kk] = (1.0 - alpha_n[kk]) * force[p]
        Fb_n[kk] = alpha_n[kk] * force[p]
    W_near = track.W_near[0]                          # pair 0: the wheel on itself
    Wrev = np.ascontiguousarray(track.W[0, :, ::-1])
    Wrev_n = np.ascontiguousarray(W_near[:, ::-1])
    for p in range(n_ref):
        kk = n_pre + p
        out_hist[p] = (convolve(Fa_n, Fb_n, row_n, seg_id_n, seg_lo_n, Wrev_n, kk, 1, n_near)
                       + convolve(Fa, Fb, row, seg_id, seg_lo, Wrev, kk, n_near, n_g))
        i0 = row_n[kk]
        a0 = alpha_n[kk]
        x = run.x_start + p * run.speed * run.dt
        e = (x / track.element_length) % 1.0 * n_int
        ie = int(math.floor(e))
        if ie >= n_int:
            ie = n_int - 1
        ae = e - ie
        out_now[p] = ((1.0 - a0) * W_near[i0, 0] + a0 * W_near[i0 + 1, 0]
                      + (1.0 - ae) * track.interior[ie] + ae * track.interior[ie + 1])


@njit(cache=True)
def periodic_wheel(wheel, u, x_start, out_hist):
    """The wheel's periodic response to the periodic input ``u`` [N] (u[p] = F[p] - P).

    With x_n = Phi x_{n-1} + G0 u_{n-1} + G1 u_n (the kernel's discretisation), one period
    from the state ``x_start`` (4,) at phase n_ref - 1 ends at Phi^n_ref x_start + x_0,
    x_0 the end state of a period from rest: the periodic state is
    (I - Phi^n_ref)^-1 x_0 (:mod:`wheelrail.solvers.steady`).  ``out_hist[p]`` [m] is written with
    C (Phi x_{p-1} + G0 u_{p-1}), the wheel displacement at phase p from the past steps.

    Returns
    -------
    ndarray (4,)
        The state at phase n_ref - 1 at the end of the period.
    """
    Phi, G0, G1, C = wheel.Phi, wheel.G0, wheel.G1, wheel.C
    n = Phi.shape[0]
    x = x_start.copy()
    tmp = np.empty(n)
    n_ref = u.shape[0]
    for p in range(n_ref):
        up = u[p - 1] if p > 0 else u[n_ref - 1]
        y = 0.0
        for q in range(n):
            t = G0[q] * up
            for r in range(n):
                t += Phi[q, r] * x[r]
            tmp[q] = t
            y += C[q] * t
        out_hist[p] = y
        for q in range(n):
            x[q] = tmp[q] + G1[q] * u[p]
    return x


@njit(cache=True, inline="always")
def _rail_step(Fa, Fb, row, seg_id, seg_lo, Wrev, Fa_n, Fb_n, row_n, alpha_n, seg_id_n,
               seg_lo_n, Wrev_n, W_near, interior, element_length, kk, x):
    """The rail under the contact at history step ``kk`` (wheel centre at ``x`` [m]).

    Returns
    -------
    conv : float, m
        Rail displacement from the past forces: the near field (lags 1 .. n_near - 1) from
        the fine table, the rest from the main one.
    w_now : float, m/N
        Compliance of the moving Green's function at lag 0 (the current force).
    c_int : float, m/N
        Element-interior compliance at ``x``.
    """
    n_near = W_near.shape[1]
    n_int = interior.shape[0] - 1
    conv = (convolve(Fa_n, Fb_n, row_n, seg_id_n, seg_lo_n, Wrev_n, kk, 1, n_near)
            + convolve(Fa, Fb, row, seg_id, seg_lo, Wrev, kk, n_near, Wrev.shape[1]))
    i0 = row_n[kk]
    a0 = alpha_n[kk]
    w_now = (1.0 - a0) * W_near[i0, 0] + a0 * W_near[i0 + 1, 0]
    e = (x / element_length) % 1.0 * n_int
    ie = int(math.floor(e))
    if ie >= n_int:
        ie = n_int - 1
    ae = e - ie
    c_int = (1.0 - ae) * interior[ie] + ae * interior[ie + 1]
    return conv, w_now, c_int


@njit(cache=True)
def run_fast(run, track, wheel, contact, prof, rough, hist, out):
    """Integrate the contact force over ``run.n_steps`` steps.

    Parameters
    ----------
    run : RunRecord
        Steps, time step [s], speed [m/s], start and impact positions [m], preload P [N],
        static approach of the bedding under P [m] and the force limit [N].
    track : GreensTrack
        Convolution weights [m/N] of the moving Green's functions (lags >= n_near from
        ``W``, lags < n_near from the near-field table ``W_near``), element-interior
        compliance [m/N], element length and sleeper spacing [m].
    wheel : StateSpaceWheel
        First-order-hold discretisation of the wheel (:func:`wheelrail.wheel.twodof.discretise`).
    contact : ContactRecord, HertzRecord or HalfspaceRecord
        The contact model's record (:mod:`wheelrail.core.contact_models`).
    prof : ProfileRecord
        Wheel profile with all flats on the contact model's wheel.
    rough : RoughnessRecord
        Combined roughness table [m] (empty: none).
    hist : HistoryRecord
        Where the run starts from (module docstring): the force before step 0 [N], the
        wheel's state, the periodic reference [N, m], the static wheel position xi_W0 [m]
        (NaN: set at step 0 so that F_0 = P, the suspension top held at xi_S(P)) and when
        to stop early.
    out : OutputRecord
        Written with force [N], wheel and rail displacement [m], contact length [m], the
        spring forces [N] (if ``out.springs`` has n_steps rows; the bedding), contact area
        [m2] and peak pressure [Pa] (if those have n_steps rows; the half-space), xi_W0 [m]
        and the final wheel state deviation.

    Returns
    -------
    status : int
        0 ok, 1 unstable (force not finite or above ``run.force_limit``), 2 contact reached
        the edge of the window, 3 the contact equation did not converge.
    step : int
        Step at which the run stopped: n_steps when ok, fewer when it settled back to the
        reference (steps ``step`` .. n_steps - 1 are not written).
    """
    n_steps, dt, v, x_start, P = run.n_steps, run.dt, run.speed, run.x_start, run.preload
    force_limit, x_impact, angle_rate = run.force_limit, run.x_impact, prof.angle_rate
    # one wheel: the tables' pair 0 (the wheel on itself), the outputs' column 0
    W, W_near, interior, element_length = (track.W[0], track.W_near[0], track.interior,
                                           track.element_length)
    Phi, G0, G1, Cw = wheel.Phi, wheel.G0, wheel.G1, wheel.C
    F_out, xiw_out, xir_out = out.force[:, 0], out.xi_wheel[:, 0], out.xi_rail[:, 0]
    store_springs = out.springs.shape[0] == n_steps
    n_pre = hist.pre_force.shape[0]
    ref_force, ref_input, ref_rail, ref_wheel = (hist.ref_force, hist.ref_input, hist.ref_rail,
                                                 hist.ref_wheel)
    n_ref = ref_force.shape[0]
    # force history (n_pre steps before step 0, then the steps' F - F_ref), split for the
    # linear interpolation between the rows of each table: Fa = (1 - alpha) F, Fb = alpha F
    (row, alpha, row_n, alpha_n, Fa, Fb, Fa_n, Fb_n, seg_id, seg_lo, seg_id_n,
     seg_lo_n) = _history_arrays(run, track, hist.pre_force, n_steps)
    Wrev = np.ascontiguousarray(W[:, ::-1])
    Wrev_n = np.ascontiguousarray(W_near[:, ::-1])
    ws = contact_workspace(contact, prof)
    state = hist.wheel_state.copy()
    tmp = np.zeros(Phi.shape[0])
    cW = 0.0
    for q in range(Cw.shape[0]):
        cW += Cw[q] * G1[q]
    u_prev = hist.wheel_input
    xi_w0 = hist.xi_wheel0
    static_w0 = not math.isfinite(xi_w0)
    if not static_w0:
        out.xi_wheel0[0] = xi_w0
    settle = hist.settle_force > 0.0
    quiet = 0
    status = STATUS_OK
    n_done = n_steps
    for n in range(n_steps):
        kk = n_pre + n
        ph = (hist.phase0 + n) % n_ref
        x = x_start + n * v * dt
        # --- rail: convolution of the past forces with the moving Green's functions, the
        # near field (lags 1 .. n_near-1) from the fine table, the rest from the main one
        conv, w_now, c_int = _rail_step(Fa, Fb, row, seg_id, seg_lo, Wrev, Fa_n, Fb_n, row_n,
                                        alpha_n, seg_id_n, seg_lo_n, Wrev_n, W_near,
                                        interior, element_length, kk, x)
        acc = ref_rail[ph] + conv
        # --- wheel: state propagated with the previous input; current force enters via cW
        y_dev = 0.0
        for q in range(state.shape[0]):
            t = G0[q] * u_prev
            for r in range(state.shape[0]):
                t += Phi[q, r] * state[r]
            tmp[q] = t
            y_dev += Cw[q] * t
        y_hist = ref_wheel[ph] + y_dev
        # xi_W = xi_w0 - (y_hist + cW (F - P));  xi_R = acc + (w_now + c_int) F
        if n == 0 and static_w0:
            xi_w0 = run.static_approach + acc + (w_now + c_int) * P
            out.xi_wheel0[0] = xi_w0
        delta_hist = xi_w0 - y_hist + cW * P - acc
        c = cW + w_now + c_int
        # --- geometry (the approach cannot exceed delta_hist) and the contact equation
        phi = (x - x_impact) * angle_rate
        contact_geometry(contact, ws, phi, x, delta_hist, prof, rough)
        F, delta, n_c = contact_solve(contact, ws, delta_hist, c)
        if n_c < 0:
            # with a compliance c <= 0 of the current force (a track or wheel that feeds the
            # force back on itself) the contact equation has no unique root: a divergence
            status = STATUS_UNSTABLE if not c > 0.0 else STATUS_NO_CONVERGENCE
            n_done = n
            break
        if not (F <= force_limit) or not math.isfinite(delta):
            status, n_done = STATUS_UNSTABLE, n
            break
        # --- store, advance the wheel state
        dF = F - ref_force[ph]
        du = F - P - ref_input[ph]
        for q in range(state.shape[0]):
            state[q] = tmp[q] + G1[q] * du
        u_prev = du
        Fa[kk] = (1.0 - alpha[kk]) * dF
        Fb[kk] = alpha[kk] * dF
        Fa_n[kk] = (1.0 - alpha_n[kk]) * dF
        Fb_n[kk] = alpha_n[kk] * dF
        F_out[n] = F
        xiw_out[n] = xi_w0 - y_hist - cW * (F - P)
        xir_out[n] = acc + (w_now + c_int) * F
        if contact_record(contact, ws, n, delta, n_c, out, store_springs, 0):
            status, n_done = STATUS_EDGE, n
            break
        # --- back at the reference: the rest of the run is the reference itself
        if settle and n >= hist.settle_after:
            dev_w = abs(y_dev + cW * du)
            dev_r = abs(conv + (w_now + c_int) * dF)
            if (abs(dF) <= hist.settle_force and dev_w <= hist.settle_disp
                    and dev_r <= hist.settle_disp):
                quiet += 1
            else:
                quiet = 0
            if quiet >= hist.settle_steps:
                n_done = n + 1
                break
    for q in range(state.shape[0]):
        out.state[q] = state[q]
    out.state[state.shape[0]] = u_prev
    return status, n_done
