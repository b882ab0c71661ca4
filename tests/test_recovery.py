"""Progress checker, oscillation detector and recovery ladder."""

from __future__ import annotations

import math

from groundnav.navigation.recovery import (
    LADDER,
    OscillationDetector,
    ProgressChecker,
    RecoveryLadder,
)


def test_progress_checker_fires_after_period_without_progress() -> None:
    pc = ProgressChecker(distance=0.5, period=10.0)
    assert not pc.stuck((0.0, 0.0), 0.0)
    assert not pc.stuck((0.3, 0.0), 9.9)
    assert pc.stuck((0.4, 0.0), 10.0)


def test_progress_resets_the_clock() -> None:
    pc = ProgressChecker(distance=0.5, period=10.0)
    pc.stuck((0.0, 0.0), 0.0)
    assert not pc.stuck((0.6, 0.0), 8.0)
    assert pc.progressed
    assert not pc.stuck((0.6, 0.0), 17.0)
    assert pc.stuck((0.6, 0.0), 18.0)


def test_oscillation_detector_sees_sign_flips_in_place() -> None:
    od = OscillationDetector(window=6.0, flips=6, radius=0.5)
    fired = False
    for k in range(80):
        t = 0.1 * k
        fired = od.update(t, (0.01 * math.sin(k), 0.0), 0.0, 0.5 if (k // 5) % 2 else -0.5) or fired
    assert fired


def test_oscillation_detector_quiet_when_moving() -> None:
    od = OscillationDetector(window=6.0, flips=6, radius=0.5)
    for k in range(80):
        t = 0.1 * k
        assert not od.update(t, (0.1 * k, 0.0), 1.0, 0.5 if (k // 5) % 2 else -0.5)


def test_ladder_escalates_then_exhausts() -> None:
    lad = RecoveryLadder()
    assert [lad.next().name for _ in LADDER] == list(LADDER)
    assert lad.next() is None
    lad.reset()
    assert lad.next().name == LADDER[0]
