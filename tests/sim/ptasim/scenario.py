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
      stall_s: 20              # stop when no step (report.py) came for this long while the
                               # walk was not finished (default 3 step periods + start)
    contact: {...}             # overrides of settings.CONTACT
    servo: {...}               # overrides of settings.SERVO
    sensors: {...}             # overrides of settings.SENSORS (noise_sigma_n, rate_hz)
    contact_state: {...}       # overrides of settings.CONTACT_STATE
    fall: {...}                # overrides of settings.FALL
    seed: 0                    # seeds the sensor noise and every random part below
                               # (run_scenario --seed N replaces it)
    random_terrain: [...]      # seeded block fields and ramps, appended to terrain
                               # (format: randomize.py)
    pushes:                    # impulses on the pelvis (base_link)
      - impulse_ns: 0.8        # N s (or [lo, hi], drawn from the seed)
        direction: forward     # forward|backward|left|right in the robot's heading frame,
                               # or direction_deg: 0 = forward, 90 = left (number or range)
        duration_s: 0.1        # the force J / duration acts this long (default 0.1)
        at: {time_s: 12.0}     # s after settling; or {walking_steps: [2, 4]}: uniform over
                               # the nominal time of those steps; or {event: liftoff|touchdown,
                               # count: n, fraction: f} (randomize.expand_pushes)
    model_error:               # the simulated robot only; the node always loads the URDF
      link_mass_scale: [0.8, 1.2]    # per link with mass      (number or [lo, hi] per item)
      link_com_offset_m: 0.005       # per link and axis, uniform in [-a, a]
      servo_kp: [20, 80]             # N m/rad per joint (settings.SERVO: 40)
      servo_kv: 0.4                  # N m s/rad per joint
      servo_backlash_rad: 0.005      # per joint: dead band of +-b/2 on the position error
      servo_delay_s: 0.005           # the servos act on the reference this much later
      sensor_bias_n: 0.3             # per foot sensor, uniform in [-b, b]
      sensor_noise_n: 0.05           # Gaussian per reading (on top of sensors.noise_sigma_n)
      sensor_dropout: 0.01           # probability that one foot_pressure message is lost
      sensor_delay_s: 0.01           # the foot_pressure published at t is the reading of t - d
      joint_state_noise_rad: 0.001   # joint_states position noise (velocity: ..._velocity_
      joint_state_delay_s: 0.005     #   noise_radps); delay as for the sensors
    imu: {...}                 # overrides of settings.IMU (noise, bias, dropout)
    truth: {...}               # overrides of settings.TRUTH (step and CoP-margin definitions)

Any unknown key, wrong type or out-of-range value raises ScenarioError naming the file and key.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import yaml

from . import nodeparams, randomize, settings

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


class Bool(_T):
    def check(self, v, where):
        if not isinstance(v, bool):
            raise ScenarioError(f"{where}: expected true or false, got {v!r}")
        return v


class Vec(_T):
    def __init__(self, n, item=None):
        self.n, self.item = n, item or Num()

    def check(self, v, where):
        if not isinstance(v, list) or len(v) != self.n:
            raise ScenarioError(f"{where}: expected a list of {self.n} numbers, got {v!r}")
        return [self.item.check(x, f"{where}[{i}]") for i, x in enumerate(v)]


class Range(_T):
    """A number, or [lo, hi] with lo <= hi (drawn uniformly from the seed, randomize.py);
    both ends checked against `item`."""
    def __init__(self, item):
        self.item = item

    def check(self, v, where):
        if isinstance(v, list):
            if len(v) != 2:
                raise ScenarioError(f"{where}: expected a number or [lo, hi], got {v!r}")
            lo, hi = (self.item.check(x, f"{where}[{i}]") for i, x in enumerate(v))
            if lo > hi:
                raise ScenarioError(f"{where}: lo {lo} is above hi {hi}")
            return [lo, hi]
        return self.item.check(v, where)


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


