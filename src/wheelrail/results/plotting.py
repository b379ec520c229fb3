"""Figures of single results (matplotlib is imported only when a figure is drawn).

No physics here: every function takes a result Dataset (or arrays computed elsewhere, see
:mod:`wheelrail.figures`) and draws it.  Axes follow the paper's conventions: forces in kN,
speeds in km/h, depths in mm.  The figures of studies are drawn by
:mod:`wheelrail.figures.study_plots`, with the helpers here (:func:`pyplot`,
:func:`finish_figure`, :func:`model_title`, :func:`static_line`).
"""

from __future__ import annotations

from ..model.units import KMH_PER_M_S

from ..contact.registry import CONTACT_LAWS, contact_law

__all__ = [
    "model_description",
    "model_title",
    "plot_result",
    "wheel_label",
    "save_figure",
    "finish_figure",
    "pyplot",
    "static_line",
    "plot_greens",
    "plot_receptance",
    "plot_results_side_by_side",
    "plot_spring_forces",
    "plot_track_loads",
    "plot_force_spectrum",
    "flat_description",
    "SPECTRUM_F_MAX",
    "SPECTRUM_RANGE_DB",
]

#: highest frequency [Hz] a force spectrum figure shows (or the Nyquist frequency if lower):
#: above a few kHz the contact filter and the time step leave little that means anything
SPECTRUM_F_MAX = 5000.0
#: a force spectrum figure shows this many dB below its peak
SPECTRUM_RANGE_DB = 80.0


def pyplot():
    """``matplotlib.pyplot``, imported on first use.

    The backend is left to matplotlib (``MPLBACKEND``, matplotlibrc, or its own default,
    which falls back to Agg where no display can be opened) and never switched here, so
    Jupyter's inline backend and macOS's native one keep working and a headless machine
    still writes figures to files.  Nothing here calls ``plt.show()``.
    """
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path) -> None:
    """Save ``fig`` to ``path``; the format (PNG, PDF, SVG) follows the extension.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path
    """
    fig.savefig(path, dpi=150, bbox_inches="tight")


def flat_description(attrs) -> str:
    """The wheel of a result in words: "round wheel", "new flat 0.9 mm deep, 80 mm long", ...

    Parameters
    ----------
    attrs : dict
        A result's ``attrs`` (``flat_kind``, ``flat_depth`` [m], ``flat_length`` [m],
        ``wheel_radius`` [m]).  The length of a new flat is l0 of its depth (paper eq. 1).
    """
    kind = str(attrs.get("flat_kind", ""))
    if kind in ("none", ""):
        return "round wheel" if kind == "none" else "wheel"
    depth = float(attrs.get("flat_depth", float("nan")))
    if kind == "new":
        from ..model.flats import new_flat_length

        radius = attrs.get("wheel_radius")
        if radius is None:
            return f"new flat {depth * 1e3:g} mm deep"
        length = new_flat_length(depth, float(radius))
        return f"new flat {depth * 1e3:g} mm deep, {length * 1e3:.1f} mm long"
    return f"{kind} flat {depth * 1e3:g} mm deep, {float(attrs.get('flat_length', 0)) * 1e3:g} mm long"


def model_description(attrs) -> str:
    """The contact model and the flat's mapping of a result or study in words: "Winkler
    bedding, time-preserving mapping", "Winkler bedding, the paper's mapping", "elastic
    half-space", ... ("" when the attributes do not say).

    Parameters
    ----------
    attrs : dict
        ``attrs`` of a result or study (``contact_model``, ``flat_mapping``).
    """
    model = str(attrs.get("contact_model", ""))
    if not model:
        return ""
    if model not in {m.value for m in CONTACT_LAWS}:
        return model
    return contact_law(model).describe(str(attrs.get("flat_mapping", "time-preserving")))


def model_title(title: str, attrs) -> str:
    """``title`` with the model of ``attrs`` (:func:`model_description`) on a line of its own.

    Parameters
    ----------
    title : str
    attrs : dict
        ``attrs`` of a result or study.
    """
    words = model_description(attrs)
    return f"{title}\n{words}" if words else title


