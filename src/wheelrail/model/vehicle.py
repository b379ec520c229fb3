"""The vehicle's parameters: how many wheels run on the rail, where, and what is above them.

The model is one rail: a "wheel" is one wheel of a wheelset, carrying its half of the
wheelset, and every mass and spring above it is the share of one rail.  The wheels stand
at fixed offsets along the rail (:attr:`Vehicle.offsets`, the first at 0, the others
behind it at negative offsets), each with its own 2-DOF wheel of :class:`~wheelrail.model.
wheel.Wheel` (the same parameters for all), its own contact and state; the main flat
(:class:`~wheelrail.model.flats.Flat`) and the wheel's irregularities of
:class:`~wheelrail.model.irregularities.Irregularities` sit on the wheel
:attr:`Vehicle.flat_wheel`, the other wheels are round and meet only the rail's
irregularities, each at its own position.

Above the primary suspension (:attr:`Vehicle.frame`):

``preload`` (the default, the paper's)
    the top of each wheel's primary suspension is held where the static preload puts it:
    the wheels interact only through the track;
``bogie``
    the wheels pair up in order into bogies (wheels 1-2, 3-4, ...); each bogie frame is a
    rigid body (bounce and pitch: ``frame_mass``, ``frame_pitch_inertia``) on the primary
    suspensions of its wheels, at their distances from the bogie's centre, and carries
    through the secondary suspension (``secondary_stiffness``, ``secondary_damping``) a
    car body that stays where its static load puts it.  The static wheel loads are
    ``Wheel.preload`` (the car body's static load is what makes them so).

The layout is either explicit (:attr:`Vehicle.wheels`, e.g. ``(0.0, -2.5)``) or that of
``axles``: 1 (one wheel, the paper), 2 (one bogie of wheelbase ``wheelbase``) or 4 (a car on
two bogies whose centres are ``bogie_spacing`` apart).  The presets
(:data:`VEHICLE_PRESETS`) are the paper's one wheel, a two-axle bogie and a four-axle car;
the bogie's parameters are those of the passenger vehicle of the Manchester benchmarks
(Iwnicki, S. (1998), Manchester benchmarks for rail vehicle simulation, Vehicle System
Dynamics 30(3-4), 295-313: bogie frame 2615 kg and 1476 kg m2, wheelbase 2.56 m, bogie
centres 19 m apart, secondary suspension 0.43 MN/m and 20 kN s/m per side), halved for one
rail, with the paper's wheel and primary suspension below.

Every quantity is in SI units; each field carries its unit and valid range
(:mod:`wheelrail.model.validation`).
"""

from __future__ import annotations

import enum
import math
import numbers
from dataclasses import dataclass, fields

from ..errors import ParameterError
from .validation import coerce_enum, param, validate

__all__ = ["Frame", "Vehicle", "VEHICLE_PRESETS", "vehicle_preset", "MIN_WHEEL_DISTANCE",
           "MAX_WHEELS"]

#: two wheels closer than this [m] overlap (twice the largest wheel radius, 2 x 0.63 m, is
#: more than any wheelset spacing allows; a wheelbase below 1.2 m is no rail vehicle's)
MIN_WHEEL_DISTANCE = 1.0
#: wheels a vehicle may have (two four-axle cars; each wheel adds its cross terms)
MAX_WHEELS = 8


class Frame(str, enum.Enum):
    """What is above the wheels' primary suspensions (:attr:`Vehicle.frame`)."""

    #: each suspension's top held where the static preload puts it (paper eq. 16)
    PRELOAD = "preload"
    #: bogie frames (bounce and pitch) under a car body held at its static position
    BOGIE = "bogie"


