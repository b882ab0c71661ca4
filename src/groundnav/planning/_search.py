"""The compiled grid search kernels: best-first search with f = g + weight * h.

``_best_first`` searches the inflated grid; ``_zone_first`` (used only when the start or goal is
inside the inflation zone) searches the product graph of cells and escape / free / approach phases
with the same cost model, heuristic, heap and tie-break. Both work on flat indices of a row-major
grid padded with a one-cell blocked border (no bounds checks), with an indexed 4-ary heap
(decrease-key) keyed by a single float, on preallocated arrays, so a query allocates nothing per
node. Work buffers live in per-thread workspaces reused between queries of the same grid size;
the kernels reset only the cells they touched, so a short query on a big grid costs
O(expanded), not O(cells). The heap, heuristic and tie-break are ``inline="always"`` helpers
(numba inlines them into each kernel's IR, so there is no call per node). The pop stays
``size -= 1`` plus a sift-down in each kernel: a helper that returned the new size measured
25-40 % slower.

``_best_first`` is the lean one (benchmarks/bench_planning.py, ns per expansion and peak memory
against pyastar2d): g is kept in the heap entries (a closed cell is never reopened, so only open
cells need it), the parent is the one-byte move that reached a cell, the neighbour offsets and
step lengths are precomputed, the node's row comes from a float multiply instead of an integer
division, and only the position array is written up front, so a query maps about 5 bytes per
reached cell besides the grid (the other buffers are paged in only where written). The
expansion order is always kept (it restores the touched cells) but converted for a result only
when asked (``record``).

Cost model (see DESIGN.md "Grid search"): straight step = resolution, diagonal step =
resolution*sqrt(2); without corner cutting a diagonal step needs both orthogonal side cells free
(the MovingAI rule, Sturtevant 2012). An optional per-cell ``half_penalty`` h >= 0 makes a step
of length L from u to v cost ``L * (1 + h[u] + h[v])`` (graded costmap costs, planners.py); every
step then costs at least its length. The heuristic is octile distance (8-connected) or Manhattan
distance (4-connected) times the resolution, admissible and consistent for that model, with or
without penalties; ``weight=0`` turns it off (exactly Dijkstra). Equal f is broken towards larger
g (see _TIE). Compiled with numba ``@njit(cache=True)`` (numba.readthedocs.io, "Compiling Python
code with @jit": ``cache=True`` writes the compiled function to a file cache).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numpy as np
from numba import njit

# Tie-break: the heap key is f - _TIE * g, so among (near-)equal f the deeper node comes first.
# It scales the heuristic by at most 1 / (1 - _TIE): the cost stays within a factor 1 + 1e-9 of
# the optimum (in practice exact: distinct octile path lengths differ by far more).
_TIE = 1e-9

# Neighbour moves (row, col): the 4 orthogonal moves first, then the 4 diagonals.
_DR = np.array([1, -1, 0, 0, 1, 1, -1, -1], dtype=np.int64)
_DC = np.array([0, 0, 1, -1, 1, -1, 1, -1], dtype=np.int64)
# Octile heuristic: max(dx, dy) + (sqrt(2) - 1) * min(dx, dy).
_OCT = math.sqrt(2.0) - 1.0


@njit(cache=True, nogil=True, inline="always")
def _heuristic(dx, dy, hw, octile):  # pragma: no cover - compiled
    """``hw`` times the octile (8-connected) or Manhattan distance of a (dx, dy) >= 0 offset."""
    if not octile:
        return hw * (dx + dy)
    if dx > dy:
        return hw * (dx + _OCT * dy)
    return hw * (dy + _OCT * dx)


@njit(cache=True, nogil=True, inline="always")
def _sift_down(heap_node, heap_f, pos, size, node, f):  # pragma: no cover - compiled
    """Put ``node`` with key ``f`` at the root of the 4-ary heap of ``size`` entries (children
    of slot i: 4i+1 .. 4i+4) and sift it down; the root's old entry is dropped."""
    i = 0
    while True:
        child = 4 * i + 1
        if child >= size:
            break
        cf = heap_f[child]
        end = min(child + 4, size)
        for j in range(child + 1, end):
            if heap_f[j] < cf:
                cf = heap_f[j]
                child = j
        if cf < f:
            cn = heap_node[child]
            heap_node[i] = cn
            heap_f[i] = cf
            pos[cn] = i
            i = child
        else:
            break
    heap_node[i] = node
    heap_f[i] = f
    pos[node] = i


