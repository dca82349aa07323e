import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from ptasim import scenario  # noqa: E402


def crouch_joints(a=0.3):
    """Knee 2a, hip and ankle pitch -a: the soles stay flat and directly below the hips."""
    from ptasim import model, urdf_info
    names = [j.name for j in urdf_info.load(model.DEFAULT_URDF).actuated]
    q = {}
    for n in names:
        if n.endswith("_knee"):
            q[n] = 2 * a
        elif n.endswith("_hip_pitch") or n.endswith("_ankle_pitch"):
            q[n] = -a
        else:
            q[n] = 0.0
    return q


@pytest.fixture
def flat():
    return scenario.load("flat")
