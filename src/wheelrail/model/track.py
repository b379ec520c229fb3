"""The track's parameters: the discretely supported rail on pads, sleepers and ballast.

Every quantity is in SI units; each field carries its unit, its symbol in the paper and its
valid range (:mod:`wheelrail.model.validation`).  The finite-element model built from it is
:mod:`wheelrail.track.fe`.
"""

from __future__ import annotations

from dataclasses import dataclass

from .validation import param, validate

__all__ = ["Track"]


@dataclass(frozen=True)
class Track:
    """Discretely supported Rayleigh-Timoshenko rail on pads, sleepers and ballast.

    The rail is undamped; each sleeper (half sleeper, one rail) is a mass on the ballast
    spring-damper, connected to the rail by the pad spring-damper.  Sleepers stand at
    x = j * sleeper_spacing, j = 0 .. n_bays; the rail ends are free.

    Attributes
    ----------
    bending_stiffness : float, N m2
        Rail bending stiffness EI (UIC60: 6.4 MN m2; at least 0.1 MN m2, below the lightest
        rails, where the time stepping of a softer beam is unstable).
    shear_stiffness : float, N
        Rail shear stiffness kGA (250 MN; at least 10 MN, for the same reason).
    mass_per_length : float, kg/m
        Rail mass per unit length m' (60 kg/m; at least 1 kg/m: the mass matrix of a
        massless rail is singular).
    rotary_inertia : float, kg m
        Rail rotary inertia per unit length rho*I (UIC60: 7850 kg/m3 * EI/E = 0.239 kg m).
    pad_stiffness : float, N/m
        Rail pad stiffness k_P.
    pad_damping : float, N s/m
        Rail pad damping c_P.
    sleeper_mass : float, kg
        Half-sleeper mass m_SL (at least 1 kg: a massless sleeper makes the matrices
        singular).
    ballast_stiffness : float, N/m
        Ballast stiffness k_B (per half sleeper).
    ballast_damping : float, N s/m
        Ballast damping c_B.
    sleeper_spacing : float, m
        Sleeper spacing L_S.
    n_bays : int, -
        Number of sleeper bays of the finite-element model.
    elements_per_bay : int, -
        Rail beam elements per sleeper bay (an even number puts a node at midspan).
    """

    # band=: rails from 40 kg/m (EI 1.9 MN m2) to 75 kg/m, pads 20-1000 MN/m (soft to stiff,
    # Thompson 2009), ballast 20-300 MN/m per half sleeper, timber to concrete half
    # sleepers 30-160 kg, spacings 0.5-0.8 m; each band wider than that experience.
    bending_stiffness: float = param(6.4e6, "N m2", 1e5, 1e10, "rail bending stiffness", symbol="EI", lo_open=False,
                                     band=(0.5e6, 20e6, "MN m2"))
    shear_stiffness: float = param(250e6, "N", 1e7, 1e13, "rail shear stiffness", symbol="kGA", lo_open=False,
                                   band=(30e6, 3000e6, "MN"))
    mass_per_length: float = param(60.0, "kg/m", 1.0, 1e4, "rail mass per length", symbol="m'", lo_open=False,
                                   band=(15.0, 150.0, "kg/m"))
    rotary_inertia: float = param(7850.0 * 6.4e6 / 210e9, "kg m", 0.0, 1e3, "rail rotary inertia per length", symbol="rho I", lo_open=False,
                                  band=(0.01, 2.0, "kg m"))
    pad_stiffness: float = param(120e6, "N/m", 0.0, 1e12, "rail pad stiffness", symbol="k_P",
                                 band=(10e6, 2000e6, "MN/m"))
    pad_damping: float = param(16e3, "N s/m", 0.0, 1e9, "rail pad damping", symbol="c_P", lo_open=False,
                               band=(1e3, 1000e3, "kN s/m"))
    sleeper_mass: float = param(125.0, "kg", 1.0, 1e5, "half-sleeper mass", symbol="m_SL", lo_open=False,
                                band=(10.0, 500.0, "kg"))
    ballast_stiffness: float = param(140e6, "N/m", 0.0, 1e12, "ballast stiffness", symbol="k_B",
                                     band=(5e6, 2000e6, "MN/m"))
    ballast_damping: float = param(165e3, "N s/m", 0.0, 1e9, "ballast damping", symbol="c_B", lo_open=False,
                                   band=(5e3, 2000e3, "kN s/m"))
    sleeper_spacing: float = param(0.65, "m", 0.05, 5.0, "sleeper spacing", symbol="L_S",
                                   band=(0.3, 1.2, "mm"))
    n_bays: int = param(70, "-", 13, 1000, "sleeper bays in the model", lo_open=False, integer=True)
    elements_per_bay: int = param(8, "-", 1, 128, "beam elements per bay", lo_open=False, integer=True)

    def __post_init__(self):
        validate(self)
