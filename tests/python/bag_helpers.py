"""Helpers of the bag tests (test_type_hash.py, test_bag_readers.py): build and run the crate's
example binaries, find the ROS interface wheels. Kept out of conftest.py so it composes with
the suite-wide conftest files."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

# tests/run_all.sh builds --release --all-targets first; reuse that build by default.
PROFILE = os.environ.get("PTA_CARGO_PROFILE", "release")


def _profile_args() -> list:
    return ["--release"] if PROFILE == "release" else ["--profile", PROFILE]


def example_binary(name: str) -> Path:
    """Build (if stale) and return the path of examples/NAME.rs."""
    cmd = ["cargo", "build", "--quiet", *_profile_args(), "--example", name]
    subprocess.run(cmd, cwd=REPO, check=True, timeout=1800)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    subdir = "debug" if PROFILE == "dev" else PROFILE
    return target / subdir / "examples" / name


def cargo_example(name: str, *args: str) -> str:
    """Run examples/NAME.rs with ARGS and return its stdout."""
    binary = example_binary(name)
    res = subprocess.run([str(binary), *args], cwd=REPO, capture_output=True, text=True,
                         timeout=600)
    if res.returncode != 0:
        raise RuntimeError(f"{binary} {' '.join(args)} failed:\n{res.stderr}")
    return res.stdout


@pytest.fixture(scope="session")
def rust_types() -> dict:
    return json.loads(cargo_example("type_hashes"))


@pytest.fixture(scope="session")
def ros_share() -> Path:
    """share/ of the venv with the ROS interface wheels (ros-std-msgs, ...)."""
    share = Path(sys.prefix) / "share"
    if not (share / "std_msgs" / "msg" / "Header.json").exists():
        pytest.fail(f"the ROS interface wheels (ros-std-msgs, ...) are not installed in "
                    f"{sys.prefix}: {share / 'std_msgs/msg/Header.json'} is missing")
    return share
