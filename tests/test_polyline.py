"""The compiled point-to-polyline distance of DWA's path critics: by hand, and the same
numbers to the bit as the NumPy version in groundnav.geometry (its own tests check it)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from groundnav import geometry
from groundnav.control.polyline import point_to_polyline_distance


def test_by_hand():
    line = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]])
    pts = np.array([[1.0, 1.0], [5.0, 4.0], [-3.0, -4.0], [4.0, 1.5]])
    np.testing.assert_allclose(point_to_polyline_distance(pts, line),
                               [1.0, np.sqrt(2.0), 5.0, 0.0])
    assert point_to_polyline_distance([[3.0, 4.0]], [[0.0, 0.0]]).tolist() == [5.0]


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), m=st.integers(0, 60), n=st.integers(2, 40),
       scale=st.floats(1e-3, 1e3), repeat=st.booleans())
def test_equals_the_numpy_version_bit_for_bit(seed, m, n, scale, repeat):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-scale, scale, (m, 2))
    line = np.cumsum(rng.normal(0.0, scale / 5.0, (n, 2)), axis=0)
    if repeat:  # a zero-length segment and a point on a vertex
        line[1] = line[0]
        pts = np.vstack([pts, line[-1]])
    np.testing.assert_array_equal(point_to_polyline_distance(pts, line),
                                  geometry.point_to_polyline_distance(pts, line))
