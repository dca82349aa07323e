"""Shared helpers of the simulator tests (a plain module, not a conftest: the names stay
unambiguous when several test suites run in one pytest session)."""

from pathlib import Path

import numpy as np

from make_test_csv import make
from ptasim import csvplan, model, urdf_info

NAMES = [j.name for j in urdf_info.load(model.DEFAULT_URDF).actuated]


def crouch_joints(a=0.3):
    """Knee 2a, hip and ankle pitch -a: the soles stay flat and directly below the hips."""
    q = {}
    for n in NAMES:
        if n.endswith("_knee"):
            q[n] = 2 * a
        elif n.endswith("_hip_pitch") or n.endswith("_ankle_pitch"):
            q[n] = -a
        else:
            q[n] = 0.0
    return q


def write_plan(path: Path, mode: str, duration: float, **kw) -> Path:
    """A make_test_csv.py plan (crouch, sway, sine, march) at 100 Hz."""
    t = np.arange(0.0, duration + 1e-9, 0.01)
    args = dict(a=0.3, amp=0.1, freq=0.5, lift=0.015, shift=0.3)
    args.update(kw)
    Q = make(mode, NAMES, t, args["a"], args["amp"], args["freq"], args["lift"], args["shift"])
    csvplan.write(path, t, NAMES, Q, phase=mode)
    return path