def _run_description(attrs) -> str:
    """Speed and impact position of a result: "50 km/h, impact position 0.2 L_S"."""
    speed_kmh = float(attrs.get('run_speed', float('nan'))) * KMH_PER_M_S
    return (f"{speed_kmh:.0f} km/h, impact position "
            f"{float(attrs.get('run_impact_position', 0)):g} L_S")


def _impact_label(attrs) -> str:
    if str(attrs.get("flat_kind", "")) == "none":
        return "\u03c6 = 0 (reference point at the bottom)"
    return "\u03c6 = 0 (flat's centre at the bottom)"


def plot_result(ds, path=None, axes=None, title=None, xlim="impact"):
    """Wheel and rail displacement (upper) and contact force (lower) over x (paper Fig. 7).

    A result of several wheels (over the dimension ``wheel``) draws every wheel, each in its
    own colour and labelled with its number and offset ("wheel 2 (-2.56 m)"), the wheel
    with the main flat in black and marked "flat"; all over the position x of that wheel
    (the result's ``x``, a time axis: x = x0 + v t, the time [ms] on the upper axis), so that
    a neighbour's response to the impact stands where and when it happens, not shifted by
    the wheel's offset.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.simulate`.
    path : str or Path, optional
        Save the figure there (PNG, PDF or SVG by extension).
    axes : pair of matplotlib Axes, optional
        Draw into these instead of a new figure.
    title : str, optional
    xlim : "impact", None or (float, float), m
        x range: "impact" shows 0.3 m before the impact position to the end, None all.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    if axes is None:
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 6), layout="constrained")
    else:
        fig = axes[0].figure
    x = ds["x"].values
    x_imp = ds.attrs.get("x_impact", None)
    ax1, ax2 = axes
    if "wheel" in ds.dims:
        _draw_wheels(ax1, ax2, ds)
    else:
        ax1.plot(x, ds["wheel_displacement"].values * 1e3, "k-", label="wheel")
        ax1.plot(x, ds["rail_displacement"].values * 1e3, "k--", label="rail")
        ax2.plot(x, ds["contact_force"].values / 1e3, "k-", label="contact force")
    ax1.set_ylabel("displacement [mm] (down)")
    ax1.invert_yaxis()
    ax1.legend(loc="best", fontsize=8 if "wheel" in ds.dims else None)
    static_line(ax2, ds)
    ax2.set_ylabel("contact force [kN]")
    ax2.set_xlabel("wheel centre position x [m] (x = 0 at a sleeper)" if "wheel" not in ds.dims
                   else "position x of the wheel with the main flat [m] (x = 0 at a sleeper)")
    for ax in axes:
        if x_imp is not None:
            ax.axvline(x_imp, color="0.5", lw=0.8,
                       label=_impact_label(ds.attrs) if ax is ax2 else None)
        ax.grid(True, lw=0.3)
    ax2.legend(loc="best", fontsize=8)
    if title is None:
        title = model_title(f"{flat_description(ds.attrs)}{_vehicle_description(ds)}\n"
                            f"{_run_description(ds.attrs)}", ds.attrs)
    ax1.set_title(title, fontsize=11)
    if isinstance(xlim, str) and xlim == "impact" and x_imp is not None:
        xlim = (max(x[0], x_imp - 0.3), x[-1])
    if xlim is not None and not isinstance(xlim, str):
        ax2.set_xlim(*xlim)
    if path is not None:
        save_figure(fig, path)
    return fig


def wheel_label(number: int, offset: float, flat: bool = False) -> str:
    """The legend label of one wheel of a result of several: "wheel 2 (-2.56 m)", with
    ", flat" for the wheel with the main flat.

    Parameters
    ----------
    number : int
        The wheel, counted from 1.
    offset : float, m
        Its offset along the rail from the first wheel (negative behind it).
    flat : bool
        Whether it carries the main flat.
    """
    return f"wheel {int(number)} ({float(offset) + 0.0:g} m{', flat' if flat else ''})"


def _wheel_styles(ds) -> list:
    """(label, line keywords) of each wheel of a result over ``wheel``: the wheel with the
    main flat black and thick, the others thinner in the colours C0, C1, ... in order."""
    flat = int(ds.attrs.get("flat_wheel", 1))
    out, colour = [], 0
    for number, offset in zip(ds["wheel"].values, ds["wheel_offset"].values):
        is_flat = int(number) == flat
        style = dict(color="k", lw=1.6, zorder=3) if is_flat else dict(color=f"C{colour}", lw=1.1)
        colour += 0 if is_flat else 1
        out.append((wheel_label(number, offset, is_flat), style))
    return out


def _draw_wheels(ax1, ax2, ds) -> None:
    """The displacements (wheel solid, rail dashed) and contact force of every wheel of a
    result over ``wheel``, over the main wheel's x, with the time [ms] on a top axis."""
    from matplotlib.lines import Line2D

    x = ds["x"].values
    for i, (label, style) in enumerate(_wheel_styles(ds)):
        w = ds.isel(wheel=i)
        ax1.plot(x, w["wheel_displacement"].values * 1e3, ls="-", label=label, **style)
        ax1.plot(x, w["rail_displacement"].values * 1e3, ls="--", **style)
        ax2.plot(x, w["contact_force"].values / 1e3, ls="-", label=label, **style)
    ax1.add_line(Line2D([], [], color="0.4", ls="-", label="wheel (solid)"))
    ax1.add_line(Line2D([], [], color="0.4", ls="--", label="rail under it (dashed)"))
    t = ds["time"].values
    if len(t) > 1 and x[-1] != x[0]:
        v = (x[-1] - x[0]) / (t[-1] - t[0])               # x = x0 + v t: one axis for both
        top = ax1.secondary_xaxis("top", functions=(lambda p: (p - x[0]) / v * 1e3,
                                                    lambda q: x[0] + v * q / 1e3))
        top.set_xlabel("time t [ms]", fontsize=8)


