#!/usr/bin/env python3
"""Hand-made test plans in the `pta_walker plan` CSV format, for the simulator's own checks until
the real planner exists. Not a gait generator: joint-space profiles that keep both soles flat.

  crouch  all joints 0 except knee = 2a, hip_pitch = ankle_pitch = -a (feet flat, below the hips)
  sway    crouch + lateral sway: hip_roll = s(t), ankle_roll = -s(t) on both legs (soles flat)
  sine    crouch + a sine of amplitude A on every joint (for tracking tests with the base fixed)
  march   crouch + weight shift onto one foot (sway), lift the other foot by folding its leg,
          put it down with zero velocity, shift back; alternating feet. Every profile is a
          cubic Hermite (smoothstep) with zero velocity at both ends.
  walk    a quasi-static forward walk through leg IK (ptasim/testgait.py): pelvis moves in
          double support only, swing foot in single support only. A fixture, not the PTA.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ptasim import csvplan, model, testgait, urdf_info  # noqa: E402


def crouch(names, a):
    q = np.zeros(len(names))
    for i, n in enumerate(names):
        if n.endswith("_knee"):
            q[i] = 2 * a
        elif n.endswith("_hip_pitch") or n.endswith("_ankle_pitch"):
            q[i] = -a
    return q


def smooth(x):
    """Hermite smoothstep on [0, 1], zero slope at both ends."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def idx(names, n):
    return names.index(n)


def make(mode, names, t, a, amp, freq, lift, shift):
    Q = np.tile(crouch(names, a), (len(t), 1))
    if mode == "crouch":
        return Q
    if mode == "sine":
        return Q + amp * np.sin(2 * np.pi * freq * t)[:, None]
    if mode == "sway":
        s = amp * np.sin(2 * np.pi * freq * t)
        for side in ("l", "r"):
            Q[:, idx(names, f"{side}_hip_roll")] += s
            Q[:, idx(names, f"{side}_ankle_roll")] -= s
        return Q
    if mode == "march":
        # one cycle per foot: shift (1.5 s), lift (0.8 s), lower (0.8 s), shift back (1.5 s), rest 0.4 s
        seg = [("shift", 1.5), ("lift", 0.8), ("lower", 0.8), ("back", 1.5), ("rest", 0.4)]
        cycle = sum(d for _, d in seg)
        for k, tk in enumerate(t):
            n_cycle = int(tk // cycle)
            tau = tk - n_cycle * cycle
            stance = "l" if n_cycle % 2 == 0 else "r"
            swing = "r" if stance == "l" else "l"
            # roll angle: positive hip roll moves the feet towards +y, i.e. the pelvis towards -y;
            # to put the pelvis over the left foot, roll negative.
            sign = -1.0 if stance == "l" else 1.0
            s = f = 0.0
            t0 = 0.0
            for name, dur in seg:
                x = (tau - t0) / dur
                if 0 <= x <= 1 or (name == "rest" and x >= 0):
                    if name == "shift":
                        s, f = smooth(x), 0.0
                    elif name == "lift":
                        s, f = 1.0, smooth(x)
                    elif name == "lower":
                        s, f = 1.0, 1.0 - smooth(x)
                    elif name == "back":
                        s, f = 1.0 - smooth(x), 0.0
                    else:
                        s, f = 0.0, 0.0
                    break
                t0 += dur
            roll = sign * shift * s
            for side in ("l", "r"):
                Q[k, idx(names, f"{side}_hip_roll")] += roll
                Q[k, idx(names, f"{side}_ankle_roll")] -= roll
            # fold the swing leg: extra crouch b shortens it by 0.22 (cos a - cos(a + b))
            if f > 0:
                b = np.arccos(np.clip(np.cos(a) - lift / 0.22, -1, 1)) - a
                Q[k, idx(names, f"{swing}_hip_pitch")] -= b * f
                Q[k, idx(names, f"{swing}_knee")] += 2 * b * f
                Q[k, idx(names, f"{swing}_ankle_pitch")] -= b * f
        return Q
    raise ValueError(mode)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["crouch", "sway", "sine", "march", "walk"])
    ap.add_argument("--out", required=True, help="CSV file to write")
    ap.add_argument("--duration", type=float, default=10.0, help="s (default 10)")
    ap.add_argument("--rate", type=float, default=100.0, help="control ticks per second (default 100)")
    ap.add_argument("--crouch", type=float, help="crouch angle a, rad (default 0.3; walk 0.4)")
    ap.add_argument("--amp", type=float, default=0.1, help="sine/sway amplitude, rad (default 0.1)")
    ap.add_argument("--freq", type=float, default=0.5, help="sine/sway frequency, Hz (default 0.5)")
    ap.add_argument("--lift", type=float, help="march/walk: foot lift, m (default 0.015 / 0.02)")
    ap.add_argument("--shift", type=float, default=0.3, help="march: roll for the weight shift, rad")
    ap.add_argument("--steps", type=int, default=4, help="walk: number of steps (default 4)")
    ap.add_argument("--stride", type=float, default=0.05, help="walk: foot lands this far ahead "
                    "of the stance foot, m (default 0.05)")
    ap.add_argument("--t-single", type=float, default=2.0, help="walk: single support, s (default 2)")
    ap.add_argument("--t-double", type=float, default=1.5, help="walk: double support, s (default 1.5)")
    ap.add_argument("--pelvis-shift", type=float, default=0.045,
                    help="walk: lateral pelvis offset in single support, m (default 0.045)")
    ap.add_argument("--foot-y", type=float, default=0.045,
                    help="walk: soles at y = +-FOOT_Y, m (default 0.045)")
    ap.add_argument("--urdf", default=str(model.DEFAULT_URDF))
    args = ap.parse_args(argv)
    if args.lift is None:
        args.lift = 0.02 if args.mode == "walk" else 0.015
    args.crouch_set = args.crouch is not None
    if args.crouch is None:
        args.crouch = 0.3
    if args.duration <= 0 or args.rate <= 0:
        ap.error("--duration and --rate must be > 0")
    info = urdf_info.load(args.urdf)
    names = [j.name for j in info.actuated]
    if args.mode == "walk":
        t, Q, _ = testgait.walk(info, names, steps=args.steps, stride=args.stride, lift=args.lift,
                                t_single=args.t_single, t_double=args.t_double,
                                shift=args.pelvis_shift, crouch=args.crouch if args.crouch_set else 0.4,
                                foot_y=args.foot_y, rate=args.rate)
        args.duration = float(t[-1])
    else:
        t = np.arange(0.0, args.duration + 1e-9, 1.0 / args.rate)
        Q = make(args.mode, names, t, args.crouch, args.amp, args.freq, args.lift, args.shift)
    csvplan.write(args.out, t, names, Q, phase=args.mode)
    print(f"wrote {args.out}: {len(t)} rows, {args.mode}, {args.duration} s at {args.rate} Hz")


if __name__ == "__main__":
    main()
