"""The model's parameters: frozen dataclasses with units and valid ranges, flats, irregularities, presets."""

__all__: list[str] = []
