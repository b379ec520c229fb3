"""Compiling a kernel ahead of its timed call, so that run times exclude numba's compilation.

numba compiles a ``@njit`` function for the types of its arguments on the first call in a
process (or loads that compilation from its disk cache, ``cache=True``).  The solvers call
:func:`ensure_compiled` before they start the clock, so ``wall_time_s`` is the time stepping
alone and the compilation is reported on its own (``compile_time_s``).  A compilation that
numba's disk cache does not hold is announced first (``before_compile``): the first run
pauses for it.
"""

from __future__ import annotations

import time

__all__ = ["ensure_compiled", "in_disk_cache"]


def in_disk_cache(kernel, sig=None) -> bool | None:
    """Whether numba's disk cache holds a compilation of ``kernel`` for the types ``sig``
    (None: for any types) that it would load (made from the same source file; None when
    that cannot be told).

    Parameters
    ----------
    kernel : numba Dispatcher
    sig : tuple of numba types, optional
    """
    try:
        cache = kernel._cache
        index = cache._cache_file._load_index()
        if sig is None:
            return bool(index)
        return cache._index_key(sig, kernel.targetctx.codegen()) in index
    except Exception:                      # numba's internals moved, or no cache: unknown
        return None


def ensure_compiled(kernel, args, before_compile=None) -> float:
    """Compile ``kernel`` for the types of ``args`` unless it is compiled for them already.

    Parameters
    ----------
    kernel : numba Dispatcher
        An ``@njit`` function (with ``NUMBA_DISABLE_JIT=1`` a plain function: nothing to do).
    args : tuple
        The arguments of the call that follows (their types select the compilation).
    before_compile : callable, optional
        Called with the kernel's name before a compilation that numba's disk cache does not
        hold (not before loading one from it).

    Returns
    -------
    float, s
        Time spent compiling or loading the compilation from numba's disk cache; 0.0 when
        the kernel was compiled for these types already (or is not jitted).
    """
    if not hasattr(kernel, "compile") or not hasattr(kernel, "typeof_pyval"):
        return 0.0
    sig = tuple(kernel.typeof_pyval(a) for a in args)
    if sig in kernel.overloads:
        return 0.0
    if before_compile is not None and in_disk_cache(kernel, sig) is False:
        before_compile(getattr(kernel, "__name__", "kernel"))
    t0 = time.perf_counter()
    kernel.compile(sig)
    return time.perf_counter() - t0
