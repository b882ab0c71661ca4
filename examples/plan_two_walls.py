"""Plan on the classic two-walls map with Dijkstra, A* and weighted A*, and plot the searches.

Run: python examples/plan_two_walls.py   (writes two-walls.png)
"""

import groundnav as gn
from groundnav.navigation.build import known_map
from groundnav.viz.plot import plot_compare, save_figure

scenario = gn.get_scenario("two-walls")
grid, _, _ = known_map(scenario)  # 2 m cells rasterised from the wall points
paths = [  # record_explored: the figure shows the explored cells
    gn.plan(grid, (-5, -5), (50, 50), planner="dijkstra", robot_radius=1.0,
            record_explored=True),
    gn.plan(grid, (-5, -5), (50, 50), planner="astar", weight=1.0, robot_radius=1.0,
            record_explored=True),
    gn.plan(grid, (-5, -5), (50, 50), planner="astar", weight=3.0, robot_radius=1.0,
            record_explored=True),
]
for p in paths:
    print(f"{p.planner:8s} w={p.weight:g}: cost {p.cost:.2f} m, {p.expanded} cells expanded")
save_figure(plot_compare(grid, paths, inflated=1.0), "two-walls.png")