@njit(cache=True, nogil=True, inline="always")
def _slot(pos, g, node, ng, size):  # pragma: no cover - compiled
    """Heap slot at which ``node`` takes cost ``ng``: its own slot if open and improved, the end
    (``size``) if unseen, -1 if closed or not improved."""
    p = pos[node]
    if p >= 0:
        return p if ng < g[node] else -1
    return -1 if p == -1 else size


@njit(cache=True, nogil=True, inline="always")
def _sift_up(heap_node, heap_f, pos, i, node, f):  # pragma: no cover - compiled
    """Put ``node`` with key ``f`` at heap slot ``i`` (a new end slot or its own, decreased)."""
    while i > 0:
        up = (i - 1) >> 2
        uf = heap_f[up]
        if f < uf:
            un = heap_node[up]
            heap_node[i] = un
            heap_f[i] = uf
            pos[un] = i
            i = up
        else:
            break
    heap_node[i] = node
    heap_f[i] = f
    pos[node] = i


@njit(cache=True, nogil=True, inline="always")
def _begin(start, goal, width, weight, resolution, octile, ints, floats):  # pragma: no cover
    """Put ``start`` on the empty heap; returns the search constants: move offsets, whether
    the heuristic is on, the goal's row and column, the heuristic's scale, the key's g factor."""
    use_h = weight > 0.0 and goal >= 0
    gr = 0
    gc = 0
    if goal >= 0:
        gr = goal // width
        gc = goal - gr * width
    hw = weight * resolution
    tie = 1.0 - _TIE if use_h else 1.0
    off = np.empty(8, dtype=np.int64)
    for k in range(8):
        off[k] = _DR[k] * width + _DC[k]
    floats[0, start] = 0.0
    ints[0, start] = -1
    h0 = 0.0
    if use_h:
        sr = start // width
        h0 = _heuristic(abs(start - sr * width - gc), abs(sr - gr), hw, octile)
    ints[2, 0] = start
    floats[1, 0] = h0
    ints[1, start] = 0
    return off, use_h, gr, gc, hw, tie


@njit(cache=True, nogil=True, inline="always")
def _sift_down_g(heap_node, heap_key, heap_g, pos, size, node, key, gv):  # pragma: no cover
    """:func:`_sift_down` for the lean kernel's heap, whose entries also carry their g."""
    i = 0
    while True:
        child = 4 * i + 1
        if child >= size:
            break
        cf = heap_key[child]
        if child + 4 <= size:  # all four children: unrolled, no loop bounds
            first = child
            f1 = heap_key[first + 1]
            f2 = heap_key[first + 2]
            f3 = heap_key[first + 3]
            if f1 < cf:
                cf = f1
                child = first + 1
            if f2 < cf:
                cf = f2
                child = first + 2
            if f3 < cf:
                cf = f3
                child = first + 3
        else:
            for j in range(child + 1, size):
                if heap_key[j] < cf:
                    cf = heap_key[j]
                    child = j
        if cf < key:
            cn = heap_node[child]
            heap_node[i] = cn
            heap_key[i] = cf
            heap_g[i] = heap_g[child]
            pos[cn] = i
            i = child
        else:
            break
    heap_node[i] = node
    heap_key[i] = key
    heap_g[i] = gv
    pos[node] = i


@njit(cache=True, nogil=True, inline="always")
def _sift_up_g(heap_node, heap_key, heap_g, pos, i, node, key, gv):  # pragma: no cover
    """:func:`_sift_up` for the lean kernel's heap, whose entries also carry their g."""
    while i > 0:
        up = (i - 1) >> 2
        uf = heap_key[up]
        if key < uf:
            un = heap_node[up]
            heap_node[i] = un
            heap_key[i] = uf
            heap_g[i] = heap_g[up]
            pos[un] = i
            i = up
        else:
            break
    heap_node[i] = node
    heap_key[i] = key
    heap_g[i] = gv
    pos[node] = i


