#!/usr/bin/env python3
"""Experiment: variants of a `pta_walker plan` CSV, to test gait ideas in the simulator before
anyone changes the node. Not part of the test suite; the numbers in tests/sim/README.md
("Open-loop replay of the node's plan") come from it.

  gait_variants.py plan.csv --out variant.csv [--approach 0.01,0.01] [--lift-first 0.15]
                   [--compliance-ff 40]

The node's plan keeps the trunk upright and the soles flat; its joint angles are then exactly
the closed-form leg IK of its Cartesian targets (hip_*, lfoot_*, rfoot_* columns; checked on
every row: see --check). A variant edits the swing foot's Cartesian path and recomputes the
swing leg's joints with that IK (ptasim/testgait.leg_ik):

  --approach D,V     slow final approach: the swing foot's descent after its apex is a cubic
                     Hermite ending D metres above the planned landing height with downward
                     speed V, then a straight descent at V to the landing height at the end of
                     single support (then it stays there). A foot that runs up to D low (servo
                     sag) touches down at about V instead of on the steep part of the cubic.
  --lift-first F     the swing foot's forward/sideways motion starts F x Ts after lift-off and
                     ends F x Ts before landing (same C1 cubic, compressed in time): it rises
                     before moving forward and descends vertically.
  --compliance-ff KP joint-level feed-forward of the servo deflection under gravity: each
                     joint is commanded q - tau_g / KP, tau_g the static gravity torque on it at
                     the planned pose (stance leg: the weight of everything above the joint; swing
                     leg: the hanging part below it; double support: shared by the model ZMP's
                     lateral position), smoothed over 0.1 s.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ptasim import csvplan, model, testgait, urdf_info  # noqa: E402

LEG = ("hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")


def _col(plan, name):
    return np.array([float(v) for v in plan.extra[name]])


def load(path, names):
    plan = csvplan.load(path, names)
    hip = np.stack([_col(plan, f"hip_{a}") for a in "xyz"], axis=1)
    feet = {s: np.stack([_col(plan, f"{s}foot_{a}") for a in "xyz"], axis=1) for s in "lr"}
    return plan, hip, feet


def leg_joints(g, hip, foot, side):
    hy = g.hip_y if side == "l" else -g.hip_y
    d = foot + np.array([0.0, 0.0, g.ankle_height]) - (hip + np.array([0.0, hy, 0.0]))
    return testgait.leg_ik(g, d)


def single_phases(plan):
    """(first row, last row, swing side) of every single-support phase."""
    ph, sup = plan.extra["phase"], plan.extra["support"]
    out, i, n = [], 0, len(ph)
    while i < n:
        if ph[i] == "single":
            j = i
            while j + 1 < n and ph[j + 1] == "single" and sup[j + 1] == sup[i]:
                j += 1
            out.append((i, j, "r" if sup[i] == "left" else "l"))
            i = j + 1
        else:
            i += 1
    return out


def hermite(s, p0, v0, p1, v1, T):
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * T * v0 + (-2 * s3 + 3 * s2) * p1
            + (s3 - s2) * T * v1)


def apply_approach(plan, feet, D, V):
    t = plan.t
    for i0, i1, sw in single_phases(plan):
        z = feet[sw][:, 2]
        seg = np.arange(i0, i1 + 1)
        im = seg[np.argmax(z[seg])]
        z_fm, z_end = z[im], z[i1]
        t_m, t_1 = t[im], t[i1]
        t_a = t_1 - D / V
        if not t_m < t_a:
            raise ValueError(f"approach {D} m at {V} m/s does not fit after the apex at {t_m:.2f} s")
        for k in range(im, i1 + 1):
            if t[k] <= t_a:
                T = t_a - t_m
                z[k] = hermite((t[k] - t_m) / T, z_fm, 0.0, z_end + D, -V, T)
            else:
                z[k] = z_end + D - V * (t[k] - t_a)


def apply_lift_first(plan, feet, F):
    t = plan.t
    for i0, i1, sw in single_phases(plan):
        t0, t1 = t[i0], t[i1]
        Dt = t1 - t0
        seg = np.arange(i0, i1 + 1)
        orig = feet[sw][seg, :2].copy()
        s = np.clip((t[seg] - t0 - F * Dt) / (Dt * (1 - 2 * F)), 0.0, 1.0)
        tt = t0 + s * Dt
        for a in range(2):
            feet[sw][seg, a] = np.interp(tt, t[seg], orig[:, a])


def gravity_torques(sm, q_rows, plan, names):
    """Static gravity torque per joint and row (see the module docstring), N m."""
    import mujoco
    m = sm.model
    d = mujoco.MjData(m)
    g = np.array([0.0, 0.0, -9.81])
    jid = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names}
    # bodies distal of each joint (its child body's subtree)
    parent = m.body_parentid
    def subtree(b):
        out = {b}
        changed = True
        while changed:
            changed = False
            for c in range(m.nbody):
                if parent[c] in out and c not in out:
                    out.add(c)
                    changed = True
        return out
    distal = {n: subtree(int(m.jnt_bodyid[jid[n]])) for n in names}
    allb = set(range(1, m.nbody))
    mass = m.body_mass
    zmp_y = _col(plan, "zmp_y")
    lf_y, rf_y = _col(plan, "lfoot_y"), _col(plan, "rfoot_y")
    ph, sup = plan.extra["phase"], plan.extra["support"]
    tau = np.zeros_like(q_rows)
    for k in range(len(q_rows)):
        d.qpos[sm.qpos_adr] = q_rows[k]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        if ph[k] == "single":
            w_left = 1.0 if sup[k] == "left" else 0.0
        else:
            w_left = float(np.clip((zmp_y[k] - rf_y[k]) / (lf_y[k] - rf_y[k]), 0.0, 1.0))
        for j, n in enumerate(names):
            a = d.xaxis[jid[n]]
            p = d.xanchor[jid[n]]
            def torque(bodies):
                tot = np.zeros(3)
                for b in bodies:
                    tot += np.cross(d.xipos[b] - p, mass[b] * g)
                return float(a @ tot)
            hang = torque(distal[n])                    # distal part hanging from the joint
            carry = -torque(allb - distal[n])           # the rest standing on the joint
            w = w_left if n.startswith("l_") else 1.0 - w_left
            tau[k, j] = w * carry + (1.0 - w) * hang
    return tau


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--out")
    ap.add_argument("--approach", help="D,V: approach height (m) and speed (m/s)")
    ap.add_argument("--lift-first", type=float, help="fraction of Ts")
    ap.add_argument("--compliance-ff", type=float, metavar="KP", help="servo stiffness, N m/rad")
    ap.add_argument("--check", action="store_true", help="only check the IK against the plan's joints")
    args = ap.parse_args(argv)
    info = urdf_info.load(model.DEFAULT_URDF)
    names = [j.name for j in info.actuated]
    geo = testgait.leg_geometry(info)
    plan, hip, feet = load(args.csv, names)
    q = plan.q.copy()
    # the IK reproduces the node's joints (otherwise the variants would mean nothing)
    err = 0.0
    for k in range(0, len(q), 7):
        for s in "lr":
            qi = leg_joints(geo, hip[k], feet[s][k], s)
            cols = [names.index(f"{s}_{n}") for n in LEG]
            err = max(err, float(np.max(np.abs(np.array(qi) - q[k, cols]))))
    if err > 1e-6:
        print(f"error: the leg IK does not reproduce the plan's joints (max {err:.2e} rad)", file=sys.stderr)
        return 2
    if args.check:
        print(f"IK matches the plan's joints: max difference {err:.1e} rad")
        return 0
    if not args.out:
        ap.error("--out is required (unless --check)")
    if args.approach:
        D, V = (float(x) for x in args.approach.split(","))
        apply_approach(plan, feet, D, V)
    if args.lift_first is not None:
        apply_lift_first(plan, feet, args.lift_first)
    if args.approach or args.lift_first is not None:
        for k in range(len(q)):
            for s in "lr":
                cols = [names.index(f"{s}_{n}") for n in LEG]
                q[k, cols] = leg_joints(geo, hip[k], feet[s][k], s)
    if args.compliance_ff:
        sm = model.build([], None)
        tau = gravity_torques(sm, q, plan, names)
        dt = float(np.median(np.diff(plan.t)))
        n = max(1, int(round(0.1 / dt)))
        kern = np.ones(n) / n
        tau = np.stack([np.convolve(np.pad(tau[:, j], (n // 2, n - 1 - n // 2), mode="edge"), kern,
                                    mode="valid") for j in range(len(names))], axis=1)
        q = q - tau / args.compliance_ff
    with open(args.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "phase", "support", "lfoot_z", "rfoot_z", *names])
        for k in range(len(q)):
            w.writerow([f"{plan.t[k]:.6f}", plan.extra["phase"][k], plan.extra["support"][k],
                        f"{feet['l'][k, 2]:.9f}", f"{feet['r'][k, 2]:.9f}",
                        *(f"{v:.12f}" for v in q[k])])
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
