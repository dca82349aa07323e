"""The trajectory follower: joint_trajectory_controller semantics, exact interpolation."""

import numpy as np
import pytest

from ptasim.follower import Follower, Point, TrajectoryError, Window

NAMES = ["a", "b", "c"]


def cubic(t, c):
    return c[0] + c[1] * t + c[2] * t ** 2 + c[3] * t ** 3, c[1] + 2 * c[2] * t + 3 * c[3] * t ** 2


def quintic(t, c):
    p = sum(c[k] * t ** k for k in range(6))
    v = sum(k * c[k] * t ** (k - 1) for k in range(1, 6))
    a = sum(k * (k - 1) * c[k] * t ** (k - 2) for k in range(2, 6))
    return p, v, a


def test_exact_at_points_and_reproduces_cubics():
    rng = np.random.default_rng(3)
    C = rng.normal(size=(3, 4))
    times = np.array([0.0, 0.013, 0.05, 0.07, 0.2])
    pts = []
    for tt in times:
        pv = [cubic(tt, C[j]) for j in range(3)]
        pts.append(Point(tt, [p for p, _ in pv], [v for _, v in pv]))
    f = Follower(NAMES, np.zeros(3))
    f.receive(Window(stamp=10.0, joint_names=NAMES, points=pts), now=10.0)
    for tt in times:
        p, v = f.sample(10.0 + tt)
        exp = [cubic(tt, C[j]) for j in range(3)]
        assert p == pytest.approx([e[0] for e in exp], abs=1e-12)
        if tt < times[-1]:
            assert v == pytest.approx([e[1] for e in exp], abs=1e-9)
    # between points: a cubic Hermite segment reproduces a cubic exactly
    for tt in np.linspace(0, 0.2, 41)[:-1]:
        p, v = f.sample(10.0 + tt)
        exp = [cubic(tt, C[j]) for j in range(3)]
        assert p == pytest.approx([e[0] for e in exp], abs=1e-10)
        assert v == pytest.approx([e[1] for e in exp], abs=1e-8)


def test_quintic_when_accelerations_given():
    C = np.array([[0.1, -0.5, 2.0, -3.0, 4.0, -5.0]] * 3) * np.array([[1], [0.5], [-2]])
    times = [0.0, 0.1, 0.25]
    pts = []
    for tt in times:
        pva = [quintic(tt, C[j]) for j in range(3)]
        pts.append(Point(tt, [x[0] for x in pva], [x[1] for x in pva], [x[2] for x in pva]))
    f = Follower(NAMES, np.zeros(3))
    f.receive(Window(1.0, NAMES, pts), now=1.0)
    for tt in np.linspace(0, 0.25, 26)[:-1]:
        p, v = f.sample(1.0 + tt)
        exp = [quintic(tt, C[j]) for j in range(3)]
        assert p == pytest.approx([e[0] for e in exp], abs=1e-10)
        assert v == pytest.approx([e[1] for e in exp], abs=1e-8)


def test_linear_with_positions_only_and_hold_after_end():
    f = Follower(NAMES, np.zeros(3))
    f.receive(Window(0.0, NAMES, [Point(0.0, [0, 0, 0]), Point(1.0, [1, 2, 3])]), now=2.0)
    p, v = f.sample(2.5)            # stamp 0: time base = reception time 2.0
    assert p == pytest.approx([0.5, 1.0, 1.5])
    assert v == pytest.approx([1, 2, 3])
    p, v = f.sample(10.0)           # after the end: hold the last point, zero velocity
    assert p == pytest.approx([1, 2, 3]) and np.all(v == 0)


def test_from_current_state_to_a_future_first_point():
    f = Follower(NAMES, np.array([1.0, 1.0, 1.0]))
    f.receive(Window(5.0, NAMES, [Point(1.0, [3, 3, 3], [0, 0, 0])]), now=5.0)
    p0, _ = f.sample(5.0)
    pm, _ = f.sample(5.5)
    p1, v1 = f.sample(6.0)
    assert p0 == pytest.approx([1, 1, 1])
    assert pm == pytest.approx([2, 2, 2])      # symmetric Hermite with zero end velocities
    assert p1 == pytest.approx([3, 3, 3]) and v1 == pytest.approx([0, 0, 0])


def test_joints_matched_by_name_and_partial_windows():
    f = Follower(NAMES, np.array([0.1, 0.2, 0.3]))
    f.receive(Window(0.0, ["c", "a"], [Point(0.0, [3.0, 1.0])]), now=0.0)
    p, _ = f.sample(1.0)
    assert p == pytest.approx([1.0, 0.2, 3.0])      # b keeps its previous reference


def test_a_new_window_replaces_the_old_one():
    f = Follower(NAMES, np.zeros(3))
    f.receive(Window(0.0, NAMES, [Point(0.0, [0, 0, 0], [0, 0, 0]), Point(10.0, [10, 10, 10], [0, 0, 0])]), now=0.0)
    f.receive(Window(1.0, NAMES, [Point(0.0, [-1, -1, -1], [0, 0, 0]), Point(1.0, [-2, -2, -2], [0, 0, 0])]), now=1.0)
    assert f.sample(2.0)[0] == pytest.approx([-2, -2, -2])
    assert f.sample(9.0)[0] == pytest.approx([-2, -2, -2])


@pytest.mark.parametrize("window, match", [
    (Window(0.0, ["a", "zz"], [Point(0.0, [0, 0])]), "unknown joints"),
    (Window(0.0, ["a", "a"], [Point(0.0, [0, 0])]), "duplicate"),
    (Window(0.0, NAMES, []), "no points"),
    (Window(0.0, NAMES, [Point(0.0, [0, 0])]), "2 positions for 3 joints"),
    (Window(0.0, NAMES, [Point(0.0, [0, 0, 0], [0, 0])]), "velocities"),
    (Window(0.0, NAMES, [Point(0.1, [0, 0, 0]), Point(0.1, [1, 1, 1])]), "strictly increasing"),
    (Window(0.0, NAMES, [Point(0.1, [0, float("nan"), 0])]), "non-finite"),
])
def test_bad_windows_are_rejected_and_the_old_one_kept(window, match):
    f = Follower(NAMES, np.zeros(3))
    f.receive(Window(0.0, NAMES, [Point(0.0, [1, 1, 1])]), now=0.0)
    with pytest.raises(TrajectoryError, match=match):
        f.receive(window, now=0.5)
    assert f.windows_rejected == 1
    assert f.sample(1.0)[0] == pytest.approx([1, 1, 1])
