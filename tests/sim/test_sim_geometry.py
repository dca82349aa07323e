import numpy as np
import pytest

from ptasim import geometry


def test_hull_of_two_rectangles():
    a = [(0, 0), (1, 0), (1, 1), (0, 1)]
    b = [(2, 0.5), (3, 0.5), (3, 1.5), (2, 1.5)]
    h = geometry.convex_hull(a + b)
    assert len(h) == 6
    # counter-clockwise: positive area
    area = 0.5 * sum(h[i, 0] * h[(i + 1) % 6, 1] - h[(i + 1) % 6, 0] * h[i, 1] for i in range(6))
    assert area == pytest.approx(3.5)
    assert sorted(map(tuple, h.tolist())) == sorted([(0, 0), (1, 0), (3, 0.5), (3, 1.5), (2, 1.5), (0, 1)])


def test_signed_distance_inside_outside_edge():
    sq = geometry.convex_hull([(0, 0), (2, 0), (2, 1), (0, 1)])
    assert geometry.signed_distance((1.0, 0.5), sq) == pytest.approx(0.5)
    assert geometry.signed_distance((0.2, 0.5), sq) == pytest.approx(0.2)
    assert geometry.signed_distance((3.0, 0.5), sq) == pytest.approx(-1.0)
    assert geometry.signed_distance((3.0, 2.0), sq) == pytest.approx(-np.sqrt(2))
    assert geometry.signed_distance((2.0, 0.5), sq) == pytest.approx(0.0)
