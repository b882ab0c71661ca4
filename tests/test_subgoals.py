"""SubgoalManager: stride, final-goal-only, lookahead pruning, skipping blocked sub-goals."""

from __future__ import annotations

import numpy as np
import pytest

from groundnav.errors import ConfigError
from groundnav.navigation.subgoals import SubgoalManager

PATH = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0], [5.0, 0.0],
                 [6.0, 0.0]])
GOAL = (6.0, 0.0)


def test_stride_one_hands_out_every_waypoint_in_order() -> None:
    m = SubgoalManager(GOAL, stride=1, tolerance=0.3, path=PATH)
    np.testing.assert_allclose(m.current(), [1.0, 0.0])
    assert len(m.queue()) == 5
    assert m.update((0.9, 0.1)) == 1
    np.testing.assert_allclose(m.current(), [2.0, 0.0])
    assert m.update((1.5, 0.0)) == 0  # 0.5 m away: not within tolerance
    np.testing.assert_allclose(m.current(), [2.0, 0.0])


def test_stride_three_keeps_the_last_waypoint() -> None:
    m = SubgoalManager(GOAL, stride=3, path=PATH)
    np.testing.assert_allclose(m.waypoints, [[3.0, 0.0], [6.0, 0.0]])
    m2 = SubgoalManager(GOAL, stride=4, path=PATH)
    np.testing.assert_allclose(m2.waypoints, [[4.0, 0.0], [6.0, 0.0]])


def test_final_mode_gives_only_the_goal() -> None:
    m = SubgoalManager(GOAL, mode="final", path=PATH)
    np.testing.assert_allclose(m.waypoints, [GOAL])
    assert m.done
    assert m.update((0.0, 0.0)) == 0
    np.testing.assert_allclose(m.current(), GOAL)


def test_reaching_several_waypoints_at_once_counts_each() -> None:
    m = SubgoalManager(GOAL, stride=1, tolerance=0.5, path=PATH)
    # at (1.5, 0): both (1, 0) and (2, 0) are within 0.5 m (exactly), (3, 0) is not
    assert m.update((1.5, 0.0)) == 2
    np.testing.assert_allclose(m.current(), [3.0, 0.0])
    assert m.reached == 2


def test_stride_waypoints_closer_than_two_tolerances_are_thinned() -> None:
    # a 0.25 m grid's path with a 0.5 m tolerance: every waypoint would lie inside the next
    # one's tolerance disc; kept ones are 1 m apart along the path (the goal always kept)
    fine = np.column_stack([np.arange(25) * 0.25, np.zeros(25)])
    m = SubgoalManager((6.0, 0.0), stride=1, tolerance=0.5, path=fine)
    np.testing.assert_allclose(m.waypoints[:, 0], [0.25, 1.25, 2.25, 3.25, 4.25, 5.25, 6.0])
    gaps = np.diff(m.waypoints[:-1, 0])
    assert gaps.min() >= 2 * 0.5
    # along the path, not straight: a hairpin's far leg is kept though it is 0.5 m away
    hairpin = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.5], [0.5, 0.5],
                        [0.0, 0.5]])
    h = SubgoalManager((0.0, 0.5), stride=1, tolerance=0.25, path=hairpin)
    np.testing.assert_allclose(h.waypoints, hairpin[1:])
    h2 = SubgoalManager((0.0, 0.5), stride=1, tolerance=0.5, path=hairpin)
    np.testing.assert_allclose(h2.waypoints, [[0.5, 0.0], [1.0, 0.5], [0.0, 0.5]])


def test_blocked_subgoal_is_skipped_but_never_the_goal() -> None:
    blocked_pts = {(2.0, 0.0), (6.0, 0.0)}

    def blocked(x: float, y: float) -> bool:
        return (x, y) in blocked_pts

    m = SubgoalManager(GOAL, stride=1, tolerance=0.3, path=PATH)
    m.update((1.0, 0.0), blocked=blocked)  # reaches (1,0), then skips the blocked (2,0)
    np.testing.assert_allclose(m.current(), [3.0, 0.0])
    assert m.skipped == 1
    for x in (3.0, 4.0, 5.0):
        m.update((x, 0.0), blocked=blocked)
    np.testing.assert_allclose(m.current(), GOAL)  # blocked goal stays the goal
    assert not m.skip()


