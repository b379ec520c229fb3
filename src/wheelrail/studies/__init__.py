"""Parameter studies: many simulations over a grid, in parallel, resumable.

:func:`sweep` runs :func:`wheelrail.simulate` for every combination of flat type, flat depth,
train speed, impact position and the values of any further model fields (``vary``, e.g.
``{"track.pad_stiffness": [60e6, 120e6, 240e6]}``) and returns, per run, the maximum and
minimum contact force, whether contact was lost and where the maximum occurred, as an xarray
Dataset with the dimensions (flat, depth, speed, position, *vary); with ``track_loads=True``
also the highest and lowest pad force, the highest ballast force [N] and the highest rail
bending moment [N m] at the sleepers and rail points around the impact bay, the numbers of
:func:`wheelrail.simulate` with ``track_loads`` (:func:`wheelrail.results.dataset.
track_load_extrema`).  With a vehicle of several wheels (``Model.vehicle``) those four
numbers are the wheel with the main flat's, and the same four of every wheel follow over
a further dimension ``wheel`` (``max_force_wheel``, ``min_force_wheel``,
``loss_of_contact_wheel``, ``x_max_force_wheel``: :data:`wheelrail.studies.records.
WHEEL_RESULTS`); the vehicle's fields can be varied too (``vehicle.wheelbase``).
:func:`envelopes` reduces a study over the impact positions (the paper's Figures 6 and 9).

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

Before any work
---------------
Every argument, varied value and model of the grid is checked (:func:`wheelrail.assembly.assemble.
check_model`, with ``limits``), and the whole study is estimated and refused beyond
``limits`` (:class:`wheelrail.plan.resources.Limits`) with the estimate, the limit and what to
change: a grid of more than :data:`MAX_RUNS` runs (before any of its values is converted),
the memory of this process (about 0.6 kB of bookkeeping a run), of the Green's-function
tables of all speeds and track variants and of the worker processes
(``Limits.study_memory``), and the wall-clock time with the workers
(``Limits.study_seconds``).  More workers than cores are capped at the cores (a
``WheelrailWarning``).  A scheduler address is checked for its form, and one that does not
answer within 5 s is an error.  An ``out`` that holds another study or another file is an
error unless ``overwrite=True``.  A round wheel (flat ``none``) does not depend on the flat
depth: it is run at the first depth only and its numbers are those of every depth.

Resuming
--------
With ``out``, every finished batch is appended (and flushed) to a sidecar file next to
``out``, named after a hash of the full grid and the model (:func:`sidecar_path`).  An
interrupted study (Ctrl-C, a killed process, a lost worker) run again with the same arguments
computes only the runs missing from the sidecar; a study with different arguments has a
different hash and never reads another's results.  When the study is complete it is written
to ``out`` (with the hash and a checksum of its numbers in its attributes) and its sidecar
is removed, and so are the sidecars of other unfinished studies of the same ``out`` (with a
warning: they could only be resumed by overwriting it); running it again then only reads
``out``.  The temporary folder of the process pool's tables is removed when the study ends,
and the folders of killed studies (``wheelrail-sweep-HOST-PID-*`` of a process that no
longer runs) by the next study.

Nothing stored is trusted.  A sidecar record is used only if its checksum (of the study's
key and its numbers) matches, its types are right and its numbers plausible
(:func:`check_results`: finite, 0 <= min_force <= max_force <= the model's force limit,
the track loads finite and min_pad_force <= max_pad_force,
loss of contact exactly where min_force = 0); the records of a sidecar whose header is
damaged are still recovered one by one.  A sidecar that is not intact gives a
``WheelrailWarning``, is rewritten with its verified records and, when some of its lines
were not used, first moved aside (``NAME.damaged``): no finished run is dropped silently.
A finished study in ``out`` is used only if its key, its checksums (:func:`study_checksum`
of its numbers and coordinates, :func:`attrs_checksum` of its attributes), its coordinates
and its numbers check; else it is computed again, with a warning.  The figures refuse a
study file that fails its checksums (:func:`check_study`).  One study at a time writes to
``out``: a second one started on it is refused while the first runs (a lock file
``.NAME.lock`` beside it holds the first's process id).

The study's hash covers the varied keys and values too (the base model's values of the
varied fields do not count: the grid sets them).

Sidecar format (``STUDY_SCHEMA`` 4): JSON lines.  The first line is the header
``{"wheelrail_sweep": STUDY_SCHEMA, "key": KEY, "shape": [...], "dims": [...], "c": C}``
(a study with track loads adds ``"r": [...]``, the names of a record's numbers); every
further line is one run, ``{"i": [flat, depth, speed, position, *vary], "r": [max_force,
min_force, loss_of_contact, x_max_force], "c": C}`` (indices into the grid, one per
dimension; N, N, 0/1, m), with track loads followed in ``r`` by ``max_pad_force,
min_pad_force, max_ballast_force, max_bending_moment`` (N, N, N, N m; a record of the other
width is not used), with N > 1 wheels then by N maxima, N minima, N losses of contact (0/1)
and N positions of each wheel (the header's ``"r"`` names them; the study's hash counts
the wheels).  ``C`` is a checksum, the first 16 hex digits of SHA-256: of
the header's other fields as compact sorted JSON, of a record's ``KEY`` followed by
``[i, r]`` as compact JSON.  A line without its newline (a write cut short) is ignored (and
cut off before the sidecar is appended to); the records of another schema (1: no varied
indices; 2: no checksums; 3: no track loads) are not used.

Modules (each imports only from those above it)
-----------------------------------------------
* :mod:`~wheelrail.studies.grid`: :class:`StudyGrid`, :func:`make_grid`, the study key, the
  keys ``vary`` accepts (:func:`vary_keys`);
* :mod:`~wheelrail.studies.records`: a run's numbers and their checks, the checksums of a
  finished study;
* :mod:`~wheelrail.studies.sidecar`: the sidecar of finished runs;
* :mod:`~wheelrail.studies.store`: :class:`Store`, the result arrays, the Dataset, NetCDF,
  the lock of the output file;
* :mod:`~wheelrail.studies.progress`: :class:`Progress`, :class:`ProgressBar` and the other
  progress reporters;
* :mod:`~wheelrail.studies.processes`: the local machine (cores, worker pool, temporary
  folders);
* :mod:`~wheelrail.studies.backends`: :class:`Backend`, serial / process pool / Dask;
* :mod:`~wheelrail.studies.study`: :class:`Study`, the grid of runs with its checks and
  cost;
* :mod:`~wheelrail.studies.sweep`: :func:`sweep`, their composition;
* :mod:`~wheelrail.studies.envelopes`: :func:`envelopes`, :func:`envelope_table`.
"""

