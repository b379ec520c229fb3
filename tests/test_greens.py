"""Track Green's functions: static limits, the moving limit v -> 0, and the disk cache."""

import dataclasses
import json

import numpy as np
import pytest

from wheelrail import Track
from wheelrail.track import greens as greens_mod
from wheelrail.track.greens import compute_moving_greens, moving_greens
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
    g = stationary_long.g[i]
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
        sub = dataclasses.replace(ref, x0=ref.x0[::k], g=ref.g[::k])
        err.append(max(np.max(np.abs(sub.at(ref.x0[j]) - ref.g[j])) for j in range(64) if j % k)
                   / scale)
        np.testing.assert_allclose(sub.at(ref.x0[k] + 3 * L), ref.g[k], rtol=0,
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
