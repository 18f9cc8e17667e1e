"""snakecpp.body: the body's centre line from a log, and the self-crossing check of summary.json."""
import math

import numpy as np
import pytest

import snakecpp as sc
from snakecpp.body import body_outline, count_self_crossings, outlines, self_crossing


@pytest.mark.parametrize("n", [4, 5, 9, 15])
def test_vectorised_outline_agrees_with_the_model(n):
    rng = np.random.default_rng(n)
    l = 0.0685
    heads = rng.uniform(-1, 1, (20, 3)) * [0.5, 0.5, math.pi]
    phis = rng.uniform(-1.2, 1.2, (20, n))
    lines = outlines(heads[:, 0], heads[:, 1], heads[:, 2], phis, l)
    assert lines.shape == (20, n + 2, 2)
    for k in range(20):
        line, wheels = body_outline(heads[k], phis[k], l)
        np.testing.assert_array_equal(lines[k], line)
        # wheel i < n - 1 sits halfway between yaw joints i and i + 1; the tail wheel is the rear end (docs/conventions.md)
        np.testing.assert_allclose(wheels[:-1], 0.5 * (line[1:-2] + line[2:-1]), atol=1e-12)
        np.testing.assert_allclose(wheels[-1], line[-1], atol=1e-12)
        np.testing.assert_allclose(wheels, sc.PlanarModel(n, l).wheel_poses(heads[k], phis[k])[:, :2], atol=1e-12)
    # the centre line is 2 n l long: l for the head link, 2 l per unit, the last unit ending at the tail wheel
    length = np.linalg.norm(np.diff(lines, axis=1), axis=2).sum(axis=1)
    np.testing.assert_allclose(length, 2 * n * l, rtol=1e-12)


def test_self_crossing_on_known_shapes():
    arch = np.array([[0, 0], [0, 1], [1, 1], [1, 0]], float)          # a U: no crossing
    assert not self_crossing(arch)
    loop = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, -1]], float)  # the last segment cuts the first
    assert self_crossing(loop)
    touching = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)  # closes on its start: touching, not crossing
    assert not self_crossing(touching)
    straight = np.c_[np.linspace(0, 1, 10), np.zeros(10)]
    assert not self_crossing(straight)


def test_counting_over_a_log_finds_the_first_crossing():
    n, l = 9, 0.0685
    straight = np.zeros(n)
    coiled = np.full(n, 0.9)  # 8.1 rad of turning over the body: it winds into itself
    phi = np.vstack([straight, straight, coiled, straight])
    line = body_outline((0, 0, 0), coiled, l)[0]
    assert self_crossing(line)
    count, first = count_self_crossings(np.zeros(4), np.zeros(4), np.zeros(4), phi, l)
    assert (count, first) == (1, 2)
