"""What every command shares: clean errors, option checks, planner specs, tables, progress.

Nothing here imports more than typer at module level (rich is imported where a table or a bar
is drawn), so ``groundnav --help`` stays fast. Planner specs (``dijkstra``, ``astar``,
``astar:W``, ``jps``) are parsed here and nowhere else.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import re
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path as FsPath
from typing import Annotated, Any, TypeVar

import typer
from typer.core import TyperCommand

from groundnav.errors import ConfigError, GroundnavError
from groundnav.registry import PLANNERS

F = TypeVar("F", bound=Callable[..., Any])

# --------------------------------------------------------------------------- errors
def error_line(message: str) -> None:
    """Print ``error: message`` on stderr as one line (a multi-line message is joined)."""
    typer.echo(f"error: {' '.join(str(message).split())}", err=True)


def clean_errors(fn: F) -> F:
    """Report groundnav errors, out-of-memory and file system errors as one line + exit code 2,
    Ctrl-C as one line + exit code 130."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except GroundnavError as exc:
            error_line(str(exc))
            raise typer.Exit(2) from None
        except MemoryError:
            error_line("out of memory: the map or the sweep is too large for this machine")
            raise typer.Exit(2) from None
        except KeyboardInterrupt:
            error_line("interrupted")
            raise typer.Exit(130) from None
        except OSError as exc:  # a file system refusal the checks before the work could not see
            where = f" {shown_path(exc.filename)}" if exc.filename else ""
            error_line(f"cannot read or write{where}: {exc.strerror or exc}")
            raise typer.Exit(2) from None

    return wrapper  # type: ignore[return-value]


def note(message: str, quiet: bool) -> None:
    """Informational line: stdout normally, stderr when stdout carries data."""
    typer.echo(message, err=quiet)


def interrupted(done: int, total: int, out: Any) -> None:
    """Say what an interrupted sweep or benchmark kept, and exit with code 130."""
    of = f" of {total}" if total >= 0 else ""
    typer.echo(f"interrupted: {done}{of} runs kept in {out}; rerun with --resume to finish",
               err=True)
    raise typer.Exit(130)


# --------------------------------------------------------------------------- X Y options
_XY_OPTIONS = ("--obstacle", "--unknown-obstacle")


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def join_xy_options(args: list[str]) -> list[str]:
    """Rewrite ``--obstacle X Y`` as ``--obstacle X,Y`` (click options take a fixed arity, and
    a repeatable two-number option is not expressible in typer)."""
    out: list[str] = []
    i = 0
    while i < len(args):
        tok = args[i]
        if (tok in _XY_OPTIONS and i + 2 < len(args) and _is_number(args[i + 1])
                and _is_number(args[i + 2])):
            out += [tok, f"{args[i + 1]},{args[i + 2]}"]
            i += 3
            continue
        out.append(tok)
        i += 1
    return out


class XYCommand(TyperCommand):
    """A typer command whose ``--obstacle`` options take two numbers: ``--obstacle 5 5``."""

    def parse_args(self, ctx: typer.Context, args: list[str]) -> list[str]:
        return super().parse_args(ctx, join_xy_options(list(args)))


def parse_xy(name: str, text: str) -> tuple[float, float]:
    """``"X,Y"`` or ``"X Y"`` -> two finite floats (ConfigError naming option ``name``)."""
    parts = [p for p in re.split(r"[,\s]+", text.strip()) if p]
    try:
        x, y = (float(p) for p in parts)
    except ValueError:
        raise ConfigError(f"{name} expects two numbers 'X,Y', got {text!r}") from None
    check_finite(name, [x, y])
    return x, y


def parse_set(text: str, option: str = "--set") -> tuple[str, Any]:
    """``KEY=VALUE`` -> (schema key, value), as :func:`groundnav.scenarios.parse_assignment`,
    with a value the key cannot take (e.g. text for a radian key converted to degrees) refused
    as one ConfigError naming the option and the value."""
    from groundnav.scenarios import parse_assignment

    try:
        return parse_assignment(text)
    except (ValueError, TypeError, OverflowError) as exc:
        key = text.split("=", 1)[0].strip()
        raise ConfigError(f"{option} {shown_path(text, 80)}: not a valid value for {key!r} "
                          f"({' '.join(str(exc).split())[:120]})") from None


# --------------------------------------------------------------------------- value checks
def check_finite(name: str, values: Any) -> None:
    """Raise ConfigError when any number in ``values`` (nested lists allowed) is NaN or inf."""
    for v in values if isinstance(values, (list, tuple)) else [values]:
        if isinstance(v, (list, tuple)):
            check_finite(name, v)
        elif v is not None and not math.isfinite(float(v)):
            raise ConfigError(f"{name} must be finite, got {v!r}")


def check_positive(name: str, value: float | None) -> None:
    """Raise ConfigError unless ``value`` is None or a finite number > 0."""
    if value is not None and not (math.isfinite(value) and value > 0):
        raise ConfigError(f"{name} must be a finite number > 0, got {value!r}")


PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".ps", ".tif", ".tiff",
                 ".webp")
