"""The ``[irregularities]`` section of a model: all roughness and irregularities together.

:class:`Irregularities` gathers the rail and wheel roughness sources
(:mod:`wheelrail.model.irregularities.sources`), the rail joints and defects
(:mod:`wheelrail.model.irregularities.defects`), the further flats and the out-of-roundness
(:mod:`wheelrail.model.irregularities.wheel_defects`); it checks them, converts them to and from
TOML tables and hashes them (with the data read from files) for resuming studies.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import ConfigError, ParameterError
from ..validation import from_table
from .defects import RailDefect, RailJoint
from .sources import SOURCE_TYPES, FileRoughness, source_from_dict
from .wheel_defects import ExtraFlat, OutOfRoundness

__all__ = ["Irregularities"]

#: item fields of :class:`Irregularities` other than the roughness sources: name -> class
_ITEM_FIELDS = {
    "rail_joints": RailJoint,
    "rail_defects": RailDefect,
    "extra_flats": ExtraFlat,
}


@dataclass(frozen=True)
class Irregularities:
    """Roughness and discrete irregularities of rail and wheel: the ``[irregularities]``
    section of a :class:`~wheelrail.model.parameters.Model` (empty by default: smooth rail).

    Attributes
    ----------
    rail_roughness : tuple of SineRoughness, SpectrumRoughness or FileRoughness
        Rail roughness sources, summed; over the track position X [m].
    wheel_roughness : tuple of SineRoughness, SpectrumRoughness or FileRoughness
        Wheel roughness sources, summed; over the arc length s [m] from the reference point.
    rail_joints : tuple of RailJoint
        Dipped joints (added to the rail roughness).
    rail_defects : tuple of RailDefect
        Local bumps and depressions (added to the rail roughness).
    extra_flats : tuple of ExtraFlat
        Flats besides ``Model.flat``, at angles from the reference point.
    out_of_roundness : OutOfRoundness or None
        Wheel radius deviation (added to the wheel roughness).
    """

    rail_roughness: tuple = ()
    wheel_roughness: tuple = ()
    rail_joints: tuple = ()
    rail_defects: tuple = ()
    extra_flats: tuple = ()
    out_of_roundness: OutOfRoundness | None = None

    def __post_init__(self):
        for name in ("rail_roughness", "wheel_roughness"):
            items = getattr(self, name)
            items = (items,) if isinstance(items, SOURCE_TYPES) else tuple(items)
            for it in items:
                if not isinstance(it, SOURCE_TYPES):
                    raise ParameterError(
                        f"Irregularities.{name} holds {it!r}; valid items: "
                        f"{', '.join(c.__name__ for c in SOURCE_TYPES)}")
            object.__setattr__(self, name, items)
        for name, cls in _ITEM_FIELDS.items():
            items = getattr(self, name)
            items = (items,) if isinstance(items, cls) else tuple(items)
            for it in items:
                if not isinstance(it, cls):
                    raise ParameterError(
                        f"Irregularities.{name} holds {it!r}; valid items: {cls.__name__}")
            object.__setattr__(self, name, items)
        if self.out_of_roundness is not None and not isinstance(self.out_of_roundness, OutOfRoundness):
            raise ParameterError(
                f"Irregularities.out_of_roundness = {self.out_of_roundness!r} must be an "
                f"OutOfRoundness or None")

    @property
    def is_empty(self) -> bool:
        """True when nothing is given (a smooth rail and a wheel with at most ``Model.flat``)."""
        return not (self.has_roughness or self.extra_flats)

    @property
    def has_roughness(self) -> bool:
        """True when anything contributes to the combined roughness r."""
        return bool(self.rail_roughness or self.wheel_roughness or self.rail_joints
                    or self.rail_defects or self.out_of_roundness is not None)

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict of the non-empty fields (TOML tables and arrays of tables)."""
        d: dict[str, Any] = {}
        for name in ("rail_roughness", "wheel_roughness", *_ITEM_FIELDS):
            items = getattr(self, name)
            if items:
                d[name] = [it.to_dict() for it in items]
        if self.out_of_roundness is not None:
            d["out_of_roundness"] = self.out_of_roundness.to_dict()
        return d

    @staticmethod
    def resolve_paths(data: dict, base_dir) -> dict:
        """A copy of the table ``data`` ([irregularities]) with its relative file paths (of
        ``file`` sources and of the out-of-roundness) taken relative to ``base_dir``.

        What :meth:`from_dict` does with its ``base_dir``; a caller that merges tables from
        several places (a TOML file and the command line) resolves each one's paths first.

        Parameters
        ----------
        data : dict
            The [irregularities] table; anything that is not a table is returned unchanged
            (:meth:`from_dict` reports it).
        base_dir : str or Path
        """
        if not isinstance(data, dict):
            return data

        def resolve(path):
            p = Path(str(path))
            return str(p if p.is_absolute() else Path(base_dir) / p)

        out = dict(data)
        for name in ("rail_roughness", "wheel_roughness"):
            items = out.get(name)
            if isinstance(items, list):
                out[name] = [dict(it, path=resolve(it["path"]))
                             if isinstance(it, dict) and it.get("type") == "file" and "path" in it
                             else it for it in items]
        oor = out.get("out_of_roundness")
        if isinstance(oor, dict) and oor.get("path"):
            out["out_of_roundness"] = dict(oor, path=resolve(oor["path"]))
        return out

    @classmethod
    def from_dict(cls, data: dict, base_dir=None) -> "Irregularities":
        """Build from a nested dict ``data`` (TOML); relative file paths are taken relative to
        ``base_dir`` when given (:meth:`resolve_paths`).  Unknown keys raise ConfigError."""
        if not isinstance(data, dict):
            raise ConfigError("[irregularities] must be a table")
        if base_dir is not None:
            data, base_dir = cls.resolve_paths(data, base_dir), None
        valid = [f.name for f in dataclasses.fields(cls)]
        bad = set(data) - set(valid)
        if bad:
            raise ConfigError(f"unknown key(s) {sorted(bad)} in [irregularities]; valid keys: {valid}")
        kw: dict[str, Any] = {}
        for name in ("rail_roughness", "wheel_roughness"):
            items = data.get(name, [])
            if not isinstance(items, list):
                raise ConfigError(f"irregularities.{name} must be an array of tables "
                                  f"([[irregularities.{name}]])")
            kw[name] = tuple(source_from_dict(it, f"[[irregularities.{name}]] #{i + 1}", base_dir)
                             for i, it in enumerate(items))
        for name, item_cls in _ITEM_FIELDS.items():
            items = data.get(name, [])
            if not isinstance(items, list):
                raise ConfigError(f"irregularities.{name} must be an array of tables "
                                  f"([[irregularities.{name}]])")
            kw[name] = tuple(from_table(item_cls, it, f"[[irregularities.{name}]] #{i + 1}", skip=())
                             for i, it in enumerate(items))
        if "out_of_roundness" in data:
            oor = data["out_of_roundness"]
            oor = dict(oor) if isinstance(oor, dict) else oor
            if isinstance(oor, dict) and oor.get("path") and base_dir is not None:
                p = Path(str(oor["path"]))
                oor["path"] = str(p if p.is_absolute() else Path(base_dir) / p)
            kw["out_of_roundness"] = from_table(OutOfRoundness, oor,
                                                 "[irregularities.out_of_roundness]", skip=())
        return cls(**kw)

    def digest(self) -> str:
        """Hash [hex] of the description and of the data read from files.

        Files are identified by their contents, not their names, so that a study whose
        roughness file changed is not resumed from results of the old file.
        """
        h = hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode())
        items = list(self.rail_roughness) + list(self.wheel_roughness)
        for it in items:
            if isinstance(it, FileRoughness):
                h.update(np.ascontiguousarray(it.positions).tobytes())
                h.update(np.ascontiguousarray(it.values).tobytes())
        oor = self.out_of_roundness
        if oor is not None and oor.path:
            h.update(np.ascontiguousarray(oor.angles).tobytes())
            h.update(np.ascontiguousarray(oor.deviations).tobytes())
        return h.hexdigest()

    def attrs(self) -> dict[str, str]:
        """``{irregularities_<field>: JSON text}`` of the non-empty fields (NetCDF attributes)."""
        return {f"irregularities_{k}": json.dumps(v, sort_keys=True) for k, v in self.to_dict().items()}
