"""Numba kernel: time stepping of the fast Green's-function model (paper eqs 16-20).

At step n (t_n = n dt, wheel centre at x_n = x_start + v t_n)::

    xi_W(t_n) = xi_W0 - int F(tau) g_W(t_n - tau) dtau                      (17)
    xi_R(t_n) = int F(tau) g_R,v^{v tau}(t_n - tau) dtau + c_int(x_n) F_n    (18)
    dzeta_j   = xi_W - xi_R + r(x_n + x'_j) - z_W(x_n, x'_j)                (19)
    F_n       = sum_j k dx' max(0, dzeta_j)

Both convolutions assume F linear between samples (first-order hold).  The wheel's is
evaluated exactly and recursively with its state-space discretisation; the track's as a sum
over the tabulated moving Green's functions with weights W[i, m] (m = lag in steps, i = table
row of the excitation position of the past force, linear interpolation between rows); the
near field (lags below n_near, the first 2 ms) comes from a table with four times as many
positions, where the response is local to the loaded element (:mod:`wheelrail.greens`).  The
current force enters both with a small weight (W[:, 0], the wheel's C G1 and the element
interior compliance), so every step solves a scalar monotone equation for F_n exactly
(:func:`wheelrail.core.contact.solve_contact`): no lag between force and displacement.

Before t = 0 the wheel has rolled with the constant force P (the history of the
convolution), which with xi_W0 chosen so that F_0 = P is the static equilibrium of eq. (16).

z_W is the profile of the wheel with all its flats: the flat of ``kind`` at the angle 0 and
the further flats of the ``extra_*`` arrays at their angles (maximum of the single-flat
profiles, :func:`wheelrail.core.profile.extra_flats_below`); r is the combined roughness
table of rail and wheel over track position (:mod:`wheelrail.irregularities`).
"""

import math

import numpy as np
from numba import njit

from .contact import solve_contact
from .profile import gap_is_round, round_profile, window_gap

__all__ = ["run_fast", "record_contact", "STATUS_OK", "STATUS_UNSTABLE", "STATUS_EDGE",
           "STATUS_NO_CONVERGENCE"]

STATUS_OK = 0
STATUS_UNSTABLE = 1
STATUS_EDGE = 2
STATUS_NO_CONVERGENCE = 3


@njit(cache=True)
def record_contact(n, delta, s, kdx, n_c, xp, contact_length, springs, store_springs):
    """Store the contact length [m] (and the spring forces [N]) of step ``n``.

    Returns True when a spring at either edge of the window is in contact: the window is
    too short to hold the contact zone.
    """
    ns = s.shape[0]
    contact_length[n] = n_c * (xp[1] - xp[0])
    if store_springs:
        for j in range(ns):
            d = delta - s[j]
            springs[n, j] = kdx * d if d > 0.0 else 0.0
    return n_c > 0 and (delta - s[0] > 0.0 or delta - s[ns - 1] > 0.0)


@njit(cache=True, fastmath=True)
def _segment_dot(Fa, Fb, Wa, Wb, k0, k1, off):
    """sum_{k0 <= k < k1} Fa[k] Wa[k + off] + Fb[k] Wb[k + off] (contiguous, vectorised)."""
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
def _convolve(Fa, Fb, row, seg_id, seg_lo, Wrev, kk, m_lo, m_hi):
    """sum over lags m_lo <= m < m_hi of Fa[kk-m] W[row, m] + Fb[kk-m] W[row+1, m].

    ``Wrev`` holds the weights time-reversed, W[i, m] = Wrev[i, L - 1 - m]; each run of
    past steps in one table interval is one contiguous dot product.
    """
    k_lo = kk - m_hi + 1
    k_hi = kk - m_lo
    acc = 0.0
    if k_hi < k_lo:
        return acc
    off = Wrev.shape[1] - 1 - kk
    for sg in range(seg_id[k_lo], seg_id[k_hi] + 1):
        a_ = max(seg_lo[sg], k_lo)
        b_ = min(seg_lo[sg + 1], k_hi + 1)
        i = row[a_]
        acc += _segment_dot(Fa, Fb, Wrev[i], Wrev[i + 1], a_, b_, off)
    return acc


