name: two-walls
description: >
  The first grid-planning exercise (as in PythonRobotics' Dijkstra/A* demos): a 60 m x 60 m field
  with border walls from -10 to 60, an inner wall at x=20 from y=-10 to 40 and one at x=40 from
  y=20 to 60, planned at 2 m resolution for a robot of radius 1 m.
map:
  bounds: [-10, 60, -10, 60]
  resolution: 2.0
  walls: true
  segments: [[20, -10, 20, 40], [40, 20, 40, 60]]
start: [-5.0, -5.0, 0.0]
goal: [50.0, 50.0]
robot: {radius: 1.0, max_speed: 2.0, max_accel: 0.5}
global_planner: {type: astar, weight: 1.0, inflation_margin: 0.0}
# the classic DWA (PythonRobotics, Fox et al.): admissibility checks the horizon only, and
# the run keeps its objective (no fallback to the ros critics) and its robot's speed limits
local_planner: {type: dwa, objective: pythonrobotics, v_resolution: 0.05, yaw_rate_resolution_deg: 1.0, stop_check: false,
                fallback_objective: null}
navigation: {follow_global: true, waypoint_stride: 3, subgoal_tolerance: 2.0, goal_tolerance: 1.5, max_time: 300,
             sensor_speed_limit: false}
sensor: {range: 5.0}
