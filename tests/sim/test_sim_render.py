"""Headless rendering of a recorded run and the plots (skipped only if no GL backend works)."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from ptasim import openloop
from sim_helpers import write_plan

HERE = Path(__file__).resolve().parent


@pytest.fixture(scope="module")
def trace(tmp_path_factory):
    from ptasim import scenario
    d = tmp_path_factory.mktemp("render")
    plan = write_plan(d / "sway.csv", "sway", 1.0, amp=0.15)
    sim, _ = openloop.run(plan, scenario.load("paper-exp1"))
    openloop.save_trace(sim, d / "run.npz")
    return d / "run.npz"


def test_plots(trace, tmp_path):
    r = subprocess.run([sys.executable, str(HERE / "render.py"), str(trace), "--plots", str(tmp_path)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    for name in ("zmp.png", "timeseries.png", "trajectories.png"):
        img = np.asarray(Image.open(tmp_path / name).convert("L"))
        assert img.shape[0] > 300 and img.std() > 5


def test_strip_and_gif(trace, tmp_path):
    strip, gif = tmp_path / "s.png", tmp_path / "a.gif"
    r = subprocess.run([sys.executable, str(HERE / "render.py"), str(trace), "--strip", str(strip),
                        "--frames", "3", "--gif", str(gif), "--max-frames", "5",
                        "--width", "160", "--height", "120"],
                       capture_output=True, text=True, timeout=300)
    if r.returncode == 3:
        pytest.fail(f"no headless GL backend (MUJOCO_GL=egl, then osmesa): {r.stderr.strip()[-300:]}")
    assert r.returncode == 0, r.stderr
    img = Image.open(strip)
    assert img.size == (3 * 160, 120)
    a = np.asarray(img.convert("RGB")).astype(float)
    assert a.std() > 10                      # not a blank image
    g = Image.open(gif)
    assert g.n_frames == 5


def test_render_bad_input(tmp_path):
    bad = tmp_path / "x.npz"
    bad.write_text("not a trace")
    r = subprocess.run([sys.executable, str(HERE / "render.py"), str(bad), "--strip", str(tmp_path / "s.png")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "not a readable trace" in r.stderr
