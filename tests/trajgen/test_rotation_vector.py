"""rotation_vector, the log map, against scipy's and as the inverse of rotation_about."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from trajgen.paths import rotation_about, rotation_vector

angles = st.one_of(st.floats(0.0, np.pi), st.floats(0.0, 1e-6), st.floats(np.pi - 1e-5, np.pi))
axes = st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 1e-3)


@given(axes, angles)
def test_it_inverts_rodrigues(axis, angle):
    k = np.array(axis) / np.linalg.norm(axis)
    v = rotation_vector(rotation_about(k, np.array([angle]))[0])
    expected = k * angle
    if angle > np.pi - 1e-3 and v @ expected < 0:  # k pi and -k pi are the same rotation
        expected = -expected
    np.testing.assert_allclose(v, expected, atol=1e-7)


def test_it_agrees_with_scipy():
    rotations = Rotation.random(500, random_state=1)
    for r in rotations:
        np.testing.assert_allclose(rotation_vector(r.as_matrix()), r.as_rotvec(), atol=1e-9)


@pytest.mark.parametrize("angle", [0.0, 1e-12, np.pi])
def test_the_edges(angle):
    k = np.array([0.0, 0.6, 0.8])
    v = rotation_vector(rotation_about(k, np.array([angle]))[0])
    assert np.linalg.norm(v) == pytest.approx(angle, abs=1e-12)
