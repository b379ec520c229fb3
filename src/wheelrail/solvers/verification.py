"""Cross-method verification: the fast solver against the direct time integration.

:func:`verify` runs :func:`wheelrail.solvers.fast.simulate` and
:func:`wheelrail.solvers.direct.simulate_direct` on the same model (both sample the same time grid)
and compares their contact forces.
"""

from __future__ import annotations

import numpy as np

from ..model.units import KMH_PER_M_S
from ..errors import ParameterError
from ..model.parameters import Model

__all__ = ["verify", "compare", "IMPACT_WINDOW_BEFORE"]

#: the impact window starts this far [m] before the impact position and runs to the end
IMPACT_WINDOW_BEFORE = 0.05


def compare(fast, direct) -> dict:
    """Compare two result Datasets of the same model on the same time grid.

    With several wheels (``contact_force`` over (time, wheel)) every wheel is compared on
    its own, relative to its own peak in the fast result (``per_wheel``), and the top-level
    values are those of the worst wheel, the one whose peak forces differ most in percent
    (``worst_wheel``).

    Parameters
    ----------
    fast, direct : xarray.Dataset
        Results of :func:`wheelrail.solvers.fast.simulate` and
        :func:`wheelrail.solvers.direct.simulate_direct`.

    Returns
    -------
    dict
        See :func:`verify`.
    """
    Ff = fast["contact_force"].values
    Fd = direct["contact_force"].values
    if Ff.shape != Fd.shape:
        raise ParameterError(
            f"the two results differ in shape: contact_force {Ff.shape} (fast) and "
            f"{Fd.shape} (direct) over (time[, wheel]); they are not runs of the same model "
            f"on the same time grid")
    if not np.allclose(fast["x"].values, direct["x"].values, rtol=0.0, atol=1e-9):
        raise ParameterError("the two results are not on the same time grid")
    case = dict(speed_kmh=float(fast.attrs["run_speed"] * KMH_PER_M_S),
                flat=str(fast.attrs["flat_kind"]),
                impact_position=float(fast.attrs["run_impact_position"]))
    times = dict(wall_time_fast_s=float(fast.attrs["wall_time_s"]),
                 greens_time_fast_s=float(fast.attrs["greens_time_s"]),
                 wall_time_direct_s=float(direct.attrs["wall_time_s"]))
    if Ff.ndim == 1:
        return {**case, **_compare_forces(fast, Ff, Fd), **times}
    wheels = [dict(wheel=int(w), wheel_offset=float(o), **_compare_forces(fast, Ff[:, k], Fd[:, k]))
              for k, (w, o) in enumerate(zip(fast["wheel"].values, fast["wheel_offset"].values))]
    worst = max(wheels, key=lambda r: abs(r["max_force_diff_pct"]))
    top = {k: v for k, v in worst.items() if k not in ("wheel", "wheel_offset")}
    return {**case, **top, **times, "worst_wheel": worst["wheel"], "per_wheel": wheels}


def _compare_forces(fast, Ff, Fd) -> dict:
    """The peak, minimum and difference measures of one wheel's forces (n_steps,) [N]."""
    t = fast["time"].values
    x = fast["x"].values
    x_impact = float(fast.attrs["x_impact"])
    window = x >= x_impact - IMPACT_WINDOW_BEFORE
    i_f, i_d = int(np.argmax(Ff)), int(np.argmax(Fd))
    peak_f, peak_d = float(Ff[i_f]), float(Fd[i_d])
    min_f, min_d = float(Ff.min()), float(Fd.min())
    diff = Ff[window] - Fd[window]
    rms = float(np.sqrt(np.mean(diff ** 2)))
    return dict(
        max_force_fast_kN=peak_f / 1e3,
        max_force_direct_kN=peak_d / 1e3,
        max_force_diff_kN=(peak_f - peak_d) / 1e3,
        max_force_diff_pct=100.0 * (peak_f - peak_d) / peak_f,
        min_force_fast_kN=min_f / 1e3,
        min_force_direct_kN=min_d / 1e3,
        min_force_diff_kN=(min_f - min_d) / 1e3,
        min_force_diff_pct=100.0 * (min_f - min_d) / peak_f,
        t_max_fast_s=float(t[i_f]),
        t_max_direct_s=float(t[i_d]),
        x_max_fast_m=float(x[i_f]),
        x_max_direct_m=float(x[i_d]),
        rms_diff_kN=rms / 1e3,
        rms_diff_pct=100.0 * rms / peak_f,
        max_abs_diff_kN=float(np.max(np.abs(diff))) / 1e3,
        window_start_m=x_impact - IMPACT_WINDOW_BEFORE,
        window_end_m=float(x[-1]),
    )


def verify(model: Model | None = None, *, cache=True, progress=None, limits=None) -> dict:
    """Run the fast and the direct solver on one case and compare the contact forces.

    The impact window, over which the RMS difference is taken, runs from
    ``x_impact - 0.05 m`` (``x_impact = Run.impact_position * L_S``, the wheel-centre
    position at which the flat's centre is at the bottom) to the end of the run
    (``x_impact + Run.run_out``).  Percentages are relative to the fast solver's peak force.

    Parameters
    ----------
    model : Model, optional
        The case; default the paper's Figure 7(a) case.
    cache : bool or path
        Green's function cache of the fast solver.
    progress : callable, optional
        ``progress(done, total)`` while Green's functions are computed.
    limits : wheelrail.plan.resources.Limits, optional
        Memory [bytes] and time [s] one run of each solver may take; a model that needs more
        is refused before any work (:func:`wheelrail.plan.resources.check_resources`).

    Returns
    -------
    dict
        ``max_force_{fast,direct}_kN``, ``max_force_diff_kN`` (fast - direct),
        ``max_force_diff_pct``; the same for ``min_force``; ``t_max_{fast,direct}_s`` [s] and
        ``x_max_{fast,direct}_m`` [m], time and wheel-centre position of each peak;
        ``rms_diff_kN`` and ``rms_diff_pct``, the RMS of F_fast - F_direct over the impact
        window; ``max_abs_diff_kN`` there; ``window_start_m``, ``window_end_m`` [m];
        the case (``speed_kmh``, ``flat``, ``impact_position``) and the solvers' wall times
        [s].  With several wheels these are the worst wheel's (:func:`compare`), named by
        ``worst_wheel`` (counted from 1), and ``per_wheel`` lists every wheel's (with its
        ``wheel`` and ``wheel_offset`` [m]), each relative to that wheel's fast peak.
    """
    from ..plan.checks import check_track_length
    from ..plan.resources import check_resources
    from .direct import simulate_direct
    from .fast import simulate

    model = Model() if model is None else model
    if not isinstance(model, Model):
        raise TypeError(f"verify() takes a wheelrail.Model, got {type(model).__name__}")
    check_track_length(model, "direct")            # the direct solver's own checks, before
    check_resources(model, limits, solver="direct")  # the fast run (which checks the rest)
    fast = simulate(model, cache=cache, progress=progress, limits=limits)
    direct = simulate_direct(model, limits=limits)
    return compare(fast, direct)
