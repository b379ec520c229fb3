"""Compiling a kernel ahead of its timed call, so that run times exclude numba's compilation.

numba compiles a ``@njit`` function for the types of its arguments on the first call in a
process (or loads that compilation from its disk cache, ``cache=True``).  The solvers call
:func:`ensure_compiled` before they start the clock, so ``wall_time_s`` is the time stepping
alone and the compilation is reported on its own (``compile_time_s``).
"""

from __future__ import annotations

import time

__all__ = ["ensure_compiled"]


def ensure_compiled(kernel, args) -> float:
    """Compile ``kernel`` for the types of ``args`` unless it is compiled for them already.

    Parameters
    ----------
    kernel : numba Dispatcher
        An ``@njit`` function (with ``NUMBA_DISABLE_JIT=1`` a plain function: nothing to do).
    args : tuple
        The arguments of the call that follows (their types select the compilation).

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
    t0 = time.perf_counter()
    kernel.compile(sig)
    return time.perf_counter() - t0
