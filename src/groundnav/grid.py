"""OccupancyGrid: an immutable 2D occupancy map in metres.

Conventions (ROS ``nav_msgs/OccupancyGrid``): ``occupied[row, col]`` with row 0 at the bottom
(row index grows with y, column index with x); ``origin`` is the (x, y) of the lower-left corner
of cell (0, 0); ``world_to_cell`` floors, ``cell_to_world`` returns cell centres.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from groundnav.errors import ConfigError, MapError, short_repr
from groundnav.geometry import require_finite, require_positive

BLOCKED_CHARS = frozenset("#@OTWX")
FREE_CHARS = frozenset(".SG ")

_EPS = 1e-9

#: Most values a grid memoises (distance field, inflated grids, planners' derived arrays); the
#: oldest is dropped beyond it.
MAX_DERIVED = 16

_T = TypeVar("_T")
_MEMO_LOCK = threading.Lock()  # guards the memo dicts' updates (planning threads share grids)


def _frozen(a: np.ndarray) -> np.ndarray:
    """Read-only view of ``a``, which cannot be made writeable again (its base is read-only)."""
    a.setflags(write=False)
    return a.view()


@dataclass(frozen=True, eq=False)
class OccupancyGrid:
    """Boolean occupancy grid with a resolution (m/cell) and origin (lower-left corner, m).

    ``occupied`` is what planners treat as blocked. ``unknown`` marks cells whose state the map
    did not know (ROS trinary maps); loaders fold them into ``occupied`` unless told that unknown
    is free, and keep the mask so plots and writers can show it.

    The grid never changes (its arrays are private read-only copies), so what is derived from it
    (``distance_field``, ``inflated``, and planners' arrays through :meth:`derived`) is computed
    once per grid object and kept with it.

    Parameters
    ----------
    occupied : numpy.ndarray
        Non-empty 2D boolean array, ``occupied[row, col]``, row 0 at the bottom.
    resolution : float
        Cell side in m/cell, in [``MIN_RESOLUTION``, ``MAX_RESOLUTION``].
    origin : tuple of float
        (x, y) in m of the lower-left corner of cell (0, 0).
    unknown : numpy.ndarray or None
        Optional boolean mask of cells the map did not know, same shape as ``occupied``.

    Raises
    ------
    MapError
        If ``occupied`` is not a non-empty 2D array, has more than ``MAX_CELLS`` cells, or
        ``unknown`` has another shape.
    ConfigError
        If ``resolution`` is out of range or ``origin`` is not a finite (x, y) pair.

    Examples
    --------
    >>> import numpy as np
    >>> g = OccupancyGrid(np.array([[0, 0, 1], [0, 0, 0]]), resolution=0.5)
    >>> g
    OccupancyGrid(2x3 cells, resolution=0.5 m, origin=(0, 0), occupied=1)
    >>> g.shape, g.extent
    ((2, 3), (0.0, 1.5, 0.0, 1.0))
    """

    occupied: np.ndarray
    resolution: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    unknown: np.ndarray | None = field(default=None)

    def __post_init__(self) -> None:
        occ = np.array(self.occupied, dtype=bool, copy=True)
        if occ.ndim != 2 or occ.shape[0] == 0 or occ.shape[1] == 0:
            raise MapError(f"occupied must be a non-empty 2D array, got shape {occ.shape}")
        _check_size(*occ.shape)
        object.__setattr__(self, "occupied", _frozen(occ))
        res = _check_resolution(self.resolution)
        object.__setattr__(self, "resolution", res)
        try:
            ox, oy = self.origin
        except (TypeError, ValueError):
            raise ConfigError(
                f"origin must be an (x, y) pair in metres, got {short_repr(self.origin)}"
            ) from None
        ox, oy = require_finite("origin.x", ox), require_finite("origin.y", oy)
        object.__setattr__(self, "origin", (ox, oy))
        if self.unknown is not None:
            unk = np.array(self.unknown, dtype=bool, copy=True)
            if unk.shape != occ.shape:
                raise MapError(f"unknown mask shape {unk.shape} != occupied shape {occ.shape}")
            object.__setattr__(self, "unknown", _frozen(unk))
        object.__setattr__(self, "_memo", {})

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("_memo", None)  # derived values are recomputed, not shipped to other processes
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.__dict__["_memo"] = {}

    def derived(self, key: Hashable, make: Callable[[], _T]) -> _T:
        """``make()``, computed once per grid and key and kept with the grid (at most
        ``MAX_DERIVED`` values, the oldest dropped first).

        For values that depend only on this (immutable) grid, such as a planner's padded copy
        of it; ``make`` must return something its users do not mutate (read-only arrays).

        Parameters
        ----------
        key : Hashable
            Name of the derived value, unique per kind of value (e.g. ``("inflated", 0.2)``).
        make : callable
            Zero-argument function computing the value; called only on a cache miss.

        Returns
        -------
        object
            The memoised value (the first one made when threads race).

        Examples
        --------
        >>> g = OccupancyGrid.from_ascii("..")
        >>> g.derived("answer", lambda: 42)
        42
        >>> g.derived("answer", lambda: 0)  # kept: make is not called again
        42
        """
        memo: dict[Hashable, Any] = self.__dict__["_memo"]
        try:
            return memo[key]
        except KeyError:
            pass
        value = make()
        with _MEMO_LOCK:
            if key in memo:  # another thread made it meanwhile: keep the first
                return memo[key]
            while len(memo) >= MAX_DERIVED:
                memo.pop(next(iter(memo)))
            memo[key] = value
        return value

    # ----------------------------------------------------------------- construction
    @classmethod
    def from_array(
        cls,
        occupied: np.ndarray,
        resolution: float = 1.0,
        origin: tuple[float, float] = (0.0, 0.0),
        *,
        top_row_first: bool = False,
        unknown: np.ndarray | None = None,
    ) -> OccupancyGrid:
        """Grid from a boolean (or 0/1) array.

        By default row 0 of ``occupied`` is the bottom of the map (y = origin.y). Pass
        ``top_row_first=True`` for image-like arrays whose first row is the top.

        Parameters
        ----------
        occupied : numpy.ndarray
            2D array; nonzero cells are occupied.
        resolution : float
            Cell side in m/cell.
        origin : tuple of float
            (x, y) in m of the lower-left corner of the map.
        top_row_first : bool
            True when row 0 of ``occupied`` (and ``unknown``) is the top of the map.
        unknown : numpy.ndarray or None
            Optional boolean mask of unknown cells, same shape as ``occupied``.

        Returns
        -------
        OccupancyGrid

        Raises
        ------
        MapError
            If ``occupied`` is not 2D, is empty or too large, or ``unknown`` has another shape.
        ConfigError
            If ``resolution`` or ``origin`` is invalid.

        Examples
        --------
        >>> import numpy as np
        >>> g = OccupancyGrid.from_array(np.eye(2), 0.1, top_row_first=True)
        >>> g.occupied.astype(int)  # row 0 is now the bottom
        array([[0, 1],
               [1, 0]])
        """
        occ = np.asarray(occupied)
        if occ.ndim != 2:
            raise MapError(f"occupied must be a 2D array, got {occ.ndim} dimensions")
        unk = None if unknown is None else np.asarray(unknown, dtype=bool)
        if top_row_first:
            occ = occ[::-1]
            unk = None if unk is None else unk[::-1]
        return cls(occ.astype(bool), resolution, origin, unk)

    @classmethod
    def from_ascii(
        cls,
        text: str | Sequence[str],
        resolution: float = 1.0,
        origin: tuple[float, float] = (0.0, 0.0),
    ) -> OccupancyGrid:
        """Grid drawn as text, top line = top of the map.

        ``#@OTWX`` are blocked; ``.SG`` or a space are free. Blank leading and trailing lines
        are dropped.

        Parameters
        ----------
        text : str or sequence of str
            The map, one line per row, all lines the same length.
        resolution : float
            Cell side in m/cell.
        origin : tuple of float
            (x, y) in m of the lower-left corner of the map.

        Returns
        -------
        OccupancyGrid

        Raises
        ------
        MapError
            If the map is empty, lines differ in length or a character is not a map character.
        ConfigError
            If ``resolution`` or ``origin`` is invalid.

        Examples
        --------
        >>> g = OccupancyGrid.from_ascii(["..#",
        ...                               "..."], resolution=0.5)
        >>> g.occupied.astype(int)  # row 0 (the bottom line) first
        array([[0, 0, 0],
               [0, 0, 1]])
        """
        lines = text.splitlines() if isinstance(text, str) else list(text)
        lines = [ln.rstrip("\r") for ln in lines]
        while lines and not lines[0].strip():
            lines.pop(0)
        while lines and not lines[-1].strip():
            lines.pop()
        if not lines:
            raise MapError("ASCII map is empty")
        width = len(lines[0])
        rows = []
        for i, ln in enumerate(lines):
            if len(ln) != width:
                raise MapError(
                    f"ASCII map line {i + 1} has length {len(ln)}, expected {width} like line 1"
                )
            bad = set(ln) - BLOCKED_CHARS - FREE_CHARS
            if bad:
                raise MapError(
                    f"ASCII map line {i + 1} has unknown characters {sorted(bad)}; "
                    f"use one of {''.join(sorted(BLOCKED_CHARS))} (blocked) or '.SG' (free)"
                )
            rows.append([c in BLOCKED_CHARS for c in ln])
        return cls.from_array(np.array(rows, dtype=bool), resolution, origin, top_row_first=True)

    @classmethod
    def from_points(
        cls,
        ox: Iterable[float],
        oy: Iterable[float],
        resolution: float,
        bounds: tuple[float, float, float, float] | None = None,
    ) -> OccupancyGrid:
        """Grid in which a cell is occupied when an obstacle point falls in it.

        ``bounds = (xmin, xmax, ymin, ymax)`` defaults to the points' extent. As in
        PythonRobotics' grid planners, cell centres sit on the lattice ``xmin + i * resolution``
        (so a point maps to its nearest lattice node and the rasterised map is not shifted
        against the true obstacles): the origin is (xmin - res/2, ymin - res/2) and there are
        ``round((max - min) / resolution) + 1`` cells per axis, the max bound included.

        Parameters
        ----------
        ox, oy : iterable of float
            Obstacle point coordinates in m, equally many.
        resolution : float
            Cell side in m/cell.
        bounds : tuple of float or None
            (xmin, xmax, ymin, ymax) in m; default the points' extent.

        Returns
        -------
        OccupancyGrid

        Raises
        ------
        MapError
            If ``ox`` and ``oy`` differ in length or are not finite, there are neither points nor
            bounds, ``bounds`` is malformed, a point lies outside ``bounds``, or the grid would
            exceed ``MAX_CELLS``.
        ConfigError
            If ``resolution`` is not a valid positive number.

        Examples
        --------
        >>> g = OccupancyGrid.from_points([0.0, 1.0, 2.0], [0.0, 0.0, 0.0], 1.0)
        >>> g
        OccupancyGrid(1x3 cells, resolution=1 m, origin=(-0.5, -0.5), occupied=3)
        >>> OccupancyGrid.from_points([5.0], [0.0], 1.0, bounds=(0, 2, 0, 2))
        Traceback (most recent call last):
        ...
        groundnav.errors.MapError: obstacle point (5, 0) lies outside bounds x [0, 2], y [0, 2]
        """
        res = _check_resolution(resolution)
        xs = np.asarray(list(ox), dtype=float).ravel()
        ys = np.asarray(list(oy), dtype=float).ravel()
        if xs.shape != ys.shape:
            raise MapError(f"ox has {xs.size} values but oy has {ys.size}")
        if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
            raise MapError("obstacle coordinates must be finite (found NaN or inf)")
        if bounds is None:
            if xs.size == 0:
                raise MapError("from_points needs obstacle points or explicit bounds")
            xmin, xmax, ymin, ymax = (float(v) for v in (xs.min(), xs.max(), ys.min(), ys.max()))
            what = "obstacle points spanning"
        else:
            what = "bounds"
            try:
                n = len(bounds)
            except TypeError:
                n = -1
            if n != 4:
                raise MapError(
                    f"bounds must be 4 numbers (xmin, xmax, ymin, ymax), got {short_repr(bounds)}"
                )
            xmin, xmax, ymin, ymax = (require_finite("bounds", b) for b in bounds)
            if xmax <= xmin or ymax <= ymin:
                raise MapError(
                    f"bounds must have xmin < xmax and ymin < ymax, got {short_repr(bounds)}"
                )
        # cell counts as floats first: a tiny resolution or huge bounds overflow int()
        with np.errstate(over="ignore"):
            spans = (np.float64(xmax) - xmin, np.float64(ymax) - ymin)
            cols_f, rows_f = (math.floor(s / res + 0.5 + _EPS) + 1.0 if math.isfinite(s / res)
                              else math.inf for s in spans)
        if not cols_f * rows_f <= MAX_CELLS:
            raise MapError(
                f"{what} x [{xmin:g}, {xmax:g}], y [{ymin:g}, {ymax:g}] at resolution {res:g} m "
                f"give {cols_f:.3g} x {rows_f:.3g} cells; at most {MAX_CELLS:,} cells "
                "(grid.MAX_CELLS) are allowed: use a coarser resolution or smaller bounds"
            )
        cols, rows = int(cols_f), int(rows_f)
        origin = (xmin - 0.5 * res, ymin - 0.5 * res)
        occ = np.zeros((rows, cols), dtype=bool)
        if xs.size:
            with np.errstate(over="ignore"):
                c_f = np.floor((xs - xmin) / res + 0.5 + _EPS)
                r_f = np.floor((ys - ymin) / res + 0.5 + _EPS)
            c = np.clip(c_f, -1, cols).astype(np.int64)
            r = np.clip(r_f, -1, rows).astype(np.int64)
            outside = (c < 0) | (c >= cols) | (r < 0) | (r >= rows)
            if outside.any():
                i = int(np.argmax(outside))
                raise MapError(
                    f"obstacle point ({xs[i]:g}, {ys[i]:g}) lies outside bounds "
                    f"x [{xmin:g}, {xmax:g}], y [{ymin:g}, {ymax:g}]"
                )
            occ[r, c] = True
        return cls(occ, res, origin)

    # ----------------------------------------------------------------- geometry
    @property
    def shape(self) -> tuple[int, int]:
        """(rows, cols) of the grid."""
        return self.occupied.shape  # type: ignore[return-value]

    @property
    def rows(self) -> int:
        """Number of rows (cells along y)."""
        return self.occupied.shape[0]

    @property
    def cols(self) -> int:
        """Number of columns (cells along x)."""
        return self.occupied.shape[1]

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """(xmin, xmax, ymin, ymax) of the map area in metres."""
        ox, oy = self.origin
        return (ox, ox + self.cols * self.resolution, oy, oy + self.rows * self.resolution)

    def world_to_cell(self, x: float | np.ndarray, y: float | np.ndarray):
        """(row, col) of the cell containing world point (x, y) (floor; may be out of bounds).

        Indices are clipped to +-``MAX_INDEX``, so a point however far away (1e308, inf) gives an
        out-of-bounds cell instead of an integer overflow; NaN raises ConfigError.

        Parameters
        ----------
        x, y : float or numpy.ndarray
            World coordinates in m (scalars or broadcastable arrays).

        Returns
        -------
        tuple
            (row, col) as ints for scalar input, int64 arrays otherwise.

        Raises
        ------
        ConfigError
            If a coordinate is not a number or is NaN.

        Examples
        --------
        >>> g = OccupancyGrid.from_ascii(["...", "..."], resolution=0.5)
        >>> g.world_to_cell(1.2, 0.7)
        (1, 2)
        >>> g.world_to_cell(-0.1, 0.0)  # outside the map: still a cell index
        (0, -1)
        """
        ox, oy = self.origin
        try:
            xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(
                f"world point must be numbers (x, y) in metres, got ({short_repr(x, 40)}, "
                f"{short_repr(y, 40)})"
            ) from None
        if np.isnan(xs).any() or np.isnan(ys).any():
            raise ConfigError(
                f"world point must not be NaN, got ({short_repr(x, 40)}, {short_repr(y, 40)})"
            )
        with np.errstate(over="ignore"):
            col = np.floor((xs - ox) / self.resolution + _EPS)
            row = np.floor((ys - oy) / self.resolution + _EPS)
        col = np.clip(col, -MAX_INDEX, MAX_INDEX)
        row = np.clip(row, -MAX_INDEX, MAX_INDEX)
        if np.ndim(col) == 0:
            return int(row), int(col)
        return row.astype(np.int64), col.astype(np.int64)

    def cell_to_world(self, row: int | np.ndarray, col: int | np.ndarray):
        """(x, y) of the centre of cell (row, col), in m.

        Parameters
        ----------
        row, col : int or numpy.ndarray
            Cell indices (need not be in bounds).

        Returns
        -------
        tuple
            (x, y) in m as floats for scalar input, float arrays otherwise.

        Examples
        --------
        >>> g = OccupancyGrid.from_ascii(["...", "..."], resolution=0.5)
        >>> g.cell_to_world(1, 2)
        (1.25, 0.75)
        """
        ox, oy = self.origin
        x = ox + (np.asarray(col, dtype=float) + 0.5) * self.resolution
        y = oy + (np.asarray(row, dtype=float) + 0.5) * self.resolution
        if np.ndim(x) == 0:
            return float(x), float(y)
        return x, y

    def in_bounds(self, row: int | np.ndarray, col: int | np.ndarray):
        """True where (row, col) is a cell of this grid.

        Parameters
        ----------
        row, col : int or numpy.ndarray
            Cell indices.

        Returns
        -------
        bool or numpy.ndarray
            A bool for scalar input, a boolean array otherwise.

        Examples
        --------
        >>> g = OccupancyGrid.from_ascii(["...", "..."])
        >>> g.in_bounds(1, 2), g.in_bounds(2, 0)
        (True, False)
        """
        row, col = np.asarray(row), np.asarray(col)
        ok = (row >= 0) & (row < self.rows) & (col >= 0) & (col < self.cols)
        return bool(ok) if ok.ndim == 0 else ok

    def is_occupied_at(self, x: float | np.ndarray, y: float | np.ndarray):
        """True where world point (x, y) is in an occupied cell or outside the map.

        Parameters
        ----------
        x, y : float or numpy.ndarray
            World coordinates in m.

        Returns
        -------
        bool or numpy.ndarray
            A bool for scalar ``x``, a boolean array otherwise.

        Raises
        ------
        ConfigError
            If a coordinate is not a number or is NaN.

        Examples
        --------
        >>> g = OccupancyGrid.from_ascii(["..#", "..."], resolution=0.5)
        >>> g.is_occupied_at(1.2, 0.7), g.is_occupied_at(0.2, 0.2), g.is_occupied_at(-1.0, 0.0)
        (True, False, True)
        """
        r, c = self.world_to_cell(x, y)
        r, c = np.atleast_1d(r), np.atleast_1d(c)
        ok = self.in_bounds(r, c)
        out = np.ones(r.shape, dtype=bool)
        out[ok] = self.occupied[r[ok], c[ok]]
        return bool(out[0]) if np.ndim(x) == 0 else out

    # ----------------------------------------------------------------- derived grids
    def distance_field(self) -> np.ndarray:
        """Distance (m) from each cell centre to the nearest occupied cell centre (0 when occupied).

        Exact Euclidean distance via ``scipy.ndimage.distance_transform_edt``; ``inf`` everywhere
        when nothing is occupied. Computed once per grid; the array is read-only.

        Returns
        -------
        numpy.ndarray
            Float array of shape ``self.shape``, distances in m.

        Examples
        --------
        >>> g = OccupancyGrid.from_ascii(["..#", "..."], resolution=0.5)
        >>> g.distance_field().round(3)
        array([[1.118, 0.707, 0.5  ],
               [1.   , 0.5  , 0.   ]])
        """
        return self.derived("distance_field", self._distance_field)

    def _distance_field(self) -> np.ndarray:
        from scipy import ndimage  # here, not at import: ``import groundnav.grid`` stays cheap

        if not self.occupied.any():
            return _frozen(np.full(self.shape, np.inf))
        return _frozen(ndimage.distance_transform_edt(~self.occupied, sampling=self.resolution))

    def inflated(self, radius: float) -> OccupancyGrid:
        """Grid in which every cell whose centre is within ``radius`` m of an occupied centre is
        occupied (this grid itself for radius 0). Computed once per grid and radius.

        Parameters
        ----------
        radius : float
            Inflation radius in m (typically the robot radius plus a margin), >= 0.

        Returns
        -------
        OccupancyGrid
            Same resolution, origin and unknown mask.

        Raises
        ------
        ConfigError
            If ``radius`` is negative or not a finite number.

        Examples
        --------
        >>> g = OccupancyGrid.from_ascii(["..#", "..."], resolution=0.5)
        >>> g.inflated(0.5).occupied.astype(int)
        array([[0, 0, 1],
               [0, 1, 1]])
        >>> g.inflated(0.0) is g
        True
        """
        r = require_positive("robot_radius", radius, allow_zero=True)
        if r == 0.0 or not self.occupied.any():
            return self
        return self.derived(("inflated", r), lambda: self._inflated(r))

    def _inflated(self, r: float) -> OccupancyGrid:
        occ = self.distance_field() <= r + _EPS * max(1.0, r)
        return OccupancyGrid(occ, self.resolution, self.origin, self.unknown)

    def with_occupied(self, x: np.ndarray, y: np.ndarray) -> OccupancyGrid:
        """New grid with the cells containing the given world points marked occupied.

        Points outside the map are ignored.

        Parameters
        ----------
        x, y : numpy.ndarray
            World coordinates in m of the points to mark (scalars allowed).

        Returns
        -------
        OccupancyGrid
            A new grid; this one is unchanged.

        Raises
        ------
        ConfigError
            If a coordinate is not a number or is NaN.

        Examples
        --------
        >>> g = OccupancyGrid.from_ascii(["...", "..."], resolution=0.5)
        >>> g.with_occupied([0.1, 9.0], [0.1, 9.0]).occupied.astype(int)
        array([[1, 0, 0],
               [0, 0, 0]])
        """
        r, c = self.world_to_cell(np.atleast_1d(x), np.atleast_1d(y))
        ok = self.in_bounds(r, c)
        occ = self.occupied.copy()
        occ[r[ok], c[ok]] = True
        return OccupancyGrid(occ, self.resolution, self.origin, self.unknown)

    def occupied_points(self) -> np.ndarray:
        """(M, 2) world coordinates (m) of the centres of occupied cells, row-major order.

        Examples
        --------
        >>> OccupancyGrid.from_ascii(["..#", "..."], resolution=0.5).occupied_points()
        array([[1.25, 0.75]])
        """
        r, c = np.nonzero(self.occupied)
        x, y = self.cell_to_world(r, c)
        return np.column_stack([np.atleast_1d(x), np.atleast_1d(y)])

    def __repr__(self) -> str:
        return (
            f"OccupancyGrid({self.rows}x{self.cols} cells, resolution={self.resolution:g} m, "
            f"origin=({self.origin[0]:g}, {self.origin[1]:g}), occupied={int(self.occupied.sum())})"
        )


#: The cell budget: no OccupancyGrid has more than 2**26 = 67,108,864 cells (8192 x 8192, the
#: image limit too). Sizes are checked against it before any array is allocated (from_points,
#: the map loaders, the constructor before derived grids are built). Why this number: the
#: float64 distance field of such a grid takes 512 MiB and scipy's exact EDT needs about as much
#: again for its feature transform, ~1 GiB at peak beside the 64 MiB boolean grid.
MAX_CELLS: int = 8192 * 8192

#: Resolutions (m/cell) a grid may have: 1 nm .. 1000 km. Within this range the extent (origin +
#: at most 8192^2 cells times the resolution) is always finite, and every distance the exact EDT
#: squares stays a normal float; beyond it the squares overflow to inf or vanish to 0.
MIN_RESOLUTION: float = 1e-9
MAX_RESOLUTION: float = 1e6

#: world_to_cell clips indices to +-MAX_INDEX: every clipped index is outside any grid (sides are
#: at most MAX_CELLS), and index arithmetic such as ``row * cols`` cannot overflow int64.
MAX_INDEX: int = 2**31


def _check_resolution(resolution: float) -> float:
    """``resolution`` as a float in [MIN_RESOLUTION, MAX_RESOLUTION], else ConfigError."""
    res = require_positive("resolution", resolution)
    if not MIN_RESOLUTION <= res <= MAX_RESOLUTION:
        raise ConfigError(
            f"resolution must be in [{MIN_RESOLUTION:g}, {MAX_RESOLUTION:g}] m/cell, "
            f"got {short_repr(resolution)}"
        )
    return res


def _check_size(rows: int, cols: int) -> None:
    """Refuse grids too large to allocate before allocating them."""
    if rows <= 0 or cols <= 0 or rows * cols > MAX_CELLS:
        raise MapError(
            f"grid of {rows} x {cols} cells is not allowed (must be 1..{MAX_CELLS:,} cells, "
            "grid.MAX_CELLS); use a coarser resolution"
        )
