"""Compiled kernels of D* Lite (Koenig & Likhachev, "D* Lite", AAAI 2002, Figure 4, the
optimised version): ComputeShortestPath, the vertex updates after cells change, and the path
read-out.

The search runs backwards, from the goal towards the start, on flat indices of a row-major grid
padded with a one-cell blocked border (no bounds checks). ``g`` and ``rhs`` are the paper's
cost-to-goal estimates; the open list U is an indexed binary heap keyed lexicographically by
``(k1, k2) = (min(g, rhs) + h(start, s) + km, min(g, rhs))``, with k1 carrying a tiny
tie-break towards the start (:func:`_key`), with decrease/increase-key and removal (``pos[s]``
is the slot of ``s``, -1 when not queued), so every vertex is queued at most once and the
arrays are preallocated per search.

Cost model (DESIGN.md "Grid search", the same as ``_search.py``): straight step = resolution,
diagonal = resolution * sqrt(2); without corner cutting a diagonal needs both orthogonal side
cells free. An optional padded per-cell ``hp`` (half penalties, >= 0; empty for plain lengths)
makes a step of length L between u and v cost ``L + L (hp[u] + hp[v])``, the graded costs of
``_search.py`` (:func:`_step`). The graph stays undirected (the cost is symmetric), so Pred(s) =
Succ(s) = the neighbours. The heuristic is the octile (8-connected) or Manhattan (4-connected)
distance to the start, consistent for both models because every step costs at least its
length, which D* Lite needs (and km keeps the queued keys lower bounds when the start moves).
A cell's penalty enters only the edges incident to it, so a changed penalty is repaired like a
changed cell (:func:`cells_changed`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

INF = math.inf
#: Tie-break weight on k1 (see _key): far above the rounding of sums of steps, far below the
#: smallest gap between two distinct octile costs on any grid this package handles.
_TIE = 1e-10
_OCT = math.sqrt(2.0) - 1.0
# Moves (row, col): 4 orthogonal, then 4 diagonal, as in _search.py.
_DR = np.array([1, -1, 0, 0, 1, 1, -1, -1], dtype=np.int64)
_DC = np.array([0, 0, 1, -1, 1, -1, 1, -1], dtype=np.int64)


def moves(width: int, resolution: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Flat offsets of the 8 moves, of their row and column parts, and their costs (m)."""
    off_r = _DR * width
    off = off_r + _DC
    cost = np.where(np.arange(8) < 4, resolution, resolution * math.sqrt(2.0))
    return off, off_r, _DC.copy(), cost


@njit(cache=True, nogil=True, inline="always")
def _h(a, b, width, res, octile):  # pragma: no cover - compiled
    """Octile or Manhattan distance (m) between flat cells ``a`` and ``b``."""
    ar = a // width
    br = b // width
    dr = abs(ar - br)
    dc = abs((a - ar * width) - (b - br * width))
    if not octile:
        return res * (dr + dc)
    if dr > dc:
        return res * (dr + _OCT * dc)
    return res * (dc + _OCT * dr)


@njit(cache=True, nogil=True, inline="always")
def _less(a1, a2, b1, b2):  # pragma: no cover - compiled
    """Lexicographic (a1, a2) < (b1, b2)."""
    return a1 < b1 or (a1 == b1 and a2 < b2)


@njit(cache=True, nogil=True, inline="always")
def _up(hk1, hk2, hn, pos, i):  # pragma: no cover - compiled
    n = hn[i]
    k1 = hk1[i]
    k2 = hk2[i]
    while i > 0:
        p = (i - 1) >> 1
        if _less(k1, k2, hk1[p], hk2[p]):
            hk1[i] = hk1[p]
            hk2[i] = hk2[p]
            hn[i] = hn[p]
            pos[hn[i]] = i
            i = p
        else:
            break
    hk1[i] = k1
    hk2[i] = k2
    hn[i] = n
    pos[n] = i


@njit(cache=True, nogil=True, inline="always")
def _down(hk1, hk2, hn, pos, i, size):  # pragma: no cover - compiled
    n = hn[i]
    k1 = hk1[i]
    k2 = hk2[i]
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and _less(hk1[c + 1], hk2[c + 1], hk1[c], hk2[c]):
            c += 1
        if _less(hk1[c], hk2[c], k1, k2):
            hk1[i] = hk1[c]
            hk2[i] = hk2[c]
            hn[i] = hn[c]
            pos[hn[i]] = i
            i = c
        else:
            break
    hk1[i] = k1
    hk2[i] = k2
    hn[i] = n
    pos[n] = i


@njit(cache=True, nogil=True, inline="always")
def _set_key(hk1, hk2, hn, pos, meta, node, k1, k2):  # pragma: no cover - compiled
    """Insert ``node`` with key (k1, k2), or move it there if it is queued."""
    p = pos[node]
    if p < 0:
        p = meta[0]
        meta[0] += 1
        hn[p] = node
        hk1[p] = k1
        hk2[p] = k2
        _up(hk1, hk2, hn, pos, p)
        return
    lower = _less(k1, k2, hk1[p], hk2[p])
    hk1[p] = k1
    hk2[p] = k2
    if lower:
        _up(hk1, hk2, hn, pos, p)
    else:
        _down(hk1, hk2, hn, pos, p, meta[0])


