"""Animations of a grid search and of a navigation run, written as GIF or MP4.

Frames are rendered by blitting (Matplotlib's "Faster rendering by using blitting" tutorial,
https://matplotlib.org/stable/users/explain/animations/blitting.html): the static artists (grid,
known obstacles, axes, legend) are drawn once into a saved background, and per frame only the
moving artists are redrawn on top of it with ``Figure.draw_artist``. That keeps a 300-frame GIF
to a few seconds; a full ``savefig`` per frame (what ``matplotlib.animation.PillowWriter`` does)
took about 25 s, most of it re-rendering text, plus a Pillow quantisation per frame.
GIFs are written with Pillow (a core dependency, the same library PillowWriter uses); MP4 with
``imageio_ffmpeg.write_frames`` from the optional ``video`` extra, which bundles its own ffmpeg.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path as FsPath

import numpy as np
from matplotlib.artist import Artist
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from PIL import Image

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.planning.path import Path
from groundnav.sim.trace import Trace
from groundnav.viz.plot import (
    LEGEND_FONTSIZE,
    OUTCOME_COLORS,
    TITLE_FONTSIZE,
    close_figure,
    draw_grid,
    draw_run,
    fit_to_content,
    grid_legend_handles,
    new_figure,
    resolve_inflation,
    run_title,
    search_title,
)

FORMATS = (".gif", ".mp4")
MP4_EXTRA_MESSAGE = (
    "MP4 output needs the optional extra: pip install 'groundnav[video]' (or write a .gif)"
)
DPI = 80


def _check_out(out: str | FsPath) -> FsPath:
    """``out`` as a Path with a supported suffix, else ConfigError naming the valid ones."""
    path = FsPath(out)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise ConfigError(
            f"animation output suffix must be one of {', '.join(FORMATS)}, "
            f"got {suffix or '(none)'!r} in {str(path)!r}"
        )
    return path


def _imageio_ffmpeg():
    """The imageio_ffmpeg module, or ConfigError naming the optional extra."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise ConfigError(MP4_EXTRA_MESSAGE) from None
    return imageio_ffmpeg


