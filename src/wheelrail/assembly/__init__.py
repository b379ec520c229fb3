"""Assembly: a Model (with Green's functions and roughness) becomes the kernels' records."""

__all__: list[str] = []
