"""The solvers: the steady start, the fast Green's-function solver, the direct finite-element solver and their cross-verification."""

__all__: list[str] = []