def _check_int(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ConfigError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _check_fps(fps: object) -> float:
    try:
        f = float(fps)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ConfigError(f"fps must be a finite number > 0, got {fps!r}") from None
    if isinstance(fps, bool) or not math.isfinite(f) or f <= 0:
        raise ConfigError(f"fps must be a finite number > 0, got {fps!r}")
    return f


def _even_figsize(width_in: float, height_in: float) -> tuple[float, float]:
    """Figure size whose pixel dimensions at ``DPI`` are even (H.264 with yuv420p needs that)."""
    w = 2 * math.ceil(width_in * DPI / 2 - 1e-6)
    h = 2 * math.ceil(height_in * DPI / 2 - 1e-6)
    return max(w, 16) / DPI, max(h, 16) / DPI


def _fit_even(fig: Figure) -> None:
    """Size ``fig`` to its content (nothing clipped), rounded up to even pixel dimensions."""
    fit_to_content(fig)
    fig.set_size_inches(*_even_figsize(*fig.get_size_inches()))


def _write_gif(out: FsPath, frames: Iterable[np.ndarray], fps: float) -> None:
    """Write RGB frames as a looping GIF (one adaptive palette per frame, no dithering)."""
    images = [
        Image.fromarray(f).quantize(
            colors=256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE
        )
        for f in frames
    ]
    images[0].save(
        out,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=max(int(round(1000.0 / fps)), 20),
        loop=0,
    )


def _write_mp4(out: FsPath, frames: Iterable[np.ndarray], fps: float) -> None:
    """Write RGB frames as H.264 MP4 through imageio-ffmpeg's bundled ffmpeg."""
    ffmpeg = _imageio_ffmpeg()
    writer = None
    try:
        for frame in frames:
            if writer is None:
                h, w = frame.shape[:2]
                writer = ffmpeg.write_frames(
                    str(out), (w, h), fps=fps, codec="libx264", macro_block_size=2
                )
                writer.send(None)
            writer.send(np.ascontiguousarray(frame))
    finally:
        if writer is not None:
            writer.close()


def _with_artists_above(dynamic: Sequence[Artist]) -> list[Artist]:
    """``dynamic`` plus every data artist (and Axes legend) at or above the lowest dynamic zorder
    in the same Axes, sorted by zorder: blitted artists are painted over the background, so what
    must stay on top of them is redrawn too."""
    chosen = list(dict.fromkeys(dynamic))
    for ax in {a.axes for a in dynamic if a.axes is not None}:
        zmin = min(a.get_zorder() for a in dynamic if a.axes is ax)
        legend = ax.get_legend()
        above = [*ax.images, *ax.collections, *ax.lines, *ax.patches, *ax.texts]
        above += [legend] if legend is not None else []
        chosen += [a for a in above if a.get_zorder() >= zmin and a not in chosen]
    return sorted(chosen, key=lambda a: a.get_zorder())


def render_frames(
    fig: Figure,
    dynamic: Sequence[Artist],
    updates: Iterable[Callable[[], None]],
) -> Iterable[np.ndarray]:
    """Yield one RGB frame (H, W, 3) per update callable, redrawing only ``dynamic`` artists.

    The constrained layout is run once and then switched off so the axes do not move between
    frames; everything not in ``dynamic`` is rendered once into the blitting background.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to render.
    dynamic : sequence of matplotlib.artist.Artist
        The artists the updates change, redrawn every frame.
    updates : iterable of callable
        Each sets the artists to one frame's state.

    Yields
    ------
    numpy.ndarray
        uint8 RGB frame (H, W, 3).
    """
    canvas = FigureCanvasAgg(fig)
    fig.draw_without_rendering()
    fig.set_layout_engine(None)
    dynamic = _with_artists_above(dynamic)
    for artist in dynamic:
        artist.set_animated(True)
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    for update in updates:
        update()
        canvas.restore_region(background)
        for artist in dynamic:
            fig.draw_artist(artist)
        yield np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


def _write(out: FsPath, frames: Iterable[np.ndarray], fps: float) -> FsPath:
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix.lower() == ".mp4":
        _write_mp4(out, frames, fps)
    else:
        _write_gif(out, frames, fps)
    return out


# ----------------------------------------------------------------- search
def animate_search(
    grid: OccupancyGrid,
    path: Path,
    out: str | FsPath,
    inflated: OccupancyGrid | float | None = None,
    fps: float = 20,
    max_frames: int = 150,
) -> FsPath:
    """Animate a search: explored cells appear in expansion order (in batches so the frame count
    stays <= ``max_frames``), then the path is drawn. Writes ``out`` (.gif or .mp4).

    Parameters
    ----------
    grid : OccupancyGrid
        The raw map.
    path : Path
        The query's result (its ``explored`` cells are animated).
    out : str or pathlib.Path
        Output file, ``.gif`` or ``.mp4`` (mp4 needs the ``video`` extra).
    inflated : OccupancyGrid, float or None
        The inflated grid or its radius in m, to shade the inflation zone.
    fps : float
        Frames per second, > 0.
    max_frames : int
        Most frames written, >= 2.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    ConfigError
        If the suffix, ``fps`` or ``max_frames`` is invalid or mp4 support is missing.
    """
    out = _check_out(out)
    fps = _check_fps(fps)
    max_frames = _check_int("max_frames", max_frames, 2)
    if out.suffix.lower() == ".mp4":
        _imageio_ffmpeg()
    explored = np.asarray(path.explored, dtype=np.int64).reshape(-1, 2)
    n = len(explored)
    order = np.full(grid.shape, np.nan)
    if n:
        order[explored[:, 0], explored[:, 1]] = np.arange(n)
    batches = max(1, min(max_frames - 1, n))
    ends = np.unique(np.linspace(0, n, batches + 1).round().astype(int)[1:])

    aspect = grid.rows / grid.cols
    fig = new_figure(figsize=_even_figsize(5.5, max(2.4, 5.5 * aspect + 1.4)), dpi=DPI)
    try:
        ax = fig.add_subplot()
        infl = resolve_inflation(grid, inflated)
        draw_grid(ax, grid, infl)
        xmin, xmax, ymin, ymax = grid.extent
        image = ax.imshow(
            np.full(grid.shape, np.nan),
            origin="lower",
            extent=(xmin, xmax, ymin, ymax),
            interpolation="nearest",
            cmap="viridis",
            vmin=0,
            vmax=max(n - 1, 1),
            alpha=0.6,
            zorder=1,
        )
        pts = np.asarray(path.points, dtype=float)
        (line,) = ax.plot([], [], color="tab:red", lw=2.0, zorder=3, label="path")
        (start,) = ax.plot(*pts[0], "o", color="tab:green", ms=8, zorder=4, label="start")
        (goal,) = ax.plot(*pts[-1], "*", color="gold", mec="k", ms=13, zorder=4, label="goal")
        handles = [line, start, goal, *grid_legend_handles(grid, infl)]
        fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 4),
                   fontsize=LEGEND_FONTSIZE, frameon=False)
        title = ax.set_title(search_title(path), fontsize=TITLE_FONTSIZE)

        def explore(end: int) -> Callable[[], None]:
            def update() -> None:
                image.set_data(np.where(order < end, order, np.nan))
                title.set_text(f"{path.planner}: expanded {end} / {n}")

            return update

        def finish() -> None:
            image.set_data(order)
            line.set_data(pts[:, 0], pts[:, 1])
            title.set_text(search_title(path))

        _fit_even(fig)
        updates = [explore(int(e)) for e in ends] + [finish]
        frames = render_frames(fig, [image, line, title], updates)
        return _write(out, frames, fps)
    finally:
        close_figure(fig)


