"""Occupancy grids from plain images (PNG, PGM, BMP, ...), and the one place that decodes images.

Every image groundnav reads goes through :func:`open_image`, which asks Pillow for the header only
(``Image.open`` is lazy) and refuses images larger than :data:`MAX_IMAGE_PIXELS` *before* any pixel
is decoded, so a hostile or mistaken file cannot exhaust memory. :func:`read_channels` then decodes
into compact integer arrays that both this module and :mod:`groundnav.maps.ros` classify.

:func:`load` is the "just a picture" loader: dark pixels are obstacles. The image's top row is the
top of the map (groundnav row ``rows - 1``), as in ROS map_server.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from groundnav.errors import MapError, short_repr
from groundnav.grid import MAX_CELLS, OccupancyGrid
from groundnav.maps._files import is_file, shown

#: Pillow format names groundnav accepts (Pillow reads PGM/PPM/PBM with its "PPM" plugin).
PILLOW_FORMATS: tuple[str, ...] = ("PNG", "PPM", "BMP", "JPEG", "GIF", "TIFF")

#: File suffixes (lower case) that :func:`groundnav.maps.load` sends to this module.
IMAGE_SUFFIXES: tuple[str, ...] = (
    ".png",
    ".pgm",
    ".ppm",
    ".bmp",
    ".jpg",
    ".jpeg",
    ".gif",
    ".tif",
    ".tiff",
)

#: Largest image (width * height pixels) groundnav decodes: 8192 x 8192 keeps the decoded RGBA
#: buffer near 256 MiB, and stays below Pillow's own decompression-bomb warning threshold.
MAX_IMAGE_PIXELS: int = min(MAX_CELLS, 8192 * 8192)


@dataclass(frozen=True, eq=False)
class Channels:
    """Decoded pixels, top image row first.

    ``colour_sum`` is the sum of the red, green and blue values (0..765; a grey pixel ``v`` counts
    three times, so ``colour_sum / 3`` is the colour mean for every image type). ``alpha`` is the
    opacity 0..255 (255 = opaque), or ``None`` when the image has no alpha channel.
    """

    colour_sum: np.ndarray
    alpha: np.ndarray | None

    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the image in pixels."""
        return self.colour_sum.shape  # type: ignore[return-value]


def _why(exc: BaseException) -> str:
    """A decoder's complaint, short and on one line."""
    return short_repr(str(exc) or type(exc).__name__, 120)[1:-1]


def _limit() -> int:
    return min(MAX_IMAGE_PIXELS, MAX_CELLS)


@contextmanager
def open_image(path: str | os.PathLike[str]) -> Iterator[Image.Image]:
    """Open an image lazily; refuse it, before decoding, when missing, corrupt or too big.

    A context manager yielding the (not yet decoded) Pillow image.

    Raises
    ------
    MapError
        If the file is missing, not a supported image, or larger than ``MAX_IMAGE_PIXELS``.
    """
    p = Path(path)
    if not is_file(p, "image file"):
        raise MapError(f"image file {shown(p)} does not exist or is not a file")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            im = Image.open(p, formats=list(PILLOW_FORMATS))
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        raise MapError(
            f"image {shown(p)} is refused as too large to decode safely "
            f"(limit {_limit():,} pixels): {exc}"
        ) from None
    except Exception as exc:  # Pillow's decoders raise many types on corrupt files
        raise MapError(
            f"cannot read image {shown(p)} ({_why(exc)}); supported formats: "
            f"{', '.join(PILLOW_FORMATS)}"
        ) from None
    with im:
        width, height = im.size
        limit = _limit()
        if width <= 0 or height <= 0 or width * height > limit:
            raise MapError(
                f"image {shown(p)} is {width} x {height} = {width * height:,} pixels; "
                f"groundnav decodes at most {limit:,} pixels (1..{limit:,}). "
                "Downscale the image or crop it"
            )
        yield im


