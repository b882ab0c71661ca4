"""Compiled kernels of the any-angle planners: exact line of sight and (Lazy) Theta*.

Coordinates are in cell units: x = column, y = row, cell (r, c) is the closed square
[c, c+1] x [r, r+1] and its centre is (c + 0.5, r + 0.5). A segment "sees" through the grid when
no blocked cell's closed square touches it: the supercover of the segment, where a segment through
a cell corner touches all four cells there, so it cannot slip between two diagonal blocked cells
(the no-corner-cutting rule of the grid search, in continuous form). Between cell centres the
arithmetic is exact (see :func:`line_of_sight`).

Theta* (Nash, Daniel, Koenig & Felner 2007, "Theta*: Any-Angle Path Planning on Grids", AAAI)
relaxes a neighbour through the parent of the expanded node whenever that parent sees it.
Lazy Theta* (Nash, Koenig & Tovey 2010, "Lazy Theta*: Any-Angle Path Planning and Path Length
Analysis in 3D", AAAI) assumes that line of sight and checks it once, when the node is expanded
(``SetVertex``), falling back to the best closed neighbour. Both search the 8-connected grid
with the Euclidean heuristic and an indexed binary heap on preallocated arrays.
Compiled with numba ``@njit(cache=True)``.
"""

from __future__ import annotations

import math
import threading

import numpy as np
from numba import njit

# Margin (cell units) by which a segment's extent is widened before it is mapped to cells: a
# near-miss of a cell boundary by less than this counts as touching it. Between cell centres
# every boundary crossing is either exact or at least 1/(2 * cols) away from a boundary, so the
# margin never changes those answers; for arbitrary end points it errs on the blocked side.
_EPS = 1e-9

_DR = np.array([1, -1, 0, 0, 1, 1, -1, -1], dtype=np.int64)
_DC = np.array([0, 0, 1, -1, 1, -1, 1, -1], dtype=np.int64)
_SQRT2 = math.sqrt(2.0)


@njit(cache=True, nogil=True)
def line_of_sight(blocked, x0, y0, x1, y1):  # pragma: no cover - compiled
    """True when no blocked cell's closed square touches the segment (x0, y0)-(x1, y1).

    ``blocked`` is a 2-D uint8/bool array (rows, cols); outside the map counts as blocked.
    The walk goes column strip by column strip; in each strip the segment's y-range decides the
    rows it touches. A crossing y is computed as ``y0 + ((x - x0) * dy) / dx``: for half-integer
    end points (cell centres) the product is exact and the quotient correctly rounded, so an
    exact corner crossing lands exactly on the integer and both of its cells are included.
    """
    rows, cols = blocked.shape
    if x1 < x0:
        x0, y0, x1, y1 = x1, y1, x0, y0
    dx = x1 - x0
    dy = y1 - y0
    ymin = min(y0, y1)
    ymax = max(y0, y1)
    c_lo = int(math.ceil(x0 - _EPS)) - 1
    c_hi = int(math.floor(x1 + _EPS))
    if c_lo < 0 or c_hi >= cols:
        return False
    for c in range(c_lo, c_hi + 1):
        if dx > 0.0:
            xa = max(float(c), x0)
            xb = min(float(c + 1), x1)
            ya = min(max(y0 + ((xa - x0) * dy) / dx, ymin), ymax)
            yb = min(max(y0 + ((xb - x0) * dy) / dx, ymin), ymax)
            lo = min(ya, yb)
            hi = max(ya, yb)
        else:
            lo = ymin
            hi = ymax
        r_lo = int(math.ceil(lo - _EPS)) - 1
        r_hi = int(math.floor(hi + _EPS))
        if r_lo < 0 or r_hi >= rows:
            return False
        for r in range(r_lo, r_hi + 1):
            if blocked[r, c]:
                return False
    return True


@njit(cache=True, nogil=True, inline="always")
def _cells_see(blocked, a, b, cols):  # pragma: no cover - compiled
    """Line of sight between the centres of flat cells ``a`` and ``b``."""
    ar = a // cols
    br = b // cols
    return line_of_sight(blocked, a - ar * cols + 0.5, ar + 0.5, b - br * cols + 0.5, br + 0.5)


@njit(cache=True, nogil=True, inline="always")
def _dist(a, b, cols):  # pragma: no cover - compiled
    """Euclidean distance (cells) between the centres of flat cells ``a`` and ``b``."""
    ar = a // cols
    br = b // cols
    return math.hypot(a - ar * cols - (b - br * cols), ar - br)


@njit(cache=True, nogil=True, inline="always")
def _sift_up(heap_node, heap_key, pos, i, node, key):  # pragma: no cover - compiled
    """Place ``node`` with ``key`` at slot ``i`` of the binary heap and restore the order."""
    while i > 0:
        up = (i - 1) >> 1
        if key < heap_key[up]:
            heap_node[i] = heap_node[up]
            heap_key[i] = heap_key[up]
            pos[heap_node[i]] = i
            i = up
        else:
            break
    heap_node[i] = node
    heap_key[i] = key
    pos[node] = i