class _Kind(_T):
    """A mapping whose `kind` key selects its schema."""
    def __init__(self, kinds: dict):
        self.kinds = kinds

    def check(self, v, where):
        if not isinstance(v, dict):
            raise ScenarioError(f"{where}: expected a mapping, got {v!r}")
        k = v.get("kind")
        if k not in self.kinds:
            raise ScenarioError(f"{where}.kind: must be one of {sorted(self.kinds)}, got {k!r}")
        return self.kinds[k].check(v, where)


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
               "yaw_rad": Num(), "pitch_rad": Num(-0.5, 0.5)}, required=("pos", "size"))

_POS_M = Num(0, lo_open=True)
_BLOCKS = Struct({
    "kind": Str(("blocks",)), "name": Str(), "count": Range(Int(lo=1)),
    "length_m": Range(_POS_M), "width_m": Range(_POS_M), "height_m": Range(Num(0.001, 0.2)),
    "yaw_deg": Range(Num(-360, 360)),
    "region": Struct({"x_m": Range(Num()), "y_m": Range(Num())}, required=("x_m", "y_m")),
    "overlap": Bool(), "min_gap_m": Num(0), "footprint_x_min_m": Num(),
}, required=("kind", "count", "length_m", "width_m", "height_m", "region"))
_RAMP = Struct({
    "kind": Str(("ramp",)), "name": Str(), "start_x_m": Range(Num(0.1)),
    "up_deg": Range(Num(0, 10, lo_open=True)), "up_length_m": Range(_POS_M),
    "top_length_m": Range(_POS_M), "down_deg": Range(Num(0, 10, lo_open=True)),
    "width_m": Range(_POS_M), "thickness_m": Range(Num(0.01, 0.2)),
}, required=("kind", "start_x_m", "up_deg", "up_length_m", "top_length_m", "down_deg"))
_PUSH = Struct({
    "impulse_ns": Range(Num(0)), "direction": Str(tuple(randomize.DIRECTIONS)),
    "direction_deg": Range(Num(-360, 360)), "duration_s": Range(Num(0.001, 2.0)),
    "at": Struct({"time_s": Range(Num(0)), "walking_steps": Vec(2, Int(lo=1)),
                  "event": Str(("liftoff", "touchdown")), "count": Range(Int(lo=1)),
                  "fraction": Range(Num(0, 1))}),
}, required=("impulse_ns", "at"))
_MODEL_ERROR = Struct({
    "link_mass_scale": Range(Num(0.1, 10)), "link_com_offset_m": Range(Num(-0.05, 0.05)),
    "servo_kp": Range(Num(0, lo_open=True)), "servo_kv": Range(Num(0)),
    "servo_backlash_rad": Range(Num(0, 0.2)), "servo_delay_s": Range(Num(0, 0.2)),
    "sensor_bias_n": Range(Num(-5, 5)), "sensor_noise_n": Range(Num(0)),
    "sensor_dropout": Range(Num(0, 0.9)), "sensor_delay_s": Range(Num(0, 0.2)),
    "joint_state_noise_rad": Range(Num(0)), "joint_state_velocity_noise_radps": Range(Num(0)),
    "joint_state_delay_s": Range(Num(0, 0.2)),
})

