"""``groundnav demo``: the three classic exercises, written as figures, animations, index.md."""

from __future__ import annotations

import time
from pathlib import Path as FsPath
from typing import Annotated

import typer

from groundnav.cli.common import clean_errors

#: Where the demo writes when ``--out`` is not given (git-ignored in a checkout).
DEFAULT_OUT = FsPath("groundnav-demo")


@clean_errors
def demo(
    out: Annotated[FsPath, typer.Option(help="Folder for figures and animations.")] = DEFAULT_OUT,
    video: Annotated[
        bool, typer.Option("--mp4/--gif", help="Write the navigation animation as MP4.")
    ] = False,
) -> None:
    """Run the three classic exercises and write their figures, animations and index.md."""
    from groundnav.experiments.demo import run_demo

    t0 = time.perf_counter()
    index = run_demo(out, mp4=video, log=lambda m: typer.echo(m))
    typer.echo(f"wrote {index} ({time.perf_counter() - t0:.1f} s)")
