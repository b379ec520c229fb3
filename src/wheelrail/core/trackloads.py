"""Numba kernel: the spectral sum of the loads at fixed points of the track.

Plain arrays only.  The loads at fixed points are convolutions of the nodal input sequences
(the contact force distributed onto the rail nodes by the element shape functions) with the
nodal Green's functions of each point (:mod:`wheelrail.track.loads`); in the frequency
domain a block of them is, per point c and frequency f::

    Y[c, f] = sum_i sum_d A[i, d, f] S[kind[c], row0[c] + i, d, f]

over the nodes i of the block and their degrees of freedom d (deflection, rotation), rows
outside the table (a node farther from the point than the table reaches) left out.
"""

from numba import njit

__all__ = ["accumulate_spectra", "resample_rows"]


@njit(cache=True, fastmath=True)
def accumulate_spectra(A_re, A_im, S_re, S_im, kind, row0, out_re, out_im):
    """out[c, f] = sum_{i, d} A[i, d, f] S[kind[c], row0[c] + i, d, f] (see the module),
    complex numbers as their real and imaginary parts (so that the loops vectorise).

    Parameters
    ----------
    A_re, A_im : ndarray (n_nodes, 2, n_freq), N s
        Spectra of the nodal input sequences of the block.
    S_re, S_im : ndarray (n_kinds, n_rows, 2, n_freq), float32, unit per N s
        Spectra of the nodal weights of each table.
    kind : ndarray (n_ch,), int64
    row0 : ndarray (n_ch,), int64
        Table row of the block's first node for each point.
    out_re, out_im : ndarray (n_ch, n_freq)
        Written with the sums.
    """
    n_nodes = A_re.shape[0]
    n_rows = S_re.shape[1]
    n_f = A_re.shape[2]
    for c in range(kind.shape[0]):
        q = kind[c]
        o_re = out_re[c]
        o_im = out_im[c]
        for f in range(n_f):
            o_re[f] = 0.0
            o_im[f] = 0.0
        for i in range(n_nodes):
            r = row0[c] + i
            if r < 0 or r >= n_rows:
                continue
            for d in range(2):
                ar = A_re[i, d]
                ai = A_im[i, d]
                sr = S_re[q, r, d]
                si = S_im[q, r, d]
                for f in range(n_f):
                    o_re[f] += ar[f] * sr[f] - ai[f] * si[f]
                    o_im[f] += ar[f] * si[f] + ai[f] * sr[f]


@njit(cache=True, fastmath=True)
def resample_rows(H, k0, w, out):
    """out[r, j] = sum_{i < 4} w[j, i] H[r, k0[j] + i]: every row of ``H`` read at new times
    by a 4-point interpolation (weights ``w``, stencils starting at ``k0``).

    Parameters
    ----------
    H : ndarray (n_rows, n), unit of the rows
    k0 : ndarray (n_out,), int64
    w : ndarray (n_out, 4), -
    out : ndarray (n_rows, n_out)
        Written with the values.
    """
    for r in range(H.shape[0]):
        h = H[r]
        o = out[r]
        for j in range(k0.shape[0]):
            k = k0[j]
            o[j] = w[j, 0] * h[k] + w[j, 1] * h[k + 1] + w[j, 2] * h[k + 2] + w[j, 3] * h[k + 3]