@njit(cache=True)
def run_fast(run, track, wheel, contact, prof, rough, out):
    """Integrate the contact force over ``run.n_steps`` steps.

    Parameters
    ----------
    run : RunRecord
        Steps, time step [s], speed [m/s], start and impact positions [m], preload P [N],
        static approach of the bedding under P [m] and the force limit [N].  The static
        wheel position xi_W0 (the suspension top held at xi_S(P)) is set at step 0 so that
        F_0 = P.
    track : GreensTrack
        Convolution weights [m/N] of the moving Green's functions (lags >= n_near from
        ``W``, lags < n_near from the near-field table ``W_near``), element-interior
        compliance [m/N], element length and sleeper spacing [m].
    wheel : StateSpaceWheel
        First-order-hold discretisation of the wheel (:func:`wheelrail.wheel.discretise`).
    contact : ContactRecord
        Spring positions x' [m] and spring stiffness k dx' [N/m].
    prof : ProfileRecord
        Wheel profile with all flats on the reduced wheel.
    rough : RoughnessRecord
        Combined roughness table [m] (empty: none).
    out : OutputRecord
        Written with force [N], wheel and rail displacement [m], contact length [m], the
        spring forces [N] (if ``out.springs`` has n_steps rows) and xi_W0 [m].

    Returns
    -------
    status : int
        0 ok, 1 unstable (force not finite or above ``run.force_limit``), 2 contact reached
        the edge of the window, 3 the contact equation did not converge.
    step : int
        Step at which the run stopped (n_steps when ok).
    """
    n_steps = run.n_steps
    dt = run.dt
    v = run.speed
    x_start = run.x_start
    P = run.preload
    W = track.W
    W_near = track.W_near
    interior = track.interior
    Phi = wheel.Phi
    G0 = wheel.G0
    G1 = wheel.G1
    Cw = wheel.C
    xp = contact.xp
    kdx = contact.kdx
    force_limit = run.force_limit
    x_impact = run.x_impact
    true_radius = prof.true_radius
    element_length = track.element_length
    F_out = out.force
    xiw_out = out.xi_wheel
    xir_out = out.xi_rail
    n_pos = W.shape[0] - 1
    n_g = W.shape[1]
    n_fine = W_near.shape[0] - 1
    n_near = W_near.shape[1]
    n_int = interior.shape[0] - 1
    ns = xp.shape[0]
    store_springs = out.springs.shape[0] == n_steps
    # force history with n_g steps of prehistory at F = P, split for the linear
    # interpolation between the rows of each table: Fa = (1 - alpha) F, Fb = alpha F
    tot = n_g + n_steps
    row = np.zeros(tot, dtype=np.int64)
    alpha = np.zeros(tot)
    row_n = np.zeros(tot, dtype=np.int64)
    alpha_n = np.zeros(tot)
    _table_rows(x_start, v * dt, n_g, track.sleeper_spacing, n_pos, row, alpha)
    _table_rows(x_start, v * dt, n_g, track.sleeper_spacing, n_fine, row_n, alpha_n)
    Fa = np.zeros(tot)
    Fb = np.zeros(tot)
    Fa_n = np.zeros(tot)
    Fb_n = np.zeros(tot)
    for k in range(n_g):
        Fa[k] = (1.0 - alpha[k]) * P
        Fb[k] = alpha[k] * P
        Fa_n[k] = (1.0 - alpha_n[k]) * P
        Fb_n[k] = alpha_n[k] * P
    Wrev = np.ascontiguousarray(W[:, ::-1])
    Wrev_n = np.ascontiguousarray(W_near[:, ::-1])
    seg_id = np.zeros(tot, dtype=np.int64)
    seg_lo = np.zeros(tot + 1, dtype=np.int64)
    seg_id_n = np.zeros(tot, dtype=np.int64)
    seg_lo_n = np.zeros(tot + 1, dtype=np.int64)
    _segments(row, seg_id, seg_lo)
    _segments(row_n, seg_id_n, seg_lo_n)
    base = np.empty(ns)
    round_profile(xp, prof.radius, base)
    z = np.empty(ns)
    zx = np.empty(ns)
    s = np.empty(ns)
    work = np.empty(ns)
    rbuf = np.zeros(ns)
    state = np.zeros(Phi.shape[0])
    tmp = np.zeros(Phi.shape[0])
    cW = 0.0
    for q in range(Cw.shape[0]):
        cW += Cw[q] * G1[q]
    u_prev = 0.0
    xi_w0 = 0.0
    s_is_base = False
    n_extra = prof.extra_kind.shape[0]
    n_rough = rough.values.shape[0]
    half_window = xp[ns - 1]
    for n in range(n_steps):
        kk = n_g + n
        x = x_start + n * v * dt
        # --- rail: convolution of the past forces with the moving Green's functions, the
        # near field (lags 1 .. n_near-1) from the fine table, the rest from the main one
        acc = (_convolve(Fa_n, Fb_n, row_n, seg_id_n, seg_lo_n, Wrev_n, kk, 1, n_near)
               + _convolve(Fa, Fb, row, seg_id, seg_lo, Wrev, kk, n_near, n_g))
        i0 = row_n[kk]
        a0 = alpha_n[kk]
        w_now = (1.0 - a0) * W_near[i0, 0] + a0 * W_near[i0 + 1, 0]
        e = (x / element_length) % 1.0 * n_int
        ie = int(math.floor(e))
        if ie >= n_int:
            ie = n_int - 1
        ae = e - ie
        c_int = (1.0 - ae) * interior[ie] + ae * interior[ie + 1]
        # --- wheel: state propagated with the previous force; current force enters via cW
        for q in range(state.shape[0]):
            t = G0[q] * u_prev
            for r in range(state.shape[0]):
                t += Phi[q, r] * state[r]
            tmp[q] = t
        y_hist = 0.0
        for q in range(Cw.shape[0]):
            y_hist += Cw[q] * tmp[q]
        # xi_W = xi_w0 - (y_hist + cW (F - P));  xi_R = acc + (w_now + c_int) F
        delta_hist = xi_w0 - y_hist + cW * P - acc
        c = cW + w_now + c_int
        if n == 0:
            xi_w0 = run.static_approach + acc + (w_now + c_int) * P
            out.xi_wheel0[0] = xi_w0
            delta_hist = xi_w0 + cW * P - acc
        # --- gap function; the approach cannot exceed delta_hist
        phi = (x - x_impact) / true_radius
        if not (s_is_base and gap_is_round(phi, prof.kind, prof.half_angle, prof.radius, n_extra,
                                           n_rough, half_window)):
            s_is_base = window_gap(phi, x, xp, prof, rough, base, delta_hist, rbuf, z, zx, s,
                                   s_is_base)
        F, delta, n_c = solve_contact(delta_hist, c, s, kdx, work)
        if n_c < 0:
            return STATUS_NO_CONVERGENCE, n
        if not (F <= force_limit) or not math.isfinite(delta):
            return STATUS_UNSTABLE, n
        # --- store, advance the wheel state
        u = F - P
        for q in range(state.shape[0]):
            state[q] = tmp[q] + G1[q] * u
        u_prev = u
        Fa[kk] = (1.0 - alpha[kk]) * F
        Fb[kk] = alpha[kk] * F
        Fa_n[kk] = (1.0 - alpha_n[kk]) * F
        Fb_n[kk] = alpha_n[kk] * F
        F_out[n] = F
        xiw_out[n] = xi_w0 - y_hist - cW * u
        xir_out[n] = acc + (w_now + c_int) * F
        if record_contact(n, delta, s, kdx, n_c, xp, out.contact_length, out.springs,
                          store_springs):
            return STATUS_EDGE, n
    return STATUS_OK, n_steps
