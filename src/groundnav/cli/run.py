"""``groundnav run``: one navigation scenario, with overrides, figures, animation and trace."""

from __future__ import annotations

import json
from pathlib import Path as FsPath
from typing import Annotated, Any

import typer

from groundnav.cli.common import (
    check_bag,
    check_finite,
    check_output_path,
    check_outputs,
    check_scenario_arg,
    clean_errors,
    error_line,
    note,
    parse_set,
    parse_xy,
)


def run_overrides(
    sets: list[str] | None,
    start: tuple[float, float, float] | None,
    goal: tuple[float, float] | None,
    follow_global: bool | None,
    waypoint_stride: int | None,
    subgoal_mode: str | None,
    lookahead: float | None,
) -> dict[str, Any]:
    """The scenario overrides the options ask for (``--set`` first, then the named options)."""
    over: dict[str, Any] = {}
    for s in sets or []:
        k, v = parse_set(s)
        over[k] = v
    if start is not None:
        check_finite("--start", start)
        over["start"] = list(start)
    if goal is not None:
        check_finite("--goal", goal)
        over["goal"] = list(goal)
    if follow_global is not None:
        over["navigation.follow_global"] = follow_global
    if waypoint_stride is not None:
        over["navigation.waypoint_stride"] = waypoint_stride
    if subgoal_mode is not None:
        over["navigation.subgoal_mode"] = subgoal_mode
    if lookahead is not None:
        over["navigation.lookahead"] = lookahead
    return over


def _metres(v: float) -> str:
    """Millimetre precision, or 3 significant digits for an absurd value (a 1e308 radius)."""
    return f"{v:.3f}" if abs(v) < 1e6 else f"{v:.3g}"


@clean_errors
def run(
    scenario: Annotated[str, typer.Argument(help="Built-in scenario name or a YAML file.")],
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="Override a scenario key: KEY=VALUE (repeatable).",
                     show_default=False),
    ] = None,
    start: Annotated[
        tuple[float, float, float] | None, typer.Option(help="Start X Y YAW (m, m, rad).")
    ] = None,
    goal: Annotated[tuple[float, float] | None, typer.Option(help="Goal X Y (m).")] = None,
    obstacle: Annotated[
        list[str] | None,
        typer.Option(metavar="X Y", help="Extra known obstacle (repeatable).",
                     show_default=False),
    ] = None,
    unknown_obstacle: Annotated[
        list[str] | None,
        typer.Option(metavar="X Y", help="Extra obstacle only the sensor finds (repeatable).",
                     show_default=False),
    ] = None,
    follow_global: Annotated[
        bool | None,
        typer.Option("--follow-global/--no-follow-global",
                     help="Feed the global path to DWA as sub-goals, or only the final goal."),
    ] = None,
    waypoint_stride: Annotated[int | None, typer.Option(help="Every Nth waypoint.")] = None,
    subgoal_mode: Annotated[str | None, typer.Option(help="stride or lookahead.")] = None,
    lookahead: Annotated[float | None, typer.Option(help="Lookahead distance (m).")] = None,
    plot: Annotated[FsPath | None, typer.Option(help="Write the final state figure.")] = None,
    animate: Annotated[FsPath | None, typer.Option(help="Write an animation (GIF/MP4).")] = None,
    show_samples: Annotated[
        bool, typer.Option("--show-samples", help="Draw all sampled trajectories, by cost.")
    ] = False,
    save_trace: Annotated[FsPath | None, typer.Option(help="Save the trace (.npz).")] = None,
    html: Annotated[
        FsPath | None,
        typer.Option(help="Write an interactive viewer (one self-contained .html file)."),
    ] = None,
    bag: Annotated[
        FsPath | None,
        typer.Option(help="Write a rosbag2 MCAP file (/map, /plan, /cmd_vel, /odom, /tf, /scan, "
                          "/local_plan; /candidates with --show-samples). Needs groundnav[ros]."),
    ] = None,
    oracle_tracks: Annotated[
        bool, typer.Option("--oracle-tracks", help="Give the controller the moving obstacles' "
                           "true states instead of the tracker's (tracking.oracle).")
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the run summary as JSON.")] = False,
) -> None:
    """Run a navigation scenario (DWA, optionally following a global path).

    Exits 0 when the run ends (reached, collision, timeout or stuck: the summary says which) and
    2 when there is no path to the goal (after printing the summary and writing the files).
    """
    from groundnav.scenarios import get_scenario

    check_outputs(plot, animate, save_trace)
    check_output_path("--html", html, "html")
    check_bag(bag)
    check_scenario_arg(scenario)
    sc = get_scenario(scenario)
    over = run_overrides(set_, start, goal, follow_global, waypoint_stride, subgoal_mode,
                         lookahead)
    if obstacle:
        over["map.obstacles"] = [list(o) for o in sc.map.obstacles] + [
            list(parse_xy("--obstacle", o)) for o in obstacle
        ]
    if oracle_tracks:
        over["tracking.oracle"] = True
    if unknown_obstacle:
        over["unknown_obstacles"] = [list(o) for o in sc.unknown_obstacles] + [
            list(parse_xy("--unknown-obstacle", o)) for o in unknown_obstacle
        ]
    if over:
        sc = sc.with_overrides(over)

    from groundnav.navigation.navigator import Navigator

    samples = html is not None or (show_samples and (animate is not None or bag is not None))
    trace = Navigator(sc, record_samples=samples, record_scan=bag is not None).run()
    summary = trace.summary()
    if as_json:
        typer.echo(json.dumps(summary))
    else:
        typer.echo(
            f"{sc.name}: {summary['outcome']} after {summary['time']:.1f} s, "
            f"{summary['path_length']:.2f} m driven, min clearance "
            f"{_metres(summary['min_clearance'])} m, {summary['replans']} replans, "
            f"{summary['recoveries']} recoveries ({summary['mean_step_ms']:.2f} ms/step)"
        )
        if summary.get("reason"):
            typer.echo(f"reason: {summary['reason']}")
    if save_trace:
        trace.save(save_trace)
        note(f"wrote {save_trace}", as_json)
    if bag:
        from groundnav.ros.bag import write_bag

        write_bag(trace, bag)
        note(f"wrote {bag}", as_json)
    if plot:
        from groundnav.viz.plot import plot_run, save_figure

        save_figure(plot_run(trace), plot)
        note(f"wrote {plot}", as_json)
    if animate:
        from groundnav.viz.animate import animate_run

        animate_run(trace, animate, show_samples=show_samples)
        note(f"wrote {animate}", as_json)
    if html:
        from groundnav.viz.html import write_html

        write_html(trace, html)
        note(f"wrote {html}", as_json)
    if summary["outcome"] == "no_path":
        reason = " ".join(str(summary.get("reason") or "").split()) or "no path to the goal"
        error_line(reason if reason.startswith("no path") else f"no path: {reason}")
        raise typer.Exit(2)
