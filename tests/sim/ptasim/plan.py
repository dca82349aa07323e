"""Running `pta_walker plan` for a scenario: the node's own open-loop walk, as a CSV.

    csv, params, summary = plan.make(scenario, out_dir)

writes `<out_dir>/<scenario>.params.yaml` (the scenario's node_parameters as a ROS 2 parameter
file) and `<out_dir>/<scenario>.plan.csv` (`pta_walker plan --params ... --steps N --rate R`),
and returns the JSON summary the command prints. The binary defaults to $PTA_WALKER_BIN or
target/release/pta_walker.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

from .scenario import Scenario

REPO_ROOT = Path(__file__).resolve().parents[3]
DEFAULT_BINARY = REPO_ROOT / "target" / "release" / "pta_walker"
PLAN_TIMEOUT_S = 300.0


class PlanCommandError(RuntimeError):
    pass


def default_binary() -> Path:
    return Path(os.environ.get("PTA_WALKER_BIN") or DEFAULT_BINARY)


def check_executable(path: Path, what: str = "pta_walker binary") -> Path:
    path = Path(path)
    if not path.is_file():
        hint = " (build it: cargo build --release, or bash tests/run_all.sh)" \
            if path == DEFAULT_BINARY else ""
        raise PlanCommandError(f"{what} {path} does not exist{hint}")
    if not os.access(path, os.X_OK):
        raise PlanCommandError(f"{what} {path} is not executable")
    return path


def run_plan_command(binary: Path, params_file: Path, steps: int, rate_hz: float, out_csv: Path,
                     urdf: Path | None = None) -> dict:
    """`pta_walker plan --params F --steps N --rate R --out CSV [--urdf U]`; its JSON summary
    (with the command under "command"). PlanCommandError with its output if it fails."""
    binary = check_executable(Path(binary))
    cmd = [str(binary), "plan", "--params", str(params_file), "--steps", str(int(steps)),
           "--rate", repr(float(rate_hz)), "--out", str(out_csv)]
    if urdf is not None:
        cmd += ["--urdf", str(urdf)]
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=PLAN_TIMEOUT_S,
                           stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise PlanCommandError(f"`{' '.join(cmd)}` did not finish within {PLAN_TIMEOUT_S} s") from None
    except OSError as exc:
        raise PlanCommandError(f"cannot run {binary}: {exc}") from None
    if r.returncode != 0:
        raise PlanCommandError(f"`{' '.join(cmd)}` failed (exit {r.returncode}): "
                               f"{r.stderr.strip() or r.stdout.strip()}")
    try:
        summary = json.loads(r.stdout)
    except json.JSONDecodeError:
        raise PlanCommandError(f"`{' '.join(cmd)}` printed no JSON summary: {r.stdout[:300]!r}") from None
    summary["command"] = cmd
    return summary


def make(scenario: Scenario, out_dir: Path, binary: Path | None = None, steps: int | None = None,
         urdf: Path | None = None, stem: str | None = None) -> tuple[Path, Path, dict]:
    """Write `<out_dir>/<stem>.params.yaml` and `<out_dir>/<stem>.plan.csv` (stem: the
    scenario's name) and return their paths and the planner's summary."""
    binary = check_executable(Path(binary) if binary else default_binary())
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = stem or scenario.name
    params = scenario.write_node_params(out_dir / f"{stem}.params.yaml")
    csv = out_dir / f"{stem}.plan.csv"
    n = scenario.steps if steps is None else int(steps)
    summary = run_plan_command(binary, params, n, scenario.control_rate_hz, csv, urdf)
    return csv, params, summary
