"""A joint trajectory follower with the semantics of ros2_control's joint_trajectory_controller.

It knows nothing about ROS: a window is a plain object (`Window`) that a ROS subscriber, a CSV
player or a test can build alike.

- A new window replaces the previous one (JTC without goal merging). Its time base is the header
  stamp (stamp 0 = "start now", i.e. the time it is received).
- Between points: linear when a point has positions only, cubic Hermite with velocities, quintic
  when velocities and accelerations are given (at both ends of the segment).
- Before the first point: from the reference state at the time the window was received to the
  first point (as JTC does from its current state).
- After the last point: hold its position with zero velocity.
- Joints are matched by name. A window may name a subset of the joints: the others keep their
  previous reference (JTC's allow_partial_joints_goal).
- Bad windows (unknown joints, duplicate names, wrong lengths, time_from_start not strictly
  increasing, non-finite numbers) raise `TrajectoryError` and leave the current one in force.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Sequence

import numpy as np


class TrajectoryError(ValueError):
    pass


@dataclasses.dataclass
class Point:
    time_from_start: float
    positions: Sequence[float]
    velocities: Sequence[float] | None = None
    accelerations: Sequence[float] | None = None


@dataclasses.dataclass
class Window:
    stamp: float                    # seconds on the simulation clock; 0 = when received
    joint_names: Sequence[str]
    points: Sequence[Point]


def _segment(t: float, t0: float, t1: float, p0, v0, a0, p1, v1, a1, order: int):
    """Position, velocity at t in [t0, t1] for arrays p/v/a (v, a may be None per order)."""
    T = t1 - t0
    if T <= 0:
        return p1.copy(), (v1.copy() if v1 is not None else np.zeros_like(p1))
    s = min(max((t - t0) / T, 0.0), 1.0)
    if order == 1:
        return p0 + (p1 - p0) * s, (p1 - p0) / T
    if order == 3:
        s2, s3 = s * s, s * s * s
        h00 = 2 * s3 - 3 * s2 + 1
        h10 = s3 - 2 * s2 + s
        h01 = -2 * s3 + 3 * s2
        h11 = s3 - s2
        dh00 = (6 * s2 - 6 * s) / T
        dh10 = (3 * s2 - 4 * s + 1)
        dh01 = (-6 * s2 + 6 * s) / T
        dh11 = (3 * s2 - 2 * s)
        pos = h00 * p0 + h10 * T * v0 + h01 * p1 + h11 * T * v1
        vel = dh00 * p0 + dh10 * v0 + dh01 * p1 + dh11 * v1
        return pos, vel
    # quintic with position, velocity, acceleration at both ends
    T2 = T * T
    c0, c1, c2 = p0, v0 * T, a0 * T2 / 2
    d = p1 - (c0 + c1 + c2)
    dv = v1 * T - (c1 + 2 * c2)
    da = a1 * T2 - 2 * c2
    c3 = 10 * d - 4 * dv + 0.5 * da
    c4 = -15 * d + 7 * dv - da
    c5 = 6 * d - 3 * dv + 0.5 * da
    pos = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    vel = (c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))) / T
    return pos, vel


class Follower:
    def __init__(self, joint_names: Sequence[str], initial_positions: Sequence[float]):
        self.joint_names = list(joint_names)
        self._index = {n: i for i, n in enumerate(self.joint_names)}
        n = len(self.joint_names)
        q0 = np.asarray(initial_positions, dtype=float)
        if q0.shape != (n,):
            raise TrajectoryError(f"initial_positions: expected {n} values, got {q0.shape}")
        # Reference held when no window covers a joint.
        self._hold_p = q0.copy()
        self._hold_v = np.zeros(n)
        self._win = None        # (cols, times (k,), P (k,m), V, A, order)
        self.windows_received = 0
        self.windows_rejected = 0

    def receive(self, window: Window, now: float):
        """Install `window` at sim time `now`. Raises TrajectoryError if it is invalid."""
        try:
            parsed = self._parse(window, now)
        except TrajectoryError:
            self.windows_rejected += 1
            raise
        # State at reception becomes the reference for all joints (continuity when replacing).
        p, v = self.sample(now)
        self._hold_p, self._hold_v = p, np.zeros_like(v)
        cols, times, P, V, A, order = parsed
        if times[0] > now:
            # prepend the current reference of the window's joints, as JTC does
            times = np.concatenate([[now], times])
            P = np.vstack([p[cols], P])
            V = np.vstack([v[cols], V]) if V is not None else None
            A = np.vstack([np.zeros(len(cols)), A]) if A is not None else None
        self._win = (cols, times, P, V, A, order)
        self.windows_received += 1

    def _parse(self, w: Window, now: float):
        names = list(w.joint_names)
        if len(set(names)) != len(names):
            raise TrajectoryError(f"duplicate joint names in {names}")
        unknown = [n for n in names if n not in self._index]
        if unknown:
            raise TrajectoryError(f"unknown joints {unknown} (known: {', '.join(self.joint_names)})")
        if not w.points:
            raise TrajectoryError("window has no points")
        m = len(names)
        base = float(w.stamp) if w.stamp else float(now)
        if not math.isfinite(base):
            raise TrajectoryError("stamp is not finite")
        times, P, V, A = [], [], [], []
        has_v = all(pt.velocities is not None and len(pt.velocities) > 0 for pt in w.points)
        has_a = has_v and all(pt.accelerations is not None and len(pt.accelerations) > 0
                              for pt in w.points)
        for k, pt in enumerate(w.points):
            if len(pt.positions) != m:
                raise TrajectoryError(f"point {k}: {len(pt.positions)} positions for {m} joints")
            if has_v and len(pt.velocities) != m:
                raise TrajectoryError(f"point {k}: {len(pt.velocities)} velocities for {m} joints")
            if has_a and len(pt.accelerations) != m:
                raise TrajectoryError(f"point {k}: {len(pt.accelerations)} accelerations for {m} joints")
            times.append(base + float(pt.time_from_start))
            P.append(pt.positions)
            if has_v:
                V.append(pt.velocities)
            if has_a:
                A.append(pt.accelerations)
        times = np.asarray(times, dtype=float)
        P = np.asarray(P, dtype=float)
        V = np.asarray(V, dtype=float) if has_v else None
        A = np.asarray(A, dtype=float) if has_a else None
        for arr in (times, P, V, A):
            if arr is not None and not np.all(np.isfinite(arr)):
                raise TrajectoryError("non-finite value in window")
        if np.any(np.diff(times) <= 0):
            raise TrajectoryError("time_from_start must be strictly increasing")
        cols = np.array([self._index[n] for n in names], dtype=int)
        order = 5 if has_a else (3 if has_v else 1)
        return cols, times, P, V, A, order

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Reference positions and velocities of all joints at sim time t."""
        p = self._hold_p.copy()
        v = self._hold_v.copy()
        if self._win is None:
            return p, v
        cols, times, P, V, A, order = self._win
        if t >= times[-1]:
            p[cols] = P[-1]
            v[cols] = 0.0
            return p, v
        if t <= times[0]:
            p[cols] = P[0]
            v[cols] = V[0] if V is not None else 0.0
            return p, v
        k = int(np.searchsorted(times, t, side="right")) - 1
        pos, vel = _segment(t, times[k], times[k + 1], P[k],
                            V[k] if V is not None else None, A[k] if A is not None else None,
                            P[k + 1], V[k + 1] if V is not None else None,
                            A[k + 1] if A is not None else None, order)
        p[cols] = pos
        v[cols] = vel
        return p, v
