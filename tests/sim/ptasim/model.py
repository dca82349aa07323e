"""Builds the MuJoCo model from the URDF alone, plus the world around it.

MuJoCo's own URDF importer reads links, joints, limits, inertias and collision/visual boxes.
This module adds only what a URDF cannot say: a free joint on the root link, the floor and the
scenario's terrain, one position servo per actuated URDF joint, sites at the sole and sensor
frames (kept as bodies: fusestatic off), the contact model and collision filtering.
"""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from . import settings, urdf_info

REPO_ROOT = Path(__file__).resolve().parents[3]
DEFAULT_URDF = REPO_ROOT / "urdf" / "dany_walker.urdf"

FLOOR_NAME = "floor"
IMU_SITE = "imu"
GROUND_GROUP = 2        # floor + terrain render in group 2, robot visuals in 1, robot collision in 0
HIDDEN_GROUP = 3        # the ground's collision geoms (not rendered by default)


class ModelError(ValueError):
    pass


@dataclasses.dataclass
class Foot:
    side: str
    sole_frame: str
    sensor_frames: list[str]
    body: int                   # MuJoCo body id of the link carrying the foot's collision box
    geoms: list[int]            # that link's collision geoms
    sole_site: int
    sensor_sites: list[int]
    box_half: np.ndarray        # half sizes of the sole box (x, y, z)
    box_center_in_sole: np.ndarray  # centre of the sole box in the sole frame
    sensor_xy: np.ndarray       # (3, 2) sensor positions in the sole frame (set after kinematics)


@dataclasses.dataclass
class SimModel:
    model: mujoco.MjModel
    urdf: urdf_info.UrdfInfo
    joint_names: list[str]      # actuated joints, URDF order
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    actuator_ids: np.ndarray
    joint_range: np.ndarray     # (n, 2)
    velocity_limit: np.ndarray  # (n,) from the URDF (nan when absent)
    base_body: int
    free_qpos: int
    free_dof: int
    feet: dict[str, Foot]
    ground_geoms: np.ndarray    # floor + terrain geom ids
    robot_geoms: np.ndarray     # collision geoms of the robot
    excluded_pairs: list[tuple[str, str]]
    total_mass: float
    settings: dict              # the settings actually used (contact, servo, ...)
    terrain: list[dict]
    ground_set: frozenset = frozenset()
    foot_of_geom: dict = dataclasses.field(default_factory=dict)

    @property
    def weight_n(self) -> float:
        return self.total_mass * settings.GRAVITY


def _urdf_text_for_mujoco(path: Path) -> str:
    """The URDF text with MuJoCo compiler options set: keep visual geoms (for rendering) and do
    not fuse fixed links (the sole and sensor frames must survive by name)."""
    try:
        tree = ET.parse(path)
    except (OSError, ET.ParseError) as exc:
        raise ModelError(f"{path}: cannot read URDF: {exc}") from exc
    robot = tree.getroot()
    for mesh in robot.iter("mesh"):
        fn = mesh.get("filename", "")
        if fn.startswith("package://"):
            raise ModelError(f"{path}: mesh '{fn}': MuJoCo cannot resolve package:// paths; "
                             "use paths relative to the URDF")
    ext = robot.find("mujoco")
    if ext is None:
        ext = ET.Element("mujoco")
        robot.insert(0, ext)
    comp = ext.find("compiler")
    if comp is None:
        comp = ET.SubElement(ext, "compiler")
    comp.set("discardvisual", "false")
    comp.set("fusestatic", "false")
    comp.set("meshdir", str(path.parent))
    return ET.tostring(robot, encoding="unicode")


