"""Keeping numba's disk cache of the kernels true to their sources.

numba caches a compiled ``@njit(cache=True)`` function and checks only the source file that
defines it.  The time-stepping kernels (:mod:`wheelrail.core.stepping`,
:mod:`wheelrail.core.direct`) inline functions of other kernel modules (the contact models
of :mod:`wheelrail.core.contact_models`, the profile, the roughness): after an edit of one of
those alone, numba would load the old compiled kernel.  :func:`refresh` therefore keeps a
hash of all kernel sources beside the cache and removes the cached compilations when it
changes; the package calls it once on import, before any kernel runs.

Every folder numba may cache the kernels in is managed (:func:`cache_dirs`, the order of
numba's cache locators): ``$NUMBA_CACHE_DIR/<core>_<sha1 of its path>`` when that variable
is set, the package's own ``core/__pycache__``, and the user-wide cache
(``~/.cache/numba/<core>_<sha1>``, where numba writes when the package is read-only).  A
folder that cannot be written is not edited.  A cache file that is cut short or damaged (a
full disk, a kill while copying) is removed too, so that numba compiles the kernel again
instead of failing to unpickle it; the check walks the pickle's opcodes
(:mod:`pickletools`) and builds nothing, so it imports neither numba nor the kernels.
"""

from __future__ import annotations

import hashlib
import io
import os
import pickletools
import sys
from pathlib import Path

__all__ = ["refresh", "sources_hash", "cache_dirs", "damaged", "STAMP"]

#: the file beside numba's cache that holds the hash of the kernel sources it was made from
#: (first line) and the cache files found whole (``name size:mtime_ns``, not read again)
STAMP = "kernel-sources.sha256"

#: numba's cache files: the index of a function's compilations and each compilation
_CACHE_SUFFIXES = (".nbi", ".nbc")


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


def _subpath(folder: str) -> str:
    """numba's name of the cache folder of the sources in ``folder`` inside a cache root
    (``_CacheLocator.get_suitable_cache_subpath``: the folder's name and the SHA-1 of its
    absolute path)."""
    folder = os.path.abspath(folder)
    return "_".join([os.path.split(folder)[-1], hashlib.sha1(folder.encode()).hexdigest()])


def _user_wide_root() -> Path:
    """numba's user-wide cache root (``appdirs.user_cache_dir("numba")``)."""
    if sys.platform == "win32":
        base = os.environ.get("LOCALAPPDATA") or os.path.expanduser("~\\AppData\\Local")
        return Path(base) / "numba" / "Cache"
    if sys.platform == "darwin":
        return Path(os.path.expanduser("~/Library/Caches")) / "numba"
    return Path(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache")) / "numba"


def cache_dirs(core_dir: Path) -> list:
    """The folders [paths] numba may keep the compiled kernels of ``core_dir`` in, in the
    order numba picks them: ``$NUMBA_CACHE_DIR/<name>_<sha1>`` (when the variable is set),
    ``core_dir/__pycache__`` and the user-wide cache ``~/.cache/numba/<name>_<sha1>``.

    Parameters
    ----------
    core_dir : Path
        The kernels' folder as the modules are imported from it (numba hashes that path).
    """
    folders = []
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        folders.append(Path(user) / _subpath(str(core_dir)))
    folders.append(Path(core_dir) / "__pycache__")
    folders.append(_user_wide_root() / _subpath(str(core_dir)))
    return folders


def damaged(path: Path) -> bool:
    """Whether numba's cache file ``path`` is not whole pickles (cut short or garbled).

    An index (``.nbi``) is two pickles, a compilation (``.nbc``) one; their opcodes are
    walked to the end, and nothing is built.

    Parameters
    ----------
    path : Path
    """
    try:
        data = Path(path).read_bytes()
    except OSError:
        return False                       # gone or unreadable: numba does not read it
    f = io.BytesIO(data)
    try:
        for _ in range(2 if Path(path).suffix == ".nbi" else 1):
            for _op in pickletools.genops(f):
                pass
    except Exception:                      # ValueError (truncated, unknown opcode), ...
        return True
    return f.tell() != len(data)           # bytes after the last pickle


def _remove(paths) -> int:
    n = 0
    for p in paths:
        try:
            p.unlink()
            n += 1
        except FileNotFoundError:          # another process removed it first
            pass
    return n


def _refresh_folder(cache: Path, digest: str, create: bool) -> bool:
    """:func:`refresh` of one cache folder; True when cached files were removed."""
    if not cache.is_dir():
        if not create:
            return False
        parent = cache.parent
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not os.access(parent, os.W_OK):
            return False
        cache.mkdir(parents=True, exist_ok=True)   # nothing cached yet: the stamp for what comes
    if not os.access(cache, os.W_OK):
        return False
    files = [p for p in cache.iterdir() if p.suffix in _CACHE_SUFFIXES]
    stamp = cache / STAMP
    lines = stamp.read_text().splitlines() if stamp.is_file() else []
    fresh = bool(lines) and lines[0].strip() == digest
    if not fresh:
        removed, checked = _remove(files), {}
    else:                                  # files checked before (same size and time) pass
        known = dict(line.rsplit(" ", 1) for line in lines[1:] if " " in line)
        checked, bad = {}, []
        for p in files:
            try:
                st = p.stat()
            except FileNotFoundError:
                continue
            sig = f"{st.st_size}:{st.st_mtime_ns}"
            if known.get(p.name) != sig and damaged(p):
                bad.append(p)
            else:
                checked[p.name] = sig
        removed = _remove(bad)
        if checked == known:
            return removed > 0
    tmp = cache / f"{STAMP}.{os.getpid()}.tmp"
    tmp.write_text("".join([digest + "\n"] + [f"{n} {v}\n" for n, v in sorted(checked.items())]))
    os.replace(tmp, stamp)
    return removed > 0


def refresh(core_dir: Path | None = None) -> bool:
    """Remove numba's cached kernels that were made from other kernel sources, or that are
    damaged, in every folder of :func:`cache_dirs`.

    Parameters
    ----------
    core_dir : Path, optional
        The kernels' folder (default: this package's ``core``, as imported and resolved).

    Returns
    -------
    bool
        True when cached compilations were removed.
    """
    if core_dir is None:
        here = Path(os.path.abspath(__file__)).parent / "core"
        cores = [here, here.resolve()]
    else:
        cores = [Path(core_dir)]
    try:
        digest = sources_hash(cores[0])
    except OSError:
        return False
    folders = []
    for core in cores:
        folders += [f for f in cache_dirs(core) if f not in folders]
    # the folder numba writes to first and the package's own are made (with their stamp)
    # when missing; the others matter only when they hold a cache already
    made = {folders[0], *(core / "__pycache__" for core in cores)}
    removed = False
    for folder in folders:
        try:
            removed |= _refresh_folder(folder, digest, create=folder in made)
        except OSError:
            pass
    return removed
