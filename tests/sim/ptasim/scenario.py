"""Scenario files (YAML, tests/sim/scenarios/NAME.yaml), validated strictly.

Top-level keys (all but `name` and `run` optional):

    name: flat                 # must equal the file name without .yaml
    description: "..."
    terrain:                   # static boxes on the floor (z = 0 is the floor's surface)
      - {name: step, pos: [x, y, z], size: [sx, sy, sz], yaw_rad: 0.0}   # centre, full sizes, m
    start:                     # where and how the robot starts (before the first trajectory)
      xy: [0.0, 0.0]           # midpoint of the two sole frames, world, m
      joint_positions: {l_knee: 0.6, ...}   # rad, URDF joint names; others 0
    node_parameters:           # overrides of the pta_walker node's parameters (dotted names
      gait.single_support_duration: 5.0   # or nested), checked against params/dany_walker.yaml
    command:
      steps: 6                 # the node walks this many steps (command.steps), then stands
    run:
      duration_s: 60           # simulated time bound (required)
      settle_s: 1.0            # the robot stands in its start pose this long first
      stop_after_steps: 8      # stop once this many touchdowns were counted
    contact: {...}             # overrides of settings.CONTACT
    servo: {...}               # overrides of settings.SERVO
    sensors: {...}             # overrides of settings.SENSORS (noise_sigma_n, rate_hz)
    contact_state: {...}       # overrides of settings.CONTACT_STATE
    fall: {...}                # overrides of settings.FALL
    seed: 0                    # seeds the sensor noise

Any unknown key, wrong type or out-of-range value raises ScenarioError naming the file and key.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import yaml

from . import nodeparams, settings

SCENARIO_DIR = Path(__file__).resolve().parents[1] / "scenarios"


class ScenarioError(ValueError):
    pass


# ---- a tiny strict schema language ------------------------------------------------------

class _T:
    def check(self, v, where: str):
        raise NotImplementedError


class Num(_T):
    def __init__(self, lo=None, hi=None, lo_open=False):
        self.lo, self.hi, self.lo_open = lo, hi, lo_open

    def check(self, v, where):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ScenarioError(f"{where}: expected a number, got {v!r}")
        if self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo):
            raise ScenarioError(f"{where}: must be {'>' if self.lo_open else '>='} {self.lo}, got {v}")
        if self.hi is not None and v > self.hi:
            raise ScenarioError(f"{where}: must be <= {self.hi}, got {v}")
        return float(v)


class Int(_T):
    def __init__(self, lo=None):
        self.lo = lo

    def check(self, v, where):
        if isinstance(v, bool) or not isinstance(v, int):
            raise ScenarioError(f"{where}: expected an integer, got {v!r}")
        if self.lo is not None and v < self.lo:
            raise ScenarioError(f"{where}: must be >= {self.lo}, got {v}")
        return v


class Str(_T):
    def __init__(self, choices=None):
        self.choices = choices

    def check(self, v, where):
        if not isinstance(v, str):
            raise ScenarioError(f"{where}: expected a string, got {v!r}")
        if self.choices and v not in self.choices:
            raise ScenarioError(f"{where}: must be one of {self.choices}, got {v!r}")
        return v


class Vec(_T):
    def __init__(self, n, item=None):
        self.n, self.item = n, item or Num()

    def check(self, v, where):
        if not isinstance(v, list) or len(v) != self.n:
            raise ScenarioError(f"{where}: expected a list of {self.n} numbers, got {v!r}")
        return [self.item.check(x, f"{where}[{i}]") for i, x in enumerate(v)]


class Optional(_T):
    def __init__(self, t):
        self.t = t

    def check(self, v, where):
        return None if v is None else self.t.check(v, where)


class AnyDict(_T):
    def check(self, v, where):
        if v is None:
            return {}
        if not isinstance(v, dict):
            raise ScenarioError(f"{where}: expected a mapping, got {v!r}")
        for k in v:
            if not isinstance(k, str):
                raise ScenarioError(f"{where}: keys must be strings, got {k!r}")
        return dict(v)


class DictOf(_T):
    def __init__(self, value):
        self.value = value

    def check(self, v, where):
        v = AnyDict().check(v, where)
        return {k: self.value.check(x, f"{where}.{k}") for k, x in v.items()}


class Struct(_T):
    def __init__(self, fields: dict, required=()):
        self.fields, self.required = fields, set(required)

    def check(self, v, where):
        if v is None:
            v = {}
        if not isinstance(v, dict):
            raise ScenarioError(f"{where}: expected a mapping, got {v!r}")
        out = {}
        for k, x in v.items():
            key = f"{where}.{k}" if where else str(k)
            if k not in self.fields:
                raise ScenarioError(f"{key}: unknown key (allowed: {', '.join(sorted(self.fields))})")
            out[k] = self.fields[k].check(x, key)
        for k in self.required:
            if k not in v:
                raise ScenarioError(f"{where + '.' if where else ''}{k}: required key missing")
        return out


class ListOf(_T):
    def __init__(self, item):
        self.item = item

    def check(self, v, where):
        if v is None:
            return []
        if not isinstance(v, list):
            raise ScenarioError(f"{where}: expected a list, got {v!r}")
        return [self.item.check(x, f"{where}[{i}]") for i, x in enumerate(v)]


_BOX = Struct({"name": Str(), "pos": Vec(3), "size": Vec(3, Num(0, lo_open=True)),
               "yaw_rad": Num()}, required=("pos", "size"))

SCHEMA = Struct({
    "name": Str(),
    "description": Str(),
    "terrain": ListOf(_BOX),
    "start": Struct({"xy": Vec(2), "joint_positions": DictOf(Num())}),
    "node_parameters": AnyDict(),
    "command": Struct({"steps": Int(lo=1)}, required=("steps",)),
    "run": Struct({"duration_s": Num(0, lo_open=True), "settle_s": Num(0),
                   "stop_after_steps": Int(lo=1)}, required=("duration_s",)),
    "contact": Struct({"solref": Vec(2), "solimp": Vec(5), "friction": Vec(3, Num(0)),
                       "condim": Int(lo=1), "cone": Str(("pyramidal", "elliptic")),
                       "margin": Num(0)}),
    "servo": Struct({"kp": Num(0, lo_open=True), "kv": Num(0), "armature": Num(0),
                     "frictionloss": Num(0), "force_limit": Optional(Num(0, lo_open=True))}),
    "sensors": Struct({"noise_sigma_n": Num(0), "rate_hz": Num(0, lo_open=True)}),
    "contact_state": Struct({"on_fraction": Num(0, lo_open=True), "off_fraction": Num(0),
                             "min_air_s": Num(0), "min_clearance_m": Num(0),
                             "impact_window_s": Num(0, lo_open=True)}),
    "fall": Struct({"min_base_height_m": Num(), "max_tilt_rad": Num(0, lo_open=True),
                    "stop_after_s": Num(0)}),
    "seed": Int(lo=0),
}, required=("name", "run", "command"))

# groups that override settings.defaults()
SETTINGS_GROUPS = ("contact", "servo", "sensors", "contact_state", "fall")


@dataclasses.dataclass
class Scenario:
    name: str
    path: Path | None
    description: str
    terrain: list[dict]
    start_xy: tuple[float, float]
    start_joints: dict[str, float]
    node_parameters: dict
    command: dict
    duration_s: float
    settle_s: float
    stop_after_steps: int | None
    overrides: dict             # {group: {key: value}} over settings.defaults()
    seed: int

    def settings(self) -> dict:
        cfg = settings.defaults()
        for g, vals in self.overrides.items():
            cfg[g].update(vals)
        return cfg

    @property
    def steps(self) -> int:
        return int(self.command["steps"])

    def node_parameter(self, name: str):
        """The value the node runs with: the scenario's override, else the node's default."""
        return nodeparams.effective(self.node_parameters)[name]

    @property
    def control_rate_hz(self) -> float:
        return float(self.node_parameter("control.rate_hz"))

    def write_node_params(self, path) -> Path:
        """The scenario's node_parameters as a ROS 2 parameter file (only the overrides), for
        `pta_walker plan --params F` and `pta_walker --ros-args --params-file F`."""
        return nodeparams.write_params_file(
            self.node_parameters, path,
            comment=f"pta_walker parameter overrides of scenario '{self.name}'"
                    + (f" ({self.path})" if self.path else "")
                    + "\nwritten by tests/sim/ptasim/scenario.py; defaults: params/dany_walker.yaml")


def from_dict(raw, source: str = "<dict>") -> Scenario:
    try:
        v = SCHEMA.check(raw, "")
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    if "solref" in v.get("contact", {}):
        tc = v["contact"]["solref"][0]
        if tc > 0 and tc < 2 * settings.TIMESTEP_S:
            raise ScenarioError(f"{source}: contact.solref: time constant {tc} s is below 2 physics "
                                f"steps ({2 * settings.TIMESTEP_S} s)")
    cs = v.get("contact_state", {})
    on = cs.get("on_fraction", settings.CONTACT_STATE["on_fraction"])
    off = cs.get("off_fraction", settings.CONTACT_STATE["off_fraction"])
    if off >= on:
        raise ScenarioError(f"{source}: contact_state.off_fraction ({off}) must be below "
                            f"on_fraction ({on})")
    names = set()
    for i, box in enumerate(v.get("terrain", [])):
        nm = box.get("name") or f"terrain_{i}"
        if nm in names or nm == "floor":
            raise ScenarioError(f"{source}: terrain[{i}].name: '{nm}' is used twice (or is 'floor')")
        names.add(nm)
    try:
        node_params = nodeparams.check(v.get("node_parameters", {}))
    except nodeparams.NodeParamError as exc:
        raise ScenarioError(f"{source}: node_parameters.{exc}") from None
    run = v["run"]
    start = v.get("start", {})
    return Scenario(
        name=v["name"], path=None, description=v.get("description", ""),
        terrain=v.get("terrain", []), start_xy=tuple(start.get("xy", (0.0, 0.0))),
        start_joints=start.get("joint_positions", {}), node_parameters=node_params,
        command=v.get("command", {}), duration_s=run["duration_s"],
        settle_s=run.get("settle_s", 1.0), stop_after_steps=run.get("stop_after_steps"),
        overrides={g: v[g] for g in SETTINGS_GROUPS if g in v}, seed=v.get("seed", 0))


def available(directory: Path = SCENARIO_DIR) -> list[str]:
    return sorted(p.stem for p in Path(directory).glob("*.yaml"))


def load_file(path: str | Path) -> Scenario:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror}") from None
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(raw, dict):
        raise ScenarioError(f"{path}: the top level must be a mapping")
    sc = from_dict(raw, str(path))
    if sc.name != path.stem:
        raise ScenarioError(f"{path}: name: '{sc.name}' does not match the file name '{path.stem}'")
    sc.path = path
    return sc


def load(name_or_path: str, directory: Path = SCENARIO_DIR) -> Scenario:
    """A scenario by name (tests/sim/scenarios/NAME.yaml) or by path to a .yaml file."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return load_file(p)
    candidate = Path(directory) / f"{name_or_path}.yaml"
    if not candidate.exists():
        raise ScenarioError(f"unknown scenario '{name_or_path}' (no {candidate}); available: "
                            f"{', '.join(available(directory)) or 'none'}")
    return load_file(candidate)
