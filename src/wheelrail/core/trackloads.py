"""Numba kernel: the spectral sum of the loads at fixed points of the track.

Plain arrays only.  The loads at fixed points are convolutions of the nodal input sequences
(the contact force distributed onto the rail nodes by the element shape functions) with the
nodal Green's functions of each point (:mod:`wheelrail.track_loads`); in the frequency
domain a block of them is, per point c and frequency f::

    Y[c, f] = sum_i sum_d A[i, d, f] S[kind[c], row0[c] + i, d, f]

over the nodes i of the block and their degrees of freedom d (deflection, rotation), rows
outside the table (a node farther from the point than the table reaches) left out.
"""

import numpy as np
from numba import njit

__all__ = ["accumulate_spectra"]


@njit(cache=True)
def accumulate_spectra(A, S, kind, row0, out):
    """out[c, f] = sum_{i, d} A[i, d, f] S[kind[c], row0[c] + i, d, f] (see the module).

    Parameters
    ----------
    A : ndarray (n_nodes, 2, n_freq), complex, N s
        Spectra of the nodal input sequences of the block.
    S : ndarray (n_kinds, n_rows, 2, n_freq), complex, unit per N s
        Spectra of the nodal weights of each table.
    kind : ndarray (n_ch,), int64
    row0 : ndarray (n_ch,), int64
        Table row of the block's first node for each point.
    out : ndarray (n_ch, n_freq), complex128
        Written with the sums.
    """
    n_nodes = A.shape[0]
    n_rows = S.shape[1]
    n_f = A.shape[2]
    for c in range(kind.shape[0]):
        q = kind[c]
        for f in range(n_f):
            out[c, f] = 0.0
        for i in range(n_nodes):
            r = row0[c] + i
            if r < 0 or r >= n_rows:
                continue
            for d in range(2):
                a = A[i, d]
                s = S[q, r, d]
                o = out[c]
                for f in range(n_f):
                    o[f] += a[f] * s[f]
