"""The compiled Jump Point Search kernel (numba), 8-connected, with or without corner cutting.

D. Harabor and A. Grastien, "Online Graph Pruning for Pathfinding on Grid Maps", AAAI 2011
(jump points, forced neighbours); the rules without corner cutting follow D. Harabor and
A. Grastien, "Improving Jump Point Search", ICAPS 2014, and were re-derived here for groundnav's
cost model (straight step = resolution, diagonal = resolution * sqrt(2)):

* **No corner cutting** (a diagonal step needs both orthogonal side cells free, the MovingAI
  rule). Arriving at ``x`` by a straight step ``d`` from ``p = x - d``, a side cell ``x + s``
  (``s`` perpendicular to ``d``) is *forced* when ``p + s`` is blocked and ``x + s`` free: the
  diagonal ``p -> x + s`` is then illegal and every other way round is longer. The forced
  successors of ``x`` are ``x + s`` and the diagonal ``x + d + s``. Arriving by a diagonal step
  there are no forced neighbours: the step itself needed both side cells free, and through them
  every pruned neighbour is reached at least as cheaply without ``x``.
* **Corner cutting** (a diagonal step needs only its target free, the 2011 paper's model).
  Arriving by a straight step ``d``, ``x + d + s`` is forced when ``x + s`` is blocked; arriving
  by a diagonal step ``(dv, dh)``, ``x - dh + dv`` is forced when ``x - dh`` is blocked (and the
  mirror image).

A straight jump walks until it hits a blocked cell (no successor), the goal, or a cell with a
forced neighbour (a jump point). A diagonal jump stops at the goal or where one of its two straight
components, jumped from the current cell, finds a jump point. Only jump points enter the open list;
the path between consecutive jump points is a straight or diagonal run of cells, which the
wrapper expands so the result is the same kind of cell path as A*'s. The open list is an indexed
4-ary heap (decrease-key) keyed by f = g * (1 - 1e-9) + octile h (equal f broken towards larger
g), on preallocated per-thread arrays; the kernel resets only the cells it touched. Octile distance
is consistent on the jump-point graph (every edge is a straight or diagonal run whose cost is the
octile distance), so closed nodes are never reopened.

Compiled with numba ``@njit(cache=True)``.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass

import numpy as np
from numba import njit

_TIE = 1e-9  # heap key = f - _TIE * g: among equal f the deeper node is popped first
_OCT = math.sqrt(2.0) - 1.0


@njit(cache=True, nogil=True, inline="always")
def _octile(a, b, width):  # pragma: no cover - compiled
    """Octile distance in cells between padded flat indices ``a`` and ``b``."""
    ar = a // width
    br = b // width
    dr = abs(ar - br)
    dc = abs((a - ar * width) - (b - br * width))
    if dr > dc:
        return dr + _OCT * dc
    return dc + _OCT * dr


@njit(cache=True, nogil=True)
def _jump_straight(blocked, x, d, s, goal, corner_cutting):  # pragma: no cover - compiled
    """First jump point from ``x`` along straight offset ``d`` (``s``: a perpendicular offset),
    or -1 when the ray runs into a blocked cell first."""
    if corner_cutting:
        while True:
            n = x + d
            if blocked[n]:
                return -1
            if n == goal:
                return n
            if (blocked[n + s] and not blocked[n + s + d]) or (
                blocked[n - s] and not blocked[n - s + d]
            ):
                return n
            x = n
    b1 = blocked[x + s]
    b2 = blocked[x - s]
    while True:
        n = x + d
        if blocked[n]:
            return -1
        if n == goal:
            return n
        n1 = blocked[n + s]
        n2 = blocked[n - s]
        if (b1 and not n1) or (b2 and not n2):
            return n
        b1 = n1
        b2 = n2
        x = n


@njit(cache=True, nogil=True)
def _jump_diagonal(blocked, x, dv, dh, goal, corner_cutting):  # pragma: no cover - compiled
    """First jump point from ``x`` along the diagonal ``dv + dh`` (``dv``: ±width, ``dh``: ±1),
    or -1 when a blocked cell (or, without corner cutting, a blocked side cell) stops it."""
    while True:
        n = x + dv + dh
        if blocked[n]:
            return -1
        if not corner_cutting and (blocked[x + dv] or blocked[x + dh]):
            return -1
        if n == goal:
            return n
        if corner_cutting and (
            (blocked[n - dh] and not blocked[n - dh + dv])
            or (blocked[n - dv] and not blocked[n - dv + dh])
        ):
            return n
        if _jump_straight(blocked, n, dh, dv, goal, corner_cutting) >= 0:
            return n
        if _jump_straight(blocked, n, dv, dh, goal, corner_cutting) >= 0:
            return n
        x = n


@njit(cache=True, nogil=True, inline="always")
def _sift_up(heap_node, heap_key, pos, i, node, key):  # pragma: no cover - compiled
    """Place ``node`` with ``key`` at slot ``i`` (new end slot or its own after a decrease)."""
    while i > 0:
        up = (i - 1) >> 2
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
def _sift_down(heap_node, heap_key, pos, size, node, key):  # pragma: no cover - compiled
    """Place ``node`` with ``key`` at the root of a heap of ``size`` entries and sift it down."""
    i = 0
    while True:
        child = 4 * i + 1
        if child >= size:
            break
        best = child
        bk = heap_key[child]
        for j in range(child + 1, min(child + 4, size)):
            if heap_key[j] < bk:
                bk = heap_key[j]
                best = j
        if bk < key:
            heap_node[i] = heap_node[best]
            heap_key[i] = bk
            pos[heap_node[i]] = i
            i = best
        else:
            break
    heap_node[i] = node
    heap_key[i] = key
    pos[node] = i


@njit(cache=True, nogil=True)
def _jps(
    blocked,  # uint8[(rows+2)*(cols+2)] padded row-major, border blocked; nonzero = blocked
    width,  # padded row length (cols + 2)
    start,  # padded flat index
    goal,  # padded flat index (!= start)
    corner_cutting,
    ints,  # int32[4, N]: parent, pos (-2 unseen, -1 closed, >= 0 heap slot), heap_node, order
    floats,  # float64[2, N]: g (in cells), heap key
    counts,  # int64[3] out: heap pushes, decrease-keys, pops
):  # pragma: no cover - compiled
    """Jump Point Search from ``start`` to ``goal``; returns (found, cost in cells, expanded).

    ``order`` receives the padded indices of the expanded jump points; ``parent`` links the
    jump points of the path. ``pos`` is restored to -2 on every touched cell.
    """
    parent = ints[0]
    pos = ints[1]
    heap_node = ints[2]
    order = ints[3]
    g = floats[0]
    heap_key = floats[1]
    sqrt2 = math.sqrt(2.0)
    tie = 1.0 - _TIE
    g[start] = 0.0
    parent[start] = -1
    heap_node[0] = start
    heap_key[0] = _octile(start, goal, width)
    pos[start] = 0
    size = 1
    n_exp = 0
    pushes = 1
    decreases = 0
    found = False
    succ = np.empty(8, dtype=np.int64)

    while size > 0:
        x = heap_node[0]
        gx = g[x]
        pos[x] = -1
        size -= 1
        if size > 0:
            _sift_down(heap_node, heap_key, pos, size, heap_node[size], heap_key[size])
        order[n_exp] = x
        n_exp += 1
        if x == goal:
            found = True
            break

        # successors: jump in the directions the arrival direction leaves unpruned
        k = 0
        p = parent[x]
        if p < 0:
            for dv in (width, -width):
                for dh in (1, -1):
                    succ[k] = _jump_diagonal(blocked, x, dv, dh, goal, corner_cutting)
                    k += 1
                succ[k] = _jump_straight(blocked, x, dv, 1, goal, corner_cutting)
                k += 1
            for dh in (1, -1):
                succ[k] = _jump_straight(blocked, x, dh, width, goal, corner_cutting)
                k += 1
        else:
            xr = x // width
            pr = p // width
            dr = xr - pr
            dc = (x - xr * width) - (p - pr * width)
            dv = 0 if dr == 0 else (width if dr > 0 else -width)
            dh = 0 if dc == 0 else (1 if dc > 0 else -1)
            if dv != 0 and dh != 0:  # diagonal arrival
                succ[k] = _jump_straight(blocked, x, dh, dv, goal, corner_cutting)
                succ[k + 1] = _jump_straight(blocked, x, dv, dh, goal, corner_cutting)
                succ[k + 2] = _jump_diagonal(blocked, x, dv, dh, goal, corner_cutting)
                k += 3
                if corner_cutting:
                    if blocked[x - dh] and not blocked[x - dh + dv]:
                        succ[k] = _jump_diagonal(blocked, x, dv, -dh, goal, corner_cutting)
                        k += 1
                    if blocked[x - dv] and not blocked[x - dv + dh]:
                        succ[k] = _jump_diagonal(blocked, x, -dv, dh, goal, corner_cutting)
                        k += 1
            else:  # straight arrival along d, sides +-s
                d = dv + dh
                s = 1 if dh == 0 else width
                succ[k] = _jump_straight(blocked, x, d, s, goal, corner_cutting)
                k += 1
                for side in (s, -s):
                    if corner_cutting:
                        if blocked[x + side] and not blocked[x + side + d]:
                            if dh == 0:
                                succ[k] = _jump_diagonal(blocked, x, d, side, goal, corner_cutting)
                            else:
                                succ[k] = _jump_diagonal(blocked, x, side, d, goal, corner_cutting)
                            k += 1
                    elif blocked[x - d + side] and not blocked[x + side]:
                        succ[k] = _jump_straight(blocked, x, side, d, goal, corner_cutting)
                        k += 1
                        if dh == 0:
                            succ[k] = _jump_diagonal(blocked, x, d, side, goal, corner_cutting)
                        else:
                            succ[k] = _jump_diagonal(blocked, x, side, d, goal, corner_cutting)
                        k += 1

        xr = x // width
        xc = x - xr * width
        for i in range(k):
            n = succ[i]
            if n < 0:
                continue
            nr = n // width
            ar = abs(nr - xr)
            ac = abs((n - nr * width) - xc)
            ng = gx + (ar * sqrt2 if ar == ac else ar + ac)
            pn = pos[n]
            if pn == -1:
                continue
            if pn >= 0:
                if ng >= g[n]:
                    continue
                slot = pn
                decreases += 1
            else:
                slot = size
                size += 1
                pushes += 1
            g[n] = ng
            parent[n] = x
            _sift_up(heap_node, heap_key, pos, slot, n, ng * tie + _octile(n, goal, width))

    for i in range(size):
        pos[heap_node[i]] = -2
    for j in range(n_exp):
        pos[order[j]] = -2
    counts[0] = pushes
    counts[1] = decreases
    counts[2] = n_exp
    return found, (g[goal] if found else np.inf), n_exp


@njit(cache=True, nogil=True)
def _expand_path(parent, goal, width, cols, out):  # pragma: no cover - compiled
    """Write the full cell path (unpadded flat indices, start first) into ``out``; its length.

    Consecutive jump points lie on one straight or diagonal line, so each link is a run of cells.
    """
    length = 1
    n = goal
    while parent[n] >= 0:
        p = parent[n]
        nr = n // width
        pr = p // width
        length += max(abs(nr - pr), abs((n - nr * width) - (p - pr * width)))
        n = p
    j = length - 1
    n = goal
    while True:
        nr = n // width
        out[j] = (nr - 1) * cols + n - nr * width - 1
        p = parent[n]
        if p < 0:
            break
        pr = p // width
        dr = nr - pr
        dc = (n - nr * width) - (p - pr * width)
        step = (0 if dr == 0 else (width if dr > 0 else -width)) + (
            0 if dc == 0 else (1 if dc > 0 else -1)
        )
        c = n - step
        while c != p:
            j -= 1
            cr = c // width
            out[j] = (cr - 1) * cols + c - cr * width - 1
            c -= step
        j -= 1
        n = p
    return length


class _Workspace:
    """Per-thread work buffers for padded grids of ``n`` cells; ``pos`` is -2 between queries."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.ints = np.empty((4, n), dtype=np.int32)
        self.ints[1] = -2
        self.floats = np.empty((2, n), dtype=np.float64)
        self.path = np.empty(n, dtype=np.int64)
        self.counts = np.zeros(3, dtype=np.int64)