ANIMATION_SUFFIXES = (".gif", ".mp4")
TRACE_SUFFIXES = (".npz",)
BAG_SUFFIXES = (".mcap",)
#: The suffixes each kind of output file may have (``folder`` outputs have none).
OUTPUT_SUFFIXES = {"plot": PLOT_SUFFIXES, "animation": ANIMATION_SUFFIXES,
                   "trace": TRACE_SUFFIXES, "html": (".html", ".htm"), "bag": BAG_SUFFIXES}
#: The longest file or folder name (bytes) common file systems (ext4, APFS, NTFS) accept.
MAX_NAME_BYTES = 255


def shown_path(path: Any, limit: int = 120) -> str:
    """``repr`` of a path for an error line, its middle elided beyond ``limit`` characters."""
    text = str(path)
    if len(text) > limit:
        text = f"{text[: limit // 2]}...{text[-limit // 2:]}"
    return repr(text)


def check_path_names(option: str, path: FsPath) -> None:
    """Refuse a path with a file or folder name over :data:`MAX_NAME_BYTES` bytes (the OS would
    raise ``OSError: File name too long`` from the first ``stat``)."""
    for part in path.parts:
        n = len(os.fsencode(part))
        if n > MAX_NAME_BYTES:
            raise ConfigError(f"{option} {shown_path(path)}: a name in the path is {n} bytes "
                              f"long; the limit is {MAX_NAME_BYTES} bytes")


def _existing_ancestor(option: str, folder: FsPath, what: str) -> FsPath:
    """The nearest folder of ``folder`` (itself included) that exists; ConfigError when that
    is a file."""
    here = folder
    while not here.exists() and here != here.parent:
        here = here.parent
    if here.exists() and not here.is_dir():
        raise ConfigError(f"{option} {what}: {shown_path(here)} is a file, not a folder")
    return here


