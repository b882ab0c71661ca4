"""``groundnav demo``: the three classic exercises end to end, with figures and an index.md.

1. two-walls: Dijkstra and A* at weights 0, 1 and 3 on the same grid (explored cells, cost);
2. dwa-field: the Dynamic Window Approach among point obstacles;
3. subgoal-12x12: a global path fed to DWA as sub-goals, with obstacles only the sensor finds,
   run with and without following the global path.

The demo has :data:`PARTS` parts; before each step of a part (planning, simulating, writing a
figure or an animation) it calls ``progress(part, parts, title, doing)``, and
``progress(part, parts, title, "")`` when the part is done.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path as FsPath

from groundnav.errors import ConfigError
from groundnav.experiments.planning import compare_planners, scenario_problem

#: The demo's parts, in order (what ``progress`` is told as ``title``).
PARTS = (
    "two-walls (Dijkstra and A* w=0, 1, 3)",
    "dwa-field (Dynamic Window Approach)",
    "subgoal-12x12 (follow_global=true)",
    "subgoal-12x12 (follow_global=false)",
)

DemoProgress = Callable[[int, int, str, str], None]


def _log_progress(part: int, parts: int, title: str, doing: str) -> None:
    print(f"[{part}/{parts}] {title}: {doing or 'done'}")


def run_demo(out: str | FsPath, mp4: bool = False,
             progress: DemoProgress = _log_progress,
             parts: Sequence[int] | None = None) -> FsPath:
    """Write every figure and animation into ``out``; returns the path of ``index.md``.

    ``progress(part, parts, title, doing)`` is called before each step (see the module doc);
    ``parts`` chooses some of the parts (numbers 1 to ``len(PARTS)``, default all).
    """
    chosen = list(range(1, len(PARTS) + 1)) if parts is None else sorted(set(parts))
    if not chosen or any(not isinstance(k, int) or not 1 <= k <= len(PARTS) for k in chosen):
        raise ConfigError(f"demo parts must be numbers 1 to {len(PARTS)}, got {parts!r}")
    out = FsPath(out)
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# groundnav demo", ""]
    for part in chosen:
        def step(doing: str, part: int = part) -> None:
            progress(part, len(PARTS), PARTS[part - 1], doing)

        if part == 1:
            lines += _grid_part(out, step)
        elif part == 2:
            lines += _dwa_part(out, step)
        else:
            if 3 not in chosen or part == 3:
                lines += ["## 3. Global path + DWA with unknown obstacles (subgoal-12x12)", ""]
            lines += _subgoal_part(out, step, follow=part == 3, ext="mp4" if mp4 else "gif")
        step("")
    index = out / "index.md"
    index.write_text("\n".join(lines))
    return index


def _grid_part(out: FsPath, step: Callable[[str], None]) -> list[str]:
    """Part 1: Dijkstra and A* at weights 0, 1, 3 on two-walls."""
    from groundnav.scenarios import get_scenario
    from groundnav.viz.animate import animate_search
    from groundnav.viz.plot import plot_compare, plot_search, save_figure

    step("planning with 4 planners")
    specs = [("dijkstra", 0.0), ("astar", 0.0), ("astar", 1.0), ("astar", 3.0)]
    res = compare_planners(scenario_problem(get_scenario("two-walls")), specs,
                           record_explored=True)
    step("writing two-walls-compare.png")
    save_figure(plot_compare(res.grid, res.paths, labels=res.labels, inflated=res.robot_radius),
                out / "two-walls-compare.png")
    step("writing two-walls-astar.png")
    save_figure(plot_search(res.grid, res.paths[2], inflated=res.robot_radius),
                out / "two-walls-astar.png")
    step("writing the search animation two-walls-astar-search.gif")
    animate_search(res.grid, res.paths[2], out / "two-walls-astar-search.gif",
                   inflated=res.robot_radius)
    lines = [
        "## 1. Grid planning on two-walls",
        "",
        "![compare](two-walls-compare.png)",
        "",
        "Look at the explored cells: Dijkstra and A* with weight 0 expand the same set, A* (w=1) "
        "finds the same optimal cost with far fewer expansions, and w=3 expands fewer still at a "
        "slightly longer path.",
        "",
        "| planner | cost (m) | expanded | time (ms) |",
        "| --- | --- | --- | --- |",
    ]
    lines += [f"| {r['planner']} | {r['cost']:.3f} | {r['expanded']} | {r['time_ms']:.2f} |"
              for r in res.rows()]
    return lines + ["", "![A* search](two-walls-astar-search.gif)", "",
                    "The animation shows A* popping cells in order, then the path.", ""]


def _dwa_part(out: FsPath, step: Callable[[str], None]) -> list[str]:
    """Part 2: the Dynamic Window Approach on dwa-field."""
    from groundnav.navigation.navigator import run
    from groundnav.scenarios import get_scenario
    from groundnav.viz.animate import animate_run
    from groundnav.viz.plot import plot_run, save_figure

    step("simulating")
    trace = run(get_scenario("dwa-field"), record_samples=True)
    step("writing dwa-field.png")
    save_figure(plot_run(trace), out / "dwa-field.png")
    step(f"writing the animation dwa-field.gif ({trace.steps} steps)")
    animate_run(trace, out / "dwa-field.gif", show_samples=True)
    m = trace.metrics
    return [
        "## 2. Dynamic Window Approach on dwa-field",
        "",
        "![dwa](dwa-field.gif)",
        "",
        f"Outcome **{m.outcome}** in {m.time:.1f} s, min clearance {m.min_clearance:.2f} m. Watch "
        "the fan of sampled trajectories (coloured by cost) and the chosen one bending around "
        "the obstacles while speed builds up within the acceleration limits.",
        "",
        "![dwa final](dwa-field.png)",
        "",
    ]


def _subgoal_part(out: FsPath, step: Callable[[str], None], follow: bool,
                  ext: str) -> list[str]:
    """Parts 3 and 4: subgoal-12x12 with and without following the global path."""
    from groundnav.navigation.navigator import run
    from groundnav.scenarios import get_scenario
    from groundnav.viz.animate import animate_run
    from groundnav.viz.plot import plot_run, save_figure

    tag = "follow" if follow else "nofollow"
    step("simulating")
    sc = get_scenario("subgoal-12x12").with_overrides({"navigation.follow_global": follow})
    trace = run(sc)
    step(f"writing subgoal-{tag}.png")
    save_figure(plot_run(trace), out / f"subgoal-{tag}.png")
    step(f"writing the animation subgoal-{tag}.{ext} ({trace.steps} steps)")
    animate_run(trace, out / f"subgoal-{tag}.{ext}")
    m = trace.metrics
    what = ("DWA steers to one sub-goal of the global path at a time and the planner replans "
            "when a sensed obstacle blocks the path" if follow else
            "DWA sees only the final goal; the global path is drawn for reference")
    return [
        f"### follow_global = {str(follow).lower()}",
        "",
        f"![{tag}](subgoal-{tag}.{ext})" if ext == "gif" else
        f"[animation](subgoal-{tag}.{ext}) ![{tag}](subgoal-{tag}.png)",
        "",
        f"{what}. Outcome **{m.outcome}** in {m.time:.1f} s, {m.replans} replans, "
        f"{m.sensed_unknown} unknown obstacles sensed, max deviation from the initial "
        f"global path {m.max_path_deviation:.2f} m.",
        "",
    ]
