"""MPPI's compiled noise: the ziggurat's tables against their defining equations, the samples
against scipy's normal distribution, and the per-sample streams (deterministic, independent,
the same numbers the rollout kernel draws)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from groundnav.control.mppi_noise import LAYERS, TAIL, standard_normal, ziggurat_tables
from groundnav.control.mppi_rollout import ObstacleHash, sample_evaluate


def test_ziggurat_layers_have_equal_area_and_close_at_the_top():
    x, f = ziggurat_tables()
    v = TAIL * math.exp(-0.5 * TAIL**2) + math.sqrt(math.pi / 2) * math.erfc(TAIL / math.sqrt(2))
    assert x[1] == TAIL and x[LAYERS] == 0.0 and np.all(np.diff(x) < 0)
    areas = x[1:LAYERS] * (f[2:LAYERS + 1] - f[1:LAYERS])  # layer i: width x[i], heights f
    # every layer (the top one included, whose upper edge is f(0) = 1) has the base's area v
    np.testing.assert_allclose(areas, v, rtol=1e-8)
    assert x[0] * f[1] == pytest.approx(v)  # the base: rectangle up to r plus the tail


def test_samples_are_standard_normal():
    z = standard_normal(11, 4000, 100).ravel()
    assert stats.kstest(z, "norm").pvalue > 1e-3
    assert abs(z.mean()) < 0.01 and abs(z.std() - 1.0) < 0.01
    # the tail beyond r has the right mass (the tail branch is exercised and correct)
    tail = np.mean(np.abs(z) > TAIL)
    assert tail == pytest.approx(2 * stats.norm.sf(TAIL), rel=0.25)
    # the wedges: the distribution is right within each of a few layer bands too
    for lo, hi in [(0.0, 0.5), (1.0, 1.5), (2.5, 3.5)]:
        got = np.mean((np.abs(z) >= lo) & (np.abs(z) < hi))
        want = 2 * (stats.norm.cdf(hi) - stats.norm.cdf(lo))
        assert got == pytest.approx(want, rel=0.05)


def test_streams_are_deterministic_and_independent():
    a = standard_normal(5, 300, 60)
    np.testing.assert_array_equal(a, standard_normal(5, 300, 60))
    np.testing.assert_array_equal(a[:100], standard_normal(5, 100, 60))  # row k is stream k
    assert not np.array_equal(a, standard_normal(6, 300, 60))
    c = np.corrcoef(a)  # rows (samples) uncorrelated
    off = c[~np.eye(len(c), dtype=bool)]
    # as for independent rows, about 1 % of the pairs beyond the two-sided 99 % bound
    assert 0.005 < np.mean(np.abs(off) > 2.576 / math.sqrt(60)) < 0.02
    lag = np.corrcoef(a[:, :-1].ravel(), a[:, 1:].ravel())[0, 1]  # steps uncorrelated
    assert abs(lag) < 0.02


@pytest.mark.parametrize("parallel", [False, True])
def test_kernel_draws_mean_plus_std_times_the_streams(parallel):
    n_t, k = 12, 50
    mean = np.column_stack([np.linspace(0.1, 0.6, n_t), np.linspace(-0.3, 0.3, n_t)])
    std = np.array([0.3, 0.6])
    fixed = np.full((4, n_t, 2), 0.25)
    h = ObstacleHash(np.array([[3.0, 3.0]]), 0.1, 1.0)
    lim = np.array([-0.5, 1.0, 1.0, 0.5, 2.0])
    geom = np.array([0.0, 0.25, 0.0, 0.0, 0.25, 0.1])
    raw = sample_evaluate(np.zeros(5), fixed, mean, std, 77, k, lim, 0.1, h, geom, 0.02,
                          np.zeros(3), 0.5, parallel)[0]
    np.testing.assert_array_equal(raw[:4], fixed)
    z = standard_normal(77, k, 2 * n_t).reshape(k, n_t, 2)
    np.testing.assert_allclose(raw[4:], mean + std * z[4:], rtol=0, atol=1e-15)