@njit(cache=True, nogil=True, inline="always")
def _remove(hk1, hk2, hn, pos, meta, node):  # pragma: no cover - compiled
    p = pos[node]
    pos[node] = -1
    meta[0] -= 1
    last = meta[0]
    if p == last:
        return
    hn[p] = hn[last]
    hk1[p] = hk1[last]
    hk2[p] = hk2[last]
    pos[hn[p]] = p
    if p > 0 and _less(hk1[p], hk2[p], hk1[(p - 1) >> 1], hk2[(p - 1) >> 1]):
        _up(hk1, hk2, hn, pos, p)
    else:
        _down(hk1, hk2, hn, pos, p, last)


@njit(cache=True, nogil=True, inline="always")
def _edge(blocked, u, k, off, off_r, off_c, corner):  # pragma: no cover - compiled
    """Whether the move ``k`` from free cell ``u`` is allowed (target and side cells free)."""
    if blocked[u + off[k]]:
        return False
    if k >= 4 and not corner:
        return not (blocked[u + off_r[k]] or blocked[u + off_c[k]])
    return True


@njit(cache=True, nogil=True, inline="always")
def _step(cost, hp, k, u, v):  # pragma: no cover - compiled
    """c(u, v) for the move ``k`` from u to v: its length, plus length x (hp[u] + hp[v]) when
    graded (``hp`` non-empty). The same float operations whichever end comes first, so the
    equality test of a raised vertex's successors holds exactly."""
    if hp.shape[0] == 0:
        return cost[k]
    return cost[k] + cost[k] * (hp[u] + hp[v])


@njit(cache=True, nogil=True, inline="always")
def _best_rhs(blocked, g, u, nk, off, off_r, off_c, cost, corner, hp):  # pragma: no cover
    """min over successors s' of c(u, s') + g(s') (inf for a blocked cell)."""
    if blocked[u]:
        return INF
    best = INF
    for k in range(nk):
        if _edge(blocked, u, k, off, off_r, off_c, corner):
            v = u + off[k]
            c = _step(cost, hp, k, u, v) + g[v]
            if c < best:
                best = c
    return best


@njit(cache=True, nogil=True, inline="always")
def _key(gu, rhsu, hu, km):  # pragma: no cover - compiled
    """Queue key (k1, k2) of an inconsistent vertex, with the paper's k2 = min(g, rhs).

    k1 is the paper's ``min(g, rhs) + h + km`` less a tie-break of relative size ``_TIE``:
    among equal k1 an underconsistent vertex (g < rhs, a stale low g) comes first, then the
    overconsistent vertex with the larger ``min(g, rhs)``, i.e. the one nearest the start, as
    in the A* kernel (``_search._TIE``). The paper's order (smaller k2 first) instead expands
    every vertex on the plateau of optimal paths, ``g* + h == g*(start)``, before it stops.
    """
    m = min(gu, rhsu)
    if m == INF:  # only the start's key: g = rhs = inf, above every queued key
        return INF, INF
    base = m + hu + km
    if gu < rhsu:
        return base - 2.0 * _TIE * base, m
    return base - _TIE * m, m


@njit(cache=True, nogil=True, inline="always")
def _update_vertex(g, rhs, hk1, hk2, hn, pos, meta, u, start, km, width, res,
                   octile):  # pragma: no cover - compiled
    if g[u] != rhs[u]:
        k1, k2 = _key(g[u], rhs[u], _h(start, u, width, res, octile), km)
        _set_key(hk1, hk2, hn, pos, meta, u, k1, k2)
    elif pos[u] >= 0:
        _remove(hk1, hk2, hn, pos, meta, u)


@njit(cache=True, nogil=True)
def initialize(g, rhs, hk1, hk2, hn, pos, meta, goal, start, width, res,
               octile):  # pragma: no cover - compiled
    """Initialize(): every g and rhs infinite but rhs(goal) = 0, U = {goal}."""
    g[:] = INF
    rhs[:] = INF
    pos[:] = -1
    meta[0] = 0
    rhs[goal] = 0.0
    k1, k2 = _key(INF, 0.0, _h(start, goal, width, res, octile), 0.0)
    _set_key(hk1, hk2, hn, pos, meta, goal, k1, k2)


@njit(cache=True, nogil=True)
def cells_changed(cells, blocked, g, rhs, hk1, hk2, hn, pos, meta, goal, start, km, width,
                  res, octile, nk, off, off_r, off_c, cost, corner, hp):  # pragma: no cover
    """Restore rhs = min(c + g) for every vertex an edge of which touches a changed cell.

    ``blocked`` and ``hp`` already hold the new occupancy and penalties. A changed cell x
    changes the edges incident to x (its occupancy or its penalty) and, without corner
    cutting, the diagonals x is a side cell of; all their end points lie in x's 3x3
    neighbourhood, so recomputing rhs there (instead of the paper's per-edge c_old test) and
    calling UpdateVertex is exact.
    """
    for i in range(cells.shape[0]):
        x = cells[i]
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                u = x + dr * width + dc
                if u == goal or u < width or u >= g.shape[0] - width:
                    continue
                col = u % width
                if col == 0 or col == width - 1:
                    continue
                rhs[u] = _best_rhs(blocked, g, u, nk, off, off_r, off_c, cost, corner, hp)
                _update_vertex(g, rhs, hk1, hk2, hn, pos, meta, u, start, km, width, res,
                               octile)