@njit(cache=True, nogil=True, inline="always")
def _pop(heap_node, heap_key, pos, size):  # pragma: no cover - compiled
    """Remove the root of the heap of ``size`` entries (size >= 1); returns the root node."""
    top = heap_node[0]
    size -= 1
    if size > 0:
        node = heap_node[size]
        key = heap_key[size]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            if child + 1 < size and heap_key[child + 1] < heap_key[child]:
                child += 1
            if heap_key[child] < key:
                heap_node[i] = heap_node[child]
                heap_key[i] = heap_key[child]
                pos[heap_node[i]] = i
                i = child
            else:
                break
        heap_node[i] = node
        heap_key[i] = key
        pos[node] = i
    return top


@njit(cache=True, nogil=True, inline="always")
def _step_ok(blocked, r, c, k):  # pragma: no cover - compiled
    """Whether the grid move ``k`` from free cell (r, c) is allowed (no corner cutting)."""
    rows, cols = blocked.shape
    nr = r + _DR[k]
    nc = c + _DC[k]
    if nr < 0 or nr >= rows or nc < 0 or nc >= cols or blocked[nr, nc]:
        return False
    if k >= 4 and (blocked[nr, c] or blocked[r, nc]):
        return False
    return True


class Workspace:
    """Work arrays of one grid size, reused between queries (one per thread, see
    :func:`workspace`): allocating and clearing them per query would cost O(cells), which
    dominates short queries on big maps. ``pos`` is all -1 between queries (each query resets
    the cells it touched)."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.g = np.empty(n)
        self.parent = np.empty(n, dtype=np.int64)
        self.pos = np.full(n, -1, dtype=np.int64)
        self.heap_node = np.empty(n, dtype=np.int64)
        self.heap_key = np.empty(n)
        self.order = np.empty(n, dtype=np.int64)

    def arrays(self) -> tuple[np.ndarray, ...]:
        """The arrays in the order :func:`theta_star` takes them."""
        return self.g, self.parent, self.pos, self.heap_node, self.heap_key, self.order


_local = threading.local()


def workspace(n: int) -> Workspace:
    """This thread's workspace for grids of ``n`` cells (the last size used is kept)."""
    ws = getattr(_local, "ws", None)
    if ws is None or ws.n != n:
        ws = _local.ws = Workspace(n)
    return ws


@njit(cache=True, nogil=True)
def theta_star(blocked, start, goal, lazy, g, parent, pos, heap_node, heap_key,
               order):  # pragma: no cover - compiled
    """(Lazy) Theta* from flat cell ``start`` to ``goal`` on the free cells of ``blocked``.

    The work arrays come from a :class:`Workspace` (``pos`` all -1 on entry and on return).
    Returns ``(found, vertices, expanded, order)``: the path's vertex cells (flat, start first),
    the number of nodes expanded and the flat cells in expansion order. Edge costs are Euclidean
    distances between cell centres in cell units; the heuristic is the Euclidean distance to the
    goal's centre (admissible and consistent for any-angle paths).
    """
    rows, cols = blocked.shape
    gr = goal // cols
    gc = goal - gr * cols
    g[start] = 0.0
    parent[start] = start
    size = 0
    sr = start // cols
    _sift_up(heap_node, heap_key, pos, 0, start, math.hypot(start - sr * cols - gc, sr - gr))
    size = 1
    expanded = 0
    found = False
    while size > 0:
        s = _pop(heap_node, heap_key, pos, size)
        size -= 1
        pos[s] = -2
        r = s // cols
        c = s - r * cols
        if lazy and parent[s] != s and not _cells_see(blocked, parent[s], s, cols):
            # SetVertex: the assumed line of sight fails; take the best closed neighbour
            best = np.inf
            for k in range(8):
                if _step_ok(blocked, r, c, k):
                    q = s + _DR[k] * cols + _DC[k]
                    if pos[q] == -2:
                        cand = g[q] + (_SQRT2 if k >= 4 else 1.0)
                        if cand < best:
                            best = cand
                            parent[s] = q
            g[s] = best
        order[expanded] = s
        expanded += 1
        if s == goal:
            found = True
            break
        p = parent[s]
        for k in range(8):
            if not _step_ok(blocked, r, c, k):
                continue
            t = s + _DR[k] * cols + _DC[k]
            if pos[t] == -2:
                continue
            if lazy or (p != s and _cells_see(blocked, p, t, cols)):
                par = p
                cand = g[p] + _dist(p, t, cols)
            else:
                par = s
                cand = g[s] + (_SQRT2 if k >= 4 else 1.0)
            slot = pos[t]
            if slot == -1 or cand < g[t]:
                g[t] = cand
                parent[t] = par
                tr = t // cols
                key = cand + math.hypot(t - tr * cols - gc, tr - gr)
                if slot == -1:
                    slot = size
                    size += 1
                _sift_up(heap_node, heap_key, pos, slot, t, key)
    for i in range(expanded):  # -1 unseen, -2 closed, >= 0 heap slot: reset what was touched
        pos[order[i]] = -1
    for i in range(size):
        pos[heap_node[i]] = -1
    if not found:
        return False, np.empty(0, dtype=np.int64), expanded, order[:expanded].copy()
    count = 1
    v = goal
    while v != start:
        v = parent[v]
        count += 1
    vertices = np.empty(count, dtype=np.int64)
    v = goal
    for i in range(count - 1, -1, -1):
        vertices[i] = v
        v = parent[v]
    return True, vertices, expanded, order[:expanded].copy()
