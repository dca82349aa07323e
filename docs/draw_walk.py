"""Draw a recorded walk from the bag's own topics: the robot from `robot_description` (the URDF
the node published) placed by `/tf` (odom -> base_link) with the joints of `joint_states` (or,
without them, the first point of each `joint_trajectory` window), and the footsteps, support
polygons, ZMPs and hip path of `~/markers`.

  .venv/bin/python docs/draw_walk.py BAG_DIR_OR_MCAP --out docs/img/walk_bag.png [--poses 7]

Needs only the venv's mcap, mcap_ros2, numpy and matplotlib (and tests/sim/ptasim/urdf_info.py
to read the URDF).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "sim"))
from ptasim import urdf_info  # noqa: E402


def ns(stamp) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def read(mcap: Path) -> dict:
    import mcap.reader as mcap_reader
    import mcap_ros2.decoder as mcap_ros2_decoder
    out: dict = {}
    with open(mcap, "rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out


def quat_matrix(x, y, z, w) -> np.ndarray:
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def axis_rotation(axis, q) -> np.ndarray:
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    R = np.eye(4)
    R[:3, :3] = np.eye(3) + np.sin(q) * k + (1 - np.cos(q)) * (k @ k)
    return R


def link_frames(info: urdf_info.UrdfInfo, base: np.ndarray, q: dict) -> dict:
    """Every link's 4x4 pose in odom for the base pose and joint positions `q` (name -> rad)."""
    frames = {info.root_link(): base}
    pending = list(info.joints)
    while pending:
        rest = []
        for j in pending:
            if j.parent not in frames:
                rest.append(j)
                continue
            T = frames[j.parent] @ urdf_info._pose(j.xyz, j.rpy)
            if j.type in ("revolute", "continuous"):
                T = T @ axis_rotation(j.axis, q.get(j.name, 0.0))
            frames[j.child] = T
        if len(rest) == len(pending):
            break
        pending = rest
    return frames


