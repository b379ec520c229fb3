"""The wheel as a linear system: the 2-DOF wheel's Green's function and receptance."""

__all__: list[str] = []
