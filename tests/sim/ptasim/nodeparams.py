"""The pta_walker node's parameters as a scenario sets them.

A scenario's `node_parameters:` overrides the node's defaults, which live in
params/dany_walker.yaml (ROS 2 parameter-file form, `pta_walker: ros__parameters:`). Keys are
dotted parameter names (`gait.single_support_duration: 5.0`) or the same nested
(`gait: {single_support_duration: 5.0}`). They are checked against that file: an unknown name
(with the closest known names suggested) or a value of another type is a scenario error, so a
typo cannot silently leave a default in force.

The runner, not the scenario, sets what it controls itself: `use_sim_time`,
`command.walk_on_start` and `command.steps` (from the scenario's `command.steps`).

`write_params_file()` writes the overrides as a ROS 2 parameter file under `/**:` (applies to
the node whatever its name), usable as `pta_walker plan --params F` and as
`pta_walker --ros-args --params-file F`.
"""

from __future__ import annotations

import difflib
import math
from functools import lru_cache
from pathlib import Path

import yaml

REPO_ROOT = Path(__file__).resolve().parents[3]
DEFAULT_PARAMS_FILE = REPO_ROOT / "params" / "dany_walker.yaml"
NODE_NAME = "pta_walker"

# Set by the runner (run_scenario / rosnode.py) from the scenario's `command`, never by
# `node_parameters`.
RESERVED = {
    "use_sim_time": "the simulator always runs the node on sim time",
    "command.walk_on_start": "the simulator starts the walk itself",
    "command.steps": "set it with the scenario's `command: {steps: N}`",
}


class NodeParamError(ValueError):
    pass


def flatten(d: dict, prefix: str = "") -> dict:
    """Nested mappings -> dotted names (a key may itself be dotted)."""
    out = {}
    for k, v in d.items():
        if not isinstance(k, str):
            raise NodeParamError(f"{prefix or '<top>'}: keys must be strings, got {k!r}")
        name = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            if not v:
                raise NodeParamError(f"{name}: empty mapping")
            out.update(flatten(v, name))
        else:
            if name in out:
                raise NodeParamError(f"{name}: given twice")
            out[name] = v
    return out


def nest(flat: dict) -> dict:
    """Dotted names -> nested mappings."""
    out: dict = {}
    for name, v in flat.items():
        parts = name.split(".")
        cur = out
        for p in parts[:-1]:
            cur = cur.setdefault(p, {})
            if not isinstance(cur, dict):
                raise NodeParamError(f"{name}: '{p}' is both a value and a group")
        cur[parts[-1]] = v
    return out


@lru_cache(maxsize=4)
def _defaults_cached(path: str) -> dict:
    p = Path(path)
    try:
        raw = yaml.safe_load(p.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise NodeParamError(f"{p}: cannot read the node's parameter file: {exc}") from None
    try:
        params = raw[NODE_NAME]["ros__parameters"]
    except (TypeError, KeyError):
        raise NodeParamError(f"{p}: no '{NODE_NAME}: ros__parameters:' section") from None
    return flatten(params)


def defaults(path: Path = DEFAULT_PARAMS_FILE) -> dict:
    """Every node parameter and its default value (dotted names)."""
    return dict(_defaults_cached(str(path)))


def _kind(v) -> str:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, int):
        return "integer"
    if isinstance(v, float):
        return "double"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list):
        return "list"
    return type(v).__name__


def check(node_parameters: dict, path: Path = DEFAULT_PARAMS_FILE) -> dict:
    """Validated overrides (dotted names, values as the node expects them: an integer given
    for a double parameter becomes a float). Raises NodeParamError naming the key."""
    flat = flatten(node_parameters)
    known = defaults(path)
    out = {}
    for name, v in flat.items():
        if name in RESERVED:
            raise NodeParamError(f"{name}: not settable here ({RESERVED[name]})")
        if name not in known:
            close = difflib.get_close_matches(name, list(known), n=3, cutoff=0.5)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise NodeParamError(f"{name}: not a pta_walker parameter (see {path.name}){hint}")
        want = _kind(known[name])
        got = _kind(v)
        if want == "double" and got == "integer":
            v = float(v)
            got = "double"
        if want != got:
            article = "an" if want[0] in "aeiou" else "a"
            raise NodeParamError(f"{name}: expected {article} {want} like the default "
                                 f"{known[name]!r}, got {v!r}")
        if want == "double" and not math.isfinite(v):
            raise NodeParamError(f"{name}: not finite: {v!r}")
        if want == "list" and known[name] and any(_kind(x) != _kind(known[name][0]) for x in v):
            raise NodeParamError(f"{name}: list items must be {_kind(known[name][0])}s")
        out[name] = v
    return out


def effective(overrides: dict, path: Path = DEFAULT_PARAMS_FILE) -> dict:
    """Defaults with the overrides applied (dotted names)."""
    eff = defaults(path)
    eff.update(overrides)
    return eff


def write_params_file(overrides: dict, out: Path, comment: str = "") -> Path:
    """A ROS 2 parameter file holding only `overrides` (dotted names), under `/**:`."""
    out = Path(out)
    text = "".join(f"# {line}\n" for line in comment.splitlines())
    # `/**: {ros__parameters: {}}` is valid for ROS but an empty mapping is clearer as {}
    body = {"/**": {"ros__parameters": nest(overrides) if overrides else {}}}
    text += yaml.safe_dump(body, sort_keys=True, default_flow_style=False)
    out.write_text(text)
    return out
