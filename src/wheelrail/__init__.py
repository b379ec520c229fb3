"""wheelrail: fast time-domain simulation of vertical wheel/rail interaction.

The sub-packages are the pipeline, in the order the data flows::

    model/       Model = Wheel, Track, Contact, Flat, Run, Irregularities: frozen
                 dataclasses with units and valid ranges, presets, the TOML file
    wheel/       the 2-DOF wheel as a linear system (Green's function, receptance)
    track/       the finite-element track, its moving Green's functions (over the offset
                 between observed point and load) and the loads on the track
    contact/     one class per contact model (Winkler bedding, Hertz springs, elastic
                 half-space), what each supports, the contact window's rule
    plan/        the run plan, computed once (start, time step, positions, window), every
                 check before heavy work, the memory and time a run needs
    assembly/    Model + plan + Green's functions -> the kernels' records
    core/        numba kernels on plain arrays and named records: the fast
                 Green's-function kernel, the direct finite-element kernel, the contact
                 models' kernels behind one interface
    solvers/     simulate (fast), simulate_direct (direct), the start strategies
                 (steady, static), the periodic steady state, verify (both compared)
    results/     labelled xarray Datasets, summary, force spectra, plots
    studies/     parameter studies: Study, Store, Backend (local or Dask), Progress
    figures/     the paper's figures, each a FigureResult(figure, findings)
    cli/         wheelrail run | verify | sweep | figure | config

The numba kernels import nothing from the rest of the package, and no module imports from
a folder after its own (``tests/test_architecture.py`` holds the order and checks it).  All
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
    "Vehicle": "model.parameters",
    "new_flat_length": "model.parameters",
    "summary": "results.dataset",
    "simulate_direct": "solvers.direct",
    "simulate": "solvers.fast",
    "envelopes": "studies", "sweep": "studies",
    "verify": "solvers.verification",
}

__all__ = [
    "Model", "Wheel", "Track", "Contact", "ContactModel", "Flat", "FlatKind", "FlatMapping",
    "Run", "Vehicle", "new_flat_length",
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
