"""MPPI's compiled Gaussian noise: one independent stream per sample, so the rollout kernel
draws each sample's noise itself (no (K, T, 2) noise array, the same numbers serial or
threaded).

- Uniform bits: SplitMix64 (G. L. Steele, D. Lea, C. H. Flood, "Fast Splittable Pseudorandom
  Number Generators", OOPSLA 2014; the 64-bit finaliser constants of S. Vigna's
  ``splitmix64.c``). Sample k's stream starts at the k-th output of the step's seed, so the
  streams are far-apart pieces of one Weyl sequence.
- Normals: the ziggurat method (G. Marsaglia, W. W. Tsang, "The Ziggurat Method for
  Generating Random Variables", J. Stat. Softw. 5(8), 2000) with 256 layers of equal area
  ``v``, r = 3.6541528853610088 as in that paper, and Marsaglia's exponential method for the
  tail beyond r. One 64-bit word gives the layer (8 bits), the sign (1 bit) and the abscissa
  (the top 53 bits); about 99 % of draws take no more.

The step's seed comes from the planner's NumPy Generator, so a run stays reproducible per
scenario seed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["LAYERS", "TAIL", "ZF", "ZX", "candidate", "next_word", "rest", "standard_normal",
           "stream_state", "ziggurat_tables"]

#: Ziggurat layers (a power of two: the layer index is the low bits of a word).
LAYERS = 256
#: Start of the tail (Marsaglia and Tsang's r for 256 layers).
TAIL = 3.6541528853610088

_GAMMA = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31 = np.uint64(30), np.uint64(27), np.uint64(31)
_S8, _S11 = np.uint64(8), np.uint64(11)
_LOW8, _ONE = np.uint64(LAYERS - 1), np.uint64(1)
_TO_UNIT = 2.0 ** -53


def ziggurat_tables(layers: int = LAYERS, r: float = TAIL) -> tuple[np.ndarray, np.ndarray]:
    """(x, f): the layers' right edges x[0..layers] (x[0] = v / f(r) is the base layer's
    virtual width, x[1] = r, x[layers] = 0) and f = exp(-x^2 / 2) at them, for layers of equal
    area v = r f(r) + the tail's area."""
    f_r = math.exp(-0.5 * r * r)
    v = r * f_r + math.sqrt(0.5 * math.pi) * math.erfc(r / math.sqrt(2.0))
    x = np.zeros(layers + 1)
    x[0], x[1] = v / f_r, r
    for i in range(1, layers - 1):
        x[i + 1] = math.sqrt(-2.0 * math.log(math.exp(-0.5 * x[i] * x[i]) + v / x[i]))
    return x, np.exp(-0.5 * x * x)


ZX, ZF = ziggurat_tables()


@njit(cache=True, inline="always")
def next_word(s):  # pragma: no cover - compiled
    """SplitMix64: the advanced state and its output word."""
    s = s + _GAMMA
    z = (s ^ (s >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    return s, z ^ (z >> _S31)


@njit(cache=True)
def stream_state(seed, k):  # pragma: no cover - compiled
    """Start state of sample ``k``'s stream: the k-th output of the stream seeded ``seed``."""
    s = np.uint64(seed) + np.uint64(k) * _GAMMA
    return next_word(s)[1]


@njit(cache=True, inline="always")
def candidate(u, zx):  # pragma: no cover - compiled
    """The ziggurat candidate of word ``u``: (layer, abscissa >= 0, negative?)."""
    i = int(u & _LOW8)
    return i, float(np.int64(u >> _S11)) * _TO_UNIT * zx[i], (u >> _S8) & _ONE


@njit(cache=True, inline="always")
def rest(s, i, x, neg, zx, zf):  # pragma: no cover - compiled
    """Finish a candidate that missed its layer's inner rectangle (the tail for layer 0, the
    wedge test otherwise), drawing new candidates until one is accepted: (state, value).

    The caller takes the common case itself (``x < zx[i + 1]``: accept x), written out in its
    loop: behind an inlined call that returns a tuple, numba's code was ten times slower."""
    while True:
        if i == 0:  # the tail beyond r
            while True:
                s, a = next_word(s)
                s, b = next_word(s)
                xt = -math.log(1.0 - float(np.int64(a >> _S11)) * _TO_UNIT) / zx[1]
                yt = -math.log(1.0 - float(np.int64(b >> _S11)) * _TO_UNIT)
                if yt + yt >= xt * xt:
                    x = zx[1] + xt
                    return s, -x if neg else x
        s, b = next_word(s)
        y = zf[i] + float(np.int64(b >> _S11)) * _TO_UNIT * (zf[i + 1] - zf[i])
        if y < math.exp(-0.5 * x * x):  # the wedge between the rectangle and the curve
            return s, -x if neg else x
        s, u = next_word(s)
        i, x, neg = candidate(u, zx)
        if x < zx[i + 1]:
            return s, -x if neg else x


@njit(cache=True)
def _fill(seed, out, zx, zf):  # pragma: no cover - compiled
    for k in range(out.shape[0]):
        s = stream_state(seed, k)
        for j in range(out.shape[1]):
            s, u = next_word(s)
            i, x, neg = candidate(u, zx)
            if x < zx[i + 1]:
                out[k, j] = -x if neg else x
            else:
                s, out[k, j] = rest(s, i, x, neg, zx, zf)


def standard_normal(seed: int, samples: int, per_sample: int) -> np.ndarray:
    """(samples, per_sample) standard normals: row k is stream k of ``seed`` (what the MPPI
    kernel draws for sample k)."""
    out = np.empty((int(samples), int(per_sample)))
    _fill(np.uint64(seed), out, ZX, ZF)
    return out
