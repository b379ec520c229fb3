"""The kernels' inputs: a few named records of plain SI floats and arrays.

Both time-stepping kernels (:func:`wheelrail.core.stepping.run_fast` and
:func:`wheelrail.core.direct.run_direct`) take the same records for what they share (the run,
the contact, the wheel profile, the roughness and the outputs) and one record each for the
track and the wheel, which they integrate by different methods, and for where they start
from: the fast kernel's history (:class:`HistoryRecord`: static equilibrium, the periodic
steady state or any earlier run), the direct kernel's state (:class:`DirectState`).  The records are
namedtuples: numba compiles functions that take them, caches them on disk, and reading a
field costs nothing in the loop.  :mod:`wheelrail.assembly.assemble` builds them from a Model; the
same name means the same quantity in both kernels.

Axes for several wheels: the per-wheel outputs of :class:`OutputRecord` are (n_steps, n_wheels)
and the Green's-function tables of :class:`GreensTrack` (n_pairs, ...), pair 0 the wheel on
itself.  :func:`wheelrail.core.stepping.run_fast` runs one wheel (it writes column 0 and
reads pair 0); :func:`wheelrail.core.group.run_group` runs several, with the vehicle as one
linear system (:class:`VehicleRecord`), the wheels' places and the pairs' tables
(:class:`GroupRecord`) and their history (:class:`GroupHistory`).
"""

from collections import namedtuple

__all__ = ["RunRecord", "ContactRecord", "ProfileRecord", "RoughnessRecord", "OutputRecord",
           "GreensTrack", "StateSpaceWheel", "HistoryRecord", "FETrack", "NewmarkWheel",
           "DirectState", "VehicleRecord", "GroupRecord", "GroupHistory"]

RunRecord = namedtuple("RunRecord", [
    "n_steps",        # int: steps of the run
    "dt",             # float, s: time step
    "speed",          # float, m/s: train speed v
    "x_start",        # float, m: wheel-centre position at step 0 (x = 0 at a sleeper)
    "x_impact",       # float, m: wheel-centre position at which phi = 0
    "preload",        # float, N: static wheel load P (the force before t = 0)
    "static_approach",  # float, m: approach of the bedding under P at the start
    "force_limit",    # float, N: a force above this (or not finite) stops the run as unstable
])
RunRecord.__doc__ = "The run: steps, time step, speed, positions, preload and limits."

ContactRecord = namedtuple("ContactRecord", [
    "xp",             # ndarray (n_springs,), m: spring positions x' in the window
    "kdx",            # float, N/m: stiffness of one spring, k dx'
])
ContactRecord.__doc__ = ("The Winkler bedding: spring positions and spring stiffness (the records "
                         "of the other contact models live in their kernel modules, "
                         "wheelrail.core.contact_models).")

ProfileRecord = namedtuple("ProfileRecord", [
    "radius",         # float, m: radius of the wheel the profile is built on: the reduced
                      # wheel R* = R/2 of the Winkler bedding, the true wheel R otherwise
    "kind",           # int: main flat's kind code (0 none, 1 new, 2 rounded)
    "depth",          # float, m: main flat's depth
    "half_angle",     # float, rad: main flat's half centre angle on that wheel
    "true_radius",    # float, m: true wheel radius R
    "angle_rate",     # float, rad/m: the wheel angle per distance travelled,
                      # phi = (x - x_impact) angle_rate = 1/R
    "scale",          # float: main flat's angle scale on that wheel (1: the paper's mapping;
                      # Phi*/Phi: time-preserving, wheelrail.core.profile.mapped_angle)
    "extra_kind",     # ndarray (n_f,), int64: further flats' kind codes (empty: none)
    "extra_depth",    # ndarray (n_f,), m
    "extra_half_angle",  # ndarray (n_f,), rad
    "extra_angle",    # ndarray (n_f,), rad: angle theta_k of each further flat's centre
    "extra_scale",    # ndarray (n_f,): each further flat's angle scale (as ``scale``)
    "contour",        # ndarray (n_c, 4), m: the main rounded flat's contour in the wheel frame
                      # at n_c angles psi, columns r sin psi, r cos psi and their derivatives
                      # in psi, for its profile by interpolation (n_c = 0: solved exactly)
])
ProfileRecord.__doc__ = "The wheel profile: main flat and further flats on the contact's wheel."

RoughnessRecord = namedtuple("RoughnessRecord", [
    "values",         # ndarray (n_r,), m: combined roughness at x0 + i dx (empty: none)
    "x0",             # float, m
    "dx",             # float, m
    "max",            # float, m: largest value (0 when empty), bounds the gap search
])
RoughnessRecord.__doc__ = "The combined roughness table of rail and wheel over track position."

