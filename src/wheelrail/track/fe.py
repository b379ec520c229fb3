"""Finite-element model of the discretely supported Rayleigh-Timoshenko rail.

The rail is a chain of two-node Timoshenko beam elements with interdependent interpolation
(Friedman & Kosmatka, Comput. Struct. 47 (1993) 473): the shape functions solve the static
homogeneous Timoshenko equations exactly, so the stiffness matrix is exact and the consistent
mass matrix (translation m' and rotary inertia rho*I, "Rayleigh-Timoshenko") follows by
integrating the same functions.  At every sleeper position the rail node is joined to the
sleeper mass by the pad (k_P, c_P); the sleeper stands on the ballast (k_B, c_B).

Displacements are positive downward, in the direction of the wheel load.  Degrees of freedom
per rail node: deflection w and cross-section rotation theta; one more per sleeper.

A point load between two nodes is distributed with the element's shape functions, and the
displacement is read with the same functions.  The shear kink of a Timoshenko beam under a
point load lies inside the element and is missed by the nodal interpolation; it is restored
exactly in statics by :func:`interior_compliance`, the deflection of the element with both
ends clamped (see docs/model.md, "A point load inside a Timoshenko element").
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.linalg
import scipy.sparse

from ..errors import ParameterError
from ..model.track import Track

__all__ = [
    "shape_functions",
    "element_matrices",
    "interior_compliance",
    "TrackModel",
    "pinned_pinned_frequency",
    "receptance_peaks",
    "receptance",
]


def shape_functions(xi, le: float, phi: float):
    """Interdependent-interpolation Timoshenko shape functions.

    Parameters
    ----------
    xi : array_like, -
        Local coordinate x / l_e in [0, 1].
    le : float, m
        Element length.
    phi : float, -
        Shear parameter 12 EI / (kGA l_e^2).

    Returns
    -------
    Nw, Nt : ndarray, shape (..., 4)
        Deflection and rotation interpolation for element DOFs (w1, theta1, w2, theta2);
        ``Nt`` is in 1/m for the deflection DOFs.
    dNw, dNt : ndarray, shape (..., 4)
        Their derivatives d/dx [1/m].
    """
    x = np.asarray(xi, dtype=float)[..., None]
    c = 1.0 / (1.0 + phi)
    x2, x3 = x * x, x * x * x
    one = np.ones_like(x)
    Nw = c * np.concatenate([
        2 * x3 - 3 * x2 - phi * x + (1 + phi) * one,
        le * (x3 - (2 + phi / 2) * x2 + (1 + phi / 2) * x),
        -(2 * x3 - 3 * x2 - phi * x),
        le * (x3 - (1 - phi / 2) * x2 - (phi / 2) * x),
    ], axis=-1)
    Nt = c * np.concatenate([
        6.0 / le * (x2 - x),
        3 * x2 - (4 + phi) * x + (1 + phi) * one,
        -6.0 / le * (x2 - x),
        3 * x2 - (2 - phi) * x,
    ], axis=-1)
    dNw = c / le * np.concatenate([
        6 * x2 - 6 * x - phi * one,
        le * (3 * x2 - (4 + phi) * x + (1 + phi / 2) * one),
        -(6 * x2 - 6 * x - phi * one),
        le * (3 * x2 - (2 - phi) * x - (phi / 2) * one),
    ], axis=-1)
    dNt = c / le * np.concatenate([
        6.0 / le * (2 * x - one),
        6 * x - (4 + phi) * one,
        -6.0 / le * (2 * x - one),
        6 * x - (2 - phi) * one,
    ], axis=-1)
    return Nw, Nt, dNw, dNt


def element_matrices(EI: float, kGA: float, rhoA: float, rhoI: float, le: float):
    """Stiffness and consistent mass matrix of one Rayleigh-Timoshenko element.

    K = int EI Nt'^T Nt' + kGA (Nw' - Nt)^T (Nw' - Nt) dx,
    M = int rhoA Nw^T Nw + rhoI Nt^T Nt dx, by 6-point Gauss quadrature (exact for these
    polynomial integrands).

    Returns
    -------
    K : ndarray, shape (4, 4), N/m, N, N m
    M : ndarray, shape (4, 4), kg, kg m, kg m2
    """
    phi = 12.0 * EI / (kGA * le * le)
    xg, wg = np.polynomial.legendre.leggauss(6)
    xi = 0.5 * (xg + 1.0)
    w = 0.5 * wg * le
    Nw, Nt, dNw, dNt = shape_functions(xi, le, phi)
    gam = dNw - Nt
    K = EI * np.einsum("g,gi,gj->ij", w, dNt, dNt) + kGA * np.einsum("g,gi,gj->ij", w, gam, gam)
    M = rhoA * np.einsum("g,gi,gj->ij", w, Nw, Nw) + rhoI * np.einsum("g,gi,gj->ij", w, Nt, Nt)
    return K, M


def interior_compliance(xi, le: float, EI: float, kGA: float):
    """Deflection under a unit point load of a Timoshenko element clamped at both ends.

    This is the part of the exact static deflection under a point load at x = xi * l_e that
    the nodal interpolation misses (the element "bubble"); it is zero at the nodes and about
    l_e / (4 kGA) at mid-element, where shear dominates.

    Parameters
    ----------
    xi : array_like, -
        Load position x / l_e.
    le : float, m
    EI : float, N m2
    kGA : float, N

    Returns
    -------
    ndarray, m/N
    """
    a = np.asarray(xi, dtype=float) * le
    L = le
    # cantilever clamped at x=0: flexibilities of the free end (tip force V, tip moment M)
    fVw = L ** 3 / (3 * EI) + L / kGA
    fVt = L ** 2 / (2 * EI)
    fMw = L ** 2 / (2 * EI)
    fMt = L / EI
    # unit load at a: tip deflection / rotation, deflection at a
    fPw = a ** 2 * (3 * L - a) / (6 * EI) + a / kGA
    fPt = a ** 2 / (2 * EI)
    faa = a ** 3 / (3 * EI) + a / kGA
    det = fVw * fMt - fMw * fVt
    V = -(fPw * fMt - fMw * fPt) / det
    Mo = -(fVw * fPt - fPw * fVt) / det
    # deflection at a due to the end reactions (reciprocity: f_aV = fPw, f_aM = fPt)
    return faa + V * fPw + Mo * fPt


def pinned_pinned_frequency(track: Track) -> float:
    """First bending frequency [Hz] of a simply supported Rayleigh-Timoshenko span L_S.

    Root of  rhoA rhoI / kGA w^4 - (rhoA + rhoI k^2 + EI rhoA k^2 / kGA) w^2 + EI k^4 = 0
    with k = pi / L_S (Timoshenko beam theory), the lower of the two branches.

    Parameters
    ----------
    track : Track
    """
    EI, kGA, rhoA, rhoI = track.bending_stiffness, track.shear_stiffness, track.mass_per_length, track.rotary_inertia
    k = np.pi / track.sleeper_spacing
    a = rhoA * rhoI / kGA
    b = rhoA + rhoI * k ** 2 + EI * rhoA * k ** 2 / kGA
    c = EI * k ** 4
    if a == 0.0:
        w2 = c / b
    else:
        w2 = (b - np.sqrt(b * b - 4 * a * c)) / (2 * a)
    return float(np.sqrt(w2) / (2 * np.pi))


@dataclass(frozen=True)
class _Layout:
    n_nodes: int
    n_dof: int
    rail_dof: np.ndarray      # (n_nodes, 2): dof index of (w, theta) per node
    sleeper_node: np.ndarray  # (n_sleepers,): node index of each sleeper
    sleeper_dof: np.ndarray   # (n_sleepers,)


class TrackModel:
    """Assembled finite-element track.

    Parameters
    ----------
    track : Track

    Attributes
    ----------
    le : float, m
        Element length L_S / elements_per_bay.
    length : float, m
        Model length n_bays * L_S; sleepers at j * L_S, j = 0 .. n_bays.
    origin : float, m
        Model coordinate of the simulation's x = 0, the sleeper at the start of the middle
        bay (index n_bays // 2).
    K, M, C : scipy.sparse.csr_matrix, shape (n_dof, n_dof)
        Stiffness [N/m], mass [kg] and damping [N s/m] matrices.
    """

    def __init__(self, track: Track):
        self.track = track
        t = track
        self.le = t.sleeper_spacing / t.elements_per_bay
        self.n_el = t.n_bays * t.elements_per_bay
        self.length = t.n_bays * t.sleeper_spacing
        self.origin = (t.n_bays // 2) * t.sleeper_spacing
        self.phi = 12.0 * t.bending_stiffness / (t.shear_stiffness * self.le ** 2)
        self.layout = self._layout()
        self.K, self.M, self.C = self._assemble()

    # ------------------------------------------------------------------ assembly
    def _layout(self) -> _Layout:
        t = self.track
        n_nodes = self.n_el + 1
        rail = np.empty((n_nodes, 2), dtype=np.int64)
        sl_node = np.arange(t.n_bays + 1) * t.elements_per_bay
        is_sl = np.zeros(n_nodes, dtype=bool)
        is_sl[sl_node] = True
        sl_dof = np.empty(len(sl_node), dtype=np.int64)
        d = 0
        j = 0
        for i in range(n_nodes):   # order w, theta, (sleeper): a narrow band
            rail[i] = (d, d + 1)
            d += 2
            if is_sl[i]:
                sl_dof[j] = d
                d += 1
                j += 1
        return _Layout(n_nodes, d, rail, sl_node, sl_dof)

    def _assemble(self):
        t = self.track
        lay = self.layout
        Ke, Me = element_matrices(t.bending_stiffness, t.shear_stiffness, t.mass_per_length,
                                  t.rotary_inertia, self.le)
        el = np.arange(self.n_el)
        edofs = np.concatenate([lay.rail_dof[el], lay.rail_dof[el + 1]], axis=1)  # (n_el, 4)
        rows = np.repeat(edofs, 4, axis=1).ravel()
        cols = np.tile(edofs, (1, 4)).ravel()
        kr, kc, kv = [rows], [cols], [np.tile(Ke.ravel(), self.n_el)]
        mr, mc, mv = [rows], [cols], [np.tile(Me.ravel(), self.n_el)]
        cr, cc, cv = [], [], []
        wr = lay.rail_dof[lay.sleeper_node, 0]
        s = lay.sleeper_dof
        ones = np.ones(len(s))
        # pad between rail and sleeper, ballast between sleeper and ground
        for (k, c) in ((t.pad_stiffness, t.pad_damping),):
            for lst_r, lst_c, lst_v, val in ((kr, kc, kv, k), (cr, cc, cv, c)):
                lst_r += [wr, s, wr, s]
                lst_c += [wr, s, s, wr]
                lst_v += [val * ones, val * ones, -val * ones, -val * ones]
        for rows, cols, vals, value in ((kr, kc, kv, t.ballast_stiffness),
                                        (cr, cc, cv, t.ballast_damping),
                                        (mr, mc, mv, t.sleeper_mass)):
            rows.append(s)
            cols.append(s)
            vals.append(value * ones)
        n = lay.n_dof

        def mk(r, c, v):
            return scipy.sparse.coo_matrix((np.concatenate(v), (np.concatenate(r), np.concatenate(c))),
                                           shape=(n, n)).tocsr()

        return mk(kr, kc, kv), mk(mr, mc, mv), mk(cr, cc, cv)

    # ------------------------------------------------------------------ point loads
    def locate(self, x):
        """Element indices and local coordinates of model positions ``x`` [m]."""
        x = np.asarray(x, dtype=float)
        e = np.clip(np.floor(x / self.le).astype(np.int64), 0, self.n_el - 1)
        xi = x / self.le - e
        return e, xi

    def element_dofs(self, e):
        """Global DOF indices (w1, theta1, w2, theta2) of elements ``e``, shape (..., 4)."""
        lay = self.layout
        e = np.asarray(e)
        return np.concatenate([lay.rail_dof[e], lay.rail_dof[e + 1]], axis=-1)

    def load_vector(self, x):
        """Consistent nodal load vectors of unit point loads at model positions ``x`` [m].

        Returns
        -------
        ndarray, shape (n_dof, len(x)), -
        """
        x = np.atleast_1d(x)
        e, xi = self.locate(x)
        Nw = shape_functions(xi, self.le, self.phi)[0]
        f = np.zeros((self.layout.n_dof, len(x)))
        dofs = self.element_dofs(e)
        cols = np.broadcast_to(np.arange(len(x))[:, None], dofs.shape)
        np.add.at(f, (dofs, cols), Nw)
        return f

    def contact_path(self, x):
        """Element DOFs, shape functions and interior compliance at many load positions.

        The quantities of :meth:`load_vector` and :meth:`interior_compliance`, without the
        dense (n_dof, n) load matrix.

        Parameters
        ----------
        x : ndarray, shape (n,), m
            Model positions of the load (the contact point).

        Returns
        -------
        dofs : ndarray, shape (n, 4), int64
            Global DOFs (w1, theta1, w2, theta2) of the element holding each position.
        Nw : ndarray, shape (n, 4), -
            Deflection shape functions there (load vector entries of a unit point load).
        cint : ndarray, shape (n,), m/N
            Element-interior compliance there.
        """
        x = np.asarray(x, dtype=float)
        e, xi = self.locate(x)
        Nw = shape_functions(xi, self.le, self.phi)[0]
        return (np.ascontiguousarray(self.element_dofs(e), dtype=np.int64),
                np.ascontiguousarray(Nw), np.ascontiguousarray(self.interior_compliance(x)))

    def interior_compliance(self, x):
        """Element-interior compliance [m/N] at model positions ``x`` [m]."""
        _, xi = self.locate(x)
        t = self.track
        return interior_compliance(xi, self.le, t.bending_stiffness, t.shear_stiffness)

    # ------------------------------------------------------------------ loads on the track
    def sleeper_index(self, x) -> np.ndarray:
        """Sleeper indices (0 .. n_bays) at model positions ``x`` [m]; ParameterError where a
        position is not a sleeper's (within 1e-9 L_S)."""
        L = self.track.sleeper_spacing
        x = np.atleast_1d(np.asarray(x, dtype=float))
        j = np.rint(x / L).astype(np.int64)
        bad = (np.abs(x / L - j) > 1e-9) | (j < 0) | (j > self.track.n_bays)
        if np.any(bad):
            raise ParameterError(
                f"sleeper position {float(x[np.argmax(bad)] - self.origin)!r} m is not at a "
                f"sleeper of the track model: sleepers lie at whole multiples of "
                f"Track.sleeper_spacing = {L!r} m within the model")
        return j

    def readout(self, quantity: str, x):
        """Linear functionals of the track's state that give a load at fixed points.

        The value is ``D @ u + V @ u_dot`` for the displacements u [m, rad] and velocities
        u_dot [m/s, rad/s] of the finite-element model (downward positive):

        * ``pad_force`` [N] at a sleeper: k_P (w - u_S) + c_P (w' - u_S'), positive in
          compression (the rail pressing on the pad), negative when the rail lifts off it;
        * ``ballast_force`` [N] under a sleeper: k_B u_S + c_B u_S';
        * ``sleeper_displacement`` [m]: u_S;
        * ``bending_moment`` [N m] of the rail at any position: -EI dtheta/dx, positive
          sagging (tension in the rail foot, as under a wheel);
        * ``shear_force`` [N] of the rail: kGA (dw/dx - theta), the derivative of the
          bending moment dM/dx (positive where the moment grows with x; it jumps by the
          load where a wheel or a pad force acts).

        At a node the mean of the two elements that meet there is taken: for the bending
        moment both agree in statics; the shear force jumps by the pad force at a sleeper,
        and the mean is its value midway between the two sides.

        Parameters
        ----------
        quantity : str
            One of the names above.
        x : array_like, m
            Model positions (sleeper positions for the sleeper quantities).

        Returns
        -------
        D, V : scipy.sparse.csr_matrix, shape (len(x), n_dof)
        """
        t = self.track
        lay = self.layout
        x = np.atleast_1d(np.asarray(x, dtype=float))
        n = len(x)
        D = scipy.sparse.lil_matrix((n, lay.n_dof))
        V = scipy.sparse.lil_matrix((n, lay.n_dof))
        if quantity in ("pad_force", "ballast_force", "sleeper_displacement"):
            j = self.sleeper_index(x)
            for i, jj in enumerate(j):
                w = lay.rail_dof[lay.sleeper_node[jj], 0]
                s = lay.sleeper_dof[jj]
                if quantity == "pad_force":
                    D[i, w], D[i, s] = t.pad_stiffness, -t.pad_stiffness
                    V[i, w], V[i, s] = t.pad_damping, -t.pad_damping
                elif quantity == "ballast_force":
                    D[i, s], V[i, s] = t.ballast_stiffness, t.ballast_damping
                else:
                    D[i, s] = 1.0
            return D.tocsr(), V.tocsr()
        if quantity not in ("bending_moment", "shear_force"):
            raise ParameterError(f"quantity = {quantity!r}: one of pad_force, ballast_force, "
                                 f"sleeper_displacement, bending_moment, shear_force")
        if np.any((x < 0.0) | (x > self.length)):
            raise ParameterError(f"rail point at model position {x!r} m lies outside the "
                                 f"track model [0, {self.length:g}] m")
        s = x / self.le
        node = np.abs(s - np.rint(s)) < 1e-9
        for i in range(n):
            if node[i]:
                k = int(np.rint(s[i]))
                sides = [(e, xi) for e, xi in ((k - 1, 1.0), (k, 0.0)) if 0 <= e < self.n_el]
            else:
                e = min(int(np.floor(s[i])), self.n_el - 1)
                sides = [(e, s[i] - e)]
            for e, xi in sides:
                _, Nt, dNw, dNt = (a[0] for a in shape_functions([xi], self.le, self.phi))
                row = (-t.bending_stiffness * dNt if quantity == "bending_moment"
                       else t.shear_stiffness * (dNw - Nt))
                for dof, val in zip(self.element_dofs(e), row):
                    D[i, dof] += val / len(sides)
        return D.tocsr(), V.tocsr()

    # ------------------------------------------------------------------ banded solvers
    def banded(self, A, u: int | None = None):
        """Upper banded storage of a symmetric sparse matrix ``A`` (LAPACK ``ab`` form) with
        ``u`` superdiagonals (default: the bandwidth of ``A``)."""
        A = A.tocoo()
        if u is None:
            u = int(np.max(np.abs(A.col - A.row)))
        ab = np.zeros((u + 1, A.shape[0]), dtype=A.dtype)
        m = A.col >= A.row
        np.add.at(ab, (u + A.row[m] - A.col[m], A.col[m]), A.data[m])
        return ab

    @cached_property
    def bandwidth(self) -> int:
        A = (self.K + self.M + self.C).tocoo()
        return int(np.max(np.abs(A.col - A.row)))

    def newmark_factor(self, dt: float):
        """Upper banded Cholesky factor of the Newmark matrix K_eff = K + 4 M / dt^2 + 2 C / dt
        of the time step ``dt`` [s] (the trapezoidal rule both the Green's functions and the
        direct solver integrate with; ``cho_solve_banded`` form).

        Parameters
        ----------
        dt : float, s
        """
        u = self.bandwidth
        a0, a1 = 4.0 / dt ** 2, 2.0 / dt
        Keff = self.banded(self.K, u) + a0 * self.banded(self.M, u) + a1 * self.banded(self.C, u)
        return np.ascontiguousarray(scipy.linalg.cholesky_banded(Keff))

    @staticmethod
    def csr_arrays(A):
        """The CSR arrays (indptr, indices, data) of the sparse matrix ``A`` as the kernels take
        them (sorted indices, int64 and float64).

        Parameters
        ----------
        A : scipy.sparse matrix
        """
        A = A.tocsr()
        A.sort_indices()
        return (np.ascontiguousarray(A.indptr, dtype=np.int64),
                np.ascontiguousarray(A.indices, dtype=np.int64),
                np.ascontiguousarray(A.data, dtype=float))

    def static_factor(self):
        """Upper banded Cholesky factor of the static stiffness K (``cho_solve_banded``).

        Raises
        ------
        ParameterError
            K is not positive definite: the rail or the sleepers have (practically) no
            support, so the track has no static equilibrium.
        """
        try:
            return scipy.linalg.cholesky_banded(self.banded(self.K, self.bandwidth))
        except np.linalg.LinAlgError:
            t = self.track
            raise ParameterError(
                f"the track has no static equilibrium: its stiffness matrix is singular "
                f"(Track.pad_stiffness = {t.pad_stiffness:g} N/m, Track.ballast_stiffness = "
                f"{t.ballast_stiffness:g} N/m: the rail or the sleepers practically without "
                f"support); the static loads and a static start need pads and ballast that "
                f"carry the load, e.g. the defaults 120 MN/m and 140 MN/m (--pad-stiffness, "
                f"--set track.ballast_stiffness)", field="Track.pad_stiffness") from None

    def static_deflection(self, x_load, x_read=None):
        """Static deflection [m/N] under a unit load at model position ``x_load`` [m].

        Read at ``x_read`` (default: under the load, including the interior compliance).
        """
        f = self.load_vector([x_load])[:, 0]
        cb = self.static_factor()
        u = scipy.linalg.cho_solve_banded((cb, False), f)
        if x_read is None:
            return float(f @ u + self.interior_compliance(x_load))
        return float(self.load_vector([x_read])[:, 0] @ u)

    def receptance(self, x, frequency):
        """Point receptance of the rail at model position ``x`` [m].

        Parameters
        ----------
        x : float, m
            Model coordinate of excitation and response.
        frequency : array_like, Hz

        Returns
        -------
        ndarray of complex, m/N
            H(f) = N^T (K - w^2 M + i w C)^-1 N plus the (static) interior compliance.
        """
        f_hz = np.atleast_1d(np.asarray(frequency, dtype=float))
        f = self.load_vector([x])[:, 0]
        u = self.bandwidth
        Kb, Mb, Cb = (self.banded(A, u) for A in (self.K, self.M, self.C))
        out = np.empty(f_hz.shape, dtype=complex)
        for i, fi in enumerate(f_hz):
            w = 2 * np.pi * fi
            ab = Kb - w * w * Mb + 1j * w * Cb
            # symmetric (not Hermitian) complex: expand to general band storage
            full = np.zeros((2 * u + 1, ab.shape[1]), dtype=complex)
            full[:u + 1] = ab
            for k in range(1, u + 1):
                full[u + k, :-k] = ab[u - k, k:]
            sol = scipy.linalg.solve_banded((u, u), full, f)
            out[i] = f @ sol
        return out + self.interior_compliance(x)


def receptance_peaks(track: Track, f_max: float = 1500.0, df: float = 2.0) -> dict:
    """The track's main resonances from its point receptance.

    Parameters
    ----------
    track : Track
    f_max : float, Hz
        Upper end of the scan.
    df : float, Hz
        Frequency resolution.

    Returns
    -------
    dict
        ``sleeper_on_ballast`` and ``rail_on_pads`` (the two largest peaks below 600 Hz at
        midspan, in ascending frequency), ``pinned_pinned`` (the largest peak between 600 Hz
        and f_max at midspan): each a tuple (frequency [Hz], receptance magnitude [m/N]).
    """
    tm = TrackModel(track)
    f = np.arange(20.0, f_max, df)
    a = np.abs(tm.receptance(tm.origin + track.sleeper_spacing / 2, f))
    i = np.where((a[1:-1] > a[:-2]) & (a[1:-1] > a[2:]))[0] + 1
    low = i[f[i] < 600]
    low = np.sort(low[np.argsort(a[low])[-2:]])
    high = i[f[i] >= 600]
    pp = high[np.argmax(a[high])]
    return dict(sleeper_on_ballast=(float(f[low[0]]), float(a[low[0]])),
                rail_on_pads=(float(f[low[1]]), float(a[low[1]])),
                pinned_pinned=(float(f[pp]), float(a[pp])))


def receptance(track: Track, x, frequency):
    """Point receptance of the rail at track position ``x``, x = 0 at a sleeper.

    Parameters
    ----------
    track : Track
    x : float, m
        Position measured from the sleeper at the start of the model's middle bay (the
        simulation's x = 0); e.g. ``L_S / 2`` for midspan.
    frequency : array_like, Hz

    Returns
    -------
    ndarray of complex, m/N
        See :meth:`TrackModel.receptance`.
    """
    tm = TrackModel(track)
    return tm.receptance(tm.origin + float(x), frequency)