def _vehicle_description(ds) -> str:
    """", 2 wheels (bogie frame)" for a result of several wheels, "" for one."""
    if "wheel" not in ds.dims:
        return ""
    bogie = str(ds.attrs.get("vehicle_frame", "preload")) == "bogie"
    return f", {ds.sizes['wheel']} wheels ({'bogie frame' if bogie else 'suspensions held'})"


def plot_track_loads(ds, path=None, title=None, xlim="sleepers"):
    """Pad (upper) and ballast (lower) forces of each sleeper over the wheel position x.

    A line per sleeper, labelled with its position, the static value under the preload
    above the sleeper dashed, forces in kN (compression positive) and the impact position
    marked, as the paper's Figure 7 draws the contact force.

    Parameters
    ----------
    ds : xarray.Dataset
        A result of :func:`wheelrail.simulate` with ``track_loads`` (``pad_force``,
        ``ballast_force`` [N] over (time, sleeper), ``sleeper_x`` [m], ``static_*`` [N]).
    path : str or Path, optional
        Save the figure there (PNG, PDF or SVG by extension).
    title : str, optional
        Default: the flat, the speed and the impact position.
    xlim : "sleepers", None or (float, float), m
        x range: "sleepers" from half a bay before the first sleeper to half a bay after
        the last (within the run), None the whole run.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import numpy as np

    from ..errors import ParameterError

    if "pad_force" not in ds or "ballast_force" not in ds:
        raise ParameterError("the result holds no track loads: run it with "
                             "wheelrail.simulate(model, track_loads=True) (wheelrail figure "
                             "track-loads)")
    plt = pyplot()
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7, 6.5), layout="constrained")
    x = ds["x"].values
    sx = ds["sleeper_x"].values
    x_imp = ds.attrs.get("x_impact")
    panels = (("pad_force", "rail-seat (pad) force [kN]"), ("ballast_force", "ballast force [kN]"))
    for ax, (name, ylabel) in zip(axes, panels):
        F = ds[name].values / 1e3
        static = ds[f"static_{name}"].values / 1e3
        for j, xs in enumerate(sx):
            ax.plot(x, F[:, j], color=f"C{j}", lw=1.8 - 0.3 * (j % 3),
                    label=f"sleeper at x = {xs:g} m")
            ax.axvline(xs, color=f"C{j}", lw=0.6, ls=":")
        if np.allclose(static, static[0], rtol=1e-6, atol=0.0):
            ax.axhline(static[0], color="0.4", lw=0.9, ls="--",
                       label="static, preload above the sleeper")
        else:
            for j, xs in enumerate(sx):
                ax.axhline(static[j], color=f"C{j}", lw=0.9, ls="--",
                           label=f"static, preload above x = {xs:g} m")
        if x_imp is not None:
            ax.axvline(x_imp, color="0.5", lw=0.8,
                       label=_impact_label(ds.attrs) if ax is axes[1] else None)
        ax.set_ylabel(f"{ylabel} (compression +)")
        ax.axhline(0.0, color="0.6", lw=0.5)
        ax.grid(True, lw=0.3)
        ax.legend(loc="best", fontsize=7)
    axes[1].set_xlabel("wheel centre position x [m] (x = 0 at a sleeper)")
    if title is None:
        title = model_title(f"{flat_description(ds.attrs)}\n{_run_description(ds.attrs)}",
                            ds.attrs)
    axes[0].set_title(title, fontsize=11)
    if isinstance(xlim, str) and xlim == "sleepers":
        half = 0.5 * float(ds.attrs.get("track_sleeper_spacing", 0.0))
        lo, hi = max(x[0], float(sx.min()) - half), min(x[-1], float(sx.max()) + half)
        xlim = (lo, hi) if hi > lo else None
    if xlim is not None and not isinstance(xlim, str):
        axes[1].set_xlim(*xlim)
    return finish_figure(fig, path)


def finish_figure(fig, path):
    """``fig``, saved to ``path`` first unless ``path`` is None (:func:`save_figure`).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : str or Path, optional
    """
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_greens(t_wheel, g_wheel, curves, path=None, x0=None):
    """Green's function of the wheel (a) and moving Green's functions of the track (b), Fig. 4.

    Parameters
    ----------
    t_wheel : ndarray, shape (n,), s
    g_wheel : ndarray, shape (n,), m/(N s)
        Wheel displacement at the contact point per unit impulse.
    curves : list of (str, ndarray, ndarray)
        (label, t [s], g [m/(N s)]) of each moving Green's function of the track.
    path : str or Path, optional
        Save the figure there (PNG, PDF or SVG by extension).
    x0 : float, m, optional
        Excitation position within the bay (for the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 7), layout="constrained")
    ax1.plot(t_wheel * 1e3, g_wheel * 1e6, "k-")
    ax1.set_title("(a) wheel, at the contact point")
    ax1.set_ylabel("g_W [\u00b5m/(N s)]")
    # the curves coincide over the first milliseconds and differ in the tail, where the
    # loaded point has moved on: each its own colour, line style and width, the tail enlarged
    styles = ["-", "--", "-.", ":"]
    tail = ax2.inset_axes([0.45, 0.42, 0.53, 0.5])
    for i, (label, t, g) in enumerate(curves):
        style = dict(color=f"C{i}", ls=styles[i % len(styles)], lw=2.0 - 0.4 * (i % 3))
        ax2.plot(t * 1e3, g * 1e6, label=label, **style)
        late = t >= 4e-3
        tail.plot(t[late] * 1e3, g[late] * 1e6, **style)
    tail.set_title("tail, enlarged", fontsize=8)
    tail.tick_params(labelsize=7)
    tail.grid(True, lw=0.3)
    where = "" if x0 is None else f"\nimpulse at x0 = {x0:.3f} m from a sleeper"
    ax2.set_title(f"(b) track, moving Green's functions{where}")
    ax2.set_ylabel("g_R,v [\u00b5m/(N s)]")
    ax2.legend(loc="upper left", bbox_to_anchor=(0.1, 0.97), title="train speed", fontsize=8,
               title_fontsize=8)
    for ax in (ax1, ax2):
        ax.set_xlabel("time t [ms]")
        ax.grid(True, lw=0.3)
        ax.axhline(0.0, color="0.5", lw=0.5)
    return finish_figure(fig, path)


