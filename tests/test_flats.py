"""Wheel flat geometry (eqs 1-15) against the paper's rotated-contour construction."""

import math

import numpy as np
import pytest

import analytical as an
from wheelrail import Flat, Model, new_flat_length
from wheelrail.errors import ParameterError
from wheelrail.model.flats import contour, flat_geometry, profile

R = 0.45
XP = np.linspace(-0.025, 0.025, 501)


def test_new_flat_length_eq1():
    d = 0.9e-3
    l0 = new_flat_length(d, R)
    # chord of depth d: (l0/2)^2 = R^2 - (R - d)^2
    assert l0 == pytest.approx(2 * math.sqrt(R ** 2 - (R - d) ** 2), rel=1e-12)
    assert l0 == pytest.approx(0.0569, abs=1e-4)


def test_reduced_wheel_keeps_depth_and_length_ratio():
    fl = Flat(kind="rounded", depth=0.9e-3, length=0.1)
    g = flat_geometry(fl, R)
    g0 = flat_geometry(Flat(kind="new", depth=0.9e-3), R)
    assert g.radius == R / 2 and g.depth == 0.9e-3
    # new flat on R* = 0.225 m: corners about 20 mm from the centre (NOTES.md)
    assert g0.length / 2 == pytest.approx(0.0201, abs=2e-4)
    assert g.length / g0.length == pytest.approx(0.1 / new_flat_length(0.9e-3, R), rel=1e-9)
    assert 0.1 / new_flat_length(0.9e-3, R) == pytest.approx(1.76, abs=0.01)


@pytest.mark.parametrize("kind", ["new", "rounded"])
def test_flat_depth_at_bottom(kind):
    g = flat_geometry(Flat(kind=kind), R)
    z = profile(g, 0.0, np.array([0.0]))
    assert z[0] == pytest.approx(0.9e-3, rel=1e-9)
    assert contour(g, 0.0) == pytest.approx(g.radius - 0.9e-3, rel=1e-12)
    # outside the flat the wheel is round
    assert contour(g, g.half_angle * 1.01) == g.radius


@pytest.mark.parametrize("kind", ["new", "rounded"])
@pytest.mark.parametrize("phi", [0.0, 0.03, -0.07, 0.15, 2 * math.pi - 0.05, 1.0])
def test_profile_equals_rotated_contour(kind, phi):
    """Kernel (chord intersection / Newton) vs the paper's eq. (9) by dense rotation."""
    g = flat_geometry(Flat(kind=kind), R)
    z = profile(g, phi, XP)
    ref = an.rotated_contour_profile(lambda psi: contour(g, psi), phi, g.radius, XP)
    assert np.max(np.abs(z - ref)) < 2e-9


def test_rounded_profile_is_smooth_and_new_has_corners():
    gr = flat_geometry(Flat(kind="rounded"), R)
    gn = flat_geometry(Flat(kind="new"), R)
    zr = profile(gr, 0.0, XP)
    zn = profile(gn, 0.0, XP)
    assert np.max(np.abs(np.diff(zr, 2))) < 5 * np.max(np.abs(np.diff(profile(gr, 3.0, XP), 2)))
    assert np.max(np.abs(np.diff(zn, 2))) > 20 * np.max(np.abs(np.diff(zr, 2)))
    # a flat only removes material
    zround = profile(flat_geometry(Flat(kind="none"), R), 0.0, XP)
    for phi in np.linspace(-0.3, 0.3, 13):
        assert np.all(profile(gr, phi, XP) >= zround - 1e-15)
        assert np.all(profile(gn, phi, XP) >= zround - 1e-15)


def test_flat_moves_backward_as_the_wheel_rolls():
    g = flat_geometry(Flat(kind="rounded"), R)
    z = profile(g, 0.05, XP) - profile(flat_geometry(Flat(kind="none"), R), 0.0, XP)
    assert XP[np.argmax(z)] < 0   # phi > 0: the flat's centre is behind the wheel centre


def test_rounded_flat_must_be_longer_than_new_flat():
    l0 = new_flat_length(0.9e-3, R)
    with pytest.raises(ParameterError, match=r"Flat.length = 0.05 .*new flat.*valid range"):
        Model(flat=Flat(kind="rounded", depth=0.9e-3, length=0.05))
    Model(flat=Flat(kind="rounded", depth=0.9e-3, length=l0 * 1.01))
    Model(flat=Flat(kind="new", depth=0.9e-3, length=0.01))   # length ignored for new flats
