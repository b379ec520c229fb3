"""The version of wheelrail (a leaf module: it imports nothing from the package)."""

__all__ = ["__version__"]

__version__ = "0.1.0"