SCHEMA = Struct({
    "name": Str(),
    "description": Str(),
    "terrain": ListOf(_BOX),
    "random_terrain": ListOf(_Kind({"blocks": _BLOCKS, "ramp": _RAMP})),
    "pushes": ListOf(_PUSH),
    "model_error": _MODEL_ERROR,
    "start": Struct({"xy": Vec(2), "joint_positions": DictOf(Num())}),
    "node_parameters": AnyDict(),
    "command": Struct({"steps": Int(lo=1)}, required=("steps",)),
    "run": Struct({"duration_s": Num(0, lo_open=True), "settle_s": Num(0),
                   "stop_after_steps": Int(lo=1), "stall_s": Num(0, lo_open=True)},
                  required=("duration_s",)),
    "contact": Struct({"solref": Vec(2), "solimp": Vec(5), "friction": Vec(3, Num(0)),
                       "condim": Int(lo=1), "cone": Str(("pyramidal", "elliptic")),
                       "margin": Num(0)}),
    "servo": Struct({"kp": Num(0, lo_open=True), "kv": Num(0), "armature": Num(0),
                     "frictionloss": Num(0), "force_limit": Optional(Num(0, lo_open=True))}),
    "sensors": Struct({"noise_sigma_n": Num(0), "rate_hz": Num(0, lo_open=True)}),
    "imu": Struct({k: Num(0) for k in settings.IMU}),
    "truth": Struct({"step_hold_s": Num(0), "step_min_travel_m": Num(0),
                     "cop_force_fraction": Num(0, 1), "edge_margin_m": Num(0)}),
    "contact_state": Struct({"on_fraction": Num(0, lo_open=True), "off_fraction": Num(0),
                             "min_air_s": Num(0), "min_clearance_m": Num(0),
                             "impact_window_s": Num(0, lo_open=True),
                             "impact_transient_s": Num(0, lo_open=True)}),
    "fall": Struct({"min_base_height_m": Num(), "max_tilt_rad": Num(0, lo_open=True),
                    "stop_after_s": Num(0)}),
    "seed": Int(lo=0),
}, required=("name", "run", "command"))

# groups that override settings.defaults()
SETTINGS_GROUPS = ("contact", "servo", "sensors", "contact_state", "fall", "imu", "truth")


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
    random_terrain: list = dataclasses.field(default_factory=list)   # the families, as given
    pushes_spec: list = dataclasses.field(default_factory=list)      # as given
    pushes: list = dataclasses.field(default_factory=list)           # expanded (randomize.py)
    model_error: dict = dataclasses.field(default_factory=dict)      # as given; drawn in sim.py
    stall_s: float | None = None
    raw: dict = dataclasses.field(default_factory=dict)              # the file's mapping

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


def _check_pushes(pushes: list, source: str):
    for i, p in enumerate(pushes):
        where = f"{source}: pushes[{i}]"
        if ("direction" in p) == ("direction_deg" in p):
            raise ScenarioError(f"{where}: give exactly one of direction, direction_deg")
        at = p["at"]
        kinds = [k for k in ("time_s", "walking_steps", "event") if k in at]
        if len(kinds) != 1:
            raise ScenarioError(f"{where}.at: give exactly one of time_s, walking_steps, event "
                                f"(got {kinds or 'none'})")
        if kinds[0] != "event" and ({"count", "fraction"} & set(at)):
            raise ScenarioError(f"{where}.at: count and fraction go with event only")
        if kinds[0] == "walking_steps" and at["walking_steps"][0] > at["walking_steps"][1]:
            raise ScenarioError(f"{where}.at.walking_steps: first step after the last")


def set_value(raw: dict, assignment: str) -> dict:
    """Apply one `KEY=VALUE` (dotted key, `[i]` for list items, VALUE parsed as YAML) to a
    copy of a scenario mapping, e.g. `pushes[0].impulse_ns=0.8`, `command.steps=6`,
    `node_parameters.gait.swing_height=0.03` (the rest of a node_parameters key is one dotted
    parameter name)."""
    import copy
    import re
    if "=" not in assignment:
        raise ScenarioError(f"--set {assignment!r}: expected KEY=VALUE")
    key, text = assignment.split("=", 1)
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(f"--set {key}: value is not valid YAML: {exc}") from None
    out = copy.deepcopy(raw)
    if key.startswith("node_parameters."):
        out.setdefault("node_parameters", {})
        if not isinstance(out["node_parameters"], dict):
            raise ScenarioError(f"--set {key}: node_parameters is not a mapping")
        out["node_parameters"][key[len("node_parameters."):]] = value
        return out
    parts = []
    for part in key.split("."):
        m = re.fullmatch(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)", part)
        if not m:
            raise ScenarioError(f"--set {key}: cannot parse {part!r}")
        parts.append(m.group(1))
        parts.extend(int(x) for x in re.findall(r"\[(\d+)\]", m.group(2)))
    cur = out
    for i, p in enumerate(parts[:-1]):
        nxt = parts[i + 1]
        if isinstance(p, int):
            if not isinstance(cur, list) or p >= len(cur):
                raise ScenarioError(f"--set {key}: no item [{p}]")
            cur = cur[p]
            continue
        if not isinstance(cur, dict):
            raise ScenarioError(f"--set {key}: '{p}' is not inside a mapping")
        if p not in cur or cur[p] is None:
            cur[p] = [] if isinstance(nxt, int) else {}
        cur = cur[p]
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(cur, list) or last >= len(cur):
            raise ScenarioError(f"--set {key}: no item [{last}]")
    elif not isinstance(cur, dict):
        raise ScenarioError(f"--set {key}: '{last}' is not inside a mapping")
    cur[last] = value
    return out


