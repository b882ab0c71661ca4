"""``groundnav demo``: the three classic exercises, written as figures, animations, index.md."""

from __future__ import annotations

import time
from pathlib import Path as FsPath
from typing import Annotated

import typer

from groundnav.cli.common import check_mp4, check_output_path, clean_errors
from groundnav.errors import ConfigError

#: Where the demo writes when ``--out`` is not given (git-ignored in a checkout).
DEFAULT_OUT = FsPath("groundnav-demo")


@clean_errors
def demo(
    out: Annotated[FsPath, typer.Option(help="Folder for figures and animations.")] = DEFAULT_OUT,
    video: Annotated[
        bool, typer.Option("--mp4/--gif", help="Write the navigation animation as MP4.")
    ] = False,
    part: Annotated[
        list[int] | None,
        typer.Option("--part", help="Run only this part, 1 to 4 (repeatable; default all).",
                     show_default=False),
    ] = None,
) -> None:
    """Run the three classic exercises and write their figures, animations and index.md.

    Prints one line per step of each part (``[part/parts] title: what it is doing``) and the
    part's time when it is done."""
    from groundnav.experiments.demo import PARTS, run_demo

    if part and any(not 1 <= k <= len(PARTS) for k in part):
        raise ConfigError(f"--part must be 1 to {len(PARTS)}, got {part}")
    check_output_path("--out", out, "folder")
    if video:
        check_mp4()
    t0 = time.perf_counter()
    started: dict[int, float] = {}

    def progress(part: int, parts: int, title: str, doing: str) -> None:
        now = time.perf_counter()
        begun = started.setdefault(part, now)
        what = doing or f"done in {now - begun:.1f} s"
        typer.echo(f"[{part}/{parts}] {title}: {what}")

    index = run_demo(out, mp4=video, progress=progress, parts=part or None)
    typer.echo(f"wrote {index} ({time.perf_counter() - t0:.1f} s)")
