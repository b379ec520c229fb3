"""The run plan: where a run starts, its time step and positions, what it covers, and every check before heavy work."""

__all__: list[str] = []