def from_dict(raw, source: str = "<dict>", seed: int | None = None) -> Scenario:
    """Validate `raw` and expand its random parts with `seed` (default: the file's `seed`)."""
    try:
        v = SCHEMA.check(raw, "")
    except ScenarioError as exc:
        raise ScenarioError(f"{source}: {exc}") from None
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ScenarioError(f"{source}: seed: must be an integer >= 0, got {seed!r}")
        v["seed"] = seed
    seed = v.get("seed", 0)
    _check_pushes(v.get("pushes", []), source)
    margin = v.get("contact", {}).get("margin", settings.CONTACT["margin"])
    try:
        generated = randomize.expand_terrain(v.get("random_terrain", []), seed, margin)
    except randomize.RandomizeError as exc:
        raise ScenarioError(f"{source}: {exc} (seed {seed})") from None
    v["terrain"] = v.get("terrain", []) + generated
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
    eff = nodeparams.effective(node_params)
    walk = {"start_s": float(eff["gait.start_duration"]), "ts": float(eff["gait.single_support_duration"]),
            "td": float(eff["gait.double_support_duration"])}
    pushes = randomize.expand_pushes(v.get("pushes", []), seed, walk)
    return Scenario(
        name=v["name"], path=None, description=v.get("description", ""),
        terrain=v.get("terrain", []), start_xy=tuple(start.get("xy", (0.0, 0.0))),
        start_joints=start.get("joint_positions", {}), node_parameters=node_params,
        command=v.get("command", {}), duration_s=run["duration_s"],
        settle_s=run.get("settle_s", 1.0), stop_after_steps=run.get("stop_after_steps"),
        overrides={g: v[g] for g in SETTINGS_GROUPS if g in v}, seed=seed,
        random_terrain=v.get("random_terrain", []), pushes_spec=v.get("pushes", []),
        pushes=pushes, model_error=v.get("model_error", {}), stall_s=run.get("stall_s"),
        raw=raw)


def available(directory: Path = SCENARIO_DIR) -> list[str]:
    return sorted(p.stem for p in Path(directory).glob("*.yaml"))


def load_file(path: str | Path, seed: int | None = None, sets=()) -> Scenario:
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
    for a in sets:
        try:
            raw = set_value(raw, a)
        except ScenarioError as exc:
            raise ScenarioError(f"{path}: {exc}") from None
    sc = from_dict(raw, str(path) + (f" (with --set {', '.join(sets)})" if sets else ""), seed)
    if sc.name != path.stem:
        raise ScenarioError(f"{path}: name: '{sc.name}' does not match the file name '{path.stem}'")
    sc.path = path
    return sc


def load(name_or_path: str, directory: Path = SCENARIO_DIR, seed: int | None = None,
         sets=()) -> Scenario:
    """A scenario by name (tests/sim/scenarios/NAME.yaml) or by path to a .yaml file; `seed`
    replaces the file's seed (its random terrain, pushes and model error are drawn from it),
    `sets` are KEY=VALUE assignments applied to the file's mapping first (set_value)."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return load_file(p, seed, sets)
    candidate = Path(directory) / f"{name_or_path}.yaml"
    if not candidate.exists():
        raise ScenarioError(f"unknown scenario '{name_or_path}' (no {candidate}); available: "
                            f"{', '.join(available(directory)) or 'none'}")
    return load_file(candidate, seed, sets)