def _add_world(spec: mujoco.MjSpec, terrain: list[dict], margin: float = 0.0):
    spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=512, height=512,
                     rgb1=[0.82, 0.84, 0.86], rgb2=[0.66, 0.69, 0.72])
    spec.add_material(name="floor", textures=["", "grid"], texrepeat=[20, 20], texuniform=True)
    spec.add_material(name="terrain", rgba=[0.62, 0.45, 0.28, 1.0])
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, width=256, height=256,
                     rgb1=[0.55, 0.70, 0.88], rgb2=[0.95, 0.97, 1.0])
    wb = spec.worldbody
    # Ground geoms carry the contact margin, which MuJoCo treats as a skin of that thickness:
    # their collision geoms are built that much smaller (the floor that much lower) so that the
    # contact surfaces are exactly where the scenario puts them. The collision geoms are hidden
    # (group 3); visual twins at the true size (group 2, no collisions) are what renders show.
    def ground(name, gtype, size, pos, euler, material, shrink):
        wb.add_geom(name=name, type=gtype, size=shrink(size), pos=pos if gtype != mujoco.mjtGeom.mjGEOM_PLANE
                    else [pos[0], pos[1], pos[2] - margin], euler=euler, group=HIDDEN_GROUP,
                    rgba=[0.5, 0.5, 0.5, 0.3])
        wb.add_geom(name=f"{name}_visual", type=gtype, size=size, pos=pos, euler=euler,
                    material=material, group=GROUND_GROUP, contype=0, conaffinity=0)

    ground(FLOOR_NAME, mujoco.mjtGeom.mjGEOM_PLANE, [5, 5, 0.05], [0, 0, 0], [0, 0, 0], "floor",
           lambda sz: sz)
    for i, box in enumerate(terrain):
        half = [v / 2.0 for v in box["size"]]
        if min(half) <= margin:
            raise ModelError(f"terrain box {i}: size {box['size']} is not larger than twice the "
                             f"contact margin ({margin} m)")
        ground(box.get("name") or f"terrain_{i}", mujoco.mjtGeom.mjGEOM_BOX, half, list(box["pos"]),
               [0, box.get("pitch_rad", 0.0), box.get("yaw_rad", 0.0)], "terrain",
               lambda sz: [v - margin for v in sz])
    wb.add_light(name="sun", pos=[0, -1, 3], dir=[0, 0.3, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                 diffuse=[0.7, 0.7, 0.7], specular=[0.1, 0.1, 0.1], castshadow=True)
    wb.add_light(name="fill", pos=[1, 1, 2], dir=[-0.3, -0.3, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                 diffuse=[0.3, 0.3, 0.3], castshadow=False)


def _is_collision(g) -> bool:
    return g.contype != 0 or g.conaffinity != 0


def _bracket_exclusions(spec: mujoco.MjSpec, root: str) -> list[tuple[str, str]]:
    """Pairs of bodies with collision geoms that are joined only through bodies without any
    (the URDF's 2 g servo brackets): in the robot they are one servo + bracket assembly whose
    relative motion the joint limits already bound, so their boxes must not collide. MuJoCo
    already filters direct parent/child pairs."""
    has_col = {b.name: any(_is_collision(g) for g in b.geoms) for b in spec.bodies}
    pairs = []
    for b in spec.bodies:
        if not has_col.get(b.name) or b.name == root:
            continue
        parent = b.parent
        direct = True
        while parent is not None and parent.name != "world":
            if has_col.get(parent.name):
                if not direct:
                    pairs.append((parent.name, b.name))
                break
            direct = False
            parent = parent.parent
    return pairs


def build(terrain: list[dict] | None = None, overrides: dict | None = None,
          urdf_path: str | Path = DEFAULT_URDF, fixed_base_height: float | None = None,
          model_error: dict | None = None) -> SimModel:
    """Compile the model. `terrain`: boxes {pos, size (full, m), name?, yaw_rad?, pitch_rad?}
    in the world frame (euler [0, pitch, yaw], MuJoCo's intrinsic xyz). `overrides`:
    {group: {key: value}} over settings.defaults(). `fixed_base_height`: weld the root link to
    the world at that height instead of a free joint (servo tests). `model_error`: the drawn
    model error (randomize.expand_model_error): link_mass_scale {link: s} scales a link's mass
    and inertia, link_com_offset_m {link: [dx, dy, dz]} moves its CoM (link frame), servo_kp /
    servo_kv {joint: gain} replace the servo gains of those joints. Only this simulated robot
    changes; the URDF file does not."""
    model_error = model_error or {}
    urdf_path = Path(urdf_path)
    info = urdf_info.load(urdf_path)
    cfg = settings.defaults()
    for group, vals in (overrides or {}).items():
        if group not in cfg:
            raise ModelError(f"unknown settings group '{group}'")
        for k, v in vals.items():
            if k not in cfg[group]:
                raise ModelError(f"unknown setting '{group}.{k}'")
            cfg[group][k] = v
    terrain = list(terrain or [])

    spec = mujoco.MjSpec.from_string(_urdf_text_for_mujoco(urdf_path))
    spec.modelname = info.name or "robot"
    spec.option.timestep = settings.TIMESTEP_S
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    cone = cfg["contact"]["cone"]
    if cone not in ("pyramidal", "elliptic"):
        raise ModelError(f"contact.cone must be 'pyramidal' or 'elliptic', got '{cone}'")
    spec.option.cone = (mujoco.mjtCone.mjCONE_PYRAMIDAL if cone == "pyramidal"
                        else mujoco.mjtCone.mjCONE_ELLIPTIC)
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.visual.quality.shadowsize = 2048

    root = info.root_link()
    base = spec.body(root)
    if base is None:
        raise ModelError(f"{urdf_path}: root link '{root}' not found in MuJoCo's import")
    if fixed_base_height is None:
        base.add_freejoint(name="base_free")
    else:
        base.pos = [0.0, 0.0, float(fixed_base_height)]

    # Name the imported geoms (MuJoCo's URDF importer leaves them unnamed).
    for b in spec.bodies:
        nv = 0
        for g in b.geoms:
            if _is_collision(g):
                g.name = f"{b.name}_collision"
            else:
                g.name = f"{b.name}_visual{nv}"
                nv += 1

    # Model error of the simulated robot (the URDF and the node's model are unchanged).
    for ln, sc in model_error.get("link_mass_scale", {}).items():
        b = spec.body(ln)
        if b is None:
            raise ModelError(f"model_error.link_mass_scale: '{ln}' is not a link")
        b.mass = b.mass * sc
        b.inertia = [v * sc for v in b.inertia]
        if np.all(np.isfinite(b.fullinertia)):
            b.fullinertia = [v * sc for v in b.fullinertia]
    for ln, off in model_error.get("link_com_offset_m", {}).items():
        b = spec.body(ln)
        if b is None:
            raise ModelError(f"model_error.link_com_offset_m: '{ln}' is not a link")
        b.ipos = [p + o for p, o in zip(b.ipos, off)]

    # An IMU site at the pelvis (the root link's origin and axes) and MuJoCo's own sensors on it.
    base.add_site(name=IMU_SITE, pos=[0, 0, 0], size=[0.003, 0, 0], group=3)
    spec.add_sensor(name="imu_gyro", type=mujoco.mjtSensor.mjSENS_GYRO,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=IMU_SITE)
    spec.add_sensor(name="imu_accel", type=mujoco.mjtSensor.mjSENS_ACCELEROMETER,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=IMU_SITE)
    spec.add_sensor(name="imu_quat", type=mujoco.mjtSensor.mjSENS_FRAMEQUAT,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=IMU_SITE)

    # Sites at every frame the simulator measures at.
    frame_names = []
    for side, feet_cfg in settings.FEET.items():
        frame_names.append(feet_cfg["sole"])
        frame_names.extend(feet_cfg["sensors"])
    for fname in frame_names:
        body = spec.body(fname)
        if body is None:
            raise ModelError(f"{urdf_path}: frame '{fname}' (settings.FEET) is not a link of the URDF")
        is_sensor = "fsr" in fname
        body.add_site(name=fname, pos=[0, 0, 0], size=[0.004 if is_sensor else 0.002, 0, 0],
                      rgba=[0.1, 0.55, 0.9, 1] if is_sensor else [0.9, 0.1, 0.1, 1], group=3)

    _add_world(spec, terrain, float(cfg["contact"]["margin"]))

    # Contact model on every collision geom (robot and ground alike).
    c = cfg["contact"]
    for g in spec.geoms:
        if _is_collision(g):
            g.solref = list(c["solref"])
            g.solimp = list(c["solimp"])
            g.friction = list(c["friction"])
            g.condim = int(c["condim"])
            if g.parent.name == "world":
                g.margin = float(c["margin"])

    excluded = _bracket_exclusions(spec, root)
    for a, b in excluded:
        spec.add_exclude(bodyname1=a, bodyname2=b)

    # Servos.
    s = cfg["servo"]
    joint_names = [j.name for j in info.actuated]
    for j in info.actuated:
        mj = spec.joint(j.name)
        if mj is None:
            raise ModelError(f"{urdf_path}: joint '{j.name}' missing after MuJoCo's import")
        mj.armature = float(s["armature"])
        mj.frictionloss = float(s["frictionloss"])
        limit = s["force_limit"] if s["force_limit"] is not None else j.effort
        if limit is None or limit <= 0:
            raise ModelError(f"{urdf_path}: joint '{j.name}' has no effort limit and "
                             "servo.force_limit is not set")
        act = spec.add_actuator(name=j.name, target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        kp = model_error.get("servo_kp", {}).get(j.name, s["kp"])
        kv = model_error.get("servo_kv", {}).get(j.name, s["kv"])
        act.set_to_position(kp=float(kp), kv=float(kv))
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-float(limit), float(limit)]

    try:
        m = spec.compile()
    except Exception as exc:  # mujoco raises ValueError with the compiler's message
        raise ModelError(f"{urdf_path}: MuJoCo cannot compile the model: {exc}") from exc

    def jid(name):
        return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)

    ids = [jid(n) for n in joint_names]
    free = jid("base_free") if fixed_base_height is None else -1
    base_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, root)

    ground = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_NAME)]
    for i, box in enumerate(terrain):
        ground.append(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, box.get("name") or f"terrain_{i}"))
    robot_geoms = [g for g in range(m.ngeom)
                   if m.geom_bodyid[g] != 0 and (m.geom_contype[g] or m.geom_conaffinity[g])]

    feet = {}
    for side, fc in settings.FEET.items():
        sole_link = fc["sole"]
        foot_link = info.parent_joint(sole_link).parent
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, foot_link)
        geoms = [g for g in robot_geoms if m.geom_bodyid[g] == body]
        if len(geoms) != 1 or m.geom_type[geoms[0]] != mujoco.mjtGeom.mjGEOM_BOX:
            raise ModelError(f"{urdf_path}: link '{foot_link}' (parent of '{sole_link}') must have "
                             f"exactly one collision box, the sole plate; found {len(geoms)} geoms")
        feet[side] = Foot(
            side=side, sole_frame=sole_link, sensor_frames=list(fc["sensors"]), body=body,
            geoms=geoms,
            sole_site=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, sole_link),
            sensor_sites=[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, n) for n in fc["sensors"]],
            box_half=m.geom_size[geoms[0]].copy(),
            box_center_in_sole=np.zeros(3), sensor_xy=np.zeros((3, 2)))

    sm = SimModel(
        model=m, urdf=info, joint_names=joint_names,
        qpos_adr=np.array([m.jnt_qposadr[i] for i in ids]),
        dof_adr=np.array([m.jnt_dofadr[i] for i in ids]),
        actuator_ids=np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in joint_names]),
        joint_range=np.array([m.jnt_range[i] for i in ids]),
        velocity_limit=np.array([j.velocity if j.velocity is not None else np.nan for j in info.actuated]),
        base_body=base_body, free_qpos=int(m.jnt_qposadr[free]) if free >= 0 else -1,
        free_dof=int(m.jnt_dofadr[free]) if free >= 0 else -1,
        feet=feet, ground_geoms=np.array(ground), robot_geoms=np.array(robot_geoms),
        excluded_pairs=excluded, total_mass=float(m.body_subtreemass[base_body]),
        settings=cfg, terrain=terrain)
    sm.ground_set = frozenset(int(g) for g in ground)
    sm.foot_of_geom = {int(g): side for side, f in feet.items() for g in f.geoms}
    _foot_geometry(sm)
    return sm


