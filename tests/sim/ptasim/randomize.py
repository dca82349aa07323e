"""Seeded random worlds: terrain, pushes and model error expanded from a scenario's seed.

Everything here is a pure function of (the validated scenario keys, the seed): the same seed
gives the same world, on any machine. Each kind of randomness draws from its own stream,
`numpy.random.default_rng([seed, STREAM_x, index])`, so adding a push to a scenario does not
move its blocks, and the n-th terrain family does not depend on the ones before it.

Value forms (scenario files): a number is used as is; `[lo, hi]` is drawn uniformly from that
interval (integers: every integer from lo to hi inclusive equally likely), once per item it
applies to (per block, per link, per joint, per sensor).

Terrain (`random_terrain:`, a list; each entry expands to boxes appended to `terrain:`):

    - kind: blocks             # rectangular blocks standing on the floor
      name: b                  # prefix of the box names (b0, b1, ...)
      count: [4, 8]
      length_m: 0.10           # x size before the yaw
      width_m: 0.08            # y size before the yaw
      height_m: 0.02           # top above the floor (e.g. [0.003, 0.008] for rough plates)
      yaw_deg: [-180, 180]
      region: {x_m: [0.15, 0.80], y_m: [-0.15, 0.15]}    # where the block centres fall
      overlap: true            # false: blocks are redrawn until their footprints are at
      min_gap_m: 0.0           #   least min_gap_m apart (error after 1000 draws per block)
      footprint_x_min_m: 0.08  # a block is redrawn while any corner of it is behind this x
                               # (keeps the start position clear: toes at x = 0.05)

  Each block is a box whose top face is height_m above the floor and which reaches
  `BURY_M` below it (the part below the floor is inside the floor and never touched): so a
  3 mm plate is still a box larger than twice the ground's contact skin (model.py).
  Overlapping blocks form one surface at the higher top.

    - kind: ramp               # up slope, level top, down slope, across the walking direction
      name: ramp
      start_x_m: [0.15, 0.25]  # where the up slope leaves the floor
      up_deg: [3, 5]           # slope of the way up (> 0)
      up_length_m: 0.30        # horizontal length of the up slope
      top_length_m: 0.25       # level top
      down_deg: [3, 5]         # slope of the way down (> 0); it ends on the floor
      width_m: 1.0
      thickness_m: 0.03        # of the slope boxes (under their top faces)

  The slopes are pitched boxes whose top faces meet the floor exactly at their low edges; each
  is `model`'s contact margin longer at its high end so that the 3 mm rounding of the box
  edges leaves no groove at the kink (a bump of at most margin x sin(slope), 0.26 mm at 5 deg).

Pushes and model error: see `expand_pushes` and `expand_model_error`.
"""

from __future__ import annotations

import math

import numpy as np

BURY_M = 0.01                   # generated boxes reach this far below the floor
STREAM_TERRAIN, STREAM_PUSH, STREAM_MODEL = 1, 2, 3
STREAM_SENSOR_BIAS, STREAM_IMU, STREAM_NOISE = 4, 5, 6
MAX_DRAWS = 1000


class RandomizeError(ValueError):
    """Raised with the key path (the scenario loader prefixes the file)."""


def rng(seed: int, stream: int, index: int = 0) -> np.random.Generator:
    return np.random.default_rng([int(seed), int(stream), int(index)])


def draw(r: np.random.Generator, v, integer: bool = False):
    """A number as is, or a uniform draw from [lo, hi]."""
    if isinstance(v, (list, tuple)):
        lo, hi = v
        if integer:
            return int(r.integers(int(lo), int(hi) + 1))
        return float(lo) if lo == hi else float(r.uniform(lo, hi))
    return int(v) if integer else float(v)


def _rect(cx, cy, hx, hy, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    return [(cx + c * x - s * y, cy + s * x + c * y) for x, y in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))]


