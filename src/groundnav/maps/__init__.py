"""Map loaders and writers; :func:`load` picks one from the file suffix.

- ``.yaml`` / ``.yml``: ROS map_server YAML + image (:mod:`groundnav.maps.ros`)
- ``.map``: MovingAI benchmark grid (:mod:`groundnav.maps.movingai`)
- image suffixes (:data:`groundnav.maps.image.IMAGE_SUFFIXES`): a plain picture, dark = obstacle
  (:mod:`groundnav.maps.image`); needs a resolution
"""

from __future__ import annotations

import os
from pathlib import Path

from groundnav.errors import MapError, short_repr
from groundnav.grid import OccupancyGrid
from groundnav.maps import image, movingai, ros
from groundnav.maps._files import is_file, shown

__all__ = ["ACCEPTED_SUFFIXES", "image", "load", "movingai", "ros"]

YAML_SUFFIXES: tuple[str, ...] = (".yaml", ".yml")
MOVINGAI_SUFFIXES: tuple[str, ...] = (".map",)

#: Every suffix :func:`load` understands (lower case; matching ignores case).
ACCEPTED_SUFFIXES: tuple[str, ...] = YAML_SUFFIXES + MOVINGAI_SUFFIXES + image.IMAGE_SUFFIXES


def _apply_unknown(grid: OccupancyGrid, unknown_free: bool) -> OccupancyGrid:
    """Fold ``unknown`` into ``occupied`` (planners avoid it) unless unknown counts as free."""
    if grid.unknown is None or not grid.unknown.any():
        return grid
    occ = grid.occupied & ~grid.unknown if unknown_free else grid.occupied | grid.unknown
    return OccupancyGrid(occ, grid.resolution, grid.origin, grid.unknown)


def load(
    path: str | os.PathLike[str],
    resolution: float | None = None,
    unknown_free: bool = False,
    origin: tuple[float, float] = (0.0, 0.0),
    *,
    ignore_yaw: bool = False,
) -> OccupancyGrid:
    """Load a map file, choosing the loader from its suffix.

    ``resolution`` (m/cell) and ``origin`` (m) are needed for plain images. A YAML file carries
    its own (``origin`` is then unused; passing ``resolution`` raises MapError). For MovingAI
    ``.map`` files, which have unit cells at (0, 0), a given ``resolution`` and ``origin`` replace
    those.
    ``unknown_free=False`` makes unknown cells occupied for planners; the ``unknown`` mask is kept
    either way so plots can show it.

    Parameters
    ----------
    path : str or os.PathLike
        Map file; its suffix (case-insensitive) must be in ``ACCEPTED_SUFFIXES``.
    resolution : float or None
        Cell side in m/cell: required for images, optional for ``.map``, refused for YAML.
    unknown_free : bool
        Treat unknown cells as free instead of occupied.
    origin : tuple of float
        (x, y) in m of the lower-left corner, for images and ``.map`` files.
    ignore_yaw : bool
        Load a ROS map whose origin has a nonzero yaw as if the yaw were 0 (refused otherwise).

    Returns
    -------
    OccupancyGrid

    Raises
    ------
    MapError
        If the suffix is not accepted, the file is missing or malformed, a resolution is
        missing (images) or given (YAML), or ``origin`` is not two numbers.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     m = pathlib.Path(d) / "tiny.map"
    ...     _ = m.write_text("type octile\\nheight 2\\nwidth 3\\nmap\\n..@\\n...\\n")
    ...     load(m, resolution=0.5)
    OccupancyGrid(2x3 cells, resolution=0.5 m, origin=(0, 0), occupied=1)
    >>> load("notes.txt")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    groundnav.errors.MapError: map file 'notes.txt' has suffix '.txt', which groundnav cannot ...
    """
    p = Path(path)
    suffix = p.suffix.lower()
    accepted = ", ".join(ACCEPTED_SUFFIXES)
    if suffix not in ACCEPTED_SUFFIXES:
        raise MapError(
            f"map file {shown(p)} has suffix {short_repr(p.suffix, 40)}, which groundnav cannot "
            "read; "
            f"accepted suffixes: {accepted}"
        )
    if not is_file(p, "map file"):
        raise MapError(
            f"map file {shown(p)} does not exist or is not a file (accepted suffixes: {accepted})"
        )
    if suffix in YAML_SUFFIXES:
        if resolution is not None:
            raise MapError(
                f"resolution ({short_repr(resolution)}) cannot be given for {shown(p)}: a "
                "map_server YAML sets its own resolution; drop --resolution"
            )
        from groundnav.maps import ros

        return ros.load(p, unknown_free=unknown_free, ignore_yaw=ignore_yaw)
    if suffix in MOVINGAI_SUFFIXES:
        from groundnav.maps import movingai

        grid = movingai.load_map(p)
        try:
            custom_origin = tuple(origin) != (0.0, 0.0)
        except TypeError:
            raise MapError(
                f"origin must be two numbers (x, y) in metres, got {short_repr(origin)}"
            ) from None
        if resolution is not None or custom_origin:
            res = grid.resolution if resolution is None else image.check_resolution(resolution)
            grid = OccupancyGrid(grid.occupied, res, origin, grid.unknown)
        return _apply_unknown(grid, unknown_free)
    if resolution is None:
        raise MapError(
            f"image map {shown(p)} needs a resolution in m/pixel (--resolution), got none"
        )
    return _apply_unknown(image.load(p, resolution, origin), unknown_free)