@njit(cache=True, nogil=True)
def _best_first(
    blocked,  # uint8[(rows+2)*(cols+2)] padded, row-major, border blocked; nonzero = blocked
    half_penalty,  # float64[n] padded (or empty: unweighted): edge cost = L (1 + hp[u] + hp[v])
    width,  # padded row length (cols + 2)
    start,  # padded flat index
    goal,  # padded flat index; < 0: no goal, run to exhaustion (all costs)
    weight,
    connectivity,
    corner_cutting,
    resolution,
    pos,  # int32[n]: -2 unseen, -1 closed, >= 0 heap slot; -2 everywhere on entry and exit
    par,  # uint8[n]: move index k that reached the cell (255 at the start)
    heap_node,  # int32[n]
    heap_key,  # float64[n]: f - _TIE * g
    heap_g,  # float64[n]: g of the open entry (closed cells need no g: never reopened)
    order,  # int32[n] out: padded cells in expansion order
    gout,  # float64[n] padded, or empty: receives g of every reached cell (all-costs queries)
):  # pragma: no cover - compiled
    """Search from ``start``; returns (found, goal cost, expanded count, open count).

    g lives in the heap entries, not in a per-cell array: with a consistent heuristic a closed
    cell is never reopened, so only open cells need their g (and the parent is one byte, the
    move that reached the cell). Per cell the search touches 5 bytes (pos, par) besides the
    grid; the blocked border makes every neighbour index valid, so there are no bounds checks.
    """
    off = np.empty(8, dtype=np.int64)
    side = np.empty(8, dtype=np.int64)  # diagonal k: the other side cell is node + _DC[k]
    step = np.empty(8, dtype=np.float64)
    for k in range(8):
        off[k] = _DR[k] * width + _DC[k]
        side[k] = _DR[k] * width
        step[k] = resolution * np.sqrt(2.0) if k >= 4 else resolution
    weighted = half_penalty.shape[0] > 0
    record_g = gout.shape[0] > 0
    octile = connectivity == 8
    use_h = weight > 0.0 and goal >= 0
    hw = weight * resolution
    tie = 1.0 - _TIE if use_h else 1.0
    gr = 0
    gc = 0
    if goal >= 0:
        gr = goal // width
        gc = goal - gr * width
    inv_w = 1.0 / width
    h0 = 0.0
    if use_h:
        sr = start // width
        h0 = _heuristic(abs(start - sr * width - gc), abs(sr - gr), hw, octile)
    heap_node[0] = start
    heap_key[0] = h0
    heap_g[0] = 0.0
    pos[start] = 0
    par[start] = 255
    size = 1
    n_exp = 0
    found = False
    cost = np.inf

    while size > 0:
        node = heap_node[0]
        gn = heap_g[0]
        pos[node] = -1
        size -= 1
        if size > 0:  # the last entry replaces the root
            _sift_down_g(heap_node, heap_key, heap_g, pos, size, heap_node[size],
                         heap_key[size], heap_g[size])
        order[n_exp] = node
        n_exp += 1
        if record_g:
            gout[node] = gn
        if node == goal:
            found = True
            cost = gn
            break
        r = 0
        c = 0
        if use_h:  # row and column by a float division (exact for any grid that fits memory)
            r = int(node * inv_w)
            if r * width > node:
                r -= 1
            elif (r + 1) * width <= node:
                r += 1
            c = node - r * width
        hp = half_penalty[node] if weighted else 0.0

        for k in range(connectivity):
            nb = node + off[k]
            if blocked[nb]:
                continue
            p = pos[nb]
            if p == -1:
                continue
            if k >= 4 and not corner_cutting:
                if blocked[node + side[k]] or blocked[node + _DC[k]]:
                    continue
            ng = gn + step[k]
            if weighted:
                ng += step[k] * (hp + half_penalty[nb])
            if p >= 0:
                if ng >= heap_g[p]:
                    continue
            else:
                p = size
                size += 1
            par[nb] = k
            f = ng * tie
            if use_h:
                f += _heuristic(abs(c + _DC[k] - gc), abs(r + _DR[k] - gr), hw, octile)
            _sift_up_g(heap_node, heap_key, heap_g, pos, p, nb, f, ng)

    if record_g:
        for i in range(size):
            gout[heap_node[i]] = heap_g[i]
    return found, cost, n_exp, size


