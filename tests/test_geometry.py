"""Core geometry: angle wrapping, poses, polyline lengths and distances (hand-checked)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.errors import ConfigError
from groundnav.geometry import (
    Pose,
    Twist,
    point_to_polyline_distance,
    polyline_length,
    require_finite,
    require_positive,
    wrap_angle,
)


@pytest.mark.parametrize(("angle", "wrapped"), [(0.0, 0.0), (3 * math.pi / 2, -math.pi / 2),
                                                 (-3 * math.pi / 2, math.pi / 2),
                                                 (7 * math.pi, -math.pi)])
def test_wrap_angle(angle: float, wrapped: float) -> None:
    assert wrap_angle(angle) == pytest.approx(wrapped)
    assert -math.pi <= wrap_angle(angle) < math.pi


def test_polyline_length_and_distance() -> None:
    line = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    assert polyline_length(line) == pytest.approx(7.0)
    pts = np.array([[1.0, 1.0], [4.0, 2.0], [-3.0, -4.0], [3.0, 6.0]])
    np.testing.assert_allclose(point_to_polyline_distance(pts, line), [1.0, 1.0, 5.0, 2.0])
    np.testing.assert_allclose(point_to_polyline_distance(pts[:1], line[:1]), [math.sqrt(2)])


def test_pose_and_twist() -> None:
    p = Pose(1.0, 2.0, 0.5)
    assert p.as_array().tolist() == [1.0, 2.0, 0.5]
    with pytest.raises(ConfigError, match="pose.yaw"):
        Pose(0.0, 0.0, math.nan)
    assert Twist().v == 0.0 and Twist().omega == 0.0


def test_require_helpers_name_the_field() -> None:
    assert require_positive("dt", 0.1) == 0.1
    assert require_positive("gain", 0, allow_zero=True) == 0.0
    with pytest.raises(ConfigError, match=r"^dt must be > 0, got -1$"):
        require_positive("dt", -1)
    with pytest.raises(ConfigError, match=r"^speed must be finite, got inf$"):
        require_finite("speed", math.inf)
    with pytest.raises(ConfigError, match="speed"):
        require_finite("speed", "fast")
