"""Exceptions raised by wheelrail."""

__all__ = ["WheelrailError", "ParameterError", "NumericalInstabilityError", "ConfigError", "StudyError"]


class WheelrailError(Exception):
    """Base class of all errors raised on purpose by wheelrail."""


class ParameterError(WheelrailError, ValueError):
    """A model parameter is outside its valid range.

    The message names the parameter, its value and the valid range.
    """


class ConfigError(WheelrailError, ValueError):
    """A configuration file cannot be read (syntax, unknown key, wrong type)."""


class NumericalInstabilityError(WheelrailError, RuntimeError):
    """The time stepping diverged; the message suggests the fix."""


class StudyError(WheelrailError, RuntimeError):
    """A parameter study cannot be completed: a worker process died, a task was cancelled,
    the study's Green's functions cannot be read back, or runs are missing.

    The runs finished so far are kept in the study's sidecar file (with ``out``); running the
    study again resumes it.
    """
