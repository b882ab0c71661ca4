"""Physical ranges every number is checked against before any arithmetic (one place for the
scenario schema and the controller configs), so nothing overflows and an absurd value is a
one-line error instead of a run that never ends.

The bounds are far beyond any ground robot and far below where floating point breaks down.
"""

from __future__ import annotations

#: Largest |coordinate| (m) anywhere: 1,000 km, far beyond any ground robot's map.
MAX_COORD = 1e6
#: Largest speed (m/s) and acceleration (m/s^2): 360 km/h and ~100 g.
MAX_SPEED = 100.0
MAX_ACCEL = 1000.0
#: Largest yaw rate (deg/s) and yaw acceleration (deg/s^2): ten and a hundred turns a second.
MAX_YAW_RATE_DEG = 3600.0
MAX_YAW_ACCEL_DEG = 36000.0
#: Largest robot dimension (m) and distance-like setting (tolerances, ranges, margins; m).
MAX_SIZE = 100.0
MAX_DISTANCE = 1000.0
#: Longest simulated time (s) a run, a stuck check or a replan period may take: one day.
MAX_TIME = 86400.0
#: Largest cost gain and heuristic weight: beyond these a sum of critics overflows to inf.
MAX_GAIN = 1e6
MAX_WEIGHT = 100.0