def plot_receptance(frequency, curves, path=None, marks=()):
    """Magnitude and phase of point receptances over frequency.

    Parameters
    ----------
    frequency : ndarray, shape (n,), Hz
    curves : list of (str, ndarray of complex)
        (label, H [m/N]) per curve, H of shape (n,).
    path : str or Path, optional
    marks : list of (str, float)
        (label, frequency [Hz]) drawn as vertical dotted lines.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import numpy as np

    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6.5), layout="constrained",
                                   gridspec_kw=dict(height_ratios=[2, 1]))
    styles = ["-", "--", "-.", ":"]
    for i, (label, H) in enumerate(curves):
        ax1.loglog(frequency, np.abs(H), color="k", ls=styles[i % len(styles)], label=label)
        ax2.semilogx(frequency, np.degrees(np.angle(H)), color="k", ls=styles[i % len(styles)])
    for label, f in marks:
        for ax in (ax1, ax2):
            ax.axvline(f, color="0.5", ls=":", lw=0.8)
        ax1.text(f, ax1.get_ylim()[1], f" {label}", va="top", ha="left", fontsize=8, color="0.3")
    ax1.set_ylabel("receptance |H| [m/N]")
    ax2.set_ylabel("phase [deg]")
    ax2.set_xlabel("frequency f [Hz]")
    ax1.legend(loc="lower left")
    ax1.set_title("track point receptance")
    for ax in (ax1, ax2):
        ax.grid(True, which="both", lw=0.3)
    return finish_figure(fig, path)


def plot_results_side_by_side(results, path=None, titles=None, xlim=None):
    """Displacements and contact force of several results, one column each (paper Fig. 7).

    Parameters
    ----------
    results : list of xarray.Dataset
        Results of :func:`wheelrail.simulate`.
    path : str or Path, optional
    titles : list of str, optional
    xlim : (float, float), m, optional
        Range of the wheel centre position x shown.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    n = len(results)
    fig, axes = plt.subplots(2, n, figsize=(5.5 * n, 6.5), squeeze=False, layout="constrained")
    for j, ds in enumerate(results):
        title = None if titles is None else titles[j]
        plot_result(ds, axes=(axes[0, j], axes[1, j]), title=title)
        if xlim is not None:
            for ax in axes[:, j]:
                ax.set_xlim(*xlim)
    wheels = {flat_description(ds.attrs) for ds in results}
    if titles is not None and len(wheels) == 1:
        ip = float(results[0].attrs.get("run_impact_position", 0))
        words = model_description(results[0].attrs)
        fig.suptitle(f"{wheels.pop()}, impact position {ip:g} L_S" + (f"; {words}" if words
                                                                        else ""))
    return finish_figure(fig, path)