_local = threading.local()


_KEEP = 2


def _workspace(n: int) -> _Workspace:
    """This thread's workspace for ``n`` padded cells (the two most recent sizes are kept)."""
    cache: dict[int, _Workspace] | None = getattr(_local, "cache", None)
    if cache is None:
        cache = _local.cache = {}
    ws = cache.pop(n, None)
    if ws is None:
        ws = _Workspace(n)
        while len(cache) >= _KEEP:
            cache.pop(next(iter(cache)))
    cache[n] = ws
    return ws


def pad(occupied: np.ndarray) -> np.ndarray:
    """Flat read-only uint8 copy of ``occupied`` with a one-cell blocked border (row length
    ``cols + 2``), so the kernel never checks bounds."""
    occ = np.asarray(occupied, dtype=bool)
    rows, cols = occ.shape
    padded = np.ones((rows + 2, cols + 2), dtype=np.uint8)
    padded[1:-1, 1:-1] = occ
    flat = padded.reshape(-1)
    flat.setflags(write=False)
    return flat


@dataclass(frozen=True, eq=False)
class JPSResult:
    """Kernel output with unpadded flat indices: the full cell ``path`` (start to goal) and the
    expanded jump points in ``order``; ``cost`` in cells (times the resolution: metres).

    ``pushes``, ``decreases`` and ``pops`` count the open-list operations (``pops`` ==
    ``expanded``); ``phases`` is always None (JPS has no inflation-zone phases).
    """

    found: bool
    cost: float
    path: np.ndarray
    order: np.ndarray
    pushes: int
    decreases: int
    phases: None = None

    @property
    def expanded(self) -> int:
        return len(self.order)

    @property
    def pops(self) -> int:
        return len(self.order)

    @property
    def heap_ops(self) -> int:
        """Pushes + decrease-keys + pops."""
        return self.pushes + self.decreases + self.pops