@njit(cache=True, nogil=True)
def _finish(pos, par, heap_node, order, n_exp, size, goal, width, cols, reset):
    """Unpadded flat cells of the path start..``goal`` (empty if ``goal < 0``); with ``reset``
    restores ``pos`` to unseen (-2) on every cell the search touched."""
    length = 0
    if goal >= 0:
        n = goal
        while True:
            length += 1
            k = par[n]
            if k == 255:
                break
            n -= _DR[k] * width + _DC[k]
    path = np.empty(length, dtype=np.int64)
    n = goal
    for j in range(length - 1, -1, -1):
        r = n // width
        path[j] = (r - 1) * cols + n - r * width - 1
        if j > 0:
            k = par[n]
            n -= _DR[k] * width + _DC[k]
    if reset:
        for i in range(size):
            pos[heap_node[i]] = -2
        for j in range(n_exp):
            pos[order[j]] = -2
    return path


@njit(cache=True, nogil=True)
def _zone_first(
    raw,  # uint8[n] padded raw grid, border blocked; nonzero = occupied
    zone,  # uint8[n] padded; nonzero = inflation-zone cell (raw free, inflated blocked)
    clearance,  # float64[n] padded clearance (m)
    half_penalty,  # float64[n] padded (or empty): edge cost = L (1 + hp[u] + hp[v])
    width,  # padded row length (cols + 2)
    start,  # padded flat index
    goal,  # padded flat index; < 0: stop at the first free-phase node (can ``start`` leave?)
    weight,
    connectivity,
    corner_cutting,
    resolution,
    approach,  # whether approach-phase nodes exist (the goal is in the zone)
    ints,  # int32[5, 2n]: parent, pos, heap_node, order (out), path (out)
    floats,  # float64[2, 2n]: g, heap key
):  # pragma: no cover - compiled
    """Best-first search on the (cell, phase) product graph; returns like :func:`_best_first`.

    Node ``layer * n + cell``: layer 0 holds the escape phase (zone cells) and the free phase
    (cells free in the inflated grid), layer 1 the approach phase (zone cells). Moves: escape ->
    escape to a zone cell of strictly greater clearance, escape -> free, free -> free, free ->
    approach, approach -> approach to a zone cell of strictly smaller clearance, and escape ->
    approach to a zone cell of strictly smaller clearance (the path inside the zone is then
    ascending, then descending). A diagonal step without corner cutting needs both side cells
    free in the inflated grid for free -> free steps, in the raw grid for the others.
    ``order`` and ``path`` receive node ids; ``pos`` is always restored to -2.
    """
    n = raw.shape[0]
    parent = ints[0]
    pos = ints[1]
    heap_node = ints[2]
    order = ints[3]
    path = ints[4]
    g = floats[0]
    heap_f = floats[1]
    straight = resolution
    diag = resolution * np.sqrt(2.0)
    octile = connectivity == 8
    off, use_h, gr, gc, hw, tie = _begin(
        start, goal, width, weight, resolution, octile, ints, floats
    )
    size = 1
    n_exp = 0
    found = False
    last = -1
    weighted = half_penalty.shape[0] > 0

    while size > 0:
        node = heap_node[0]
        gn = g[node]
        pos[node] = -1
        size -= 1
        if size > 0:  # the last entry replaces the root
            _sift_down(heap_node, heap_f, pos, size, heap_node[size], heap_f[size])
        order[n_exp] = node
        n_exp += 1
        layer = node // n
        cell = node - layer * n
        in_zone = zone[cell] != 0
        if cell == goal or (goal < 0 and not in_zone):
            found = True
            last = node
            break
        r = cell // width
        c = cell - r * width
        cl = clearance[cell]

        for k in range(connectivity):
            nb = cell + off[k]
            if raw[nb]:
                continue
            nb_zone = zone[nb] != 0
            to = 0  # layer of the neighbour node
            if layer == 1:  # approach: only down the clearance, inside the zone
                if not nb_zone or clearance[nb] >= cl:
                    continue
                to = 1
            elif in_zone:  # escape: up the clearance, out of the zone, or start the approach
                if nb_zone:
                    if clearance[nb] < cl and approach:
                        to = 1
                    elif clearance[nb] <= cl:
                        continue
            elif nb_zone:  # free: may enter the zone only to approach the goal
                if not approach:
                    continue
                to = 1
            if k >= 4:
                if not corner_cutting:
                    a = cell + off[k] - _DC[k]
                    b = cell + _DC[k]
                    if raw[a] or raw[b]:
                        continue
                    if not in_zone and not nb_zone and (zone[a] or zone[b]):
                        continue
                step = diag
            else:
                step = straight
            ng = gn + step
            if weighted:
                ng += step * (half_penalty[cell] + half_penalty[nb])
            nid = to * n + nb
            p = _slot(pos, g, nid, ng, size)
            if p < 0:
                continue
            if p == size:
                size += 1
            g[nid] = ng
            parent[nid] = node
            f = ng * tie
            if use_h:
                f += _heuristic(abs(c + _DC[k] - gc), abs(r + _DR[k] - gr), hw, octile)
            _sift_up(heap_node, heap_f, pos, p, nid, f)

    for i in range(size):
        pos[heap_node[i]] = -2
    for j in range(n_exp):
        pos[order[j]] = -2
    cost = np.inf
    length = 0
    if found:
        cost = g[last]
        node = last
        while node != -1:
            length += 1
            node = parent[node]
        node = last
        for j in range(length - 1, -1, -1):
            path[j] = node
            node = parent[node]
    return found, cost, n_exp, length