def _foot_geometry(sm: SimModel):
    """Sensor positions and the sole box in each sole frame, from forward kinematics at q = 0."""
    m = sm.model
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    for foot in sm.feet.values():
        R = d.site_xmat[foot.sole_site].reshape(3, 3)
        o = d.site_xpos[foot.sole_site]
        pts = np.array([R.T @ (d.site_xpos[s] - o) for s in foot.sensor_sites])
        if np.max(np.abs(pts[:, 2])) > 1e-6:
            raise ModelError(f"sensor frames of '{foot.sole_frame}' are not in the sole plane: "
                             f"z = {pts[:, 2]}")
        tri = np.column_stack([pts[:, :2], np.ones(3)])
        if abs(np.linalg.det(tri)) < 1e-9:
            raise ModelError(f"sensor frames of '{foot.sole_frame}' are collinear")
        foot.sensor_xy = pts[:, :2]
        g = foot.geoms[0]
        foot.box_center_in_sole = R.T @ (d.geom_xpos[g] - o)
        bottom = foot.box_center_in_sole[2] - foot.box_half[2]
        if abs(bottom) > 1e-6:
            raise ModelError(f"the collision box of '{foot.sole_frame}'s link has its bottom face "
                             f"{bottom:+.4f} m from the sole frame (expected 0)")


