"""A model's description as plain tables: the sections, config files, presets and layers.

A model built from several layers (the defaults, a config file, overrides of single fields
such as the command line's options) is merged here as plain tables ``{section: {field:
value}}``; :meth:`wheelrail.model.parameters.Model.from_layers` validates the result once.
Nothing in this module validates a value.
"""

from __future__ import annotations

import copy
import dataclasses
import tomllib
from pathlib import Path

from ..errors import ConfigError
from .contact import Contact
from .flats import Flat
from .irregularities import Irregularities
from .run import Run
from .track import Track
from .vehicle import Vehicle
from .wheel import Wheel

__all__ = ["SECTIONS", "OPTIONAL_SECTIONS", "read_config", "PRESETS", "apply_preset",
           "merge_layers", "field_metadata", "field_key"]

#: the five sections of a model: ``{name: class}``, in the order of the TOML text
SECTIONS = {"wheel": Wheel, "track": Track, "contact": Contact, "flat": Flat, "run": Run}
#: optional sections: written to TOML and dicts only when not empty
OPTIONAL_SECTIONS = {"irregularities": Irregularities, "vehicle": Vehicle}


def read_config(path) -> dict:
    """The model description of a TOML file as a nested dict ``{section: {field: value}}``.

    Relative file paths in ``[irregularities]`` are made relative to the file's folder
    (:meth:`Irregularities.resolve_paths`), so the table can be merged with others
    (:func:`merge_layers`) and built anywhere.  Nothing is validated here.

    Parameters
    ----------
    path : str or Path

    Raises
    ------
    ConfigError
        The file does not exist or is not valid TOML.
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"config file {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise ConfigError(f"config file {str(path)!r} is a folder") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config file {str(path)!r} is not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"config file {str(path)!r} is not a text file (not UTF-8 at byte "
                          f"{exc.start}); give a TOML file") from None
    if "irregularities" in data:
        data["irregularities"] = Irregularities.resolve_paths(data["irregularities"], path.parent)
    return data


#: named starting points of a model: ``{name: {section: {field: value}}}`` under a config's
#: own tables (``preset = "paper"`` at the top of a config, ``--preset`` on the command line,
#: :meth:`Model.paper`).  ``default``: the defaults, right by default (the time-preserving
#: mapping of the flat, :mod:`wheelrail.model.flats`); ``paper``: the paper's settings exactly
#: (its mapping of the flat onto the reduced wheel; every other default is the paper's).
PRESETS = {
    "default": {},
    "paper": {"flat": {"mapping": "paper"}},
}


def apply_preset(data: dict) -> dict:
    """A config table with its ``preset`` key (if any) replaced by the preset's values,
    beneath the table's own (a new dict; nothing validated).

    Parameters
    ----------
    data : dict
        ``{"preset": name, section: {field: value}}``; without ``preset`` it is returned
        as it is.

    Raises
    ------
    ConfigError
        The preset is not one of :data:`PRESETS`.
    """
    if not isinstance(data, dict) or "preset" not in data:
        return data
    name = data["preset"]
    if not isinstance(name, str) or name not in PRESETS:
        raise ConfigError(f"preset = {name!r}: not one of {list(PRESETS)}", field="preset")
    out = copy.deepcopy(PRESETS[name])
    for key, value in data.items():
        if key == "preset":
            continue
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = {**out[key], **value}
        else:
            out[key] = value
    return out


def merge_layers(config=None, overrides=None) -> dict:
    """A config table with overrides of single fields applied (a new dict; nothing validated).

    What is in neither stays out: :meth:`Model.from_dict` fills in the defaults.

    Parameters
    ----------
    config : dict, optional
        ``{section: {field: value}}`` (e.g. :func:`read_config`).
    overrides : dict, optional
        ``{"section.field": value}``; a longer dotted key reaches into a table of the
        optional section (``"irregularities.out_of_roundness.harmonics"``).

    Raises
    ------
    ConfigError
        A key is not dotted, or names no section or no field of its section (the message
        lists the valid ones; the error's ``field`` is the key).
    """
    data = copy.deepcopy(config) if config else {}
    if not isinstance(data, dict):
        raise ConfigError(f"model description must be a table, got {type(data).__name__}")
    data = apply_preset(data)
    every = {**SECTIONS, **OPTIONAL_SECTIONS}
    for key, value in (overrides or {}).items():
        parts = str(key).split(".")
        if len(parts) < 2 or not all(p.strip() for p in parts):
            raise ConfigError(f"{key!r} is not a key SECTION.FIELD; valid sections: {list(every)}",
                              field=key)
        section, name = parts[0], parts[1]
        if section not in every:
            raise ConfigError(f"unknown section {section!r} in {key!r}; valid sections: "
                              f"{list(every)}", field=key)
        valid = sorted(f.name for f in dataclasses.fields(every[section]) if f.init)
        if name not in valid:
            raise ConfigError(f"unknown key {name!r} in [{section}]; valid keys: {valid}",
                              field=key)
        node = data.setdefault(section, {})
        for part in parts[1:-1]:
            if not isinstance(node, dict):
                break
            node = node.setdefault(part, {})
        if not isinstance(node, dict):
            raise ConfigError(f"[{'.'.join(parts[:-1])}] must be a table to set {key!r}", field=key)
        node[parts[-1]] = value
    return data


def field_metadata(key: str):
    """The metadata (unit, valid range, plausibility band) of the field ``section.field``
    of one of the five sections, and its name ``Class.field``; None for another key.

    Parameters
    ----------
    key : str
        A dotted key, e.g. ``"track.pad_stiffness"``.

    Returns
    -------
    (str, mapping) or None
    """
    section, _, name = str(key).partition(".")
    cls = SECTIONS.get(section)
    if cls is None:
        return None
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f"{cls.__name__}.{name}", f.metadata
    return None


def field_key(field: str) -> str | None:
    """The dotted key ``section.field`` of a parameter named ``Class.field`` (as in
    :attr:`ParameterError.field`), e.g. ``"Run.speed"`` -> ``"run.speed"``; None when the
    class is not a section of :class:`Model`.

    Parameters
    ----------
    field : str
    """
    cls, _, name = str(field).partition(".")
    for section, sec_cls in SECTIONS.items():
        if sec_cls.__name__ == cls and name:
            return f"{section}.{name}"
    return None
