"""ROS map_server maps: a YAML metadata file plus an occupancy image (PGM, PNG, ...).

Semantics follow the ROS ``map_server`` documentation (wiki.ros.org/map_server, "Map format"; the
``MapMode`` notes at docs.ros.org/api/map_server/html/image__loader_8h.html) and the loaders
themselves: nav2 ``nav2_map_server/src/map_io.cpp`` (github.com/ros-navigation/navigation2) and
ROS 1 ``map_server/src/image_loader.cpp`` (github.com/ros-planning/navigation):

- Required keys: ``image`` (absolute, or relative to the YAML file's folder), ``resolution``
  (m/pixel), ``origin`` ``[x, y, yaw]`` (pose of the lower-left pixel), ``negate`` (0/1),
  ``occupied_thresh`` and ``free_thresh``. ``mode`` is optional: ``trinary`` (default),
  ``scale`` or ``raw``. Unlike map_server, which ignores keys it does not know, groundnav
  refuses them (naming the valid keys), so that a typo such as ``mdoe: raw`` is not silently
  read as the default.
- A pixel's shade is the mean of its channels; in trinary mode an alpha channel (opacity,
  255 = opaque) is averaged in with the colour channels, as map_server does. Occupancy is
  ``p = (255 - mean) / 255`` (``mean / 255`` with ``negate: 1``); a cell is occupied when
  ``p > occupied_thresh``, free when ``p < free_thresh``, otherwise unknown.
- ``scale`` mode: any pixel that is not fully opaque is unknown, then the same thresholds apply;
  map_server gives pixels between the thresholds a graded cost, which a boolean grid cannot hold,
  so groundnav marks them unknown (planners then avoid them unless unknown counts as free).
- ``raw`` mode: the colour mean (no alpha, no negate) is the cell value; values 0..100 are an
  occupancy percentage, anything else is unknown. groundnav classifies ``value / 100`` with the
  thresholds above.
- The image's top row is the top of the map (groundnav row ``rows - 1``).

:class:`~groundnav.grid.OccupancyGrid` is axis-aligned. ROS says "many parts of the system"
ignore the origin yaw; groundnav does not do so silently: :func:`load_metadata` keeps the yaw in
:class:`RosMapInfo`, and :func:`load` refuses a nonzero yaw (every obstacle would be misplaced)
unless called with ``ignore_yaw=True``.

The YAML is read by :func:`groundnav.yamlsafe.load` (size, depth and alias limits).

:func:`save` writes what ROS ``map_saver`` writes: a P5 PGM with 0 = occupied, 254 = free and
205 = unknown, and a YAML with ``negate: 0``, ``occupied_thresh: 0.65``, ``free_thresh: 0.196``.
"""

from __future__ import annotations

import difflib
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from PIL import Image

from groundnav import yamlsafe
from groundnav.errors import MapError, short_repr
from groundnav.grid import OccupancyGrid
from groundnav.maps import image as _image
from groundnav.maps._files import is_file, read_bytes, shown

__all__ = ["MODES", "RosMapInfo", "load", "load_metadata", "save"]

#: Map modes map_server understands; ``trinary`` is the default.
MODES: tuple[str, ...] = ("trinary", "scale", "raw")

REQUIRED_KEYS: tuple[str, ...] = (
    "image",
    "resolution",
    "origin",
    "negate",
    "occupied_thresh",
    "free_thresh",
)

#: Every key a map YAML may hold: the required ones and ``mode``.
KNOWN_KEYS: tuple[str, ...] = (*REQUIRED_KEYS, "mode")

#: Pixel values map_saver writes.
OCCUPIED_PIXEL = 0
FREE_PIXEL = 254
UNKNOWN_PIXEL = 205

#: Thresholds map_saver writes into the YAML it saves.
SAVE_OCCUPIED_THRESH = 0.65
SAVE_FREE_THRESH = 0.196


@dataclass(frozen=True)
class RosMapInfo:
    """Validated contents of a map_server YAML file; ``image`` is resolved against its folder.

    ``resolution`` is in m/pixel, ``origin`` is (x (m), y (m), yaw (rad)) of the lower-left
    pixel, the thresholds are occupancy probabilities in [0, 1] and ``mode`` is ``trinary``,
    ``scale`` or ``raw`` (map_server's meanings).
    """

    yaml_path: Path
    image: Path
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str = "trinary"

    @property
    def origin_yaw(self) -> float:
        """Yaw (rad) of the map origin; :func:`load` refuses a nonzero one (see the module)."""
        return self.origin[2]


