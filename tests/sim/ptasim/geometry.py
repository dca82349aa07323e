"""2D helpers: convex hull and signed distance to a convex polygon (positive inside).

Plain Python on a handful of points (support polygons have 4 or 8 corners): much faster than
numpy at this size, and called at the sensor rate."""

from __future__ import annotations

import math

import numpy as np


def _cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convex_hull(points) -> np.ndarray:
    """Counter-clockwise hull (Andrew's monotone chain) of (n, 2) points, no repeated vertex."""
    pts = sorted(set((float(p[0]), float(p[1])) for p in points))
    if len(pts) <= 2:
        return np.array(pts)
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def signed_distance(point, poly) -> float:
    """Distance from `point` to the boundary of the convex CCW polygon `poly`: > 0 inside,
    < 0 outside."""
    px, py = float(point[0]), float(point[1])
    verts = poly.tolist() if isinstance(poly, np.ndarray) else list(poly)
    n = len(verts)
    if n < 3:
        raise ValueError("polygon needs at least 3 vertices")
    inside = True
    best = math.inf
    for i in range(n):
        ax, ay = verts[i]
        bx, by = verts[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        wx, wy = px - ax, py - ay
        ee = ex * ex + ey * ey
        t = 0.0 if ee == 0 else min(max((wx * ex + wy * ey) / ee, 0.0), 1.0)
        dx, dy = wx - t * ex, wy - t * ey
        best = min(best, math.hypot(dx, dy))
        if ex * wy - ey * wx < 0:
            inside = False
    return best if inside else -best
