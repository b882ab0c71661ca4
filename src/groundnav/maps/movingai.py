"""MovingAI grid benchmark files: ``.map`` grids and ``.map.scen`` scenario lists.

Format (N. R. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012;
movingai.com/benchmarks): a ``.map`` file has the header lines ``type octile``, ``height H``,
``width W``, ``map``, then H rows of W characters, ``.``, ``G``, ``S`` passable and ``@``, ``O``,
``T``, ``W`` blocked. A ``.scen`` file starts with ``version 1`` and has one tab-separated problem
per line: bucket, map, width, height, start x, start y, goal x, goal y, optimal length, with x the
column and y the row counted from the top. Grids use resolution 1 and origin (0, 0); file row y
becomes grid row ``H - 1 - y`` (row 0 is the bottom, see DESIGN.md). CRLF line endings and a
missing final newline are accepted.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from groundnav import grid as _grid
from groundnav.errors import MapError, short_repr
from groundnav.grid import OccupancyGrid
from groundnav.maps._files import shown

__all__ = ["MovingAIProblem", "load_map", "load_scenarios"]

PASSABLE = ".GS"
BLOCKED = "@OTW"

_LUT = np.full(256, 2, dtype=np.uint8)  # 0 free, 1 blocked, 2 unknown character
for _ch in PASSABLE:
    _LUT[ord(_ch)] = 0
for _ch in BLOCKED:
    _LUT[ord(_ch)] = 1


def _read_lines(path: Path) -> list[str]:
    """Lines of ``path`` without line terminators (LF, CRLF or a missing final newline)."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise MapError(f"cannot read MovingAI file {shown(path)}: {exc.strerror}") from None
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError as exc:
        raise MapError(
            f"{shown(path)}: byte {exc.start} is not ASCII; MovingAI files are plain ASCII text"
        ) from None
    return text.replace("\r\n", "\n").replace("\r", "\n").split("\n")


def _header_int(path: Path, lines: list[str], i: int, key: str) -> int:
    line = lines[i].strip() if i < len(lines) else ""
    parts = line.split()
    if len(parts) != 2 or parts[0].lower() != key or not _INT.fullmatch(parts[1]):
        raise MapError(
            f"{shown(path)}: line {i + 1} must be '{key} <positive int>', got {short_repr(line)}"
        )
    value = int(parts[1])
    if value <= 0:
        raise MapError(f"{shown(path)}: line {i + 1}: {key} must be > 0, got {value}")
    return value


def load_map(path: str | PathLike[str]) -> OccupancyGrid:
    """Read a MovingAI ``.map`` file as an :class:`OccupancyGrid` (resolution 1, origin (0, 0)).

    Raises MapError naming the file, the line number and what was expected for a bad header,
    a wrong number or length of rows, unknown characters, or a size above ``grid.MAX_CELLS``
    (refused before the grid is allocated).
    """
    p = Path(path)
    lines = _read_lines(p)
    first = lines[0].strip() if lines else ""
    if first.split() != ["type", "octile"]:
        raise MapError(f"{shown(p)}: line 1 must be 'type octile', got {short_repr(first)}")
    height = _header_int(p, lines, 1, "height")
    width = _header_int(p, lines, 2, "width")
    if height * width > _grid.MAX_CELLS:
        raise MapError(
            f"{shown(p)}: map of height {height} x width {width} = {height * width:,} cells "
            f"exceeds the limit of {_grid.MAX_CELLS:,} cells (grid.MAX_CELLS)"
        )
    tag = lines[3].strip() if len(lines) > 3 else ""
    if tag != "map":
        raise MapError(f"{shown(p)}: line 4 must be 'map', got {short_repr(tag)}")
    body = lines[4:]
    while body and body[-1] == "":
        body.pop()
    if len(body) != height:
        raise MapError(
            f"{shown(p)}: expected {height} map rows (lines 5..{4 + height}) as declared by "
            f"'height {height}', found {len(body)}"
        )
    codes = np.empty((height, width), dtype=np.uint8)
    for y, row in enumerate(body):
        if len(row) != width:
            raise MapError(
                f"{shown(p)}: line {y + 5} has {len(row)} characters, expected width {width}"
            )
        codes[y] = _LUT[np.frombuffer(row.encode("ascii"), dtype=np.uint8)]
    bad = np.argwhere(codes == 2)
    if bad.size:
        y, x = (int(v) for v in bad[0])
        raise MapError(
            f"{shown(p)}: line {y + 5}, column {x + 1}: unknown character "
            f"{short_repr(body[y][x])}; expected one of {PASSABLE!r} (passable) or "
            f"{BLOCKED!r} (blocked)"
        )
    return OccupancyGrid.from_array(codes == 1, 1.0, (0.0, 0.0), top_row_first=True)