def _probe_folder(option: str, folder: FsPath, what: str) -> None:
    """Raise ConfigError unless a file can be created in the existing ``folder``."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise ConfigError(f"{option} {what}: cannot write in {shown_path(folder)} "
                          f"({exc.strerror or exc})") from None


def check_output_path(option: str, path: FsPath | str | None, kind: str) -> FsPath | None:
    """Check an output path before any work starts, creating its folder; returns it as a Path.

    ``kind`` is ``plot``, ``animation``, ``trace`` (a file whose suffix must be one of
    :data:`OUTPUT_SUFFIXES`; its missing parent folders are created) or ``folder`` (left for the
    work to create, but its nearest existing ancestor must be a writable folder: an existing
    file is refused). Every name must fit the file system and the place must be writable: a
    temporary file is created and removed there, and a file is opened for appending (an
    existing file is left unchanged) or created and removed. Raises ConfigError naming
    ``option`` and the path.
    """
    if path is None:
        return None
    p = FsPath(path)
    check_path_names(option, p)
    if kind == "folder":
        _probe_folder(option, _existing_ancestor(option, p, shown_path(p)), shown_path(p))
        return p
    valid = OUTPUT_SUFFIXES[kind]
    if p.suffix.lower() not in valid:
        raise ConfigError(f"{option} {shown_path(p)}: the suffix must be one of "
                          f"{', '.join(valid)}")
    if p.is_dir():
        raise ConfigError(f"{option} {shown_path(p)} is a folder; give a file name")
    _probe_folder(option, _existing_ancestor(option, p.parent, shown_path(p)), shown_path(p))
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        existed = p.exists()
        with open(p, "ab" if existed else "xb"):
            pass
        if not existed:
            p.unlink()
    except OSError as exc:
        raise ConfigError(f"{option} {shown_path(p)}: cannot write this file "
                          f"({exc.strerror or exc})") from None
    return p


def check_input_path(option: str, path: FsPath | str | None) -> None:
    """Refuse an input path whose names cannot exist (too long) before a loader stats it."""
    if path is not None:
        check_path_names(option, FsPath(path))


def check_scenario_arg(name: str) -> None:
    """A scenario argument that is a path must have names the file system can hold."""
    check_input_path("SCENARIO", name)


def check_outputs(plot: FsPath | None = None, animate: FsPath | None = None,
                  trace: FsPath | None = None) -> None:
    """Refuse unusable output paths before any work is done (not after a long run)."""
    check_output_path("--plot", plot, "plot")
    check_output_path("--animate", animate, "animation")
    check_output_path("--save-trace", trace, "trace")
    if animate is not None and animate.suffix.lower() == ".mp4":
        check_mp4()


def check_bag(path: FsPath | None) -> None:
    """Refuse an unusable ``--bag`` path, or a bag when the optional ros extra is missing."""
    if path is None:
        return
    import importlib.util

    if importlib.util.find_spec("rosbags") is None:
        raise ConfigError("--bag needs the optional extra ros: pip install 'groundnav[ros]'")
    check_output_path("--bag", path, "bag")


def check_mp4() -> None:
    """Refuse MP4 output when the optional video extra (imageio-ffmpeg) is missing."""
    import importlib.util

    if importlib.util.find_spec("imageio_ffmpeg") is None:
        raise ConfigError(
            "MP4 output needs the optional extra: pip install 'groundnav[video]' "
            "(or write a .gif)"
        )


# --------------------------------------------------------------------------- planner specs
#: The global planners a spec may name.
PLANNER_NAMES = tuple(sorted(PLANNERS.builtins, key=lambda n: (n != "dijkstra", n)))
#: Planners without a heuristic weight, and the weight they stand for.
FIXED_WEIGHT = {"dijkstra": 0.0, "jps": 1.0, "dstar-lite": 1.0, "theta*": 1.0,
                "lazy-theta*": 1.0}
# escaped (names such as "lazy-theta*" hold regex characters), longest first
_SPEC = re.compile(
    rf"^({'|'.join(re.escape(n) for n in sorted(PLANNER_NAMES, key=len, reverse=True))})"
    r"(?::([^:]+))?$"
)


def is_planner_spec(text: str) -> bool:
    """True when ``text`` has the form of a planner spec (its weight is checked on parsing)."""
    return _SPEC.match(text.strip().lower()) is not None


def parse_planner_spec(text: str) -> tuple[str, float]:
    """``dijkstra`` | ``astar`` | ``astar:W`` | ``jps`` | ``dstar-lite`` | ``theta*`` |
    ``lazy-theta*`` -> (planner, weight); planners that take no weight get the one they stand
    for (:data:`FIXED_WEIGHT`: Dijkstra 0, the others 1)."""
    m = _SPEC.match(text.strip().lower())
    if not m:
        raise ConfigError(
            f"planner spec {text!r} is not valid; use {', '.join(FIXED_WEIGHT)}, astar or "
            "astar:WEIGHT (e.g. astar:3)"
        )
    name, w = m.group(1), m.group(2)
    if name in FIXED_WEIGHT:
        if w is not None:
            raise ConfigError(f"{name} takes no weight (it is weight {FIXED_WEIGHT[name]:g}), "
                              f"got {text!r}")
        return name, FIXED_WEIGHT[name]
    try:
        weight = 1.0 if w is None else float(w)
    except ValueError:
        raise ConfigError(f"weight in {text!r} must be a number >= 0") from None
    if not (math.isfinite(weight) and weight >= 0):
        raise ConfigError(f"weight in {text!r} must be a finite number >= 0")
    return name, weight


def check_planner(planner: str, weight: float) -> None:
    """Refuse a ``--planner`` name that is not a planner, or Dijkstra / JPS with a weight."""
    if planner not in PLANNER_NAMES:
        raise ConfigError(f"--planner must be {' or '.join(PLANNER_NAMES)}, got {planner!r}")
    fixed = FIXED_WEIGHT.get(planner)
    if fixed is not None and weight != fixed:
        raise ConfigError(
            f"{planner} has no heuristic weight (it is weight {fixed:g}), got --weight "
            f"{weight:g}; use --planner astar --weight W"
        )


# --------------------------------------------------------------------------- tables
def fmt_number(v: Any) -> str:
    """A table cell for the terminal: 4 significant digits, large numbers without exponent."""
    if isinstance(v, float):
        return f"{v:.4g}" if abs(v) < 1e4 else f"{v:.0f}"
    return "" if v is None else str(v)


def print_table(columns: list[str], rows: list[dict], title: str | None = None) -> None:
    """Print a rich table on stdout, as wide as it needs (never truncating cells)."""
    from rich.console import Console
    from rich.measure import Measurement
    from rich.table import Table

    table = Table(*columns, title=title)
    for r in rows:
        table.add_row(*[str(r.get(c, "")) for c in columns])
    console = Console()
    needed = Measurement.get(console, console.options.update(max_width=100_000), table).maximum
    if needed > console.width:
        console = Console(width=needed)
    console.print(table)


# --------------------------------------------------------------------------- progress
ProgressCallback = Callable[[int, int, dict], None]


@contextlib.contextmanager
def progress_bar(description: str, enabled: bool = True) -> Iterator[ProgressCallback]:
    """A rich progress bar with ETA on stderr, as a ``progress(done, total, row)`` callback.

    The bar appears on the first call, so argument errors raised before it print alone.
    """
    if not enabled:
        yield lambda done, total, row: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                   TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn(),
                   console=Console(stderr=True), transient=False)
    task: list[Any] = []

    def update(done: int, total: int, row: dict) -> None:
        if not task:
            bar.start()
            task.append(bar.add_task(description, total=None))
        bar.update(task[0], completed=done, total=total)

    try:
        yield update
    finally:
        if task:
            bar.stop()


# --------------------------------------------------------------------------- shared options
Workers = Annotated[
    int | None, typer.Option(help="Worker processes (default: all CPUs; 1 = in-process).")
]
ExecutorOpt = Annotated[str, typer.Option("--executor", help="local or dask.")]
Scheduler = Annotated[
    str | None, typer.Option(help="Dask scheduler address tcp://HOST:PORT (with --executor dask).")
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print only JSON on stdout.")]