@njit(cache=True, nogil=True)
def _extract_all(pos, par, gout, rows, cols, costs, parent):
    """Unpadded per-cell costs (inf if unreached) and parents (-1) after an all-costs query of
    :func:`_best_first`; resets ``pos`` to unseen."""
    width = cols + 2
    for r in range(rows):
        for c in range(cols):
            node = (r + 1) * width + c + 1
            i = r * cols + c
            if pos[node] == -2:
                costs[i] = np.inf
                parent[i] = -1
            else:
                costs[i] = gout[node]
                k = par[node]
                if k == 255:
                    parent[i] = -1
                else:
                    parent[i] = i - _DR[k] * cols - _DC[k]
                pos[node] = -2


class Workspace:
    """Preallocated work buffers of :func:`_zone_first` for padded grids of ``n`` cells.

    Between queries every ``pos`` entry is -2 (unseen); the kernel restores the cells it touched,
    so a query costs O(touched cells), not O(cells).
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self.ints = np.empty((5, n), dtype=np.int32)
        self.ints[1] = -2
        self.floats = np.empty((2, n), dtype=np.float64)


class LeanWorkspace:
    """Preallocated buffers of :func:`_best_first` for padded grids of ``n`` cells.

    Only ``pos`` (4 bytes per cell, -2 between queries) is written up front; the other arrays
    are ``np.empty``, so the operating system maps their pages only where a search writes:
    ``par`` (1 byte per reached cell) and prefixes of the heap and the expansion order.
    """

    def __init__(self, n: int) -> None:
        self.n = n
        self.pos = np.full(n, -2, dtype=np.int32)
        self.par = np.empty(n, dtype=np.uint8)
        self.heap_node = np.empty(n, dtype=np.int32)
        self.heap_key = np.empty(n, dtype=np.float64)
        self.heap_g = np.empty(n, dtype=np.float64)
        self.order = np.empty(n, dtype=np.int32)


_local = threading.local()


_KEEP = 2
# Empty stand-ins for the optional arrays, typed like the real ones (read-only penalties,
# writable g output), so that numba compiles one specialisation of each kernel, not two.
_NO_PENALTY = np.empty(0, dtype=np.float64)
_NO_PENALTY.setflags(write=False)
_NO_G = np.empty(0, dtype=np.float64)


def _cached(name: str, n: int, make):
    cache: dict[int, object] | None = getattr(_local, name, None)
    if cache is None:
        cache = {}
        setattr(_local, name, cache)
    ws = cache.pop(n, None)
    if ws is None:
        ws = make(n)
        while len(cache) >= _KEEP:
            cache.pop(next(iter(cache)))
    cache[n] = ws
    return ws


def workspace(n: int) -> Workspace:
    """This thread's :class:`Workspace` for ``n`` cells (keeps the two most recently used)."""
    return _cached("cache", n, Workspace)


def lean_workspace(n: int) -> LeanWorkspace:
    """This thread's :class:`LeanWorkspace` for ``n`` cells (keeps the two most recently used)."""
    return _cached("lean", n, LeanWorkspace)


def clear_workspaces() -> None:
    """Drop this thread's cached work buffers (frees their memory)."""
    for name in ("cache", "lean"):
        getattr(_local, name, {}).clear()


