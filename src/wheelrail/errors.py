"""Exceptions raised by wheelrail, its warnings, and where a warning points."""

import os
import sys

__all__ = ["WheelrailError", "ParameterError", "NumericalInstabilityError", "ConfigError", "StudyError",
           "WheelrailWarning", "ImplausibleValueWarning", "user_stacklevel"]

#: the package's folder: frames in it are the library's, not the user's
_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__)) + os.sep


def user_stacklevel() -> int:
    """The ``stacklevel`` for :func:`warnings.warn` that names the first caller outside
    wheelrail, however deep in the package the warning is raised: a user sees the line of
    their script (``simulate(model)``), not a line of the library.

    Called in the argument list of the ``warnings.warn`` call:
    ``warnings.warn(text, WheelrailWarning, stacklevel=user_stacklevel())``.
    """
    frame, level = sys._getframe(1), 1           # the function that warns: stacklevel 1
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(_PACKAGE_DIR):
        frame, level = frame.f_back, level + 1
    return level


class WheelrailError(Exception):
    """Base class of all errors raised on purpose by wheelrail.

    Errors about one parameter say which, so that a caller that knows where the value came
    from (the command line: which option, typed how) can restate the message in its terms.

    Parameters
    ----------
    message : str
        The full message, in SI units and the library's field names.
    field : str, optional
        The parameter the error is about: ``Class.field`` (``"Run.speed"``) for a value out
        of range, or a dotted key ``section.field`` (``"run.speeed"``) for a key that names
        no field.
    reason : str, optional
        What is wrong, without the value and the valid range (None: the value lies outside
        the valid range).
    valid : tuple (lo, hi, lo_open, hi_open, unit), optional
        The valid range in SI ``unit``.

    Attributes
    ----------
    field, reason, valid
        As given.
    """

    def __init__(self, message="", *, field=None, reason=None, valid=None):
        super().__init__(message)
        self.field = field
        self.reason = reason
        self.valid = valid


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


class WheelrailWarning(UserWarning):
    """Something in the input has no effect or was adjusted, e.g. a rail joint outside the
    stretch of track that the run goes over."""


class ImplausibleValueWarning(WheelrailWarning):
    """A value inside its valid range but far outside what rail vehicles and tracks have (its
    field's plausibility band): most likely a unit slip, which the message names ("did you
    mean 120 MN/m?").

    Parameters
    ----------
    message : str
    field : str, optional
        The field, ``Class.field``.
    value : number, optional
        Its value in the field's SI unit.
    metadata : mapping, optional
        The field's metadata (with its ``band``), so that a caller that knows how the value
        was typed can restate the slip in those units
        (:func:`wheelrail.model.validation.slip_message`).

    Attributes
    ----------
    field, value, metadata
        As given.
    """

    def __init__(self, message="", *, field=None, value=None, metadata=None):
        super().__init__(message)
        self.field = field
        self.value = value
        self.metadata = metadata