@njit(cache=True, nogil=True)
def compute_shortest_path(blocked, g, rhs, hk1, hk2, hn, pos, meta, goal, start, km, width,
                          res, octile, nk, off, off_r, off_c, cost, corner, hp,
                          order):  # pragma: no cover - compiled
    """ComputeShortestPath(); returns (vertices expanded, heap pops, expansions that raised g
    to inf (underconsistent), expansions that gave a vertex of g = inf a finite g). Pops count
    the expansions and the stale keys re-queued after ``km`` grew. The first expanded vertices
    (as many as ``order`` holds) are written to ``order``.

    The paper's loop: while the top key is below the start's or the start is inconsistent
    (``rhs != g``, not ``rhs > g``: an overconsistent start tied with the top key would keep
    g = inf, and the path read-out follows g). With the keys of :func:`_key` the stop is exact
    where it matters: a stale (underconsistent) vertex whose k1 ties the start's sorts below
    the start and is processed, while an overconsistent vertex that ties it need not be (its
    g cannot lower the start's: with a consistent h, a vertex whose value is still too high
    has a strictly larger k1 than the vertex that will lower it, the A* argument), so the
    plateau of equally short paths is not swept.
    """
    expanded = 0
    pops = 0
    raised = 0
    reached = 0
    cap = order.shape[0]
    while meta[0] > 0:
        s1, s2 = _key(g[start], rhs[start], 0.0, km)
        k1 = hk1[0]
        k2 = hk2[0]
        if not (_less(k1, k2, s1, s2) or rhs[start] != g[start]):
            break
        u = hn[0]
        pops += 1
        n1, m = _key(g[u], rhs[u], _h(start, u, width, res, octile), km)
        if _less(k1, k2, n1, m):
            _set_key(hk1, hk2, hn, pos, meta, u, n1, m)
            continue
        if expanded < cap:
            order[expanded] = u
        expanded += 1
        if g[u] > rhs[u]:
            if g[u] == INF:
                reached += 1
            g[u] = rhs[u]
            _remove(hk1, hk2, hn, pos, meta, u)
            gu = g[u]
            for k in range(nk):
                if not blocked[u] and _edge(blocked, u, k, off, off_r, off_c, corner):
                    s = u + off[k]
                    if s != goal:
                        c = _step(cost, hp, k, u, s) + gu
                        if c < rhs[s]:
                            rhs[s] = c
                        _update_vertex(g, rhs, hk1, hk2, hn, pos, meta, s, start, km, width,
                                       res, octile)
        else:
            raised += 1
            g_old = g[u]
            g[u] = INF
            if not blocked[u]:
                for k in range(nk):
                    if _edge(blocked, u, k, off, off_r, off_c, corner):
                        s = u + off[k]
                        if s != goal and rhs[s] == _step(cost, hp, k, s, u) + g_old:
                            rhs[s] = _best_rhs(blocked, g, s, nk, off, off_r, off_c, cost,
                                               corner, hp)
                            _update_vertex(g, rhs, hk1, hk2, hn, pos, meta, s, start, km,
                                           width, res, octile)
            if u != goal:
                rhs[u] = _best_rhs(blocked, g, u, nk, off, off_r, off_c, cost, corner, hp)
            _update_vertex(g, rhs, hk1, hk2, hn, pos, meta, u, start, km, width, res, octile)
    return expanded, pops, raised, reached


@njit(cache=True, nogil=True)
def extract_path(blocked, g, start, goal, nk, off, off_r, off_c, cost, corner, hp,
                 out):  # pragma: no cover - compiled
    """Follow argmin c(s, s') + g(s') from ``start`` to ``goal`` into ``out``; returns
    (number of cells, length in m, cost: the sum of c), or (-1, inf, inf) when the walk does
    not reach the goal."""
    n = 0
    cur = start
    out[0] = cur
    total = 0.0
    weighted = 0.0
    while cur != goal:
        best = INF
        step = 0.0
        edge = 0.0
        nxt = -1
        for k in range(nk):
            if _edge(blocked, cur, k, off, off_r, off_c, corner):
                v = cur + off[k]
                e = _step(cost, hp, k, cur, v)
                c = e + g[v]
                if c < best:
                    best = c
                    step = cost[k]
                    edge = e
                    nxt = v
        n += 1
        if nxt < 0 or best == INF or n >= out.shape[0]:
            return -1, INF, INF
        out[n] = nxt
        total += step
        weighted += edge
        cur = nxt
    return n + 1, total, weighted
