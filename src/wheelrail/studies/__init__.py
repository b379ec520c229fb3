"""Parameter studies: many simulations over a grid, in parallel, resumable.

:func:`sweep` runs :func:`wheelrail.simulate` for every combination of flat type, flat depth,
train speed and impact position and returns, per run, the maximum and minimum contact force,
whether contact was lost and where the maximum occurred, as an xarray Dataset with the
dimensions (flat, depth, speed, position).  :func:`envelopes` reduces a study over the impact
positions (the paper's Figures 6 and 9).

Data flow::

    grid (StudyGrid) -> one Green's-function integration for all speeds (moving_greens)
      -> batches of runs at one speed -> serial / process pool / Dask cluster
      -> each finished batch appended to the sidecar file -> Dataset -> NetCDF

Execution
---------
* serial (``workers=1``), in this process;
* a local process pool (default, one process per core): the numba kernels hold the GIL, so
  threads would not help.  The Green's functions of each speed are written once to a
  temporary file that a worker reads at most once (tasks carry only the file name);
* a Dask distributed cluster (``client=`` or ``scheduler="tcp://HOST:PORT"``): the Green's
  functions of each speed are scattered once to the workers; tasks refer to them.

All three give bit-identical numbers: each run is the same deterministic computation on the
same arrays.

Resuming
--------
With ``out``, every finished batch is appended (and flushed) to a sidecar file next to
``out``, named after a hash of the full grid and the model (:func:`sidecar_path`).  An
interrupted study (Ctrl-C, a killed process, a lost worker) run again with the same arguments
computes only the runs missing from the sidecar; a study with different arguments has a
different hash and never reads another's results.  When the study is complete it is written
to ``out`` (with the hash in its attributes) and the sidecar is removed; running it again
then only reads ``out``.

Sidecar format: JSON lines.  The first line is the header
``{"wheelrail_sweep": STUDY_SCHEMA, "key": KEY, "shape": [...]}``; every further line is one
run, ``{"i": [flat, depth, speed, position], "r": [max_force, min_force, loss_of_contact,
x_max_force]}`` (indices into the grid; N, N, 0/1, m).  A line without its newline (a write
cut short) is ignored.

Modules (each imports only from those above it)
-----------------------------------------------
* :mod:`~wheelrail.studies.grid`: :class:`StudyGrid`, :func:`make_grid`, the study key;
* :mod:`~wheelrail.studies.store`: the sidecar, the result arrays, the Dataset, NetCDF;
* :mod:`~wheelrail.studies.progress`: :class:`ProgressBar` and the other progress reporters;
* :mod:`~wheelrail.studies.backends`: :class:`Backend`, serial / process pool / Dask;
* :mod:`~wheelrail.studies.sweep`: :func:`sweep`;
* :mod:`~wheelrail.studies.envelopes`: :func:`envelopes`, :func:`envelope_table`.
"""

from .grid import STUDY_SCHEMA, StudyGrid, make_grid
from .store import RESULT_VARIABLES, read_sidecar, sidecar_path
from .progress import ProgressBar
from .backends import Backend
from .sweep import sweep
from .envelopes import envelope_table, envelopes

__all__ = [
    "Backend",
    "StudyGrid",
    "ProgressBar",
    "sweep",
    "envelopes",
    "envelope_table",
    "make_grid",
    "sidecar_path",
    "read_sidecar",
    "STUDY_SCHEMA",
    "RESULT_VARIABLES",
]
