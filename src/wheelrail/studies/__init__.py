"""Parameter studies: many simulations over a grid, in parallel, resumable.

:func:`sweep` runs :func:`wheelrail.simulate` for every combination of flat type, flat depth,
train speed, impact position and the values of any further model fields (``vary``, e.g.
``{"track.pad_stiffness": [60e6, 120e6, 240e6]}``) and returns, per run, the maximum and
minimum contact force, whether contact was lost and where the maximum occurred, as an xarray
Dataset with the dimensions (flat, depth, speed, position, *vary).  :func:`envelopes` reduces
a study over the impact positions (the paper's Figures 6 and 9).

Data flow::

    grid (StudyGrid) -> one Green's-function integration for all speeds per track variant
      (moving_greens; shared by the wheel, contact and run variants)
      -> batches of runs sharing one table -> serial / process pool / Dask cluster
      -> each finished batch appended to the sidecar file -> Dataset -> NetCDF

Execution
---------
* serial (``workers=1``), in this process;
* a local process pool (default, one process per core): the numba kernels hold the GIL, so
  threads would not help.  The Green's functions of each speed (and track variant) are
  written once to a temporary file that a worker reads at most once (tasks carry only the
  file name and the runs' values);
* a Dask distributed cluster (``client=`` or ``scheduler="tcp://HOST:PORT"``): the Green's
  functions of each speed (and track variant) are scattered once to the workers; tasks refer
  to them.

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

The study's hash covers the varied keys and values too (the base model's values of the
varied fields do not count: the grid sets them).

Sidecar format (``STUDY_SCHEMA`` 2): JSON lines.  The first line is the header
``{"wheelrail_sweep": STUDY_SCHEMA, "key": KEY, "shape": [...], "dims": [...]}``; every
further line is one run, ``{"i": [flat, depth, speed, position, *vary], "r": [max_force,
min_force, loss_of_contact, x_max_force]}`` (indices into the grid, one per dimension; N, N,
0/1, m).  A line without its newline (a write cut short) is ignored, and so is a sidecar of
another schema (schema 1 had no varied indices).

Modules (each imports only from those above it)
-----------------------------------------------
* :mod:`~wheelrail.studies.grid`: :class:`StudyGrid`, :func:`make_grid`, the study key, the
  keys ``vary`` accepts (:func:`vary_keys`);
* :mod:`~wheelrail.studies.store`: the sidecar, the result arrays, the Dataset, NetCDF;
* :mod:`~wheelrail.studies.progress`: :class:`ProgressBar` and the other progress reporters;
* :mod:`~wheelrail.studies.backends`: :class:`Backend`, serial / process pool / Dask;
* :mod:`~wheelrail.studies.sweep`: :func:`sweep`;
* :mod:`~wheelrail.studies.envelopes`: :func:`envelopes`, :func:`envelope_table`.
"""

from .grid import STUDY_SCHEMA, StudyGrid, make_grid, vary_keys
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
    "vary_keys",
    "sidecar_path",
    "read_sidecar",
    "STUDY_SCHEMA",
    "RESULT_VARIABLES",
]