def _decode(im: Image.Image, path: Path) -> Channels:
    """Decode an opened image into :class:`Channels` (raises MapError on truncated data)."""
    mode = im.mode
    if mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
        # 16-bit grey: scale 0..65535 to 0..255 (what an 8-bit quantum would hold).
        raw = np.asarray(im).astype(np.int64)
        grey = np.clip((raw * 255 + 32767) // 65535, 0, 255).astype(np.uint16)
        return Channels(grey * 3, None)
    if mode == "F":
        raise MapError(
            f"image {shown(path)} has floating-point pixels (mode 'F'); "
            "save it as 8-bit grey or RGB"
        )
    if mode == "P":
        mode_to = "RGBA" if "transparency" in im.info else "RGB"
    elif mode in ("1", "L"):
        mode_to = "L"
    elif mode in ("LA", "La", "PA"):
        mode_to = "LA"
    elif mode in ("RGBA", "RGBa"):
        mode_to = "RGBA"
    else:
        mode_to = "RGB"
    conv = im if im.mode == mode_to else im.convert(mode_to)
    arr = np.asarray(conv)
    if mode_to == "L":
        return Channels(arr.astype(np.uint16) * 3, None)
    if mode_to == "LA":
        return Channels(arr[..., 0].astype(np.uint16) * 3, arr[..., 1].copy())
    colour = arr[..., :3].sum(axis=2, dtype=np.uint16)
    alpha = arr[..., 3].copy() if mode_to == "RGBA" else None
    return Channels(colour, alpha)


def read_channels(path: str | os.PathLike[str]) -> Channels:
    """Decode an image file (size-guarded) into colour sums and optional alpha, top row first.

    Parameters
    ----------
    path : str or os.PathLike
        The image file.

    Returns
    -------
    Channels

    Raises
    ------
    MapError
        As :func:`open_image`, or when the pixel data are truncated or of an unsupported kind.
    """
    p = Path(path)
    with open_image(p) as im:
        try:
            im.load()
            return _decode(im, p)
        except MapError:
            raise
        except Exception as exc:  # Pillow's decoders raise many types on corrupt files
            raise MapError(f"cannot decode image {shown(p)}: {_why(exc)}") from None


def check_resolution(resolution: float | None) -> float:
    """``resolution`` (m/pixel) as a float, or MapError unless it is a finite number > 0.

    Examples
    --------
    >>> check_resolution(0.05)
    0.05
    >>> check_resolution(-1)
    Traceback (most recent call last):
    ...
    groundnav.errors.MapError: resolution must be finite and > 0 (m/pixel), got -1
    """
    if resolution is None:
        raise MapError("an image map needs a resolution in m/pixel (--resolution), got none")
    try:
        res = float(resolution)
    except (TypeError, ValueError):
        raise MapError(
            f"resolution must be a number > 0 (m/pixel), got {short_repr(resolution)}"
        ) from None
    if not math.isfinite(res) or res <= 0:
        raise MapError(
            f"resolution must be finite and > 0 (m/pixel), got {short_repr(resolution)}"
        )
    return res


def load(
    path: str | os.PathLike[str],
    resolution: float,
    origin: tuple[float, float] = (0.0, 0.0),
    threshold: float = 0.5,
    negate: bool = False,
) -> OccupancyGrid:
    """Grid from an image: a pixel is an obstacle when its occupancy exceeds ``threshold``.

    Occupancy is ``(255 - v) / 255`` (``v / 255`` with ``negate``), ``v`` the mean of the colour
    channels. Transparent pixels are composited over white first, so a transparent background is
    free space. The image's top row becomes the top of the map; ``origin`` is the (x, y) of the
    lower-left pixel's lower-left corner.

    Parameters
    ----------
    path : str or os.PathLike
        The image file (see ``IMAGE_SUFFIXES``).
    resolution : float
        Pixel side in m/pixel, > 0.
    origin : tuple of float
        (x, y) in m of the lower-left corner of the map.
    threshold : float
        Occupancy in [0, 1] above which a pixel is an obstacle.
    negate : bool
        Light pixels are obstacles instead of dark ones.

    Returns
    -------
    OccupancyGrid

    Raises
    ------
    MapError
        If an option is invalid or the image cannot be read (see :func:`read_channels`).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from PIL import Image
    >>> pixels = np.array([[0, 255, 255], [255, 255, 255]], dtype=np.uint8)  # black top-left
    >>> with tempfile.TemporaryDirectory() as d:
    ...     Image.fromarray(pixels).save(pathlib.Path(d) / "plan.png")
    ...     grid = load(pathlib.Path(d) / "plan.png", resolution=0.1)
    >>> grid.occupied.astype(int)
    array([[0, 0, 0],
           [1, 0, 0]])
    """
    res = check_resolution(resolution)
    try:
        thr = float(threshold)
    except (TypeError, ValueError):
        raise MapError(
            f"threshold must be a number in [0, 1], got {short_repr(threshold)}"
        ) from None
    if not 0.0 <= thr <= 1.0:
        raise MapError(f"threshold must be in [0, 1], got {short_repr(threshold)}")
    try:
        ox, oy = (float(v) for v in origin)
    except (TypeError, ValueError):
        raise MapError(
            f"origin must be two numbers (x, y) in metres, got {short_repr(origin)}"
        ) from None
    if not (math.isfinite(ox) and math.isfinite(oy)):
        raise MapError(f"origin must be finite, got {short_repr(origin)}")
    ch = read_channels(path)
    if ch.alpha is None:
        # Classify the 766 possible colour sums once, then index: exact and memory-light.
        mean = np.arange(766, dtype=np.float64) / 3.0
        occ = mean / 255.0 if negate else (255.0 - mean) / 255.0
        occupied = (occ > thr)[ch.colour_sum]
    else:
        a = ch.alpha.astype(np.float32) / np.float32(255.0)
        mean = ch.colour_sum.astype(np.float32) / np.float32(3.0) * a + 255.0 * (1.0 - a)
        occ = mean / 255.0 if negate else (255.0 - mean) / 255.0
        occupied = occ > thr
    return OccupancyGrid.from_array(occupied, res, (ox, oy), top_row_first=True)