@dataclass(frozen=True, eq=False)
class SearchResult:
    """Kernel output: flat-index ``path`` and ``order``; ``costs``/``parent`` only if asked.

    ``order`` is empty unless the exploration was recorded; ``n_expanded`` (None: the length
    of ``order``) counts the expansions either way. ``phases`` (zone search only): the phase of
    each path cell, ESCAPE, FREE or APPROACH.
    """

    found: bool
    cost: float
    path: np.ndarray
    order: np.ndarray
    costs: np.ndarray | None = None
    parent: np.ndarray | None = None
    phases: np.ndarray | None = None
    n_expanded: int | None = None

    @property
    def expanded(self) -> int:
        """Nodes taken off the open list."""
        return len(self.order) if self.n_expanded is None else self.n_expanded


def pad_blocked(occupied: np.ndarray) -> np.ndarray:
    """Flat read-only uint8 copy of ``occupied`` with a one-cell blocked border added.

    The kernel works on this padded layout (row length ``cols + 2``), so it never checks bounds.
    """
    occ = np.asarray(occupied, dtype=bool)
    rows, cols = occ.shape
    padded = np.ones((rows + 2, cols + 2), dtype=np.uint8)
    padded[1:-1, 1:-1] = occ
    flat = padded.reshape(-1)
    flat.setflags(write=False)
    return flat


def as_blocked(occupied: np.ndarray) -> np.ndarray:
    """Flat read-only uint8 view (no copy when possible) of a boolean occupancy array."""
    occ = np.ascontiguousarray(occupied, dtype=bool)
    flat = occ.reshape(-1).view(np.uint8).view()
    flat.setflags(write=False)
    return flat


def search_padded(
    padded: np.ndarray,
    rows: int,
    cols: int,
    start: int,
    goal: int,
    weight: float = 1.0,
    connectivity: int = 8,
    corner_cutting: bool = False,
    resolution: float = 1.0,
    *,
    full: bool = False,
    half_penalty: np.ndarray | None = None,
    record: bool = True,
) -> SearchResult:
    """Run the kernel on a :func:`pad_blocked` array; ``start``/``goal`` are unpadded flat
    indices (``goal < 0`` runs to exhaustion, use weight 0). Results use unpadded indices.

    With ``full=True`` the result also carries ``costs`` (inf where unreached) and ``parent``
    (-1 where unreached or at the start) for every cell, in O(cells) extra; costs are exact for
    expanded cells (all reached cells when ``goal < 0``), tentative for cells still open.
    ``half_penalty`` (padded flat float64, >= 0, see :func:`half_penalties`) weights the edges:
    a step of length L between cells u and v costs ``L * (1 + hp[u] + hp[v])``. With
    ``record=False`` the result's ``order`` is empty (``n_expanded`` still counts).
    Inputs are assumed validated by the caller (planners.py does it).
    """
    width = cols + 2
    ws = lean_workspace((rows + 2) * width)

    r, c = divmod(int(start), cols)
    s = (r + 1) * width + c + 1
    t = -1
    if goal >= 0:
        r, c = divmod(int(goal), cols)
        t = (r + 1) * width + c + 1
    gout = np.empty(ws.n, dtype=np.float64) if full else _NO_G
    hp = _NO_PENALTY if half_penalty is None else half_penalty
    found, cost, n_exp, size = _best_first(
        padded,
        hp,
        width,
        s,
        t,
        float(weight),
        int(connectivity),
        bool(corner_cutting),
        float(resolution),
        ws.pos,
        ws.par,
        ws.heap_node,
        ws.heap_key,
        ws.heap_g,
        ws.order,
        gout,
    )
    order = _unpad(ws.order[:n_exp], width, cols) if record else np.empty(0, dtype=np.int64)
    path = _finish(ws.pos, ws.par, ws.heap_node, ws.order, n_exp, size, t if found else -1,
                   width, cols, not full)
    costs = parent = None
    if full:
        costs = np.empty(rows * cols, dtype=np.float64)
        parent = np.empty(rows * cols, dtype=np.int64)
        _extract_all(ws.pos, ws.par, gout, rows, cols, costs, parent)
    return SearchResult(
        found=bool(found),
        cost=float(cost),
        path=path,
        order=order,
        costs=costs,
        parent=parent,
        n_expanded=int(n_exp),
    )


