"""Track Green's functions: static limits, the moving limit v -> 0, and the disk cache."""

import dataclasses
import json

import numpy as np
import pytest
import scipy.sparse

from wheelrail import Track
from wheelrail.track import greens as greens_mod
from wheelrail.track import storage
from wheelrail.track.greens import compute_moving_greens, compute_tables, moving_greens
from wheelrail.track.fe import TrackModel

DT = 2e-5


@pytest.fixture(scope="module")
def stationary_long():
    # a long stationary response (0.3 s) for the static integrals; 16 positions per bay
    return compute_moving_greens(Track(), [0.0], DT, 0.3, 16)[0]


@pytest.mark.parametrize("where, local", [("midspan", 0.325), ("sleeper", 0.0)])
def test_integral_of_stationary_greens_function_is_static_deflection(stationary_long, where, local):
    tm = TrackModel(Track())
    i = int(round(local / 0.65 * 16)) % 16
    g = stationary_long.g[0, i]
    integral = np.trapezoid(g, dx=DT)
    static = tm.static_deflection(tm.origin + local)   # at a node: no interior compliance
    # int g dt = H(0), the static receptance; what is left after 0.3 s and the trapezoidal
    # rule's error measure 8e-6 (midspan) and 5e-8 (sleeper)
    assert integral == pytest.approx(static, rel=5e-5)


def test_moving_greens_function_tends_to_stationary_as_speed_tends_to_zero():
    gs = compute_moving_greens(Track(), [0.0, 0.05, 0.5, 5.0], DT, 0.02, 8)
    g0 = gs[0].g
    err = [np.max(np.abs(g.g - g0)) / np.max(np.abs(g0)) for g in gs[1:]]
    assert err[0] < 1e-3
    assert err[0] < err[1] < err[2]
    # roughly linear in v for small v
    assert err[1] / err[0] == pytest.approx(10, rel=0.3)


def test_moving_point_must_stay_on_the_model():
    with pytest.raises(ValueError, match="n_bays"):
        compute_moving_greens(Track(n_bays=20), [50.0], DT, 0.3, 8)


def test_interpolation_between_positions_converges_at_second_order():
    """Linear interpolation over the excitation position x0 against the computed functions.

    A table of n positions is every (64/n)-th row of the 64-position table (one integration,
    each column independent), so the rows in between are the exact functions there.  The
    functions vary smoothly with x0 inside an element (cubic shape functions) and the
    positions of 8, 16 and 32 per bay include the element nodes (8 elements per bay), so
    the interpolation error is O(dx0^2) (measured order 1.96: 37 %, 9.3 %, 2.4 % of the
    largest value).  The table is periodic over the bay.
    """
    ref = compute_moving_greens(Track(), [10.0], DT, 0.005, 64)[0]
    L = ref.sleeper_spacing
    scale = np.max(np.abs(ref.g))
    ns = np.array([8, 16, 32])
    err = []
    for n in ns:
        k = 64 // n
        sub = dataclasses.replace(ref, x0=ref.x0[::k], g=ref.g[:, ::k])
        err.append(max(np.max(np.abs(sub.at(ref.x0[j]) - ref.g[0, j])) for j in range(64) if j % k)
                   / scale)
        np.testing.assert_allclose(sub.at(ref.x0[k] + 3 * L), ref.g[0, k], rtol=0,
                                   atol=1e-9 * scale)                        # periodic
    order = float(np.polyfit(np.log(L / ns), np.log(err), 1)[0])
    assert order == pytest.approx(2.0, abs=0.15)


# ---------------------------------------------------------------- cache
def _args():
    return Track(n_bays=30), [20.0], DT, 0.004, 4


def test_cache_round_trip(tmp_path):
    a = moving_greens(*_args(), cache=tmp_path)[0]
    files = list(tmp_path.glob("greens-*.npz"))
    assert len(files) == 1
    b = moving_greens(*_args(), cache=tmp_path)[0]
    np.testing.assert_array_equal(a.g, b.g)


def test_cache_key_covers_every_parameter(tmp_path):
    moving_greens(*_args(), cache=tmp_path)
    track, speeds, dt, dur, npos = _args()
    moving_greens(Track(n_bays=30, pad_stiffness=200e6), speeds, dt, dur, npos, cache=tmp_path)
    moving_greens(track, [21.0], dt, dur, npos, cache=tmp_path)
    moving_greens(track, speeds, dt, dur, 5, cache=tmp_path)
    assert len(list(tmp_path.glob("greens-*.npz"))) == 4


def _count_computations(monkeypatch):
    """A list that gets one entry per call of compute_moving_greens."""
    calls = []
    real = greens_mod.compute_moving_greens
    monkeypatch.setattr(greens_mod, "compute_moving_greens",
                        lambda *a, **k: calls.append(1) or real(*a, **k))
    return calls


def _read(f):
    with np.load(f, allow_pickle=False) as z:
        return {k: np.array(z[k]) for k in z.files}


def _only_file(tmp_path):
    (f,) = list(tmp_path.glob("greens-*.npz"))
    return f


def test_damaged_cache_file_is_recomputed(tmp_path, monkeypatch):
    good = moving_greens(*_args(), cache=tmp_path)[0]
    f = _only_file(tmp_path)
    f.write_bytes(f.read_bytes()[: 200])          # truncated
    calls = _count_computations(monkeypatch)
    again = moving_greens(*_args(), cache=tmp_path)[0]
    assert calls == [1]
    np.testing.assert_array_equal(again.g, good.g)


def test_tampered_cache_data_fails_its_checksum(tmp_path, monkeypatch):
    moving_greens(*_args(), cache=tmp_path)
    f = _only_file(tmp_path)
    data = _read(f)
    data["g"] = data["g"] * 2.0                    # wrong numbers, key unchanged
    np.savez(f, **data)
    calls = _count_computations(monkeypatch)
    moving_greens(*_args(), cache=tmp_path)
    assert calls == [1]


