"""Discrete irregularities of the rail: dipped joints and local bumps or depressions.

* :class:`RailJoint`: a V-shaped dip centred on a joint, given by its depth or its total
  dip angle;
* :class:`RailDefect`: a local bump or depression of :class:`DefectShape` ``cosine`` or
  ``triangle``.

Both are fixed to the track: their roughness is a function of the track position X [m]
(x = 0 at a sleeper) and is added to the rail roughness.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import ParameterError
from ..validation import coerce_enum, fields_dict, param, validate

__all__ = ["DefectShape", "RailJoint", "RailDefect"]

_TWO_PI = 2.0 * math.pi


class DefectShape(str, enum.Enum):
    """Shape of a local rail irregularity (:class:`RailDefect`)."""

    COSINE = "cosine"      #: h (1 + cos(2 pi (X - X0) / l)) / 2 over |X - X0| < l / 2
    TRIANGLE = "triangle"  #: h (1 - 2 |X - X0| / l) over |X - X0| < l / 2


def _shape(X, position, length, height, shape):
    u = (np.asarray(X, dtype=float) - position) / length
    inside = np.abs(u) < 0.5
    out = np.zeros(np.shape(u))
    if shape is DefectShape.COSINE:
        out[inside] = 0.5 * height * (1.0 + np.cos(_TWO_PI * u[inside]))
    else:
        out[inside] = height * (1.0 - 2.0 * np.abs(u[inside]))
    return out


@dataclass(frozen=True)
class RailJoint:
    """A dipped rail joint: a V-shaped dip of the rail, centred on the joint.

    r(X) = -d (1 - 2 |X - X0| / l) for |X - X0| < l / 2: each rail end dips with the slope
    2 d / l towards the joint.  Give the depth d, or the total dip angle 2 alpha (the change
    of slope across the joint, the sum of the two legs' inclinations; Jenkins et al. 1974),
    from which d = 2 alpha l / 4.

    Attributes
    ----------
    position : float, m
        Track position X0 of the joint (x = 0 at a sleeper).
    length : float, m
        Length l of the dip (both legs together).
    depth : float, m
        Depth d of the dip at the joint (0 when ``dip_angle`` is given).
    dip_angle : float, rad
        Total dip angle 2 alpha = 4 d / l (0 when ``depth`` is given).
    """

    position: float = param(0.0, "m", -1e4, 1e4, "joint position", lo_open=False)
    length: float = param(0.5, "m", 0.0, 20.0, "dip length", band=(0.05, 3.0, "mm"))
    depth: float = param(0.0, "m", 0.0, 0.05, "dip depth", lo_open=False,
                         band=(0.0, 5e-3, "mm"))
    dip_angle: float = param(0.0, "rad", 0.0, 0.5, "total dip angle", lo_open=False)

    def __post_init__(self):
        validate(self)
        if (self.depth > 0) == (self.dip_angle > 0):
            raise ParameterError(
                f"RailJoint: give exactly one of depth (= {self.depth!r} m, valid range "
                f"(0, 0.05] m) and dip_angle (= {self.dip_angle!r} rad, valid range (0, 0.5] rad)")

    @property
    def dip_depth(self) -> float:
        """Depth d [m] of the dip."""
        return self.depth if self.depth > 0 else self.dip_angle * self.length / 4.0

    def evaluate(self, X) -> np.ndarray:
        """r [m] at the track positions ``X`` [m]."""
        return _shape(X, self.position, self.length, -self.dip_depth, DefectShape.TRIANGLE)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (TOML)."""
        return fields_dict(self)


@dataclass(frozen=True)
class RailDefect:
    """A local bump (height > 0) or depression (height < 0) of the rail.

    Attributes
    ----------
    position : float, m
        Track position X0 of its centre.
    length : float, m
        Length l over which it extends (|X - X0| < l / 2).
    height : float, m
        Height h at the centre (negative: a depression).
    shape : DefectShape
        ``cosine`` (h (1 + cos(2 pi (X - X0) / l)) / 2) or ``triangle``.
    """

    position: float = param(0.0, "m", -1e4, 1e4, "defect position", lo_open=False)
    length: float = param(0.05, "m", 0.0, 20.0, "defect length", band=(1e-3, 2.0, "mm"))
    height: float = param(-1e-4, "m", -0.05, 0.05, "defect height", lo_open=False,
                          band=(0.0, 5e-3, "mm"))
    shape: DefectShape = DefectShape.COSINE

    def __post_init__(self):
        validate(self)
        coerce_enum(self, "shape", DefectShape)

    def evaluate(self, X) -> np.ndarray:
        """r [m] at the track positions ``X`` [m]."""
        return _shape(X, self.position, self.length, self.height, self.shape)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (TOML)."""
        return fields_dict(self)