def _unpad(nodes: np.ndarray, width: int, cols: int) -> np.ndarray:
    """Unpadded flat indices (int64) of padded flat indices."""
    r, c = np.divmod(nodes.astype(np.int64), width)
    return (r - 1) * cols + c - 1


def half_penalties(penalty: np.ndarray) -> np.ndarray:
    """Padded flat read-only ``penalty / 2`` (float64, 0 on the border) for the kernels'
    ``half_penalty``: the per-cell penalty p makes a step of length L from u to v cost
    ``L * (1 + (p[u] + p[v]) / 2)`` (the trapezoid rule along the step)."""
    p = np.asarray(penalty, dtype=np.float64)
    rows, cols = p.shape
    padded = np.zeros((rows + 2, cols + 2))
    padded[1:-1, 1:-1] = 0.5 * p
    flat = padded.reshape(-1)
    flat.setflags(write=False)
    return flat


def search(
    blocked: np.ndarray,
    rows: int,
    cols: int,
    start: int,
    goal: int,
    weight: float = 1.0,
    connectivity: int = 8,
    corner_cutting: bool = False,
    resolution: float = 1.0,
    *,
    full: bool = False,
    penalty: np.ndarray | None = None,
) -> SearchResult:
    """Like :func:`search_padded` on a flat unpadded blocked array (pads it: O(cells) copy);
    ``penalty`` (unpadded, rows x cols, >= 0) is the per-cell edge penalty of
    :func:`half_penalties`.

    Callers that run many queries on one grid should pad once with :func:`pad_blocked`.
    """
    padded = pad_blocked(np.asarray(blocked).reshape(rows, cols).astype(bool))
    hp = None if penalty is None else half_penalties(np.asarray(penalty).reshape(rows, cols))
    return search_padded(
        padded,
        rows,
        cols,
        start,
        goal,
        weight,
        connectivity,
        corner_cutting,
        resolution,
        full=full,
        half_penalty=hp,
    )


ESCAPE, FREE, APPROACH = 0, 1, 2


def search_zone(
    raw: np.ndarray,
    zone: np.ndarray,
    clearance: np.ndarray,
    rows: int,
    cols: int,
    start: int,
    goal: int,
    weight: float = 1.0,
    connectivity: int = 8,
    corner_cutting: bool = False,
    resolution: float = 1.0,
    *,
    approach: bool = True,
    half_penalty: np.ndarray | None = None,
    record: bool = True,
) -> SearchResult:
    """Run the inflation-zone kernel :func:`_zone_first` (see there for the phase rule).

    ``raw`` and ``zone`` are :func:`pad_blocked` arrays, ``clearance`` the padded flat
    clearance; ``start``/``goal`` are unpadded flat indices. ``goal < 0`` stops at the first
    free-phase cell: ``found`` then says whether ``start`` can leave its zone. Results use
    unpadded indices; ``order`` may list a zone cell twice (escape and approach phase) and is
    empty with ``record=False``; ``half_penalty`` as in :func:`search_padded`.
    """
    width = cols + 2
    n = (rows + 2) * width
    ws = workspace(2 * n)
    r, c = divmod(int(start), cols)
    s = (r + 1) * width + c + 1
    t = -1
    if goal >= 0:
        r, c = divmod(int(goal), cols)
        t = (r + 1) * width + c + 1
    found, cost, n_exp, length = _zone_first(
        raw,
        zone,
        clearance,
        _NO_PENALTY if half_penalty is None else half_penalty,
        width,
        s,
        t,
        float(weight),
        int(connectivity),
        bool(corner_cutting),
        float(resolution),
        bool(approach),
        ws.ints,
        ws.floats,
    )

    def unpad(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unpadded flat cells, padded cells and layers of kernel node ids."""
        layer, cell = np.divmod(nodes.astype(np.int64), n)
        r, c = np.divmod(cell, width)
        return (r - 1) * cols + c - 1, cell, layer

    path, cell, layer = unpad(ws.ints[4, :length])
    phases = np.where(layer == 1, APPROACH, np.where(zone[cell] != 0, ESCAPE, FREE))
    return SearchResult(
        found=bool(found),
        cost=float(cost),
        path=path,
        order=unpad(ws.ints[3, :n_exp])[0] if record else np.empty(0, dtype=np.int64),
        phases=phases,
        n_expanded=int(n_exp),
    )
