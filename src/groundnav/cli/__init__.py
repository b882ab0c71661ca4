"""The ``groundnav`` command line: plan, run, sweep, tune, bench, scenarios, demo.

One module per command (:mod:`~groundnav.cli.plan`, :mod:`~groundnav.cli.run`, ...) and one
shared module (:mod:`~groundnav.cli.common`). Every command turns a
:class:`~groundnav.errors.GroundnavError` (bad input, unreachable goal, malformed file) into one
line on stderr and exit code 2, with no traceback. ``--json`` output is the only thing printed on
stdout when it is asked for. Importing this package loads typer and nothing heavy: each command
imports the navigator, planners, scenarios or plots only when it runs.
"""

from __future__ import annotations

from typing import Annotated

import typer

from groundnav.cli import bench, demo, plan, run, scenarios, sweep, tune
from groundnav.cli.common import XYCommand

__all__ = ["app", "main"]

app = typer.Typer(
    name="groundnav",
    help="2D ground-robot path planning and collision avoidance.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _print_version(value: bool) -> None:
    if value:
        from groundnav.version import __version__

        typer.echo(f"groundnav {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[
        bool | None,
        typer.Option("--version", callback=_print_version, is_eager=True,
                     help="Print the version and exit."),
    ] = None,
) -> None:
    pass


app.command("plan", cls=XYCommand)(plan.plan)
app.command("run", cls=XYCommand)(run.run)
app.command("scenarios")(scenarios.scenarios)
app.command("demo")(demo.demo)
app.command("sweep")(sweep.sweep)
app.command("tune")(tune.tune)
app.add_typer(bench.app, name="bench")


def main() -> None:
    """Run the command line (``python -m groundnav``)."""
    app()
