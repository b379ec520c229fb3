"""Sampling the Newmark integration of the track at points that move with the load.

The moving Green's functions (:mod:`wheelrail.track.greens`) are the rail's displacement at
x0 + d + v t for impulses at x0, read out of the finite-element track's nodal field with the
element shape functions (:func:`moving_readout`).  A speed may be sampled at an interval of its
own, shorter than the integration step: its samples are read within the steps from the
displacement that the average-acceleration scheme implies there (:func:`sample_plan`,
:func:`step_samples`, :func:`read_within`).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from .fe import TrackModel, shape_functions

__all__ = ["newmark_system", "sample_plan", "moving_readout", "step_samples", "read_within"]


def newmark_system(tm: TrackModel, dt: float):
    """The track's Newmark system at the step ``dt``.

    Parameters
    ----------
    tm : TrackModel
    dt : float, s
        Step of the integration.

    Returns
    -------
    csr : list of ndarray
        The CSR arrays (indptr, indices, data) of M, then of C.
    cK : ndarray
        Banded Cholesky factor of K_eff = K + 4 M / dt^2 + 2 C / dt.
    cM : ndarray
        Banded Cholesky factor of M.
    """
    cM = scipy.linalg.cholesky_banded(tm.banded(tm.M, tm.bandwidth))
    csr = [*tm.csr_arrays(tm.M), *tm.csr_arrays(tm.C)]
    return csr, tm.newmark_factor(dt), cM


def sample_plan(dt: float, sdt: float, n: int):
    """Newmark interval k and offset tau [s] of the samples j = 0 .. n-1 at t = j sdt.

    Sample j lies in [k dt, (k + 1) dt) with tau = j sdt - k dt; a sample that lands within
    1e-9 dt of a step is read at that step (tau = 0), all of them once step k + 1 is known.

    Parameters
    ----------
    dt : float, s
        Step of the integration.
    sdt : float, s
        Sampling interval.
    n : int
        Number of samples.
    """
    t = np.arange(n) * sdt
    k = np.floor(t / dt + 1e-9).astype(np.int64)
    tau = t - k * dt
    tau[np.abs(tau) < 1e-9 * dt] = 0.0
    return k, np.maximum(tau, 0.0)


def moving_readout(tm: TrackModel, X0, positions, t, v, offset: float):
    """Where to read the displacement at x0 + offset + v t for the impulses at ``X0[positions]``.

    Parameters
    ----------
    tm : TrackModel
    X0 : ndarray, m
        Model coordinates of the impulses.
    positions : ndarray of int
        The columns (impulses) to read.
    t : ndarray, s
        Times since the impulse.
    v : ndarray, m/s
        Speeds.
    offset : float, m
        Offset of the observed point from the load.

    Returns
    -------
    dofs, cols, Nw : ndarray, each of shape (speed, position, t, 4)
        Element DOFs, columns and shape-function values: the displacement is
        ``sum(u[dofs, cols] * Nw, axis=-1)``.
    """
    xr = (X0[positions] + offset)[None, :, None] + v[:, None, None] * t[None, None, :]
    e, xi = tm.locate(xr)
    Nw = shape_functions(xi, tm.le, tm.phi)[0]
    dofs = tm.element_dofs(e)
    cols = np.broadcast_to(np.arange(len(positions))[None, :, None, None], dofs.shape)
    return dofs, cols, Nw


def step_samples(tm: TrackModel, X0, positions, plans: dict, speeds, offset: float, fine: bool):
    """Per Newmark step m >= 1: the (speed, sample) pairs of the speeds sampled at an interval
    of their own that are read there, with their readout.

    Parameters
    ----------
    tm : TrackModel
    X0 : ndarray, m
        Model coordinates of the impulses.
    positions : ndarray of int
        The columns (impulses) to read.
    plans : dict
        ``{speed index: (k, tau, n_near, t)}``: the :func:`sample_plan` of each speed, its
        near-field samples and its sample times [s].
    speeds : ndarray, m/s
    offset : float, m
        Offset of the observed point from the load.
    fine : bool
        True: the near-field samples 1 .. n_near; False: the later ones.

    Returns
    -------
    dict
        ``{m: (q, j, tau, dofs, Nw)}`` as :func:`read_within` takes them; ``q`` counts the
        speeds of ``plans`` in their order.
    """
    rows = []
    for q, (i, (k, tau, nn_i, t_i)) in enumerate(plans.items()):
        js = np.arange(1, (nn_i + 1) if fine else len(k))
        if not fine:
            js = js[js > nn_i]
        m_of = k[js] + 1                     # interval k is known once step k + 1 is
        dofs, _, Nw = moving_readout(tm, X0, positions, t_i[js], speeds[i:i + 1], offset)
        for n, j in enumerate(js):
            rows.append((int(m_of[n]), q, int(j), float(tau[j]), dofs[0, :, n], Nw[0, :, n]))
    by_m = {}
    for r in rows:
        by_m.setdefault(r[0], []).append(r[1:])
    out = {}
    for m, lst in by_m.items():
        out[m] = (np.array([r[0] for r in lst]), np.array([r[1] for r in lst]),
                  np.array([r[2] for r in lst])[:, None, None],
                  np.stack([r[3] for r in lst]), np.stack([r[4] for r in lst]))
    return out


def read_within(lists: dict, m: int, old, new_acc):
    """The samples inside the step from m - 1 to m: u_k + u'_k tau + (u''_k + u''_{k+1}) tau^2 / 4.

    Parameters
    ----------
    lists : dict
        :func:`step_samples`.
    m : int
        The step just made.
    old : (ndarray, ndarray, ndarray)
        Displacement, velocity and acceleration at step m - 1.
    new_acc : ndarray
        Acceleration at step m.

    Returns
    -------
    q, j, values : ndarray
        Speed (in the order of the plans), sample index and value of each sample.
    """
    q, j, tau, dofs, Nw = lists[m]
    d_old, v_old, a_old = old
    cols = np.arange(dofs.shape[1])[None, :, None]
    val = (d_old[dofs, cols] + v_old[dofs, cols] * tau
           + (a_old[dofs, cols] + new_acc[dofs, cols]) * (tau * tau / 4.0))
    return q, j, np.einsum("spk,spk->sp", val, Nw)
