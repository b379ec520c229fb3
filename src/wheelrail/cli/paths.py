"""The paths of the files a command reads and writes, checked before any work.

:func:`check_output` (and :func:`check_outputs` for several) checks an output path: its
folder exists and is writable, its extension is one the writer supports (:data:`NETCDF`,
:data:`FIGURE`, :data:`TOML`); :func:`check_input` checks that an input file can be read.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import ParameterError

__all__ = ["check_output", "check_outputs", "check_input", "NETCDF", "FIGURE", "TOML"]

#: the extensions of the outputs each writer supports
NETCDF = (".nc",)
FIGURE = (".png", ".pdf", ".svg")
TOML = (".toml",)


def check_output(path, option: str, suffixes, *, force=None, overwrite=None):
    """Check an output path before any work; returns it as a Path (None stays None).

    The folder must exist and be writable, the path must not be a folder and its extension
    must be one that the writer supports.

    Parameters
    ----------
    path : str or None
        The path as typed.
    option : str
        The option (or argument) that gave it, for the message.
    suffixes : tuple of str
        The extensions the writer supports (:data:`NETCDF`, :data:`FIGURE`, :data:`TOML`).
    force : bool, optional
        When not None: an existing file is an error unless ``force`` (``--force``).
    overwrite : bool, optional
        When not None: an existing file is an error unless ``overwrite`` (``--overwrite``).

    Raises
    ------
    ParameterError
        What is wrong with the path.
    """
    if path is None:
        return None
    text = str(path)
    if not text.strip():
        raise ParameterError(f"{option} {text!r}: give a file name")
    p = Path(text)                     # as the writer takes it (no ~ expansion)
    if p.is_dir():
        raise ParameterError(f"{option} {text}: is a folder; give a file name in it, e.g. "
                             f"{p / ('result' + suffixes[0])}")
    if p.suffix.lower() not in suffixes:
        raise ParameterError(f"{option} {text}: the extension {p.suffix or '(none)'!r} is not "
                             f"supported; give a file ending in {' or '.join(suffixes)}")
    folder = p.parent
    if not folder.exists():
        raise ParameterError(f"{option} {text}: folder {str(folder)!r} does not exist")
    if not folder.is_dir():
        raise ParameterError(f"{option} {text}: {str(folder)!r} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ParameterError(f"{option} {text}: folder {str(folder)!r} is not writable")
    if p.exists() and not os.access(p, os.W_OK):
        raise ParameterError(f"{option} {text}: the file exists and is not writable")
    if force is not None and p.exists() and not force:
        raise ParameterError(f"{option} {text}: the file exists; give --force to overwrite it")
    if overwrite is not None and os.path.lexists(p) and not overwrite:
        raise ParameterError(f"{option} {text}: the file exists; give --overwrite to replace "
                             f"it, or another file")
    return p


def check_outputs(*specs, overwrite=None) -> None:
    """:func:`check_output` of every ``(path, option, suffixes)``, and no file given twice.

    Parameters
    ----------
    *specs : tuple (path or None, option, suffixes)
    overwrite : bool, optional
        When not None: an existing file is an error unless ``overwrite`` (``--overwrite``).
    """
    seen = {}
    for path, option, suffixes in specs:
        p = check_output(path, option, suffixes, overwrite=overwrite)
        if p is None:
            continue
        key = os.path.abspath(p)
        if key in seen:
            raise ParameterError(f"{seen[key]} and {option} name the same file {str(path)!r}; "
                                 f"give each output its own file")
        seen[key] = option


def check_input(path, option: str):
    """Check an input file before any work: it exists, is a file and can be read.

    Parameters
    ----------
    path : str or None
    option : str

    Raises
    ------
    ParameterError
        What is wrong with the path.
    """
    if path is None:
        return None
    p = Path(str(path))
    if not p.exists():
        raise ParameterError(f"{option} {path}: the file does not exist")
    if p.is_dir():
        raise ParameterError(f"{option} {path}: is a folder, not a file")
    if not os.access(p, os.R_OK):
        raise ParameterError(f"{option} {path}: the file cannot be read (permission denied)")
    return p
