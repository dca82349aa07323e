"""A quasi-static test walk in joint space, for exercising the simulator before the real
planner exists. NOT the PTA and not the node's gait: the pelvis moves only in double support
(laterally over the next stance foot and forward), the swing foot moves only in single support
with smoothstep (cubic Hermite, zero end velocity) profiles (up and down over the whole phase,
forward during its middle 60 %), the trunk stays upright, the soles
flat. Leg lengths, hip width and ankle height are read from the URDF.

Leg IK (pelvis upright, sole flat): with d = ankle - hip joint in the pelvis frame,
hip_roll = atan2(d_y, -d_z); in the rolled leg plane, a two-link chain (thigh, shank) reaches
(d_x, -sqrt(d_y^2 + d_z^2)); ankle_pitch = -(hip_pitch + knee), ankle_roll = -hip_roll.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import urdf_info


@dataclasses.dataclass
class LegGeometry:
    hip_y: float            # |y| of the hip joints from base_link
    thigh: float
    shank: float
    ankle_height: float     # ankle axes above the sole


def leg_geometry(urdf: urdf_info.UrdfInfo) -> LegGeometry:
    j = {x.name: x for x in urdf.joints}
    return LegGeometry(hip_y=abs(j["l_hip_roll"].xyz[1]), thigh=abs(j["l_knee"].xyz[2]),
                       shank=abs(j["l_ankle_pitch"].xyz[2]),
                       ankle_height=-urdf.fixed_frame_in("l_sole", "l_foot")[2, 3])


def leg_ik(g: LegGeometry, d):
    """Joint angles (hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll) putting the ankle at
    d = (x, y, z) from the hip joint, pelvis upright, sole flat."""
    dx, dy, dz = d
    roll = math.atan2(dy, -dz)
    D = math.hypot(dy, dz)
    r2 = dx * dx + D * D
    c2 = (r2 - g.thigh ** 2 - g.shank ** 2) / (2 * g.thigh * g.shank)
    if not -1.0 <= c2 <= 1.0:
        raise ValueError(f"target {d} out of reach")
    knee = math.acos(c2)
    psi = math.atan2(-dx, D)
    beta = math.atan2(g.shank * math.sin(knee), g.thigh + g.shank * math.cos(knee))
    hip_pitch = psi - beta
    return roll, hip_pitch, knee, -(hip_pitch + knee), -roll


def smooth(x):
    x = min(max(x, 0.0), 1.0)
    return x * x * (3 - 2 * x)


def walk(urdf: urdf_info.UrdfInfo, joint_names, steps=4, stride=0.05, lift=0.02,
         t_single=2.0, t_double=1.5, shift=0.045, crouch=0.4, foot_y=0.045, rate=100.0,
         t_start=0.5, t_end=1.0, bounce_step: int | None = None, bounce_depth=0.005,
         bounce_window=(0.42, 0.56)):
    """Returns (t, Q, info) for a walk of `steps` steps (first swing: right foot). Each swing
    lands the foot `stride` ahead of the stance foot. Soles at y = +-foot_y (narrower than the
    hips, so that the pelvis can get over a sole within the hip-roll limits); `shift`: lateral
    pelvis offset in single support. Pelvis height: legs crouched by `crouch` (rad)."""
    g = leg_geometry(urdf)
    z_hip = (g.thigh + g.shank) * math.cos(crouch) + g.ankle_height   # pelvis above the soles
    feet = {"l": [0.0, foot_y, 0.0], "r": [0.0, -foot_y, 0.0]}
    pelvis = [0.0, 0.0]
    # key frames: list of (duration, function(s) -> (pelvis xy, feet)) built step by step
    segments = []

    def hold(dur):
        p, f = list(pelvis), {k: list(v) for k, v in feet.items()}
        segments.append((dur, lambda s, p=p, f=f: (p, f)))

    hold(t_start)
    for k in range(steps):
        stance, swing = ("l", "r") if k % 2 == 0 else ("r", "l")
        side = 1.0 if stance == "l" else -1.0
        p0 = list(pelvis)
        p1 = [feet[stance][0], side * shift]
        f_now = {kk: list(v) for kk, v in feet.items()}
        segments.append((t_double, lambda s, p0=p0, p1=p1, f=f_now:
                         ([p0[0] + (p1[0] - p0[0]) * smooth(s), p0[1] + (p1[1] - p0[1]) * smooth(s)], f)))
        pelvis[:] = p1
        x0 = feet[swing][0]
        x1 = feet[stance][0] + stride
        f_fixed = {kk: list(v) for kk, v in feet.items()}

        def swing_fn(s, p=list(p1), f=f_fixed, sw=swing, x0=x0, x1=x1, dip=bounce_step == k):
            ff = {kk: list(v) for kk, v in f.items()}
            ff[sw][0] = x0 + (x1 - x0) * smooth((s - 0.2) / 0.6)   # forward once lifted
            ff[sw][2] = lift * (smooth(2 * s) if s < 0.5 else 1.0 - smooth(2 * s - 1))
            a, b = bounce_window
            if dip and a < s < b:
                w = math.sin(math.pi * (s - a) / (b - a)) ** 2
                ff[sw][2] -= (ff[sw][2] + bounce_depth) * w
            return p, ff

        segments.append((t_single, swing_fn))
        feet[swing][0] = x1
    p0 = list(pelvis)
    p1 = [(feet["l"][0] + feet["r"][0]) / 2, 0.0]
    f_now = {kk: list(v) for kk, v in feet.items()}
    segments.append((t_double, lambda s, p0=p0, p1=p1, f=f_now:
                     ([p0[0] + (p1[0] - p0[0]) * smooth(s), p0[1] + (p1[1] - p0[1]) * smooth(s)], f)))
    pelvis[:] = p1
    hold(t_end)

    total = sum(dur for dur, _ in segments)
    t = np.arange(0.0, total + 1e-9, 1.0 / rate)
    Q = np.zeros((len(t), len(joint_names)))
    col = {n: i for i, n in enumerate(joint_names)}
    bounds = np.cumsum([0.0] + [dur for dur, _ in segments])
    for i, tt in enumerate(t):
        k = min(int(np.searchsorted(bounds, tt, side="right")) - 1, len(segments) - 1)
        dur, fn = segments[k]
        p, f = fn((tt - bounds[k]) / dur)
        for leg, sgn in (("l", 1.0), ("r", -1.0)):
            ankle = np.array([f[leg][0], f[leg][1], f[leg][2] + g.ankle_height])
            hip = np.array([p[0], p[1] + sgn * g.hip_y, z_hip])
            angles = leg_ik(g, ankle - hip)
            for name, v in zip(("hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"), angles):
                Q[i, col[f"{leg}_{name}"]] = v
    info = {"pelvis_height": z_hip, "final_feet_x": {k: v[0] for k, v in feet.items()},
            "touchdown_times": [float(bounds[2 + 2 * k + 1]) for k in range(steps)]}
    return t, Q, info
