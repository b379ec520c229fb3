"""The wheel's parameters: the two-degree-of-freedom wheel below the primary suspension.

Every quantity is in SI units; each field carries its unit, its symbol in the paper and its
valid range (:mod:`wheelrail.model.validation`).  The linear system built from it is
:mod:`wheelrail.wheel.twodof`.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

from ..errors import WheelrailWarning, user_stacklevel
from .validation import param, validate

__all__ = ["Wheel"]


@dataclass(frozen=True)
class Wheel:
    """Two-degree-of-freedom wheel below a fixed primary-suspension top (paper Fig. 3).

    The top of the primary suspension is held where the static preload puts it (eq. 16).
    The wheel mass ``mass`` hangs on the suspension (``suspension_stiffness``,
    ``suspension_damping``) and carries, through ``stiffness`` and ``damping``, the small
    ``contact_mass`` on which the contact force acts.

    Attributes
    ----------
    mass : float, kg
        Wheel mass M_W (at least 1 kg).
    contact_mass : float, kg
        Contact mass m_W below the wheel stiffness (at least 1 g; a warning when it exceeds
        the wheel mass).
    suspension_stiffness : float, N/m
        Primary suspension stiffness k_S.
    suspension_damping : float, N s/m
        Primary suspension damping c_S.
    stiffness : float, N/m
        Wheel stiffness k_W between wheel mass and contact mass.
    damping : float, N s/m
        Wheel damping c_W.
    radius : float, m
        Wheel radius R (the contact model uses R* = R/2).
    preload : float, N
        Static wheel load P (axle load 24 t: 117.7 kN), at least 1 kN (far below any rail
        vehicle's; a load of 1e-300 N underflows the contact's Hertz approach).
    """

    # band= (plausibility): what rail vehicles have, so that a value outside is most likely a
    # unit slip and a run warns (wheelrail.model.validation.implausible). Wheel masses of trams to
    # heavy haul (half a wheelset 300-1500 kg), primary suspensions per wheel 0.5-5 MN/m,
    # wheel loads of 2.5 t to 40 t axles (12-200 kN), wheel radii 0.3-0.63 m (Knothe &
    # Grassie 1993; EN 13979-1; Pieringer et al. 2014); each band is wider by a factor of
    # 2-10 than that experience.
    mass: float = param(592.5, "kg", 1.0, 1e5, "wheel mass", symbol="M_W", lo_open=False,
                        band=(100.0, 3000.0, "kg"))
    contact_mass: float = param(3.0, "kg", 1e-3, 1e4, "contact mass", symbol="m_W", lo_open=False,
                                band=(0.1, 100.0, "kg"))
    suspension_stiffness: float = param(1.12e6, "N/m", 0.0, 1e10, "primary suspension stiffness", symbol="k_S",
                                        band=(0.05e6, 50e6, "MN/m"))
    suspension_damping: float = param(13.2e3, "N s/m", 0.0, 1e8, "primary suspension damping", symbol="c_S", lo_open=False,
                                      band=(0.5e3, 500e3, "kN s/m"))
    stiffness: float = param(2.4e9, "N/m", 0.0, 1e12, "wheel stiffness", symbol="k_W",
                             band=(0.1e9, 50e9, "GN/m"))
    damping: float = param(155e3, "N s/m", 0.0, 1e9, "wheel damping", symbol="c_W", lo_open=False,
                           band=(5e3, 5000e3, "kN s/m"))
    radius: float = param(0.45, "m", 0.05, 2.0, "wheel radius", symbol="R",
                          band=(0.15, 0.8, "mm"))
    preload: float = param(117.7e3, "N", 1e3, 1e7, "static wheel load", symbol="P", lo_open=False,
                           band=(10e3, 250e3, "kN"))

    def __post_init__(self):
        validate(self)
        if self.contact_mass > self.mass:
            warnings.warn(
                f"Wheel.contact_mass = {self.contact_mass:g} kg is larger than the wheel mass "
                f"Wheel.mass = {self.mass:g} kg: m_W is the small mass below the wheel "
                f"stiffness (the paper's 3 kg against 592.5 kg); check the two values",
                WheelrailWarning, stacklevel=user_stacklevel())
