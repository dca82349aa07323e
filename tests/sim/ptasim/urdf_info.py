"""What the simulator reads from the URDF directly (independently of MuJoCo's parser): the
actuated joints with their limits, the link masses and the fixed frames. Used to configure the
actuators and, in the tests, to check that MuJoCo's model matches the file."""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np


class UrdfError(ValueError):
    pass


@dataclasses.dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float | None
    upper: float | None
    effort: float | None
    velocity: float | None


@dataclasses.dataclass
class UrdfInfo:
    path: Path
    name: str
    links: dict[str, float]            # link name -> mass (0 for frames without inertial)
    joints: list[Joint]                # in file order

    @property
    def actuated(self) -> list[Joint]:
        return [j for j in self.joints if j.type in ("revolute", "continuous", "prismatic")]

    @property
    def total_mass(self) -> float:
        return float(sum(self.links.values()))

    def root_link(self) -> str:
        children = {j.child for j in self.joints}
        roots = [name for name in self.links if name not in children]
        if len(roots) != 1:
            raise UrdfError(f"{self.path}: expected one root link, found {roots}")
        return roots[0]

    def parent_joint(self, link: str) -> Joint:
        for j in self.joints:
            if j.child == link:
                return j
        raise UrdfError(f"{self.path}: link '{link}' has no parent joint (or does not exist)")

    def fixed_frame_in(self, frame: str, ancestor: str) -> np.ndarray:
        """4x4 pose of `frame` in `ancestor`, through fixed joints only."""
        T = np.eye(4)
        link = frame
        while link != ancestor:
            j = self.parent_joint(link)
            if j.type != "fixed":
                raise UrdfError(f"{self.path}: '{frame}' is not fixed to '{ancestor}' "
                                f"(joint '{j.name}' is {j.type})")
            T = _pose(j.xyz, j.rpy) @ T
            link = j.parent
        return T


def _floats(text: str | None, n: int, default: tuple, where: str) -> tuple:
    if text is None:
        return default
    try:
        vals = tuple(float(v) for v in text.split())
    except ValueError as exc:
        raise UrdfError(f"{where}: not numbers: '{text}'") from exc
    if len(vals) != n:
        raise UrdfError(f"{where}: expected {n} numbers, got '{text}'")
    return vals


def _pose(xyz, rpy) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    R = np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = xyz
    return T


def load(path: str | Path) -> UrdfInfo:
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise UrdfError(f"{path}: cannot read URDF: {exc}") from exc
    if root.tag != "robot":
        raise UrdfError(f"{path}: root element is <{root.tag}>, expected <robot>")
    links: dict[str, float] = {}
    for link in root.findall("link"):
        name = link.get("name")
        mass_el = link.find("inertial/mass")
        mass = 0.0
        if mass_el is not None:
            try:
                mass = float(mass_el.get("value"))
            except (TypeError, ValueError) as exc:
                raise UrdfError(f"{path}: link '{name}': bad mass") from exc
        links[name] = mass
    joints = []
    for j in root.findall("joint"):
        name = j.get("name")
        where = f"{path}: joint '{name}'"
        origin = j.find("origin")
        xyz = _floats(origin.get("xyz") if origin is not None else None, 3, (0.0, 0.0, 0.0), where)
        rpy = _floats(origin.get("rpy") if origin is not None else None, 3, (0.0, 0.0, 0.0), where)
        axis_el = j.find("axis")
        axis = _floats(axis_el.get("xyz") if axis_el is not None else None, 3, (1.0, 0.0, 0.0), where)
        lim = j.find("limit")

        def attr(key):
            if lim is None or lim.get(key) is None:
                return None
            try:
                return float(lim.get(key))
            except ValueError as exc:
                raise UrdfError(f"{where}: limit {key} is not a number") from exc

        parent, child = j.find("parent"), j.find("child")
        if parent is None or child is None:
            raise UrdfError(f"{where}: missing <parent> or <child>")
        joints.append(Joint(name, j.get("type"), parent.get("link"), child.get("link"), xyz, rpy,
                            axis, attr("lower"), attr("upper"), attr("effort"), attr("velocity")))
    return UrdfInfo(path=path, name=root.get("name", ""), links=links, joints=joints)
