"""The field's units that the command line and the figures speak, as factors to SI.

The library is SI throughout; only the command line (and the labels of figures) use km/h,
mm, kN and tonnes.  A value typed in one of these units times its factor is SI:
``speed_m_s = speed_kmh * KMH``.
"""

__all__ = ["KMH", "MM", "KN", "MN_PER_M", "TONNE_FORCE", "G"]

#: m/s per km/h
KMH = 1 / 3.6
#: m per mm
MM = 1e-3
#: N per kN
KN = 1e3
#: N/m per MN/m
MN_PER_M = 1e6
#: standard gravity [m/s2]
G = 9.80665
#: N of weight per tonne of mass
TONNE_FORCE = 1e3 * G