def plot_spring_forces(panels, path=None, xlim=None, title=None):
    """Force distribution in the contact zone over x and x' (paper Fig. 8).

    One shared grey scale for all panels.

    Parameters
    ----------
    panels : list of dict
        Each with ``x`` (n_t,) [m] wheel centre positions, ``x_prime`` (n_s,) [m] spring
        positions, ``q`` (n_t, n_s) [N/m] force per unit length of the bedding,
        ``x_impact`` [m] (where phi = 0) and ``title``.
    path : str or Path, optional
    xlim : (float, float), m, optional
        Range of x shown (default each panel's whole run).
    title : str, optional
        Title above all panels (e.g. the flat, :func:`flat_description`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    import numpy as np

    plt = pyplot()
    n = len(panels)
    fig, axes = plt.subplots(n, 1, figsize=(7, 3.2 * n + 0.6), squeeze=False,
                             layout="constrained")
    if title:
        fig.suptitle(title)
    axes = axes[:, 0]
    vmax = 0.0
    crops = []
    for p in panels:
        x = np.asarray(p["x"])
        lo, hi = (x[0], x[-1]) if xlim is None else xlim
        sel = (x >= lo) & (x <= hi)
        q = np.asarray(p["q"])[sel] * 1e-6           # N/m -> kN/mm
        crops.append((x[sel], q))
        if q.size:
            vmax = max(vmax, float(q.max()))
    vmax = vmax or 1.0
    im = None
    for ax, p, (x, q) in zip(axes, panels, crops):
        xp = np.asarray(p["x_prime"]) * 1e3
        if x.size:
            im = ax.imshow(q.T, origin="lower", aspect="auto", cmap="Greys", vmin=0.0, vmax=vmax,
                           extent=[x[0], x[-1], xp[0], xp[-1]], interpolation="nearest")
        ax.axvline(p["x_impact"], color="k", lw=0.8, label="\u03c6 = 0 (flat's centre at the bottom)")
        ax.axhline(0.0, color="0.6", lw=0.5, ls=":")
        ax.set_ylabel("x' [mm] (ahead of wheel centre)")
        ax.set_title(p.get("title", ""))
    axes[-1].set_xlabel("wheel centre position x [m] (x = 0 at a sleeper)")
    if im is not None:
        fig.colorbar(im, ax=list(axes), label="contact force per unit length [kN/mm]")
    return finish_figure(fig, path)


def static_line(ax, ds):
    """The static load of ``ds`` (its ``static_force`` or ``wheel_preload`` attribute [N]) as a
    dashed horizontal line in kN on ``ax``; nothing where ``ds`` records neither.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    ds : xarray.Dataset
        A result or study.
    """
    P = ds.attrs.get("static_force", ds.attrs.get("wheel_preload"))
    if P is not None:
        ax.axhline(float(P) / 1e3, color="0.5", lw=0.8, ls="--", label="static load")


def plot_force_spectrum(spec, path=None, title=None, f_range=None):
    """Contact force spectrum: narrow-band PSD (upper) and one-third-octave levels (lower).

    Parameters
    ----------
    spec : xarray.Dataset
        A result of :func:`wheelrail.results.spectra.force_spectrum` (``psd`` [N^2/Hz] over
        ``frequency`` [Hz], ``band_level`` [dB re 1 N] over ``band`` [Hz] with
        ``band_lower`` and ``band_upper``).
    path : str or Path, optional
        Save the figure there (PNG, PDF or SVG by extension).
    title : str, optional
    f_range : (float, float), Hz, optional
        Frequency range shown (default: from the lowest band up to :data:`SPECTRUM_F_MAX` or
        the Nyquist frequency, whichever is lower).

    Returns
    -------
    matplotlib.figure.Figure
        Both panels show :data:`SPECTRUM_RANGE_DB` below their peak in the range shown.
    """
    import numpy as np

    plt = pyplot()
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(7, 6.5), layout="constrained")
    f = spec["frequency"].values
    psd = spec["psd"].values
    lo = spec["band_lower"].values
    hi = spec["band_upper"].values
    lev = spec["band_level"].values
    if f_range is None:
        f_top = min(SPECTRUM_F_MAX, float(f[-1]))            # f[-1]: the Nyquist frequency
        f_range = (lo[0] if lo.size else max(f[1], 1.0), f_top)
    sel = (f > 0) & (f >= f_range[0]) & (f <= f_range[1])
    ax1.loglog(f[sel], np.maximum(psd[sel], 1e-300), "k-", lw=0.8)
    ax1.set_ylabel("PSD of the contact force [N\u00b2/Hz]")
    if sel.any() and psd[sel].max() > 0:
        peak = float(psd[sel].max())
        ax1.set_ylim(peak * 10 ** (-SPECTRUM_RANGE_DB / 10), peak * 3)
    ok = np.isfinite(lev) & (hi > f_range[0]) & (lo < f_range[1])
    if ok.any():
        edges = np.concatenate([lo[ok][:1], hi[ok]])
        ax2.stairs(lev[ok], edges, color="k", fill=False, baseline=None)
        ax2.plot(np.sqrt(lo[ok] * hi[ok]), lev[ok], "ko", ms=3)
    ax2.set_xscale("log")
    ax2.set_ylabel(f"band level [{spec['band_level'].attrs.get('units', 'dB re 1 N')}]")
    ax2.set_xlabel("frequency f [Hz] (one-third-octave bands below)")
    ax2.set_xlim(*f_range)
    if ok.any():
        top = float(lev[ok].max())
        ax2.set_ylim(top - SPECTRUM_RANGE_DB, top + 5.0)
    for ax in (ax1, ax2):
        ax.grid(True, which="both", lw=0.3)
    if title is None:
        a = spec.attrs
        v = a.get("speed", float("nan")) * KMH_PER_M_S
        title = (f"contact force spectrum: {flat_description(a)}, {v:.0f} km/h\n"
                 f"x = {a.get('x_start', 0):.2f} .. {a.get('x_end', 0):.2f} m, "
                 f"rms {a.get('rms_force', 0) / 1e3:.2f} kN")
    ax1.set_title(title, fontsize=10)
    return finish_figure(fig, path)