@dataclass(frozen=True)
class Vehicle:
    """The wheels on the rail and what is above their primary suspensions.

    Attributes
    ----------
    wheels : tuple of float, m
        Explicit offsets of the wheels along the rail, the first 0 and the others behind
        it (negative, decreasing); empty: the layout of ``axles``.
    axles : int, -
        Without ``wheels``: 1 (one wheel), 2 (one bogie, offsets 0 and -wheelbase) or 4
        (two bogies: 0, -a, -s, -s - a with a the wheelbase and s the bogie spacing).
    wheelbase : float, m
        Distance between the axles of a bogie, a.
    bogie_spacing : float, m
        Distance between the centres of the two bogies of a car, s (4 axles).
    flat_wheel : int, -
        The wheel, counted from 1 in the order of the offsets, that carries the main flat
        and the wheel's irregularities; its contact force is the result's main one.
    frame : Frame
        ``"preload"`` (default) or ``"bogie"`` (module docstring).
    frame_mass : float, kg
        Mass of one bogie frame on one rail (half the frame).
    frame_pitch_inertia : float, kg m2
        Pitch moment of inertia of one bogie frame on one rail (half the frame's).
    secondary_stiffness : float, N/m
        Secondary suspension of one bogie on one rail.
    secondary_damping : float, N s/m
        Its damping.
    """

    wheels: tuple = ()
    axles: int = param(1, "-", 1, 4, "axles of the layout (1, 2 or 4)", lo_open=False,
                       integer=True)
    wheelbase: float = param(2.56, "m", MIN_WHEEL_DISTANCE, 20.0, "bogie wheelbase",
                             symbol="a", lo_open=False, band=(1.2, 4.0, "m"))
    bogie_spacing: float = param(19.0, "m", 2.0, 40.0, "distance between bogie centres",
                                 symbol="s", lo_open=False, band=(5.0, 30.0, "m"))
    flat_wheel: int = param(1, "-", 1, MAX_WHEELS, "wheel with the main flat (from 1)",
                            lo_open=False, integer=True)
    frame: Frame = Frame.PRELOAD
    frame_mass: float = param(1307.5, "kg", 1.0, 1e5, "bogie frame mass per rail",
                              symbol="M_B", lo_open=False, band=(200.0, 5000.0, "kg"))
    frame_pitch_inertia: float = param(738.0, "kg m2", 1.0, 1e5,
                                       "bogie frame pitch inertia per rail", symbol="J_B",
                                       lo_open=False, band=(50.0, 5000.0, "kg m2"))
    secondary_stiffness: float = param(0.43e6, "N/m", 0.0, 1e9,
                                       "secondary suspension stiffness per bogie and rail",
                                       symbol="k_2",
                                       band=(0.05e6, 10e6, "MN/m"))
    secondary_damping: float = param(20e3, "N s/m", 0.0, 1e7,
                                     "secondary suspension damping per bogie and rail",
                                     symbol="c_2", lo_open=False, band=(1e3, 500e3, "kN s/m"))

    def __post_init__(self):
        validate(self)
        coerce_enum(self, "frame", Frame)
        object.__setattr__(self, "wheels", _checked_wheels(self.wheels))
        if self.wheels and self.axles != 1:
            raise ParameterError(
                f"Vehicle.wheels = {list(self.wheels)!r} and Vehicle.axles = {self.axles!r}: give "
                f"the offsets or the number of axles, not both", field="Vehicle.axles",
                reason="conflicts with Vehicle.wheels")
        if not self.wheels and self.axles not in (1, 2, 4):
            raise ParameterError(f"Vehicle.axles = {self.axles!r} is not one of 1, 2 or 4 (one "
                                 f"wheel, a bogie, a car); give other layouts as Vehicle.wheels",
                                 field="Vehicle.axles", reason="is not one of 1, 2 or 4")
        x = self.offsets
        if self.axles == 4 and not self.wheels and self.bogie_spacing < self.wheelbase + MIN_WHEEL_DISTANCE:
            raise ParameterError(
                f"Vehicle.bogie_spacing = {self.bogie_spacing:g} m puts the bogies' inner wheels "
                f"closer than {MIN_WHEEL_DISTANCE:g} m with Vehicle.wheelbase = "
                f"{self.wheelbase:g} m; valid range [{self.wheelbase + MIN_WHEEL_DISTANCE:g}, 40] m",
                field="Vehicle.bogie_spacing", reason="overlapping wheels",
                valid=(self.wheelbase + MIN_WHEEL_DISTANCE, 40.0, False, False, "m"))
        if self.flat_wheel > len(x):
            raise ParameterError(
                f"Vehicle.flat_wheel = {self.flat_wheel!r}: the vehicle has {len(x)} wheel"
                f"{'s' if len(x) > 1 else ''} (offsets {list(x)} m); valid range [1, {len(x)}]",
                field="Vehicle.flat_wheel", reason="names no wheel of the vehicle",
                valid=(1, len(x), False, False, "-"))
        if self.frame is Frame.BOGIE and len(x) % 2:
            raise ParameterError(
                f"Vehicle.frame = 'bogie' pairs the wheels into two-axle bogies, but the vehicle "
                f"has {len(x)} wheel{'s' if len(x) > 1 else ''} (offsets {list(x)} m): give an "
                f"even number of wheels, or frame = 'preload'", field="Vehicle.frame",
                reason="needs an even number of wheels")

    @property
    def offsets(self) -> tuple:
        """Offsets [m] of the wheels along the rail, the first 0, the others behind it."""
        if self.wheels:
            return self.wheels
        a, s = float(self.wheelbase), float(self.bogie_spacing)
        return {1: (0.0,), 2: (0.0, -a), 4: (0.0, -a, -s, -s - a)}[self.axles]

    @property
    def n_wheels(self) -> int:
        """Number of wheels."""
        return len(self.offsets)

    @property
    def flat_offset(self) -> float:
        """Offset [m] of the wheel with the main flat."""
        return self.offsets[self.flat_wheel - 1]

    @property
    def relative_offsets(self) -> tuple:
        """Offsets [m] of the wheels from the wheel with the main flat (whose position is
        the result's ``x``)."""
        f = self.flat_offset
        return tuple(d - f for d in self.offsets)

    @property
    def bogies(self) -> tuple:
        """With the bogie frame: per bogie the indices of its two wheels and its centre's
        offset [m]; empty with the preload."""
        if self.frame is not Frame.BOGIE:
            return ()
        x = self.offsets
        return tuple(((i, i + 1), 0.5 * (x[i] + x[i + 1])) for i in range(0, len(x), 2))

    @property
    def is_single(self) -> bool:
        """One wheel under a held suspension top: the paper's model."""
        return self.n_wheels == 1 and self.frame is Frame.PRELOAD

    def to_dict(self) -> dict:
        """The fields as a plain table (TOML, JSON): the frame as its name, the offsets as a
        list."""
        return {f.name: (getattr(self, f.name).value if f.name == "frame"
                         else list(getattr(self, f.name)) if f.name == "wheels"
                         else getattr(self, f.name)) for f in fields(self)}

    @classmethod
    def from_dict(cls, data) -> "Vehicle":
        """A vehicle from a plain table (``[vehicle]`` of a config); a ``preset`` key (a key of
        :data:`VEHICLE_PRESETS`) puts the preset's fields beneath the table's own.

        Raises
        ------
        ConfigError
            Not a table, or an unknown key (the message lists the valid ones).
        """
        from ..errors import ConfigError

        if isinstance(data, Vehicle):
            return data
        if not isinstance(data, dict):
            raise ConfigError(f"[vehicle] must be a table, got {data!r}")
        data = dict(data)
        base = vehicle_preset(data.pop("preset")) if "preset" in data else {}
        valid = {f.name for f in fields(cls)}
        bad = set(data) - valid
        if bad:
            raise ConfigError(f"unknown key(s) {sorted(bad)} in [vehicle]; valid keys: "
                              f"{sorted(valid | {'preset'})}")
        if "wheels" in data and "axles" not in data:
            base.pop("axles", None)                  # explicit wheels replace the layout
        return cls(**{**base, **data})

    @property
    def is_default(self) -> bool:
        """Equal to ``Vehicle()`` (left out of a model's TOML text and attributes)."""
        return self == Vehicle()


