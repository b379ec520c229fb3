"""wheelrail: fast time-domain simulation of vertical wheel/rail interaction.

Data flow, one way::

    parameters       Model = Wheel, Track, Contact, Flat, Run, Irregularities
                     (parameters, flats, irregularities/, validation)
    subsystems       the 2-DOF wheel (wheel), the finite-element track (track), the contact
                     models: Winkler bedding, Hertz springs, elastic half-space (contact),
                     the track's moving Green's functions (greens)
    checks           where a run starts and what it covers (timeline, coverage), every
                     check before heavy work and the kernels' status (checks)
    assembly         Model (+ Green's functions, roughness) -> kernel records (assembly)
    kernels          numba time stepping on plain arrays (core/): fast Green's-function
                     kernel and the direct finite-element kernel, one gap function, one
                     contact solve
    solvers          simulate (solver: fast), simulate_direct (direct: verification),
                     verify (verify: both, compared)
    results          labelled xarray Datasets, summary (results), force spectra (spectra)
    studies          parameter studies over a grid, resumable, local or Dask (studies/)
    figures          plotting (plotting) and the paper's figures (figures)
    command line     wheelrail run | verify | sweep | figure (cli/)

The numba kernels import nothing from the rest of the package, and no module imports from
a layer after its own (``tests/test_architecture.py`` holds the layers and checks it).  All
quantities are SI.
"""

import importlib

from . import kernel_cache as _kernel_cache
from ._version import __version__
from .errors import ConfigError, NumericalInstabilityError, ParameterError, StudyError, WheelrailError

_kernel_cache.refresh()          # numba's cached kernels match the kernel sources

#: public name -> the module that defines it.  The modules are imported on first use
#: (PEP 562), so that ``import wheelrail.cli`` -- ``wheelrail --version``, ``--help`` -- loads
#: neither numba nor xarray; ``import wheelrail.results.dataset`` (or any call of the API that makes
#: a result) registers the ``ds.wheelrail`` accessor of xarray Datasets.
_LAZY = {
    "Limits": "plan.resources",
    "MovingGreens": "track.greens", "moving_greens": "track.greens",
    "Contact": "model.parameters", "ContactModel": "model.parameters", "Flat": "model.parameters",
    "FlatKind": "model.parameters", "FlatMapping": "model.parameters",
    "Model": "model.parameters", "Run": "model.parameters", "Track": "model.parameters", "Wheel": "model.parameters",
    "new_flat_length": "model.parameters",
    "summary": "results.dataset",
    "simulate_direct": "solvers.direct",
    "simulate": "solvers.fast",
    "envelopes": "studies", "sweep": "studies",
    "verify": "solvers.verification",
}

__all__ = [
    "Model", "Wheel", "Track", "Contact", "ContactModel", "Flat", "FlatKind", "FlatMapping",
    "Run", "new_flat_length",
    "simulate", "simulate_direct", "verify", "summary", "sweep", "envelopes", "moving_greens", "MovingGreens",
    "WheelrailError", "ParameterError", "ConfigError", "NumericalInstabilityError", "StudyError",
    "Limits", "__version__",
]


def __getattr__(name):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'wheelrail' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
