name: crossing
description: >
  A 20 m x 4 m corridor with five pedestrians (discs of radius 0.25 m) walking back and forth
  across it at 0.5-1.0 m/s; the robot drives its length. The pedestrians are tracked from the
  range sensor and the controller predicts where they will be (local_planner.params.prediction).
map:
  bounds: [0, 20, 0, 4]
  resolution: 0.1
  walls: true
moving_obstacles:
  - {radius: 0.25, waypoints: [[5.0, 0.45], [5.0, 3.55]], speed: 0.8, phase: 0.0}
  - {radius: 0.25, waypoints: [[8.0, 3.55], [8.0, 0.45]], speed: 0.6, phase: 1.5}
  - {radius: 0.25, waypoints: [[11.0, 0.45], [11.0, 3.55]], speed: 1.0, phase: 3.0}
  - {radius: 0.25, waypoints: [[14.0, 3.55], [14.0, 0.45]], speed: 0.7, phase: 0.5}
  - {radius: 0.25, waypoints: [[17.0, 0.45], [17.0, 3.55]], speed: 0.5, phase: 2.0}
start: [1.0, 2.0, 0.0]
goal: [19.0, 2.0]
robot: {radius: 0.3, max_speed: 1.0, min_speed: -0.3, max_yaw_rate_deg: 90, max_accel: 1.0, max_delta_yaw_rate_deg: 180}
global_planner: {type: astar, weight: 1.0}
local_planner: {type: dwa, objective: ros, v_resolution: 0.05, yaw_rate_resolution_deg: 5.0, predict_time: 2.0, params: {safety_margin: 0.02, prediction: true, prediction_horizon: 2.0, prediction_inflation_rate: 0.1}}
navigation: {follow_global: true, subgoal_mode: lookahead, lookahead: 1.0, goal_tolerance: 0.5, max_time: 90}
sensor: {range: 5.0}
