name: subgoal-12x12
description: >
  Global path + DWA integration: a 12 m x 12 m room with border walls, one obstacle at (5, 5)
  known to the global planner (Dijkstra at 1 m resolution) and obstacles the global map does not
  have, two of them sitting on the initial global path; the range sensor reveals them and the
  robot must avoid them and replan.
map:
  bounds: [0, 12, 0, 12]
  resolution: 1.0
  walls: true
  obstacles: [[5, 5]]
unknown_obstacles: [[2.2, 4.3], [6.4, 6.6], [3.0, 2.5], [2.0, 9.0], [9.5, 4.0]]
start: [1.0, 1.0, 0.0]
goal: [8.0, 8.0]
robot: {shape: circle, radius: 0.5, max_speed: 1.0, min_speed: -0.5, max_yaw_rate_deg: 40,
        max_accel: 0.2, max_delta_yaw_rate_deg: 40}
global_planner: {type: dijkstra, inflation_margin: 0.0}
# the classic DWA (PythonRobotics, Fox et al.): admissibility checks the horizon only, and
# the robot drives at its own speed limits, whatever its sensor range
local_planner: {type: dwa, objective: pythonrobotics, v_resolution: 0.01,
                yaw_rate_resolution_deg: 0.5, dt: 0.1, predict_time: 3.0,
                to_goal_cost_gain: 0.15, speed_cost_gain: 1.0, obstacle_cost_gain: 1.0,
                stop_check: false, fallback_objective: null}
navigation: {follow_global: true, subgoal_mode: stride, waypoint_stride: 1, lookahead: 1.5,
             subgoal_tolerance: 0.5, goal_tolerance: 0.5, max_time: 120, sensor_speed_limit: false}
sensor: {range: 3.0}
seed: 0
