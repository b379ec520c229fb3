"""Roughness and discrete irregularities of rail and wheel (paper eq. 19).

The contact springs see the combined roughness r(x + x') of rail and wheel (eq. 19): the
spring at x' ahead of the wheel centre x is compressed by r more; r is positive for an
asperity on the rail, and a local increase of the wheel radius acts the same way.  The
bedding itself is the contact filter: the force responds to the roughness averaged over
the springs in contact.  This package describes the inputs as frozen dataclasses, gathers
them in the :class:`Irregularities` section of a :class:`~wheelrail.model.parameters.Model`, and
turns them into the one table r(X) over track position X that both solvers take.

Conventions
-----------
Track position X [m]: the coordinate of the result's ``x`` (x = 0 at a sleeper); the
contact point of the spring at x' lies at X = x + x'.

Rail: r_R(X) is fixed to the track.

Wheel: r_W(s) is fixed to the wheel, a function of the arc length s [m] along the true
circumference C = 2 pi R, measured in the direction of rolling from the *reference point*:
the wheel point that is at the bottom when the wheel angle phi = 0, i.e. when the wheel
centre stands at ``x_impact = Run.impact_position * L_S`` (where the centre of
``Model.flat`` is at the bottom).  The wheel rolls without slip with phi = (x - x_impact)/R
(eq. 15 with the true radius), so the wheel point at arc length s touches the rail at the
track position X = x_impact + s + n C; conversely the wheel point over the track position X
is at s = (X - x_impact) mod C.  r_W is therefore periodic in X with the period C, and

    r(X) = r_R(X) + r_W((X - x_impact) mod C).

Wheel sources are realised periodic over C: a sine's wavelength is rounded to C / n with n
the nearest whole number of wavelengths per revolution; a spectrum is realised with the
harmonics of the circumference; a file is one revolution.

Out-of-roundness as wheel roughness: a radius deviation dr(theta) (theta = s / R from the
reference point) moves the wheel surface at the contact down by dr, which is exactly a
roughness r_W(s) = dr(s / R) to first order.  The wheel profile in the window is that of the
round reduced wheel lowered by dr(s(x + x')); what this neglects is of order dr (a/R)^2 and
dr'' a^2 (a the contact half-length, about 7 mm, R* = 0.225 m): below 0.1 % of dr for
harmonic orders up to about 50 (wavelengths above about 5 cm).  It is therefore exact enough
for out-of-roundness of small amplitude (the usual tens of micrometres), and it keeps the
rigid-body motion of an eccentric wheel (order 1) out of the model, as the fixed suspension
top of eq. (16) does anyway.

Several flats: ``Model.flat`` is the flat at the angle 0 (its centre is the reference point);
each :class:`ExtraFlat` is a further flat whose centre lies at ``angle`` theta_k [rad] from
the reference point, so it is at the bottom when phi = theta_k, at x = x_impact + R theta_k
(mod C).  The run-in must be free of impacts (see :class:`~wheelrail.model.parameters.Model`).

Sources of roughness (each usable for rail or wheel)
----------------------------------------------------
* :class:`FileRoughness`: a measured profile, CSV (see :func:`read_profile_csv`), resampled
  by linear interpolation;
* :class:`SpectrumRoughness`: a random realisation of a one-third-octave band spectrum with a
  given seed (the EN ISO 3095 limit is the preset ``"iso3095"``);
* :class:`SineRoughness`: one sinusoid.

Discrete irregularities: :class:`RailJoint` (dipped joint), :class:`RailDefect` (local bump
or depression), :class:`ExtraFlat`, :class:`OutOfRoundness` (harmonics or a file).

Submodules
----------
* :mod:`~wheelrail.model.irregularities.sources`: the roughness sources (sine, spectrum, file)
  and the spectrum presets;
* :mod:`~wheelrail.model.irregularities.profile_files`: measured profiles from CSV;
* :mod:`~wheelrail.model.irregularities.defects`: rail joints and rail defects;
* :mod:`~wheelrail.model.irregularities.wheel_defects`: further flats and out-of-roundness;
* :mod:`~wheelrail.model.irregularities.collection`: the :class:`Irregularities` section;
* :mod:`~wheelrail.model.irregularities.table`: the combined roughness table of the kernels;
* :mod:`~wheelrail.model.irregularities.text`: the command-line text forms.

Everything public is re-exported here: ``from wheelrail.model.irregularities import ...``.
"""

from .collection import Irregularities
from .defects import DefectShape, RailDefect, RailJoint
from .profile_files import read_profile_csv
from .sources import (ISO3095_RAIL_LIMIT, SPECTRA, FileRoughness, Realisation, SineRoughness,
                      SourceType, SpectrumRoughness, third_octave_band)
from .table import (combined_roughness, rail_roughness, roughness_table, table_spacing,
                    wheel_roughness)
from .text import (defect_from_text, extra_flat_from_text, harmonic_from_text, joint_from_text,
                   source_from_text)
from .wheel_defects import ExtraFlat, OutOfRoundness

__all__ = [
    "SourceType",
    "DefectShape",
    "SineRoughness",
    "SpectrumRoughness",
    "FileRoughness",
    "RailJoint",
    "RailDefect",
    "ExtraFlat",
    "OutOfRoundness",
    "Irregularities",
    "Realisation",
    "SPECTRA",
    "ISO3095_RAIL_LIMIT",
    "read_profile_csv",
    "third_octave_band",
    "rail_roughness",
    "wheel_roughness",
    "combined_roughness",
    "table_spacing",
    "roughness_table",
    "source_from_text",
    "joint_from_text",
    "defect_from_text",
    "extra_flat_from_text",
    "harmonic_from_text",
]