# ----------------------------------------------------------------- YAML parsing and validation
def _where(path: Path, key: str) -> str:
    return f"{shown(path)}: key {key!r}"


def _number(path: Path, key: str, value: Any, valid: str) -> float:
    """A finite real number (YAML int or float, not a bool or string) or MapError."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MapError(f"{_where(path, key)} must be {valid}, got {short_repr(value)}")
    v = float(value)
    if not math.isfinite(v):
        raise MapError(f"{_where(path, key)} must be {valid}, got {short_repr(value)}")
    return v


def _parse_yaml(path: Path) -> dict[str, Any]:
    if not is_file(path, "map YAML file"):
        raise MapError(f"map YAML file {shown(path)} does not exist or is not a file")
    raw = read_bytes(path, "map YAML file")
    doc = yamlsafe.load(raw, shown(path), error=MapError).data
    if not isinstance(doc, dict):
        raise MapError(
            f"{shown(path)}: a map YAML must be a mapping with keys {', '.join(REQUIRED_KEYS)}; "
            f"got {type(doc).__name__}"
        )
    unknown = [k for k in doc if k not in KNOWN_KEYS]
    if unknown:
        key = unknown[0]
        close = difflib.get_close_matches(str(key), KNOWN_KEYS, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise MapError(
            f"{shown(path)}: unknown key {short_repr(key, 40)}{hint}; valid keys: "
            f"{', '.join(KNOWN_KEYS)}"
        )
    missing = [k for k in REQUIRED_KEYS if k not in doc]
    if missing:
        raise MapError(
            f"{shown(path)}: missing required key(s) {', '.join(missing)}; a map_server YAML "
            f"needs {', '.join(REQUIRED_KEYS)} (mode is optional, default trinary)"
        )
    return doc


def load_metadata(path: str | os.PathLike[str]) -> RosMapInfo:
    """Read and validate a map_server YAML file without decoding its image.

    Parameters
    ----------
    path : str or os.PathLike
        The map YAML file.

    Returns
    -------
    RosMapInfo

    Raises
    ------
    MapError
        If the file is missing, not a YAML mapping, has unknown or missing keys, or a value is
        out of range (the message names the key).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from groundnav.grid import OccupancyGrid
    >>> with tempfile.TemporaryDirectory() as d:
    ...     _ = save(OccupancyGrid.from_ascii([".#"], 0.05), pathlib.Path(d) / "room.yaml")
    ...     info = load_metadata(pathlib.Path(d) / "room.yaml")
    >>> info.resolution, info.origin, info.mode, info.image.name
    (0.05, (0.0, 0.0, 0.0), 'trinary', 'room.pgm')
    """
    p = Path(path)
    doc = _parse_yaml(p)

    img = doc["image"]
    if not isinstance(img, str) or not img.strip():
        raise MapError(
            f"{_where(p, 'image')} must be a non-empty file name, got {short_repr(img)}"
        )
    if "\0" in img:
        raise MapError(f"{_where(p, 'image')} must not contain a NUL byte, got {short_repr(img)}")
    image_path = p.parent / img

    res = _number(p, "resolution", doc["resolution"], "a finite number > 0 (m/pixel)")
    if res <= 0:
        raise MapError(f"{_where(p, 'resolution')} must be > 0 (m/pixel), got {res!r}")

    origin = doc["origin"]
    if not isinstance(origin, (list, tuple)) or len(origin) != 3:
        raise MapError(
            f"{_where(p, 'origin')} must be a list of 3 numbers [x, y, yaw], got "
            f"{short_repr(origin)}"
        )
    if not all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in origin
    ):
        raise MapError(
            f"{_where(p, 'origin')} must be 3 finite numbers [x (m), y (m), yaw (rad)], "
            f"got {short_repr(origin)}"
        )
    ox, oy, yaw = (float(v) for v in origin)

    negate = doc["negate"]
    if isinstance(negate, bool):
        neg = negate
    elif isinstance(negate, int) and negate in (0, 1):
        neg = bool(negate)
    else:
        raise MapError(f"{_where(p, 'negate')} must be 0 or 1, got {short_repr(negate)}")

    occ = _number(p, "occupied_thresh", doc["occupied_thresh"], "a number in [0, 1]")
    free = _number(p, "free_thresh", doc["free_thresh"], "a number in [0, 1]")
    for key, v in (("occupied_thresh", occ), ("free_thresh", free)):
        if not 0.0 <= v <= 1.0:
            raise MapError(f"{_where(p, key)} must be in [0, 1], got {v!r}")
    if free >= occ:
        raise MapError(
            f"{shown(p)}: free_thresh ({free!r}) must be smaller than occupied_thresh ({occ!r})"
        )

    mode = doc.get("mode", "trinary")
    if not isinstance(mode, str) or mode not in MODES:
        raise MapError(
            f"{_where(p, 'mode')} must be one of {', '.join(MODES)}, got {short_repr(mode)}"
        )

    return RosMapInfo(p, image_path, res, (ox, oy, yaw), neg, occ, free, mode)


# ----------------------------------------------------------------- classification
def _classify(info: RosMapInfo, ch: _image.Channels) -> tuple[np.ndarray, np.ndarray]:
    """(occupied, unknown) boolean arrays, top image row first, following map_server."""
    total = ch.colour_sum.astype(np.float64)
    n = 3.0
    if info.mode == "raw":
        value = np.round(total / n)
        unknown = value > 100
        p = value / 100.0
    else:
        if info.mode == "trinary" and ch.alpha is not None:
            total = total + ch.alpha
            n = 4.0
        # One division from exact integers keeps p correctly rounded, e.g. v = 204 -> 0.2.
        p = total / (255.0 * n) if info.negate else (255.0 * n - total) / (255.0 * n)
        unknown = np.zeros(p.shape, dtype=bool)
        if info.mode == "scale" and ch.alpha is not None:
            unknown = ch.alpha != 255
    occupied = (p > info.occupied_thresh) & ~unknown
    free = (p < info.free_thresh) & ~unknown
    return occupied, ~(occupied | free)


def load(
    path: str | os.PathLike[str], unknown_free: bool = False, *, ignore_yaw: bool = False
) -> OccupancyGrid:
    """Grid from a map_server YAML file (and the image it names).

    The returned grid's ``unknown`` mask holds the unknown cells; ``occupied`` includes them
    unless ``unknown_free`` is True. A nonzero origin yaw raises MapError, since the grid is
    axis-aligned; ``ignore_yaw=True`` loads such a map as if the yaw were 0 (as parts of ROS do).

    Parameters
    ----------
    path : str or os.PathLike
        The map YAML file; a relative ``image`` is resolved against its folder.
    unknown_free : bool
        Treat unknown cells as free instead of occupied.
    ignore_yaw : bool
        Load a map with a nonzero origin yaw (rad) as if the yaw were 0.

    Returns
    -------
    OccupancyGrid
        Resolution (m/cell) and origin (m) from the YAML, ``unknown`` mask set.

    Raises
    ------
    MapError
        If the YAML is invalid (see :func:`load_metadata`), the yaw is nonzero, or the image is
        missing, corrupt or too large.

    Examples
    --------
    See :func:`save` for a round trip.
    """
    info = load_metadata(path)
    if info.origin_yaw != 0.0 and not ignore_yaw:
        raise MapError(
            f"{_where(info.yaml_path, 'origin')}: yaw {info.origin_yaw!r} rad is not supported: "
            "groundnav grids are axis-aligned, so every obstacle would be misplaced; rotate the "
            "image and set yaw 0, or drop the yaw (plan --ignore-yaw, map.ignore_yaw: true, "
            "ignore_yaw=True in Python)"
        )
    if not is_file(info.image, f"{_where(info.yaml_path, 'image')} names"):
        raise MapError(
            f"{_where(info.yaml_path, 'image')} names {shown(info.image)}, which does not exist "
            "(a relative image path is resolved against the YAML file's folder)"
        )
    ch = _image.read_channels(info.image)
    occupied, unknown = _classify(info, ch)
    if not unknown_free:
        occupied = occupied | unknown
    return OccupancyGrid.from_array(
        occupied, info.resolution, info.origin[:2], top_row_first=True, unknown=unknown
    )


# ----------------------------------------------------------------- writing
def _pixels(grid: OccupancyGrid) -> np.ndarray:
    """map_saver pixel values, top image row first; unknown wins over occupied."""
    px = np.full(grid.shape, FREE_PIXEL, dtype=np.uint8)
    px[grid.occupied] = OCCUPIED_PIXEL
    if grid.unknown is not None:
        px[grid.unknown] = UNKNOWN_PIXEL
    return px[::-1]


def save(
    grid: OccupancyGrid,
    yaml_path: str | os.PathLike[str],
    image_name: str | None = None,
) -> Path:
    """Write ``grid`` as a map_server YAML plus image next to it; returns the image path.

    The image is a P5 PGM (``image_name`` ending in ``.png`` writes an 8-bit PNG instead) with
    0 = occupied, 254 = free, 205 = unknown; a cell in both ``occupied`` and ``unknown`` is
    written unknown. :func:`load` reproduces ``occupied``, ``unknown``, ``resolution`` and
    ``origin`` exactly when ``occupied`` contains ``unknown`` (load with ``unknown_free=False``)
    or is disjoint from it (load with ``unknown_free=True``).

    Parameters
    ----------
    grid : OccupancyGrid
        The map to write (its origin yaw is written as 0 rad).
    yaml_path : str or os.PathLike
        Where to write the YAML; must end in ``.yaml`` or ``.yml``, its folder must exist.
    image_name : str or None
        Plain file name of the image beside the YAML (``.pgm`` or ``.png``); default the YAML's
        stem + ``.pgm``.

    Returns
    -------
    pathlib.Path
        The path of the written image.

    Raises
    ------
    MapError
        If a name or suffix is invalid, the folder does not exist or a file cannot be written.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from groundnav.grid import OccupancyGrid
    >>> grid = OccupancyGrid.from_ascii(["..#", "..."], resolution=0.05, origin=(-1.0, 2.0))
    >>> with tempfile.TemporaryDirectory() as d:
    ...     image = save(grid, pathlib.Path(d) / "room.yaml")
    ...     back = load(pathlib.Path(d) / "room.yaml")
    >>> image.name, back, bool((back.occupied == grid.occupied).all())
    ('room.pgm', OccupancyGrid(2x3 cells, resolution=0.05 m, origin=(-1, 2), occupied=1), True)
    """
    yp = Path(yaml_path)
    if yp.suffix.lower() not in (".yaml", ".yml"):
        raise MapError(f"yaml_path must end in .yaml or .yml, got {shown(yp)}")
    name = image_name if image_name is not None else yp.stem + ".pgm"
    if not isinstance(name, str) or not name or Path(name).name != name:
        raise MapError(
            f"image_name must be a plain file name such as 'map.pgm', got {short_repr(name)}"
        )
    suffix = Path(name).suffix.lower()
    if suffix not in (".pgm", ".png"):
        raise MapError(f"image_name must end in .pgm or .png, got {short_repr(name)}")
    try:
        folder_ok = yp.parent.is_dir()
    except OSError as exc:
        raise MapError(f"folder {shown(yp.parent)} cannot be used: {exc.strerror}") from None
    if not folder_ok:
        raise MapError(f"folder {shown(yp.parent)} for the map YAML does not exist")
    image_path = yp.parent / name
    px = _pixels(grid)
    meta = {
        "image": name,
        "resolution": float(grid.resolution),
        "origin": [float(grid.origin[0]), float(grid.origin[1]), 0.0],
        "negate": 0,
        "occupied_thresh": SAVE_OCCUPIED_THRESH,
        "free_thresh": SAVE_FREE_THRESH,
        "mode": "trinary",
    }
    try:
        if suffix == ".pgm":
            header = f"P5\n# CREATOR: groundnav {grid.resolution!r} m/pix\n"
            header += f"{grid.cols} {grid.rows}\n255\n"
            image_path.write_bytes(header.encode("ascii") + px.tobytes())
        else:
            Image.fromarray(np.ascontiguousarray(px)).save(image_path, format="PNG")
        with yp.open("w", encoding="utf-8") as fh:
            yaml.safe_dump(meta, fh, sort_keys=False, default_flow_style=None)
    except OSError as exc:
        raise MapError(f"cannot write map {shown(yp)}: {exc.strerror or exc}") from None
    return image_path
