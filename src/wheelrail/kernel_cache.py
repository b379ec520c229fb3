"""Keeping numba's disk cache of the kernels true to their sources.

numba caches a compiled ``@njit(cache=True)`` function and checks only the source file that
defines it.  The time-stepping kernels (:mod:`wheelrail.core.stepping`,
:mod:`wheelrail.core.direct`) inline functions of other kernel modules (the contact models
of :mod:`wheelrail.core.contact_models`, the profile, the roughness): after an edit of one of
those alone, numba would load the old compiled kernel.  :func:`refresh` therefore keeps a
hash of all kernel sources beside the cache and removes the cached compilations when it
changes; the package calls it once on import, before any kernel runs.  Only the cache in
the package's own ``core/__pycache__`` is managed (where numba writes when it may); a
read-only installation is not edited in place.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

__all__ = ["refresh", "sources_hash", "STAMP"]

#: the file beside numba's cache that holds the hash of the kernel sources it was made from
STAMP = "kernel-sources.sha256"


def sources_hash(core_dir: Path) -> str:
    """SHA-256 of the kernel modules' sources (``*.py`` of ``core_dir``, by name).

    Parameters
    ----------
    core_dir : Path
    """
    h = hashlib.sha256()
    for path in sorted(Path(core_dir).glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def refresh(core_dir: Path | None = None) -> bool:
    """Remove numba's cached kernels if they were made from other kernel sources.

    Parameters
    ----------
    core_dir : Path, optional
        The kernels' folder (default: this package's ``core``).

    Returns
    -------
    bool
        True when cached compilations were removed.
    """
    core_dir = Path(__file__).resolve().parent / "core" if core_dir is None else Path(core_dir)
    cache = core_dir / "__pycache__"
    try:
        digest = sources_hash(core_dir)
        stamp = cache / STAMP
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return False
        if not cache.is_dir():
            if not os.access(core_dir, os.W_OK):
                return False
            cache.mkdir(exist_ok=True)      # nothing cached yet: the stamp for what comes
        if not os.access(cache, os.W_OK):
            return False
        stale = [p for p in cache.iterdir() if p.suffix in (".nbi", ".nbc")]
        for p in stale:
            try:
                p.unlink()
            except FileNotFoundError:        # another process removed it first
                pass
        tmp = cache / f"{STAMP}.{os.getpid()}.tmp"
        tmp.write_text(digest + "\n")
        os.replace(tmp, stamp)
        return bool(stale)
    except OSError:
        return False