from .grid import MAX_RUNS, STUDY_SCHEMA, StudyGrid, make_grid, vary_keys
from .records import (RESULT_VARIABLES, STATIC_LOAD_VARIABLES, TRACK_LOAD_RESULTS, attrs_checksum,
                      check_results, check_study, study_checksum)
from .sidecar import read_sidecar, sidecar_path
from .store import Store
from .progress import Progress, ProgressBar
from .backends import Backend
from .study import Study
from .sweep import StudyInterrupted, sweep
from .envelopes import (LIMIT_STATUS, envelope_table, envelopes, limit_depths, select_variant,
                        study_variants)

__all__ = [
    "Study",
    "Store",
    "Backend",
    "Progress",
    "StudyGrid",
    "ProgressBar",
    "sweep",
    "StudyInterrupted",
    "envelopes",
    "envelope_table",
    "limit_depths",
    "LIMIT_STATUS",
    "study_variants",
    "select_variant",
    "make_grid",
    "vary_keys",
    "sidecar_path",
    "read_sidecar",
    "check_results",
    "study_checksum",
    "attrs_checksum",
    "check_study",
    "STUDY_SCHEMA",
    "MAX_RUNS",
    "RESULT_VARIABLES",
    "TRACK_LOAD_RESULTS",
    "STATIC_LOAD_VARIABLES",
]