# ----------------------------------------------------------------- run
def frame_steps(n_steps: int, max_frames: int) -> np.ndarray:
    """Steps 0..n_steps to show, evenly subsampled to at most ``max_frames`` (always the last).

    Examples
    --------
    >>> frame_steps(3, 10), frame_steps(100, 5)
    (array([0, 1, 2, 3]), array([  0,  25,  50,  75, 100]))
    """
    if n_steps + 1 <= max_frames:
        return np.arange(n_steps + 1)
    return np.unique(np.linspace(0, n_steps, max_frames).round().astype(int))


def animate_run(
    trace: Trace,
    out: str | FsPath,
    fps: float | None = None,
    show_samples: bool = False,
    max_frames: int = 300,
) -> FsPath:
    """Animate a run step by step and write ``out`` (.gif or .mp4).

    Each frame shows what :func:`groundnav.viz.plot.draw_run` draws at that step; steps are
    subsampled to at most ``max_frames``. ``fps=None`` plays at (about) real time, kept within
    1..30 frames per second. ``show_samples`` draws all DWA samples coloured by cost when the
    trace recorded them.

    Parameters
    ----------
    trace : Trace
        The run.
    out : str or pathlib.Path
        Output file, ``.gif`` or ``.mp4`` (mp4 needs the ``video`` extra).
    fps : float or None
        Frames per second, > 0; None: about real time.
    show_samples : bool
        See above.
    max_frames : int
        Most frames written, >= 2.

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    ConfigError
        If the suffix, ``fps`` or ``max_frames`` is invalid or mp4 support is missing.
    """
    out = _check_out(out)
    max_frames = _check_int("max_frames", max_frames, 2)
    if out.suffix.lower() == ".mp4":
        _imageio_ffmpeg()
    steps = frame_steps(trace.steps, max_frames)
    if fps is None:
        times = np.asarray(trace.times, dtype=float)
        duration = float(times[-1] - times[0]) if len(times) > 1 else 0.0
        fps = float(np.clip((len(steps) - 1) / duration, 1.0, 30.0)) if duration > 0 else 10.0
    fps = _check_fps(fps)

    fig = new_figure(figsize=_even_figsize(7.6, 6.0), dpi=DPI)
    try:
        ax = fig.add_subplot()
        artists = draw_run(ax, trace, step=0, show_samples=show_samples, legend=False)
        fig.legend(handles=artists.legend_handles(), loc="outside right upper",
                   fontsize=LEGEND_FONTSIZE, frameon=False)
        title = ax.set_title(run_title(trace), fontsize=TITLE_FONTSIZE)
        last = len(steps) - 1

        def show(i: int, k: int) -> Callable[[], None]:
            def update() -> None:
                artists.update(k)
                final = i == last
                title.set_text(run_title(trace) if final else run_title(trace, k))
                title.set_color(OUTCOME_COLORS.get(trace.outcome, "k") if final else "k")

            return update

        _fit_even(fig)
        updates = [show(i, int(k)) for i, k in enumerate(steps)]
        frames = render_frames(fig, [*artists.dynamic, title], updates)
        return _write(out, frames, fps)
    finally:
        close_figure(fig)


__all__ = [
    "FORMATS",
    "MP4_EXTRA_MESSAGE",
    "animate_run",
    "animate_search",
    "frame_steps",
    "render_frames",
]