def test_stale_cache_key_is_not_trusted(tmp_path, monkeypatch):
    moving_greens(*_args(), cache=tmp_path)
    f = _only_file(tmp_path)
    data = _read(f)
    key = json.loads(str(data["key"]))
    key["schema"] = -1                             # e.g. written by an older version
    data["key"] = np.array(json.dumps(key, sort_keys=True))
    np.savez(f, **data)
    calls = _count_computations(monkeypatch)
    moving_greens(*_args(), cache=tmp_path)
    assert calls == [1]


def test_cache_never_unpickles(tmp_path, monkeypatch):
    moving_greens(*_args(), cache=tmp_path)
    f = _only_file(tmp_path)
    # replace the data by an object array: loading it would need pickle
    data = _read(f)
    data["g"] = np.array([object()], dtype=object)
    np.savez(f, **data)
    calls = _count_computations(monkeypatch)
    mg = moving_greens(*_args(), cache=tmp_path)[0]
    assert calls == [1]
    assert mg.g.dtype == np.float64


def _schema2_file(path, mg, key):
    """``mg`` written in the layout of schema 2: no offsets, 2-D tables, a valid checksum."""
    arrays = dict(x0=mg.x0, g=mg.g[0], interior=mg.interior, g_near=mg.g_near[0],
                  scalars=np.array([mg.speed, mg.dt, mg.sleeper_spacing, mg.element_length]))
    storage.save_checked(path, key, arrays)


def test_cache_of_the_layout_without_offsets_is_recomputed(tmp_path, monkeypatch):
    """A file of schema 2 (tables without the offset axis) under the name of today's key is
    never read: neither with its own key (schema 2) nor with today's (the arrays lack the
    offsets); moving_greens recomputes and rewrites it."""
    good = moving_greens(*_args(), cache=tmp_path)[0]
    f = _only_file(tmp_path)
    old_key = {k: v for k, v in good.key.items() if k != "offsets"}
    old_key["schema"] = 2
    _schema2_file(f, good, old_key)
    assert greens_mod.read_npz(f) is None
    _schema2_file(f, good, good.key)
    assert greens_mod.read_npz(f, good.key) is None
    calls = _count_computations(monkeypatch)
    again = moving_greens(*_args(), cache=tmp_path)[0]
    assert calls == [1]
    np.testing.assert_array_equal(again.g, good.g)
    assert greens_mod.read_npz(f, good.key) is not None


def test_offsets_are_stored_and_checked(tmp_path):
    """Tables with offsets [0, 0.4] m have their own cache entry and read back with them; a
    file whose offsets differ from its key's is not used."""
    track, speeds, dt, dur, npos = _args()
    plain = moving_greens(*_args(), cache=tmp_path)[0]
    both = moving_greens(track, speeds, dt, dur, npos, cache=tmp_path, offsets=[0.0, 0.4])[0]
    assert len(list(tmp_path.glob("greens-*.npz"))) == 2
    assert both.g.shape == (2,) + plain.g.shape[1:] and both.key["offsets"] == [0.0, 0.4]
    np.testing.assert_array_equal(both.g[0], plain.g[0])           # offset 0: the same table
    np.testing.assert_array_equal(both.g_near[0], plain.g_near[0])
    path = tmp_path / f"greens-{storage.key_hash(both.key)}.npz"
    back = greens_mod.read_npz(path, both.key)
    np.testing.assert_array_equal(back.offsets, [0.0, 0.4])
    np.testing.assert_array_equal(back.g, both.g)
    greens_mod.write_npz(dataclasses.replace(both, offsets=np.array([0.0, 0.5])), path)
    assert greens_mod.read_npz(path, both.key) is None
    assert greens_mod.read_npz(path) is None
    with pytest.raises(ValueError, match="offsets"):
        compute_moving_greens(track, speeds, dt, dur, npos, offsets=[0.4, 0.0])


@pytest.mark.parametrize("d", [0.4, -1.0])
def test_offset_table_at_rest_is_the_rail_displacement_at_that_distance(d):
    """At speed 0 the table at offset d is the rail's displacement at the fixed point x0 + d:
    read by the fixed-point readout (the shape functions' load vector at x0 + d as a sparse
    row, another path through compute_tables), both for a speed sampled at the integration
    step and for one sampled within the steps (dt / 2, every second sample on a step)."""
    track, _, dt, dur, npos = _args()
    tm = TrackModel(track)
    x_read = tm.origin + np.arange(npos) * (track.sleeper_spacing / npos) + d
    D = scipy.sparse.csr_matrix(tm.load_vector(x_read).T)
    V = scipy.sparse.csr_matrix(D.shape)
    (at_step, within), points = compute_tables(track, [0.0, 0.0], dt, dur, npos,
                                               sample_dts=[dt, dt / 2], readout=(D, V),
                                               offsets=[0.0, d])
    fixed = points[np.arange(npos), np.arange(npos)]          # impulse k read at x0_k + d
    scale = np.max(np.abs(fixed))
    assert scale > 0
    np.testing.assert_allclose(at_step.g[1], fixed, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(within.g[1][:, ::2], fixed, rtol=0, atol=1e-12 * scale)
    n_near = at_step.g_near.shape[-1]
    np.testing.assert_allclose(at_step.g_near[1][::4], fixed[:, :n_near], rtol=0,
                               atol=1e-12 * scale)
    # the load point's own table differs from the offset's (the test can fail)
    assert np.max(np.abs(at_step.g[0] - at_step.g[1])) > 0.1 * scale
