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
import math

import mujoco
import numpy as np

from .model import Foot, SimModel


@dataclasses.dataclass
class FootContact:
    normal_force: float          # N, along the sole's z axis
    cop_sole: np.ndarray         # (2,) in the sole frame; nan when unloaded
    touching: bool               # any contact with the ground at all (even unloaded)
    n_contacts: int
    points: list = dataclasses.field(default_factory=list)  # (u, v, fn) per contact, sole frame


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
        pts = []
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
            u = px * xx + py * xy + pz * xz
            v = px * yx + py * yy + pz * yz
            total += fn
            mx += fn * u
            my += fn * v
            pts.append((u, v, fn))
        cop = np.array([mx / total, my / total]) if total > 1e-9 else np.full(2, np.nan)
        out[side] = FootContact(total, cop, True, len(items), pts)
    return out


def foot_contact(sm: SimModel, d: mujoco.MjData, foot: Foot) -> FootContact:
    return foot_contacts(sm, d)[foot.side]


class SensorModel:
    """Readings of all feet, with optional seeded noise and (model error) a constant bias per
    sensor and a second noise source: reading = max(0, true + bias + n1 + n2), n1 ~ N(0,
    noise_sigma) (sensors.noise_sigma_n, from the generator seeded with the scenario's seed as
    before), n2 ~ N(0, extra_noise) (model_error.sensor_noise_n, its own stream)."""

    def __init__(self, sm: SimModel, noise_sigma: float = 0.0, seed: int | None = None,
                 bias: dict | None = None, extra_noise: float = 0.0):
        self.sm = sm
        self.sigma = float(noise_sigma)
        self.rng = np.random.default_rng(seed)
        self.extra = float(extra_noise)
        self.rng2 = np.random.default_rng([int(seed or 0), 6])
        self.bary = {side: barycentric_matrix(f.sensor_xy) for side, f in sm.feet.items()}
        bias = bias or {}
        self.bias = {side: np.array([bias.get(n, 0.0) for n in f.sensor_frames])
                     for side, f in sm.feet.items()}
        self.biased = any(b.any() for b in self.bias.values())

    def read(self, contacts: dict[str, FootContact]) -> dict[str, FootReading]:
        out = {}
        for side, c in contacts.items():
            forces, clipped = distribute(c.normal_force, c.cop_sole, self.bary[side])
            if self.sigma > 0 or self.extra > 0 or self.biased:
                if self.sigma > 0:
                    forces = forces + self.rng.normal(0.0, self.sigma, 3)
                if self.extra > 0:
                    forces = forces + self.rng2.normal(0.0, self.extra, 3)
                forces = np.clip(forces + self.bias[side], 0.0, None)
            out[side] = FootReading(forces, clipped)
        return out

    def sensor_world_xy(self, d: mujoco.MjData, side: str) -> np.ndarray:
        return np.array([d.site_xpos[s][:2] for s in self.sm.feet[side].sensor_sites])


def _quat_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


@dataclasses.dataclass
class ImuReading:
    orientation_xyzw: np.ndarray    # pelvis orientation in the world (x forward, z up), ROS order
    angular_velocity: np.ndarray    # rad/s, pelvis frame
    linear_acceleration: np.ndarray  # m/s^2, pelvis frame, specific force (+9.81 up at rest)


class ImuModel:
    """The pelvis IMU from MuJoCo's gyro, accelerometer and frame-orientation sensors on the
    `imu` site (model.py: base_link's origin and axes), plus noise and a constant bias per axis
    (settings.IMU). The orientation is the true one rotated by a small random rotation (a
    rotation vector with each component ~ N(0, orientation_noise_rad)); it has no bias. The
    seed stream is separate from every other (randomize.STREAM_IMU)."""

    def __init__(self, m: mujoco.MjModel, cfg: dict, seed: int):
        self.cfg = dict(cfg)
        self.rng = np.random.default_rng([int(seed), 5, 1])
        rb = np.random.default_rng([int(seed), 5, 0])
        self.gyro_bias = rb.uniform(-1, 1, 3) * cfg["gyro_bias_radps"]
        self.accel_bias = rb.uniform(-1, 1, 3) * cfg["accel_bias_mps2"]
        adr = {}
        for name in ("imu_gyro", "imu_accel", "imu_quat"):
            i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)
            adr[name] = int(m.sensor_adr[i])
        self.adr = adr

    def true_values(self, d: mujoco.MjData):
        a = self.adr
        return (d.sensordata[a["imu_quat"]:a["imu_quat"] + 4].copy(),
                d.sensordata[a["imu_gyro"]:a["imu_gyro"] + 3].copy(),
                d.sensordata[a["imu_accel"]:a["imu_accel"] + 3].copy())

    def read(self, d: mujoco.MjData) -> ImuReading:
        """Of the state whose derived quantities `d` holds (call mj_forward first)."""
        q, w, acc = self.true_values(d)
        c = self.cfg
        if c["orientation_noise_rad"] > 0:
            rv = self.rng.normal(0.0, c["orientation_noise_rad"], 3)
            ang = float(np.linalg.norm(rv))
            if ang > 0:
                dq = np.concatenate([[math.cos(ang / 2)], math.sin(ang / 2) * rv / ang])
                q = _quat_mul(q, dq)
        w = w + self.gyro_bias + (self.rng.normal(0.0, c["gyro_noise_radps"], 3)
                                  if c["gyro_noise_radps"] > 0 else 0.0)
        acc = acc + self.accel_bias + (self.rng.normal(0.0, c["accel_noise_mps2"], 3)
                                       if c["accel_noise_mps2"] > 0 else 0.0)
        return ImuReading(np.array([q[1], q[2], q[3], q[0]]), w, acc)
