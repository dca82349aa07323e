"""Shared fixtures: build and run the crate's example binaries."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def cargo_example(name: str, *args: str) -> str:
    """Run `cargo run --example NAME -- ARGS` and return its stdout."""
    cmd = ["cargo", "run", "--quiet", "--example", name, "--", *args]
    res = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=900)
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{res.stderr}")
    return res.stdout


@pytest.fixture(scope="session")
def rust_types() -> dict:
    return json.loads(cargo_example("type_hashes"))


@pytest.fixture(scope="session")
def ros_share() -> Path:
    """share/ of the venv with the ROS interface wheels (ros-std-msgs, ...)."""
    import sys

    share = Path(sys.prefix) / "share"
    if not (share / "std_msgs" / "msg" / "Header.json").exists():
        pytest.skip(f"ROS interface wheels not installed in {sys.prefix}")
    return share


os.environ.setdefault("CARGO_TERM_COLOR", "never")
