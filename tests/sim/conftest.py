"""pytest fixtures of the simulator tests (helpers live in sim_helpers.py)."""
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from ptasim import scenario  # noqa: E402


@pytest.fixture
def flat():
    return scenario.load("flat")