OutputRecord = namedtuple("OutputRecord", [
    "force",          # ndarray (n_steps, n_wheels), N: contact force of each wheel
    "xi_wheel",       # ndarray (n_steps, n_wheels), m: wheel displacement at the contact
                      # (downward)
    "xi_rail",        # ndarray (n_steps, n_wheels), m: rail displacement at the contact
                      # (downward)
    "contact_length",  # ndarray (n_steps, n_wheels), m
    "springs",        # ndarray (n_steps or 0, n_springs), N: force in each spring of the
                      # first wheel's contact if stored
    "xi_wheel0",      # ndarray (1,), m: written with the static wheel position xi_W0
    "state",          # ndarray (5,): written by the fast kernel with the wheel's state
                      # deviation (4, m and m/s) and input deviation [N] after its last step
    "track_loads",    # ndarray (n_steps or 0, n_points): loads at fixed points of the track
                      # (wheelrail.track.loads), written by the direct kernel with its
                      # readout (FETrack.R_*); the fast solver fills it after its kernel
    "contact_area",   # ndarray (n_steps or 0, n_wheels), m2: contact area (half-space
                      # contact model)
    "peak_pressure",  # ndarray (n_steps or 0, n_wheels), Pa: largest contact pressure
                      # (half-space)
])
OutputRecord.__doc__ = ("Output arrays, written by the kernel; the per-wheel ones are "
                        "(n_steps, n_wheels), column 0 the first wheel.")

GreensTrack = namedtuple("GreensTrack", [
    "W",              # ndarray (n_pairs, n_pos + 1, n_g), m/N: convolution weights of the
                      # rail at wheel i under a load at wheel j per pair (pair 0: a wheel on
                      # itself, offset 0), last row of each = first
    "W_near",         # ndarray (n_pairs, n_fine + 1, n_near), m/N: near-field weights
    "interior",       # ndarray (n_int + 1,), m/N: element-interior compliance, last = first
    "element_length",  # float, m
    "sleeper_spacing",  # float, m
])
GreensTrack.__doc__ = "The track as tabulated moving Green's functions (fast kernel)."

StateSpaceWheel = namedtuple("StateSpaceWheel", [
    "Phi",            # ndarray (4, 4): state transition over one step
    "G0",             # ndarray (4,), per N: input matrix of the force at the step's start
    "G1",             # ndarray (4,), per N: input matrix of the force at the step's end
    "C",              # ndarray (4,): output row, u_m = C x
])
StateSpaceWheel.__doc__ = "The wheel as its exact first-order-hold discretisation (fast kernel)."

HistoryRecord = namedtuple("HistoryRecord", [
    "pre_force",      # ndarray (n_pre,), N: force of the n_pre steps before step 0 (convolved)
    "wheel_state",    # ndarray (4,), m and m/s: wheel state deviation at step -1
    "wheel_input",    # float, N: wheel input deviation at step -1
    "ref_force",      # ndarray (n_ref,), N: periodic reference force, subtracted from the
                      # force of steps >= 0 before they are convolved with the track
    "ref_input",      # ndarray (n_ref,), N: the wheel's periodic reference input F_ref - P
    "ref_rail",       # ndarray (n_ref,), m: rail displacement of the reference from its
                      # past steps (lags >= 1)
    "ref_wheel",      # ndarray (n_ref,), m: wheel displacement of the reference from its
                      # past steps
    "phase0",         # int: reference phase of step 0 (phase of step n: (phase0 + n) % n_ref)
    "xi_wheel0",      # float, m: static wheel position xi_W0 (NaN: set so that F_0 = P)
    "settle_force",   # float, N: stop once |F - F_ref| stays below this (<= 0: never stop)
    "settle_disp",    # float, m: ... and the wheel's and rail's displacement deviations too
    "settle_steps",   # int: ... for this many steps in a row
    "settle_after",   # int: ... counted from this step on
])
HistoryRecord.__doc__ = ("What the fast kernel starts from: the past force, the wheel state, "
                         "a periodic reference and when to stop.")

FETrack = namedtuple("FETrack", [
    "U",              # ndarray (bw + 1, n_dof), sqrt(N/m): banded Cholesky factor of K_eff
    "M_ptr", "M_ind", "M_dat",  # CSR mass matrix (kg)
    "C_ptr", "C_ind", "C_dat",  # CSR damping matrix (N s/m)
    "dofs",           # ndarray (n_steps, 4), int64: DOFs of the element under the contact
                      # (several wheels, run_direct_group: (n_wheels, n_steps, 4), each
                      # wheel's contact path; so for Nw, cint and x)
    "Nw",             # ndarray (n_steps, 4): its deflection shape functions at the contact
    "cint",           # ndarray (n_steps,), m/N: element-interior compliance at the contact
    "x",              # ndarray (n_steps,), m: wheel-centre position of each step
    "R_ptr", "R_ind", "R_dat",  # CSR readout (n_points, 2 n_dof) of the track loads over
                      # the state [u; u_dot] (units of the load per m and per m/s)
])
FETrack.__doc__ = "The track as its finite-element matrices along the contact path (direct)."