def set_standing(sm: SimModel, d: mujoco.MjData, joints: dict[str, float] | np.ndarray | None = None,
                 xy: tuple[float, float] = (0.0, 0.0), ground_z: float = 0.0, yaw: float = 0.0):
    """Put the robot at rest with the lower sole on the ground at height `ground_z` and the
    midpoint of the two sole frames at `xy`."""
    m = sm.model
    mujoco.mj_resetData(m, d)
    q = np.zeros(len(sm.joint_names))
    if isinstance(joints, dict):
        for name, v in joints.items():
            if name not in sm.joint_names:
                raise ModelError(f"unknown joint '{name}' (joints: {', '.join(sm.joint_names)})")
            q[sm.joint_names.index(name)] = v
    elif joints is not None:
        q = np.asarray(joints, dtype=float)
    d.qpos[sm.qpos_adr] = q
    fq = sm.free_qpos
    if fq < 0:                       # fixed base: nothing to place
        d.ctrl[sm.actuator_ids] = q
        mujoco.mj_forward(m, d)
        return q
    d.qpos[fq:fq + 3] = [0, 0, 1.0]
    d.qpos[fq + 3:fq + 7] = [np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]
    mujoco.mj_kinematics(m, d)
    soles = np.array([d.site_xpos[f.sole_site] for f in sm.feet.values()])
    lowest = np.inf
    for f in sm.feet.values():
        g = f.geoms[0]
        R = d.geom_xmat[g].reshape(3, 3)
        for sx in (-1, 1):
            for sy in (-1, 1):
                for sz in (-1, 1):
                    p = d.geom_xpos[g] + R @ (f.box_half * [sx, sy, sz])
                    lowest = min(lowest, p[2])
    mid = soles.mean(axis=0)
    d.qpos[fq] += xy[0] - mid[0]
    d.qpos[fq + 1] += xy[1] - mid[1]
    d.qpos[fq + 2] += ground_z - lowest
    d.ctrl[sm.actuator_ids] = q
    mujoco.mj_forward(m, d)
    return q
