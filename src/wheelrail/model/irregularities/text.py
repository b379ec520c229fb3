"""Command-line text forms of the roughness sources and irregularities.

Each function parses the argument of one command-line option into the dataclass it names:
:func:`source_from_text` (``FILE.csv``, ``spectrum:NAME``, ``sine:WAVELENGTH_M,AMPLITUDE_M``),
:func:`joint_from_text`, :func:`defect_from_text`, :func:`extra_flat_from_text` (``KEY=VALUE``
lists) and :func:`harmonic_from_text` (``ORDER,AMPLITUDE_M[,PHASE_RAD]``).  A malformed text
raises :class:`~wheelrail.errors.ParameterError`.
"""

from __future__ import annotations

from ...errors import ParameterError
from .defects import RailDefect, RailJoint
from .sources import FileRoughness, SineRoughness, SpectrumRoughness
from .wheel_defects import ExtraFlat

__all__ = ["source_from_text", "joint_from_text", "defect_from_text", "extra_flat_from_text",
           "harmonic_from_text"]


def _numbers(text: str, n: int, what: str, form: str):
    parts = [p.strip() for p in text.split(",")]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        vals = []
    if len(vals) != n:
        raise ParameterError(f"{what} {text!r}: expected {form}")
    return vals


def source_from_text(text: str, seed: int = 0, units: str = "m"):
    """A roughness source from its command-line form.

    Parameters
    ----------
    text : str
        ``FILE.csv`` (a measured profile), ``spectrum:NAME`` (a preset of :data:`~.SPECTRA`)
        or ``sine:WAVELENGTH_M,AMPLITUDE_M`` (SI units).
    seed : int, -
        Seed of a spectrum realisation.
    units : str
        The unit of a file's roughness column (:attr:`FileRoughness.units`: m, mm or um).
    """
    if text.startswith("spectrum:"):
        return SpectrumRoughness(name=text[len("spectrum:"):].strip(), seed=int(seed))
    if text.startswith("sine:"):
        lam, amp = _numbers(text[len("sine:"):], 2, "roughness", "sine:WAVELENGTH_M,AMPLITUDE_M")
        return SineRoughness(wavelength=lam, amplitude=amp)
    return FileRoughness(path=text, units=units)


def _keyvals(text: str, valid: dict, what: str, required=()) -> dict:
    """The ``KEY=VALUE`` items of ``text`` as keyword arguments (``valid``: key -> argument);
    every key of ``required`` must be given (a tuple in it: one of those keys)."""
    out = {}
    given = set()
    for item in text.split(","):
        if not item.strip():
            continue
        if "=" not in item:
            raise ParameterError(f"{what} {text!r}: expected KEY=VALUE items, one of {sorted(valid)}")
        k, v = (s.strip() for s in item.split("=", 1))
        if k not in valid:
            raise ParameterError(f"{what} {text!r}: unknown key {k!r}; valid keys: {sorted(valid)}")
        if k in given:
            raise ParameterError(f"{what} {text!r}: {k} is given twice")
        given.add(k)
        try:
            out[valid[k]] = v if k in ("kind", "shape") else float(v)
        except ValueError:
            raise ParameterError(f"{what} {text!r}: {k} = {v!r} is not a number") from None
    for need in required:
        keys = need if isinstance(need, tuple) else (need,)
        if not given & set(keys):
            raise ParameterError(f"{what} {text!r}: give {' or '.join(k + '=...' for k in keys)}")
    return out


def joint_from_text(text: str) -> RailJoint:
    """RailJoint from ``text``: ``x=POS,length=L,depth=D`` or ``x=POS,length=L,angle=A`` (m, rad)."""
    kw = _keyvals(text, {"x": "position", "length": "length", "depth": "depth", "angle": "dip_angle"},
                  "rail joint", required=("x", "length", ("depth", "angle")))
    return RailJoint(**kw)


def defect_from_text(text: str) -> RailDefect:
    """RailDefect from ``text``: ``x=POS,length=L,height=H[,shape=cosine|triangle]`` (m)."""
    kw = _keyvals(text, {"x": "position", "length": "length", "height": "height", "shape": "shape"},
                  "rail defect", required=("x", "length", "height"))
    return RailDefect(**kw)


def extra_flat_from_text(text: str, default=None) -> ExtraFlat:
    """ExtraFlat from ``text``: ``angle=RAD[,kind=new|rounded][,depth=M][,length=M]``.

    Parameters
    ----------
    text : str
    default : Flat, optional
        Missing keys are taken from it (e.g. the model's flat, unless round), else from the
        ExtraFlat defaults.
    """
    kw = _keyvals(text, {"angle": "angle", "kind": "kind", "depth": "depth", "length": "length"},
                  "extra flat", required=("angle",))
    if default is not None and getattr(getattr(default, "kind", None), "value", "none") != "none":
        kw.setdefault("kind", default.kind.value)
        kw.setdefault("depth", default.depth)
        kw.setdefault("length", default.length)
    return ExtraFlat(**kw)


def harmonic_from_text(text: str) -> tuple[int, float, float]:
    """(order, amplitude [m], phase [rad]) from ``text``: ``ORDER,AMPLITUDE_M[,PHASE_RAD]``."""
    parts = [p for p in text.split(",") if p.strip()]
    vals = _numbers(",".join(parts), len(parts) if len(parts) in (2, 3) else -1,
                    "out-of-roundness harmonic", "ORDER,AMPLITUDE_M[,PHASE_RAD]")
    n, a = vals[0], vals[1]
    p = vals[2] if len(vals) == 3 else 0.0
    return (n, a, p)