def _checked_wheels(wheels) -> tuple:
    """The explicit offsets as a tuple of floats: the first 0, then decreasing, at least
    MIN_WHEEL_DISTANCE apart, at most MAX_WHEELS."""
    if isinstance(wheels, (str, bytes)) or not hasattr(wheels, "__len__"):
        raise ParameterError(f"Vehicle.wheels = {wheels!r} must be a list of offsets [m] (the "
                             f"first 0, the others behind it, negative)", field="Vehicle.wheels",
                             reason="must be a list of offsets")
    out = []
    for i, d in enumerate(wheels):
        if isinstance(d, bool) or not isinstance(d, numbers.Real) or not math.isfinite(float(d)):
            raise ParameterError(f"Vehicle.wheels[{i}] = {d!r} must be a finite offset [m]",
                                 field="Vehicle.wheels", reason="must be finite numbers")
        out.append(float(d))
    if not out:
        return ()
    if len(out) > MAX_WHEELS:
        raise ParameterError(f"Vehicle.wheels has {len(out)} wheels; at most {MAX_WHEELS}",
                             field="Vehicle.wheels", reason=f"more than {MAX_WHEELS} wheels")
    if out[0] != 0.0:
        raise ParameterError(f"Vehicle.wheels = {out!r}: the first wheel stands at 0 and the "
                             f"others behind it (negative offsets [m]); got {out[0]!r} first",
                             field="Vehicle.wheels", reason="the first offset must be 0")
    for i in range(1, len(out)):
        gap = out[i - 1] - out[i]
        if gap <= 0:
            raise ParameterError(
                f"Vehicle.wheels = {out!r}: wheel {i + 1} at {out[i]:g} m is not behind wheel "
                f"{i} at {out[i - 1]:g} m; give the wheels front to back, the first at 0 and "
                f"the others behind it at negative offsets [m] (e.g. 0,-2.5)",
                field="Vehicle.wheels", reason="unordered wheels")
        if gap < MIN_WHEEL_DISTANCE:
            raise ParameterError(
                f"Vehicle.wheels = {out!r}: wheel {i + 1} at {out[i]:g} m is only {gap:g} m "
                f"behind wheel {i} at {out[i - 1]:g} m; the wheels overlap unless each stands "
                f"at least {MIN_WHEEL_DISTANCE:g} m behind the one before",
                field="Vehicle.wheels", reason="overlapping wheels")
    return tuple(out)


#: the vehicle presets (``--vehicle``, ``[vehicle] preset``): ``{name: {field: value}}``
VEHICLE_PRESETS = {
    "one-wheel": {},
    "bogie": {"axles": 2, "frame": "bogie"},
    "car": {"axles": 4, "frame": "bogie"},
}


def vehicle_preset(name: str) -> dict:
    """The fields of the vehicle preset ``name`` (a key of :data:`VEHICLE_PRESETS`).

    Parameters
    ----------
    name : str
    """
    if name not in VEHICLE_PRESETS:
        raise ParameterError(f"vehicle = {name!r} is not one of {list(VEHICLE_PRESETS)}",
                             field="Vehicle", reason=f"not one of {list(VEHICLE_PRESETS)}")
    return dict(VEHICLE_PRESETS[name])
