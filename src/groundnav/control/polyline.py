"""Compiled distance from many points to a polyline, for DWA's path critics.

The same arithmetic as :func:`groundnav.geometry.point_to_polyline_distance` (NumPy there,
kept import-light for the core), operation for operation: ``t = clip(ap . ab / |ab|^2, 0, 1)``,
the distance ``hypot`` to ``a + t ab``, the minimum over the segments; so the numbers are the
same to the bit, without NumPy's (M, N, 2) temporaries (a 200-point path cost DWA's ``ros``
objective two thirds of its step).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from groundnav.control.window import kernel_array

__all__ = ["point_to_polyline_distance"]


@njit(cache=True)
def _distance(px, py, line):  # pragma: no cover - compiled
    n_s = line.shape[0] - 1
    ax = np.empty(n_s)
    ay = np.empty(n_s)
    bx = np.empty(n_s)
    by = np.empty(n_s)
    den = np.empty(n_s)
    for j in range(n_s):
        ax[j], ay[j] = line[j, 0], line[j, 1]
        bx[j], by[j] = line[j + 1, 0] - line[j, 0], line[j + 1, 1] - line[j, 1]
        d = bx[j] * bx[j] + by[j] * by[j]
        den[j] = 1.0 if d == 0.0 else d
    out = np.empty(px.shape[0])
    for i in range(px.shape[0]):
        best = np.inf
        for j in range(n_s):
            qx, qy = px[i] - ax[j], py[i] - ay[j]
            t = (qx * bx[j] + qy * by[j]) / den[j]
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            d = math.hypot(px[i] - (ax[j] + t * bx[j]), py[i] - (ay[j] + t * by[j]))
            if d < best or math.isnan(d):
                best = d
        out[i] = best
    return out


def point_to_polyline_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance (m) from each of (M, 2) ``points`` to the (N, 2) ``polyline``; a one-point
    polyline is a point (see :func:`groundnav.geometry.point_to_polyline_distance`)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    line = np.asarray(polyline, dtype=float).reshape(-1, 2)
    if len(line) == 1:
        return np.hypot(*(p - line[0]).T)
    return _distance(kernel_array(p[:, 0]), kernel_array(p[:, 1]), kernel_array(line))
