"""Checked ``.npz`` files of the disk caches: written atomically with their key and a checksum.

The one writer and reader of the caches of the Green's-function tables
(:mod:`wheelrail.track.greens`), the point tables (:mod:`wheelrail.track.loads`) and the
steady states (:mod:`wheelrail.solvers.steady`); a file is never unpickled, and one whose key
or checksum does not match is not used.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["cache_dir", "key_hash", "save_checked", "load_checked"]


def cache_dir() -> Path:
    """Cache folder: ``$WHEELRAIL_CACHE``, else ``~/.cache/wheelrail``."""
    env = os.environ.get("WHEELRAIL_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "wheelrail"


def key_hash(key: dict) -> str:
    """A short hash of a cache key (the file name of its cache entry)."""
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:32]


def _checksum(*arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def save_checked(path, key: dict, arrays: dict) -> None:
    """Write ``arrays`` to an ``.npz`` file atomically, with ``key`` (as JSON) and a checksum.

    The one writer of the disk caches (Green's functions, steady states); read back with
    :func:`load_checked`.

    Parameters
    ----------
    path : str or Path
    key : dict
        What the arrays were computed for.
    arrays : dict of str to ndarray
        In the order :func:`load_checked` is given their names.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    checksum = _checksum(*arrays.values())
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp.npz")
    os.close(fd)
    try:
        np.savez(tmp, key=np.array(json.dumps(key, sort_keys=True)),
                 checksum=np.array(checksum), **arrays)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def load_checked(path, names, key: dict | None = None):
    """The stored key and arrays of a file of :func:`save_checked`, or None.

    None when the file cannot be read, its checksum fails, or (with ``key``) its stored key
    differs.  Never unpickles.

    Parameters
    ----------
    path : str or Path
    names : sequence of str
        The arrays to read, in the order they were written.
    key : dict, optional

    Returns
    -------
    (dict, dict of str to ndarray) or None
    """
    try:
        with np.load(path, allow_pickle=False) as z:
            stored = json.loads(str(z["key"]))
            if key is not None and stored != key:
                return None
            arrays = {n: np.array(z[n]) for n in names}
            if str(z["checksum"]) != _checksum(*(arrays[n] for n in names)):
                return None
    except Exception:
        return None
    return stored, arrays
