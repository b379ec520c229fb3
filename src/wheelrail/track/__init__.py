"""The track as a linear system: the finite-element rail on discrete supports, its moving Green's functions and the loads on pads, sleepers and ballast."""

__all__: list[str] = []