def _separated(a, b, gap) -> bool:
    """True if the convex polygons a and b are at least `gap` apart along some edge normal
    (separating-axis test; with gap > 0 a sufficient, slightly conservative check)."""
    for poly in (a, b):
        n = len(poly)
        for i in range(n):
            (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
            nx, ny = y2 - y1, x1 - x2
            ln = math.hypot(nx, ny)
            nx, ny = nx / ln, ny / ln
            pa = [nx * x + ny * y for x, y in a]
            pb = [nx * x + ny * y for x, y in b]
            if min(pb) - max(pa) >= gap or min(pa) - max(pb) >= gap:
                return True
    return False


def blocks(spec: dict, r: np.random.Generator, where: str) -> list[dict]:
    name = spec.get("name", "block")
    n = draw(r, spec["count"], integer=True)
    reg = spec["region"]
    overlap = spec.get("overlap", True)
    gap = spec.get("min_gap_m", 0.0)
    xmin = spec.get("footprint_x_min_m")
    out, polys = [], []
    for i in range(n):
        for _ in range(MAX_DRAWS):
            lx = draw(r, spec["length_m"])
            wy = draw(r, spec["width_m"])
            h = draw(r, spec["height_m"])
            yaw = math.radians(draw(r, spec.get("yaw_deg", 0.0)))
            cx = draw(r, reg["x_m"])
            cy = draw(r, reg["y_m"])
            poly = _rect(cx, cy, lx / 2, wy / 2, yaw)
            if xmin is not None and min(x for x, _ in poly) < xmin:
                continue
            if overlap or all(_separated(poly, p, gap) for p in polys):
                break
        else:
            raise RandomizeError(f"{where}: cannot place block {i + 1} of {n} in the region "
                                 f"(overlap {overlap}, min_gap_m {gap}, footprint_x_min_m "
                                 f"{xmin}) after {MAX_DRAWS} draws")
        polys.append(poly)
        out.append({"name": f"{name}{i}", "pos": [cx, cy, (h - BURY_M) / 2],
                    "size": [lx, wy, h + BURY_M], "yaw_rad": yaw,
                    "top_z_m": h, "generated_by": where})
    return out


def ramp(spec: dict, r: np.random.Generator, where: str, margin: float) -> list[dict]:
    name = spec.get("name", "ramp")
    x0 = draw(r, spec["start_x_m"])
    up = math.radians(draw(r, spec["up_deg"]))
    lu = draw(r, spec["up_length_m"])
    lt = draw(r, spec["top_length_m"])
    dn = math.radians(draw(r, spec["down_deg"]))
    width = draw(r, spec.get("width_m", 1.0))
    t = draw(r, spec.get("thickness_m", 0.03))
    h = lu * math.tan(up)
    ld = h / math.tan(dn)                                 # the way down ends on the floor
    x1, x2 = x0 + lu, x0 + lu + lt
    x3 = x2 + ld

    def slope(xa, za, xb, zb, extend_at_b):
        # top face from (xa, za) to (xb, zb) (+ `margin` along the slope at the high end)
        ln = math.hypot(xb - xa, zb - za)
        ux, uz = (xb - xa) / ln, (zb - za) / ln
        if extend_at_b:
            xb, zb = xb + ux * margin, zb + uz * margin
        else:
            xa, za = xa - ux * margin, za - uz * margin
        ln = math.hypot(xb - xa, zb - za)
        nx, nz = -uz, ux                                  # upward normal of the top face
        cx, cz = (xa + xb) / 2 - nx * t / 2, (za + zb) / 2 - nz * t / 2
        pitch = -math.atan2(zb - za, xb - xa)             # rotation about y: -slope
        return cx, cz, ln, pitch

    boxes = []
    cx, cz, ln, pitch = slope(x0, 0.0, x1, h, True)
    boxes.append({"name": f"{name}_up", "pos": [cx, 0.0, cz], "size": [ln, width, t],
                  "yaw_rad": 0.0, "pitch_rad": pitch, "slope_deg": math.degrees(up),
                  "generated_by": where})
    boxes.append({"name": f"{name}_top", "pos": [(x1 + x2) / 2, 0.0, (h - BURY_M) / 2],
                  "size": [lt, width, h + BURY_M], "yaw_rad": 0.0, "top_z_m": h,
                  "generated_by": where})
    cx, cz, ln, pitch = slope(x2, h, x3, 0.0, False)
    boxes.append({"name": f"{name}_down", "pos": [cx, 0.0, cz], "size": [ln, width, t],
                  "yaw_rad": 0.0, "pitch_rad": pitch, "slope_deg": -math.degrees(dn),
                  "generated_by": where})
    boxes[0]["ramp"] = {"start_x_m": x0, "top_start_x_m": x1, "top_end_x_m": x2, "end_x_m": x3,
                        "height_m": h, "up_deg": math.degrees(up), "down_deg": math.degrees(dn)}
    return boxes


def expand_terrain(families: list[dict], seed: int, margin: float) -> list[dict]:
    out = []
    for i, fam in enumerate(families):
        where = f"random_terrain[{i}]"
        r = rng(seed, STREAM_TERRAIN, i)
        if fam["kind"] == "blocks":
            out.extend(blocks(fam, r, where))
        elif fam["kind"] == "ramp":
            out.extend(ramp(fam, r, where, margin))
        else:                                   # the schema allows only the kinds above
            raise RandomizeError(f"{where}.kind: unknown kind {fam['kind']!r}")
    return out


DIRECTIONS = {"forward": 0.0, "left": 90.0, "backward": 180.0, "right": -90.0}


def expand_pushes(pushes: list[dict], seed: int, walk: dict) -> list[dict]:
    """Pushes with every range drawn. `walk` gives the nominal gait timing from the node's
    parameters: start_s (start_duration), ts, td. Each push becomes

        {impulse_ns, direction_deg (0 = the robot's forward, 90 = its left, in the heading
         frame at the push's start), duration_s, force_n = impulse / duration,
         trigger: {"time_s": t} | {"event": "liftoff"|"touchdown", "count": n, "fraction": f}}

    `at: {time_s: T}` is T s after the end of settling (the node's first tick);
    `at: {walking_steps: [a, b]}` is uniform over the nominal time of steps a..b (the single
    support of step a begins start_s + (a - 1)(ts + td) after the first tick; step b's double
    support ends b (ts + td) later than that of step 0): a random gait phase;
    `at: {event: liftoff, count: n, fraction: f}` is f x Ts after the n-th time a foot unloads
    (the simulator's contact state: a foot lifting off), `event: touchdown` f x Td after the
    n-th counted touchdown: a chosen gait phase."""
    out = []
    for i, p in enumerate(pushes):
        r = rng(seed, STREAM_PUSH, i)
        J = draw(r, p["impulse_ns"])
        if "direction" in p:
            ddeg = DIRECTIONS[p["direction"]]
        else:
            ddeg = draw(r, p["direction_deg"])
        dur = draw(r, p.get("duration_s", 0.1))
        at = p["at"]
        if "time_s" in at:
            trig = {"time_s": draw(r, at["time_s"])}
        elif "walking_steps" in at:
            a, b = at["walking_steps"]
            T = walk["ts"] + walk["td"]
            lo = walk["start_s"] + (a - 1) * T
            hi = walk["start_s"] + b * T
            trig = {"time_s": float(r.uniform(lo, hi)), "walking_steps": [a, b],
                    "window_s": [lo, hi]}
        else:
            trig = {"event": at["event"], "count": draw(r, at.get("count", 1), integer=True),
                    "fraction": draw(r, at.get("fraction", 0.5))}
            trig["delay_s"] = trig["fraction"] * (walk["ts"] if at["event"] == "liftoff" else walk["td"])
        out.append({"index": i, "impulse_ns": J, "direction_deg": ddeg,
                    "direction": p.get("direction"), "duration_s": dur, "force_n": J / dur,
                    "trigger": trig})
    return out


def expand_model_error(me: dict, seed: int, links: list[str], joints: list[str],
                       sensor_names: list[str]) -> dict:
    """Per-item draws of the model error (`model_error:` of a scenario). Returns

        {"link_mass_scale": {link: s}, "link_com_offset_m": {link: [dx, dy, dz]},
         "servo_kp": {joint: kp}, "servo_kv": {joint: kv}, "servo_backlash_rad": {joint: b},
         "servo_delay_s": d, "sensor_bias_n": {sensor: b}, "sensor_noise_n": s,
         "sensor_dropout": p, "sensor_delay_s": d, "joint_state_noise_rad": s,
         "joint_state_velocity_noise_radps": s, "joint_state_delay_s": d}

    with only the keys the scenario gives. Links: those with mass; a range of link_com_offset_m
    or sensor_bias_n given as one number a means uniform in [-a, a] for each link axis / sensor.
    Each key draws from its own stream, in a fixed order of the items."""
    out = {}
    for k in sorted(me):
        r = rng(seed, STREAM_MODEL, hash_key(k))
        v = me[k]
        if k == "link_mass_scale":
            out[k] = {ln: draw(r, v) for ln in links}
        elif k == "link_com_offset_m":
            a = [-v, v] if not isinstance(v, list) else v
            out[k] = {ln: [draw(r, a) for _ in range(3)] for ln in links}
        elif k in ("servo_kp", "servo_kv", "servo_backlash_rad"):
            out[k] = {j: draw(r, v) for j in joints}
        elif k == "sensor_bias_n":
            a = [-v, v] if not isinstance(v, list) else v
            out[k] = {s: draw(r, a) for s in sensor_names}
        else:
            out[k] = draw(r, v)
    return out


def hash_key(k: str) -> int:
    """A stable small integer per key name (Python's hash() is salted per process)."""
    return sum((i + 1) * ord(c) for i, c in enumerate(k)) % 9973