def jps_search(
    padded: np.ndarray,
    rows: int,
    cols: int,
    start: int,
    goal: int,
    resolution: float = 1.0,
    corner_cutting: bool = False,
) -> JPSResult:
    """Run the kernel on a :func:`pad` array between unpadded flat indices ``start`` and
    ``goal`` (inputs assumed validated: both free, in bounds). Cost in metres."""
    width = cols + 2
    ws = _workspace((rows + 2) * width)
    r, c = divmod(int(start), cols)
    s = (r + 1) * width + c + 1
    r, c = divmod(int(goal), cols)
    t = (r + 1) * width + c + 1
    if s == t:
        one = np.array([start], dtype=np.int64)
        return JPSResult(True, 0.0, one, one.copy(), 1, 0)
    found, cost, n_exp = _jps(padded, width, s, t, bool(corner_cutting), ws.ints, ws.floats,
                              ws.counts)
    order = ws.ints[3, :n_exp].astype(np.int64)
    orow = order // width
    order = (orow - 1) * cols + order - orow * width - 1
    path = np.empty(0, dtype=np.int64)
    if found:
        length = _expand_path(ws.ints[0], t, width, cols, ws.path)
        path = ws.path[:length].copy()
    pushes, decreases, _ = (int(v) for v in ws.counts)
    return JPSResult(bool(found), float(cost) * resolution, path, order, pushes, decreases)