def main(argv=None) -> int:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bag", type=Path)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--poses", type=int, default=7, help="robot poses drawn in the side view")
    a = ap.parse_args(argv)
    mcap = a.bag if a.bag.suffix == ".mcap" else next(a.bag.glob("*.mcap"))
    msgs = read(mcap)
    (_, desc), = msgs["/robot_description"][:1]
    with tempfile.NamedTemporaryFile("w", suffix=".urdf") as f:
        f.write(desc.data)
        f.flush()
        info = urdf_info.load(f.name)
    base = {}
    for _, m in msgs["/tf"]:
        for t in m.transforms:
            if t.child_frame_id == info.root_link():
                tr, r = t.transform.translation, t.transform.rotation
                T = np.eye(4)
                T[:3, :3] = quat_matrix(r.x, r.y, r.z, r.w)
                T[:3, 3] = (tr.x, tr.y, tr.z)
                base[ns(t.header.stamp)] = T
    joints = {}
    if msgs.get("/joint_states"):
        for _, m in msgs["/joint_states"]:
            joints[ns(m.header.stamp)] = dict(zip(m.name, m.position))
        source = "joint_states"
    else:
        for _, m in msgs["/joint_trajectory"]:
            if m.points:
                joints[ns(m.header.stamp)] = dict(zip(m.joint_names, m.points[0].positions))
        source = "joint_trajectory"
    markers = [m for _, m in msgs.get("/pta_walker/markers", [])]

    fig, (top, side) = plt.subplots(2, 1, figsize=(13, 5.6), height_ratios=(1.1, 1))
    colours = {"l": "tab:blue", "r": "tab:red"}
    # footsteps (every foothold the arrays planned), support polygons, ZMPs, hip path
    feet = {}
    zmp_meas, zmp_model = [], []
    for k, arr in enumerate(markers):
        for m in arr.markers:
            if m.action != 0:
                continue
            if m.ns == "footsteps":
                p = m.pose.position
                feet[(round(p.x, 4), round(p.y, 4))] = (m.scale.x, m.scale.y, m.color)
            elif m.ns == "zmp_measured":
                zmp_meas.append((m.pose.position.x, m.pose.position.y))
            elif m.ns == "zmp_model":
                zmp_model.append((m.pose.position.x, m.pose.position.y))
            elif m.ns == "support_polygon" and k % 3 == 0:
                xs, ys = [p.x for p in m.points], [p.y for p in m.points]
                top.plot(xs, ys, color="tab:green", lw=0.6, alpha=0.6)
    for (x, y), (sx, sy, c) in feet.items():
        top.add_patch(Rectangle((x - sx / 2, y - sy / 2), sx, sy, facecolor=(c.r, c.g, c.b, 0.25),
                                edgecolor=(c.r, c.g, c.b, 0.9), lw=1.0))
    if markers:
        walked = [m for m in markers[-1].markers if m.ns == "hip_path" and m.id == 1]
        if walked:
            top.plot([p.x for p in walked[0].points], [p.y for p in walked[0].points],
                     color="0.35", lw=1.2, label="hip target (~/markers hip_path)")
    b = np.array([T[:3, 3] for _, T in sorted(base.items())])
    if len(b):
        top.plot(b[:, 0], b[:, 1], "--", color="tab:purple", lw=1.0,
                 label="base_link on /tf (legged odometry)")
    if zmp_model:
        z = np.array(zmp_model)
        top.plot(z[:, 0], z[:, 1], ".", color="tab:blue", ms=2, label="model ZMP")
    if zmp_meas:
        z = np.array(zmp_meas)
        top.plot(z[:, 0], z[:, 1], ".", color="k", ms=2.5, label="measured ZMP")
    top.plot([], [], color="tab:green", lw=0.6, label="support polygon (every 3rd array)")
    top.set_aspect("equal")
    top.set_xlabel("x in odom [m]")
    top.set_ylabel("y [m]")
    top.set_title("top view: footsteps (blue left, red right), support polygons, ZMP")
    top.legend(loc="upper center", bbox_to_anchor=(0.5, -0.28), fontsize=7, ncols=5, frameon=False)

    # side view: the robot at a few instants, from robot_description + /tf + joints
    stamps = sorted(set(base) & set(joints))
    if not stamps:
        stamps = sorted(base)
    picks = [stamps[int(i)] for i in np.linspace(0, len(stamps) - 1, a.poses)] if stamps else []
    for i, s in enumerate(picks):
        frames = link_frames(info, base[s], joints.get(s, {}))
        shade = 0.35 + 0.65 * i / max(1, len(picks) - 1)
        for j in info.joints:
            if j.child not in frames or j.parent not in frames:
                continue
            p, c = frames[j.parent][:3, 3], frames[j.child][:3, 3]
            col = colours.get(j.child[:1], "0.2")
            side.plot([p[0], c[0]], [p[2], c[2]], color=col, lw=1.6, alpha=shade)
        side.plot(*base[s][[0, 2], 3], "o", color="k", ms=3, alpha=shade)
        side.annotate(f"{(s - stamps[0]) * 1e-9:.0f} s", base[s][[0, 2], 3] + [0, 0.012],
                      ha="center", fontsize=7)
    for (x, y), (sx, sy, c) in feet.items():
        side.plot([x - sx / 2, x + sx / 2], [0, 0], color=(c.r, c.g, c.b, 0.8), lw=3)
    side.set_aspect("equal")
    side.set_xlabel("x in odom [m]")
    side.set_ylabel("z [m]")
    side.set_title(f"side view: the URDF on robot_description, base_link from /tf, joints from "
                   f"{source}")
    fig.suptitle(f"{mcap.parent.name}: drawn from the bag's /tf, robot_description and ~/markers")
    fig.tight_layout()
    a.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out} ({len(markers)} marker arrays, {len(base)} transforms, "
          f"{len(picks)} poses)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
