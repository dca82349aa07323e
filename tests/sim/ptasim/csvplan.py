"""Walk plans as CSV (the format of `pta_walker plan --out walk.csv`): a header, then one row per
control tick. Required columns: `t` (s, strictly increasing) and one column per actuated URDF
joint (rad), named by the joint. Other columns (phase, support, Cartesian targets, ...) are kept
but not interpreted. Optional `<joint>.vel` / `<joint>.acc` columns give velocities and
accelerations; without them velocities come from finite differences of the positions.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path
from typing import Sequence

import numpy as np

from .follower import Point, Window


class PlanError(ValueError):
    pass


@dataclasses.dataclass
class Plan:
    path: Path
    t: np.ndarray               # (n,)
    joint_names: list[str]
    q: np.ndarray               # (n, j)
    qd: np.ndarray              # (n, j)
    qdd: np.ndarray | None      # (n, j) or None
    extra: dict[str, list[str]]  # other columns, raw text
    velocities_from_file: bool

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def initial_positions(self) -> dict[str, float]:
        return dict(zip(self.joint_names, self.q[0].tolist()))

    def window(self, i: int, n_points: int, stamp: float, with_acc: bool = False) -> Window:
        """The window a controller would publish at tick i: rows i .. i+n_points-1, stamped
        `stamp` (the sim time of tick i), time_from_start relative to row i."""
        j = min(i + n_points, len(self.t))
        pts = []
        for k in range(i, j):
            acc = self.qdd[k].tolist() if (with_acc and self.qdd is not None) else None
            pts.append(Point(float(self.t[k] - self.t[i]), self.q[k].tolist(), self.qd[k].tolist(), acc))
        return Window(stamp=stamp, joint_names=list(self.joint_names), points=pts)


def load(path: str | Path, joint_names: Sequence[str]) -> Plan:
    path = Path(path)
    try:
        f = path.open(newline="")
    except OSError as exc:
        raise PlanError(f"{path}: cannot read: {exc.strerror}") from None
    with f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise PlanError(f"{path}: empty file") from None
        header = [h.strip() for h in header]
        if len(set(header)) != len(header):
            raise PlanError(f"{path}: duplicate column names in the header")
        if "t" not in header:
            raise PlanError(f"{path}: no 't' column (header: {','.join(header)})")
        missing = [n for n in joint_names if n not in header]
        if missing:
            raise PlanError(f"{path}: missing joint columns {missing} (the URDF's joints are "
                            f"{', '.join(joint_names)})")
        rows = []
        for lineno, row in enumerate(reader, start=2):
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(header):
                raise PlanError(f"{path}:{lineno}: {len(row)} fields, the header has {len(header)}")
            rows.append((lineno, row))
    if len(rows) < 2:
        raise PlanError(f"{path}: needs at least 2 data rows, found {len(rows)}")
    col = {h: i for i, h in enumerate(header)}
    numeric = ["t"] + list(joint_names)
    vel_cols = [f"{n}.vel" for n in joint_names]
    acc_cols = [f"{n}.acc" for n in joint_names]
    has_vel = all(c in col for c in vel_cols)
    has_acc = has_vel and all(c in col for c in acc_cols)
    numeric += (vel_cols if has_vel else []) + (acc_cols if has_acc else [])
    data = np.empty((len(rows), len(numeric)))
    for r, (lineno, row) in enumerate(rows):
        for c, name in enumerate(numeric):
            text = row[col[name]].strip()
            try:
                v = float(text)
            except ValueError:
                raise PlanError(f"{path}:{lineno}: column '{name}': not a number: '{text}'") from None
            if not math.isfinite(v):
                raise PlanError(f"{path}:{lineno}: column '{name}': not finite: '{text}'")
            data[r, c] = v
    t = data[:, 0]
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if len(bad):
        raise PlanError(f"{path}:{rows[bad[0] + 1][0]}: t must increase strictly "
                        f"({t[bad[0]]} then {t[bad[0] + 1]})")
    nj = len(joint_names)
    q = data[:, 1:1 + nj]
    if has_vel:
        qd = data[:, 1 + nj:1 + 2 * nj]
    else:
        qd = np.gradient(q, t, axis=0)
    qdd = data[:, 1 + 2 * nj:1 + 3 * nj] if has_acc else None
    extra = {h: [row[col[h]] for _, row in rows] for h in header if h not in numeric}
    return Plan(path, t, list(joint_names), q, qd, qdd, extra, has_vel)


def write(path: str | Path, t: np.ndarray, joint_names: Sequence[str], q: np.ndarray,
          phase: str = "stand", support: str = "both"):
    """Write a plan CSV (used to make test plans)."""
    path = Path(path)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", "phase", "support", *joint_names])
        for k in range(len(t)):
            w.writerow([f"{t[k]:.6f}", phase, support, *(f"{v:.9f}" for v in q[k])])