def test_lookahead_picks_first_point_beyond_distance_from_projection() -> None:
    m = SubgoalManager(GOAL, mode="lookahead", lookahead=1.5, path=PATH)
    m.update((0.2, 0.3))  # projection at x=0.2: first point > 1.5 m along is x=2
    np.testing.assert_allclose(m.current(), [2.0, 0.0])
    m.update((2.6, -0.2))  # projection at x=2.6 -> first beyond 4.1 is x=5
    np.testing.assert_allclose(m.current(), [5.0, 0.0])
    assert m.reached == 2  # vertices 1 and 2 were passed and pruned
    np.testing.assert_allclose(m.remaining_path()[0], [2.0, 0.0])


def test_lookahead_never_goes_back_after_pruning() -> None:
    m = SubgoalManager(GOAL, mode="lookahead", lookahead=1.0, path=PATH)
    m.update((3.5, 0.0))
    first = m.current().copy()
    m.update((0.5, 0.0))  # robot pushed back: the pruned part is not handed out again
    assert m.current()[0] >= first[0]


def test_lookahead_near_end_targets_goal() -> None:
    m = SubgoalManager(GOAL, mode="lookahead", lookahead=1.5, path=PATH)
    m.update((5.2, 0.0))
    np.testing.assert_allclose(m.current(), GOAL)
    assert m.done


def test_set_path_restarts() -> None:
    m = SubgoalManager(GOAL, stride=1, tolerance=0.3, path=PATH)
    m.update((1.0, 0.0))
    new = np.array([[1.0, 0.0], [1.0, 1.0], [6.0, 0.0]])
    m.set_path(new)
    np.testing.assert_allclose(m.current(), [1.0, 1.0])


@pytest.mark.parametrize(
    "kwargs", [{"mode": "spiral"}, {"stride": 0}, {"tolerance": 0.0}, {"lookahead": -1.0}]
)
def test_bad_options_raise_config_error(kwargs: dict) -> None:
    with pytest.raises(ConfigError):
        SubgoalManager(GOAL, path=PATH, **kwargs)


# an L-shaped path round a wall: right along y = 0 to x = 2, then up to y = 2 and left to x = 0
# (the wall fills 0 <= x <= 1.6, 0.5 <= y <= 1.5, between the two legs)
L_PATH = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0],
                   [0.0, 2.0]])


def _wall_sight(robot: tuple[float, float]):
    """Whether the straight line from ``robot`` to (x, y) misses the wall (dense sampling)."""
    def sight(x: float, y: float) -> bool:
        s = np.linspace(0.0, 1.0, 2001)[:, None]
        p = np.asarray(robot) + s * (np.array([x, y]) - np.asarray(robot))
        inside = (p[:, 0] <= 1.6) & (p[:, 1] >= 0.5) & (p[:, 1] <= 1.5)
        return not inside.any()
    return sight


def test_lookahead_sight_pulls_the_target_back_from_behind_a_wall() -> None:
    m = SubgoalManager((0.0, 2.0), mode="lookahead", lookahead=2.5, path=L_PATH)
    m.update((1.0, 0.0))
    np.testing.assert_allclose(m.current(), [2.0, 2.0])  # 3 m along the path: the plain target
    m.update((1.0, 0.0), sight=_wall_sight((1.0, 0.0)))
    # from (1, 0) the line to (2, 2) enters the wall at (1.25, 0.5) and the line to (2, 1) at
    # (1.5, 0.5); the corner (2, 0) is in view
    np.testing.assert_allclose(m.current(), [2.0, 0.0])


def test_lookahead_sight_keeps_a_visible_target_and_falls_back_when_none_is() -> None:
    m = SubgoalManager((0.0, 2.0), mode="lookahead", lookahead=2.4, path=L_PATH)
    m.update((1.9, 0.5), sight=lambda x, y: True)
    np.testing.assert_allclose(m.current(), [1.0, 2.0])  # 2.5 m on: the plain target, in view
    m2 = SubgoalManager((0.0, 2.0), mode="lookahead", lookahead=2.5, path=L_PATH)
    m2.update((1.0, 0.0), sight=lambda x, y: False)
    np.testing.assert_allclose(m2.current(), [2.0, 2.0])  # nothing in view: the plain target
