"""wheelrail: fast time-domain simulation of vertical wheel/rail interaction.

Data flow, one way::

    parameters       Model = Wheel, Track, Contact, Flat, Run, Irregularities
                     (parameters, flats, irregularities/, validation)
    subsystems       the 2-DOF wheel (wheel), the finite-element track (track), the Winkler
                     bedding (contact), the track's moving Green's functions (greens)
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

from ._version import __version__
from .assembly import Limits
from .errors import ConfigError, NumericalInstabilityError, ParameterError, StudyError, WheelrailError
from .greens import MovingGreens, moving_greens
from .parameters import Contact, Flat, FlatKind, Model, Run, Track, Wheel, new_flat_length
from .results import summary
from .direct import simulate_direct
from .solver import simulate
from .studies import envelopes, sweep
from .verify import verify

__all__ = [
    "Model", "Wheel", "Track", "Contact", "Flat", "FlatKind", "Run", "new_flat_length",
    "simulate", "simulate_direct", "verify", "summary", "sweep", "envelopes", "moving_greens", "MovingGreens",
    "WheelrailError", "ParameterError", "ConfigError", "NumericalInstabilityError", "StudyError",
    "Limits", "__version__",
]
