"""``groundnav scenarios``: the built-in scenarios, one line each."""

from __future__ import annotations

import typer

from groundnav.cli.common import clean_errors


@clean_errors
def scenarios() -> None:
    """List the built-in scenarios."""
    from groundnav.scenarios import builtin_names, get_scenario

    for name in builtin_names():
        desc = " ".join(get_scenario(name).description.split())
        typer.echo(f"{name}: {desc}")
