name: dwa-field
description: >
  The classic Dynamic Window Approach exercise (PythonRobotics' dynamic_window_approach.py
  defaults): point obstacles, no global planner, DWA drives straight for the goal.
map:
  obstacles: [[-1, -1], [0, 2], [4, 2], [5, 4], [5, 5], [5, 6], [5, 9], [8, 9], [7, 9],
              [8, 10], [9, 11], [12, 13], [12, 12], [15, 15], [13, 13]]
  resolution: 0.5
start: [0.0, 0.0, 0.39269908169872414]   # yaw = pi/8
goal: [10.0, 10.0]
robot: {shape: circle, radius: 1.0, max_speed: 1.0, min_speed: -0.5, max_yaw_rate_deg: 40,
        max_accel: 0.2, max_delta_yaw_rate_deg: 40}
global_planner: {type: none, inflation_margin: 0.0}
# the classic DWA (PythonRobotics, Fox et al.): admissibility checks the horizon only, and
# the robot drives at its own speed limits, whatever its sensor range
local_planner: {type: dwa, objective: pythonrobotics, v_resolution: 0.01,
                yaw_rate_resolution_deg: 0.1, dt: 0.1, predict_time: 3.0,
                to_goal_cost_gain: 0.15, speed_cost_gain: 1.0, obstacle_cost_gain: 1.0,
                stop_check: false, fallback_objective: null}
navigation: {follow_global: false, goal_tolerance: 1.0, max_time: 120, sensor_speed_limit: false}
sensor: {range: 5.0}
seed: 0