@dataclass(frozen=True)
class MovingAIProblem:
    """One ``.scen`` row. ``*_xy`` are file coordinates (x = column, y = row from the top);
    ``start_cell``/``goal_cell`` are grid (row, col) = (height - 1 - y, x)."""

    bucket: int
    map_name: str
    width: int
    height: int
    start_xy: tuple[int, int]
    goal_xy: tuple[int, int]
    optimal_length: float

    @property
    def start_cell(self) -> tuple[int, int]:
        return (self.height - 1 - self.start_xy[1], self.start_xy[0])

    @property
    def goal_cell(self) -> tuple[int, int]:
        return (self.height - 1 - self.goal_xy[1], self.goal_xy[0])


#: Integers are plain ASCII digits (Python's int() would also take "1_0", "+1" or " 1"); 18
#: digits keep every value inside int64.
_MAX_DIGITS = 18
_INT = re.compile(rf"[0-9]{{1,{_MAX_DIGITS}}}")
#: The optimal length: digits with an optional fraction and exponent, no sign, inf or nan.
_DECIMAL = re.compile(r"(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]{1,3})?")

_FIELDS = ("bucket", "map", "width", "height", "start_x", "start_y", "goal_x", "goal_y")


def _parse_row(path: Path, lineno: int, line: str) -> MovingAIProblem:
    parts = line.split("\t")
    if len(parts) != 9:
        raise MapError(
            f"{shown(path)}: line {lineno} has {len(parts)} tab-separated fields, expected 9 "
            "(bucket, map, width, height, start_x, start_y, goal_x, goal_y, optimal_length)"
        )
    ints: dict[str, int] = {}
    for name, text in zip(_FIELDS, parts[:8], strict=False):
        if name == "map":
            continue
        if not _INT.fullmatch(text):
            if text[:1] == "-" and _INT.fullmatch(text[1:]):
                raise MapError(f"{shown(path)}: line {lineno}: {name} must be >= 0, got {text}")
            raise MapError(
                f"{shown(path)}: line {lineno}: {name} must be an integer, got "
                f"{short_repr(text)} (plain digits 0-9, at most {_MAX_DIGITS})"
            )
        ints[name] = int(text)
    length = float(parts[8]) if _DECIMAL.fullmatch(parts[8]) else math.nan
    if not math.isfinite(length):
        raise MapError(
            f"{shown(path)}: line {lineno}: optimal_length must be a decimal number >= 0, "
            f"got {short_repr(parts[8])}"
        )
    w, h = ints["width"], ints["height"]
    for name, hi in (("start_x", w), ("start_y", h), ("goal_x", w), ("goal_y", h)):
        if ints[name] >= hi:
            bound = "width" if name.endswith("x") else "height"
            raise MapError(
                f"{shown(path)}: line {lineno}: {name} = {ints[name]} is outside 0..{hi - 1} "
                f"({bound} {hi})"
            )
    return MovingAIProblem(
        bucket=ints["bucket"],
        map_name=parts[1],
        width=w,
        height=h,
        start_xy=(ints["start_x"], ints["start_y"]),
        goal_xy=(ints["goal_x"], ints["goal_y"]),
        optimal_length=length,
    )


def load_scenarios(path: str | PathLike[str]) -> list[MovingAIProblem]:
    """Read a MovingAI ``.scen`` file (``version 1``) as a list of problems in file order.

    Blank lines are skipped; a malformed row raises MapError with its line number.
    """
    p = Path(path)
    lines = _read_lines(p)
    first = lines[0].strip() if lines else ""
    parts = first.split()
    if len(parts) != 2 or parts[0] != "version" or parts[1] not in ("1", "1.0"):
        raise MapError(f"{shown(p)}: line 1 must be 'version 1', got {short_repr(first)}")
    return [
        _parse_row(p, i + 1, line.strip(" "))
        for i, line in enumerate(lines[1:], start=1)
        if line.strip()
    ]