NewmarkWheel = namedtuple("NewmarkWheel", [
    "M",              # ndarray (2, 2), kg: mass matrix, DOFs (u_M, u_m) upward (several
                      # wheels: the vehicle's (n_v, n_v), wheelrail.wheel.vehicle.matrices)
    "C",              # ndarray (2, 2), N s/m: damping matrix
    "K_eff_inv",      # ndarray (2, 2), m/N: inverse of K + (4/dt^2) M + (2/dt) C
])
NewmarkWheel.__doc__ = "The wheel as its matrices for the Newmark scheme (direct kernel)."

DirectState = namedtuple("DirectState", [
    "u", "ud", "udd",  # ndarray (n_dof,), m, m/s, m/s2: track state (downward)
    "z", "zd", "zdd",  # ndarray (2,), m, m/s, m/s2: wheel state from static equilibrium (up)
                      # (several wheels: the vehicle's DOFs, wheelrail.wheel.vehicle.matrices)
    "work",           # ndarray (4, n_dof): scratch space (several wheels: 3 + n_wheels rows)
])
DirectState.__doc__ = "The direct kernel's state, updated in place (a run may be chunked)."

VehicleRecord = namedtuple("VehicleRecord", [
    "Phi",            # ndarray (n, n): state transition of the vehicle over one step
    "G0",             # ndarray (n, n_wheels), per N: input of the forces at the step's start
    "G1",             # ndarray (n, n_wheels), per N: input of the forces at the step's end
    "C",              # ndarray (n_wheels, n): outputs, the contact masses' displacements (up)
    "CG1",            # ndarray (n_wheels, n_wheels), m/N: C G1, the current forces' weights
    "coupled",        # bool: C G1 has off-diagonal terms (a bogie frame): the contacts of a
                      # step are solved together
])
VehicleRecord.__doc__ = ("The vehicle of several wheels as its exact first-order-hold "
                         "discretisation (wheelrail.wheel.vehicle.discretise).")

GroupRecord = namedtuple("GroupRecord", [
    "rel",            # ndarray (n_wheels,), m: each wheel's position relative to the run's x
                      # (the wheel with the main flat)
    "pair",           # ndarray (n_wheels, n_wheels), int64: table pair of the rail at wheel i
                      # under the load of wheel j (0 on the diagonal)
    "lag_lo",         # ndarray (n_pairs,), int64: first lag a pair's table is summed from
                      # (1 for pair 0; a cross term is zero before its first wave)
    "lag_hi",         # ndarray (n_pairs,), int64: lag at which a pair's sum is cut
    "static_approach",  # ndarray (n_wheels,), m: each wheel's approach under P at the start
    "main",           # int: the wheel with the main flat (its springs are stored)
    "Wrev",           # ndarray (n_pairs, n_pos + 1, n_g), m/N: GreensTrack.W time-reversed
                      # (contiguous, made once per table: what the convolutions read)
    "Wrev_near",      # ndarray (n_pairs, n_fine + 1, n_near), m/N: W_near time-reversed
])
GroupRecord.__doc__ = "Where the wheels of a vehicle stand and which tables couple them."

GroupHistory = namedtuple("GroupHistory", [
    "pre_force",      # ndarray (n_wheels, n_pre), N: each wheel's force before step 0
    "state",          # ndarray (n,): the vehicle's state deviation at step -1
    "inputs",         # ndarray (n_wheels,), N: its input deviations at step -1
    "ref_force",      # ndarray (n_ref, n_wheels), N: periodic reference force
    "ref_input",      # ndarray (n_ref, n_wheels), N: the vehicle's periodic input F_ref - P
    "ref_rail",       # ndarray (n_ref, n_wheels), m: rail displacement of the reference from
                      # its past steps
    "ref_wheel",      # ndarray (n_ref, n_wheels), m: wheel displacement of the reference from
                      # its past steps
    "phase0",         # int: reference phase of step 0
    "xi_wheel0",      # ndarray (n_wheels,), m: static wheel positions (NaN: set at step 0 so
                      # that F_0 = P)
    "settle_force",   # float, N: as HistoryRecord's, for every wheel
    "settle_disp",    # float, m
    "settle_steps",   # int
    "settle_after",   # int
])
GroupHistory.__doc__ = ("What the group kernel starts from: the wheels' past forces, the "
                        "vehicle's state, a periodic reference and when to stop.")
