"""MovingAI grid benchmark files: ``.map`` grids and ``.map.scen`` scenario lists.

Format (N. R. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE TCIAIG 4(2), 2012;
movingai.com/benchmarks): a ``.map`` file has the header lines ``type octile``, ``height H``,
``width W``, ``map``, then H rows of W characters, ``.``, ``G``, ``S`` passable and ``@``, ``O``,
``T``, ``W`` blocked. A ``.scen`` file starts with ``version 1`` and has one tab-separated problem
per line: bucket, map, width, height, start x, start y, goal x, goal y, optimal length, with x the
column and y the row counted from the top. Grids use resolution 1 and origin (0, 0); file row y
becomes grid row ``H - 1 - y`` (row 0 is the bottom, see DESIGN.md). CRLF line endings and a
missing final newline are accepted.

:func:`scenario_pairs` finds the (map, scenario file) pairs of a benchmark from the paths a user
gives (maps, ``.scen`` files or folders of the benchmark's published layouts).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np

from groundnav import grid as _grid
from groundnav.errors import ConfigError, MapError, short_repr
from groundnav.grid import OccupancyGrid
from groundnav.maps._files import shown

__all__ = ["MovingAIProblem", "load_map", "load_scenarios", "scen_map", "scenario_pairs"]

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

    Parameters
    ----------
    path : str or os.PathLike
        The ``.map`` file.

    Returns
    -------
    OccupancyGrid
        1 m cells, origin (0, 0), file row 0 at the top of the map.

    Raises
    ------
    MapError
        For an unreadable or malformed file (see above).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     m = pathlib.Path(d) / "tiny.map"
    ...     _ = m.write_text("type octile\\nheight 2\\nwidth 3\\nmap\\n..@\\n...\\n")
    ...     grid = load_map(m)
    >>> grid.occupied.astype(int)  # the '@' of the top file row is in grid row 1
    array([[0, 0, 0],
           [0, 0, 1]])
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
        """Start as a grid cell (row, col), row 0 at the bottom."""
        return (self.height - 1 - self.start_xy[1], self.start_xy[0])

    @property
    def goal_cell(self) -> tuple[int, int]:
        """Goal as a grid cell (row, col), row 0 at the bottom."""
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

    Parameters
    ----------
    path : str or os.PathLike
        The ``.scen`` file.

    Returns
    -------
    list of MovingAIProblem
        ``optimal_length`` in cells (= m at resolution 1).

    Raises
    ------
    MapError
        If the file is unreadable, line 1 is not ``version 1`` or a row is malformed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> row = "0\\ttiny.map\\t3\\t2\\t0\\t0\\t2\\t1\\t2.41421356\\n"
    >>> with tempfile.TemporaryDirectory() as d:
    ...     s = pathlib.Path(d) / "tiny.map.scen"
    ...     _ = s.write_text("version 1\\n" + row)
    ...     problems = load_scenarios(s)
    >>> p = problems[0]
    >>> p.start_xy, p.start_cell, p.goal_cell, p.optimal_length
    ((0, 0), (1, 0), (0, 2), 2.41421356)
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


def _scen_map_name(scen: Path) -> str | None:
    """The map name in the first data row of ``scen`` (second column), or None."""
    try:
        with scen.open("rb") as fh:
            for i, raw in enumerate(fh):
                line = raw.decode("ascii", "replace").strip()
                if i == 0 or not line:
                    continue
                parts = line.split("\t")
                return parts[1].strip() if len(parts) > 1 and parts[1].strip() else None
    except OSError:
        return None
    return None


def scen_map(scen: str | PathLike[str]) -> Path | None:
    """The ``.map`` file a ``.scen`` file refers to, or None when it cannot be found.

    Tried in order: ``X.map`` for ``X.map.scen``; the map-name column relative to the ``.scen``'s
    folder (as written, then its base name); a ``.map`` of the folder with that base name or stem;
    the folder's ``.map`` whose stem is the longest prefix of the ``.scen``'s name (MAPF style,
    ``random-32-32-20-random-1.scen`` -> ``random-32-32-20.map``).

    Parameters
    ----------
    scen : str or os.PathLike
        The ``.scen`` file.

    Returns
    -------
    pathlib.Path or None
    """
    scen = Path(scen)
    folder = scen.parent
    if scen.name.endswith(".map.scen") and scen.with_suffix("").is_file():
        return scen.with_suffix("")
    name = _scen_map_name(scen)
    siblings = sorted(folder.glob("*.map"))
    if name:
        ref = Path(name.replace("\\", "/"))
        for cand in (folder / ref, folder / ref.name):
            if cand.is_file():
                return cand
        for m in siblings:
            if m.name == ref.name or m.stem == ref.stem or m.stem == ref.name:
                return m
    stem = scen.name[: -len(".scen")]
    prefixed = [m for m in siblings if stem == m.stem or stem.startswith(m.stem + "-")]
    return max(prefixed, key=lambda m: len(m.stem)) if prefixed else None


def _map_scens(mp: Path) -> list[Path]:
    """The scenario files of map ``mp``: ``<map>.map.scen`` / ``<map>.scen`` beside it, else
    every ``.scen`` of its folder that refers to it."""
    named = [s for s in (mp.with_name(mp.name + ".scen"), mp.with_suffix(".scen")) if s.is_file()]
    if named:
        return named
    return [s for s in sorted(mp.parent.glob("*.scen")) if scen_map(s) == mp]


def scenario_pairs(paths: Sequence[str | PathLike[str]]) -> list[tuple[Path, Path]]:
    """The (map, scenario file) pairs to benchmark, in the order given (folders sorted).

    Each path is a ``.map`` (with ``<map>.scen`` or ``<map>.map.scen`` beside it), a ``.scen``
    file (its map resolved by :func:`scen_map`) or a folder, searched recursively for every
    ``.scen`` whose map is found. Raises ConfigError naming the path that gives no pair.

    Parameters
    ----------
    paths : sequence of str or os.PathLike
        Maps, scenario files or folders.

    Returns
    -------
    list of tuple of pathlib.Path
        (map, scenario file) pairs without duplicates.

    Raises
    ------
    ConfigError
        If a path is missing, of another kind, has no partner file, or no pair is found at all.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     folder = pathlib.Path(d)
    ...     _ = (folder / "tiny.map").write_text("type octile\\nheight 1\\nwidth 1\\nmap\\n.\\n")
    ...     _ = (folder / "tiny.map.scen").write_text("version 1\\n")
    ...     [(m.name, s.name) for m, s in scenario_pairs([d])]
    [('tiny.map', 'tiny.map.scen')]
    """
    pairs: list[tuple[Path, Path]] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            for scen in sorted(p.rglob("*.scen")):
                mp = scen_map(scen)
                if mp is not None:
                    pairs.append((mp, scen))
        elif p.suffix == ".map":
            if not p.is_file():
                raise ConfigError(f"MovingAI map {str(p)!r} does not exist")
            scens = _map_scens(p)
            if not scens:
                raise ConfigError(
                    f"MovingAI map {str(p)!r} has no scenario file: expected {p.name}.scen or "
                    f"{p.stem}.scen beside it (or a .scen there naming {p.name})"
                )
            pairs += [(p, s) for s in scens]
        elif p.suffix == ".scen":
            if not p.is_file():
                raise ConfigError(f"MovingAI scenario file {str(p)!r} does not exist")
            mp = scen_map(p)
            if mp is None:
                name = _scen_map_name(p)
                raise ConfigError(
                    f"cannot find the map {name!r} named by MovingAI scenario file {str(p)!r}; "
                    f"put it in {str(p.parent)!r}"
                )
            pairs.append((mp, p))
        else:
            raise ConfigError(
                f"{str(p)!r} is neither a MovingAI .map file (with a .scen beside it), a .scen "
                "file, nor a folder containing some"
            )
    if not pairs:
        raise ConfigError(
            f"no MovingAI .scen files with their .map found in {list(map(str, paths))}"
        )
    return list(dict.fromkeys(pairs))
