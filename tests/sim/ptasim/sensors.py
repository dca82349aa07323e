"""Foot force sensors, physically consistent with MuJoCo's contacts.

For each sole: the contacts between the foot's collision box and the ground (floor or terrain)
give a total normal force Fn (the component of the contact forces along the sole's z axis) and
a centre of pressure c (normal-force-weighted mean of the contact points, in the sole frame,
projected on the sole plane). Fn is split over the three sensors with the barycentric
coordinates of c in the sensor triangle, so that

    sum(f_i) = Fn   and   sum(f_i * s_i) / Fn = c.

When c lies outside the triangle (the sole plate is larger than it) some coordinate is negative
and no non-negative split exists: negative coordinates are clipped to 0 and the rest rescaled
to sum 1. The sum is still Fn, but the sensors' CoP is then a point on the triangle's boundary
instead of c; `FootReading.clipped` says when that happened. (A real plate resting on three
sensors behaves the same way: its load can only pass through them.)

Optional noise: Gaussian with standard deviation sigma per sensor, from a seeded generator,
then clamped at 0 (a force-sensing resistor does not read negative).
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np

from .model import Foot, SimModel


@dataclasses.dataclass
class FootContact:
    normal_force: float          # N, along the sole's z axis
    cop_sole: np.ndarray         # (2,) in the sole frame; nan when unloaded
    touching: bool               # any contact with the ground at all (even unloaded)
    n_contacts: int


@dataclasses.dataclass
class FootReading:
    forces: np.ndarray           # (3,) N, order toe_left, toe_right, heel (settings.FEET order)
    clipped: bool                # contact CoP was outside the sensor triangle


def barycentric_matrix(sensor_xy: np.ndarray) -> np.ndarray:
    """Inverse of [[x1 x2 x3], [y1 y2 y3], [1 1 1]]: lambda = M @ (cx, cy, 1)."""
    A = np.vstack([sensor_xy[:, 0], sensor_xy[:, 1], np.ones(3)])
    return np.linalg.inv(A)


def distribute(normal_force: float, cop_xy: np.ndarray, bary_inv: np.ndarray) -> tuple[np.ndarray, bool]:
    """Split `normal_force` over three sensors so their CoP is `cop_xy` (clip + renormalise
    when it is outside their triangle)."""
    if not normal_force > 0.0:
        return np.zeros(3), False
    lam = bary_inv @ np.array([cop_xy[0], cop_xy[1], 1.0])
    clipped = bool(np.any(lam < 0.0))
    if clipped:
        lam = np.clip(lam, 0.0, None)
        lam /= lam.sum()
    return normal_force * lam, clipped


_f6 = np.zeros(6)
_NO_CONTACT = None


def foot_contacts(sm: SimModel, d: mujoco.MjData) -> dict[str, FootContact]:
    """Normal force and CoP (sole frame) of every foot, from MuJoCo's contacts between the
    foot's collision box and the ground (floor or terrain).

    Plain Python floats: with ~4 contacts per foot this is several times faster than numpy."""
    out = {}
    ncon = d.ncon
    sel = {side: [] for side in sm.feet}
    if ncon:
        con = d.contact
        ground = sm.ground_set
        owner = sm.foot_of_geom
        for i, (g1, g2) in enumerate(con.geom.tolist()):
            if g2 in ground and g1 in owner:
                sel[owner[g1]].append((i, -1.0))
            elif g1 in ground and g2 in owner:
                sel[owner[g2]].append((i, 1.0))
        if any(sel.values()):
            frames = con.frame.tolist()
            positions = con.pos.tolist()
            m = sm.model
            f6 = _f6
    for side, foot in sm.feet.items():
        items = sel[side]
        if not items:
            out[side] = FootContact(0.0, np.full(2, np.nan), False, 0)
            continue
        r = d.site_xmat[foot.sole_site].tolist()       # row-major 3x3: columns are sole axes
        ox, oy, oz = d.site_xpos[foot.sole_site].tolist()
        xx, xy, xz = r[0], r[3], r[6]                  # sole x axis (world)
        yx, yy, yz = r[1], r[4], r[7]                  # sole y axis
        zx, zy, zz = r[2], r[5], r[8]                  # sole z axis
        total = mx = my = 0.0
        for i, sign in items:
            mujoco.mj_contactForce(m, d, i, f6)       # on geom2 from geom1, contact frame
            fr = frames[i]                             # rows: normal, tangent1, tangent2
            a, b, c = f6[:3].tolist()
            fwx = a * fr[0] + b * fr[3] + c * fr[6]
            fwy = a * fr[1] + b * fr[4] + c * fr[7]
            fwz = a * fr[2] + b * fr[5] + c * fr[8]
            fn = sign * (fwx * zx + fwy * zy + fwz * zz)
            px, py, pz = positions[i]
            px, py, pz = px - ox, py - oy, pz - oz
            total += fn
            mx += fn * (px * xx + py * xy + pz * xz)
            my += fn * (px * yx + py * yy + pz * yz)
        cop = np.array([mx / total, my / total]) if total > 1e-9 else np.full(2, np.nan)
        out[side] = FootContact(total, cop, True, len(items))
    return out


def foot_contact(sm: SimModel, d: mujoco.MjData, foot: Foot) -> FootContact:
    return foot_contacts(sm, d)[foot.side]


class SensorModel:
    """Readings of all feet, with optional seeded noise."""

    def __init__(self, sm: SimModel, noise_sigma: float = 0.0, seed: int | None = None):
        self.sm = sm
        self.sigma = float(noise_sigma)
        self.rng = np.random.default_rng(seed)
        self.bary = {side: barycentric_matrix(f.sensor_xy) for side, f in sm.feet.items()}

    def read(self, contacts: dict[str, FootContact]) -> dict[str, FootReading]:
        out = {}
        for side, c in contacts.items():
            forces, clipped = distribute(c.normal_force, c.cop_sole, self.bary[side])
            if self.sigma > 0:
                forces = np.clip(forces + self.rng.normal(0.0, self.sigma, 3), 0.0, None)
            out[side] = FootReading(forces, clipped)
        return out

    def sensor_world_xy(self, d: mujoco.MjData, side: str) -> np.ndarray:
        return np.array([d.site_xpos[s][:2] for s in self.sm.feet[side].sensor_sites])
