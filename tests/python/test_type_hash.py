"""The Rust type hashes and schema texts against the ROS 2 wheels and rosidl itself.

- Standard types: the hash in share/<pkg>/msg/<Type>.json ("type_hashes") that the wheels
  install, i.e. what rclpy's generated code reports, and the .msg text installed next to it.
- pta_walker_msgs: the hash rosidl's own generator computes (msg -> idl with rosidl_adapter,
  then rosidl_generator_type_description), and the one rosbags computes.
"""

import json
from pathlib import Path

from bag_helpers import REPO, ros_share, rust_types  # noqa: F401 (fixtures)

CUSTOM = ["pta_walker_msgs/msg/FootPressure", "pta_walker_msgs/msg/WalkState"]


def standard_types(rust_types):
    return [t for t in rust_types if not t.startswith("pta_walker_msgs/")]


def test_standard_hashes_match_installed_type_descriptions(rust_types, ros_share):
    checked = 0
    for ty in standard_types(rust_types):
        pkg, _, name = ty.split("/")
        desc = json.loads((ros_share / pkg / "msg" / f"{name}.json").read_text())
        expected = {h["type_name"]: h["hash_string"] for h in desc["type_hashes"]}
        assert rust_types[ty]["type_hash"] == expected[ty], ty
        # The hashes of the referenced types too.
        for ref, h in expected.items():
            if ref in rust_types:
                assert rust_types[ref]["type_hash"] == h, ref
        checked += 1
    assert checked == 32


def test_standard_msg_texts_are_the_installed_files(rust_types, ros_share):
    for ty in standard_types(rust_types):
        pkg, _, name = ty.split("/")
        assert rust_types[ty]["msg"] == (ros_share / pkg / "msg" / f"{name}.msg").read_text(), ty


def test_custom_msg_texts_are_the_package_files(rust_types):
    for ty in CUSTOM:
        name = ty.split("/")[-1]
        assert rust_types[ty]["msg"] == (REPO / "msg" / "msg" / f"{name}.msg").read_text()


def rosidl_hashes(tmp_path: Path, share: Path) -> dict:
    """Run rosidl's msg->idl conversion and type-description generator on msg/msg/*.msg."""
    from rosidl_adapter.msg import convert_msg_to_idl
    from rosidl_generator_type_description import generate_type_hash

    pkg_dir = tmp_path / "pta_walker_msgs"
    (pkg_dir / "msg").mkdir(parents=True)
    idl_tuples = []
    for ty in CUSTOM:
        name = ty.split("/")[-1]
        src = pkg_dir / "msg" / f"{name}.msg"
        src.write_text((REPO / "msg" / "msg" / f"{name}.msg").read_text())
        convert_msg_to_idl(pkg_dir, "pta_walker_msgs", Path("msg") / f"{name}.msg", pkg_dir / "msg")
        idl_tuples.append(f"{pkg_dir}:msg/{name}.idl")
    out = tmp_path / "out"
    args = {
        "package_name": "pta_walker_msgs",
        "output_dir": str(out),
        "idl_tuples": idl_tuples,
        "include_paths": [
            f"{p}:{share / p}" for p in ("std_msgs", "builtin_interfaces", "geometry_msgs")
        ],
    }
    args_file = tmp_path / "args.json"
    args_file.write_text(json.dumps(args))
    hashes = {}
    for f in generate_type_hash(str(args_file)):
        d = json.loads(Path(f).read_text())
        hashes[d["type_hashes"][0]["type_name"]] = d["type_hashes"][0]["hash_string"]
    return hashes


def test_custom_hashes_match_rosidl_generator(rust_types, ros_share, tmp_path):
    expected = rosidl_hashes(tmp_path, ros_share)
    for ty in CUSTOM:
        assert rust_types[ty]["type_hash"] == expected[ty], ty


def test_all_hashes_match_rosbags(rust_types):
    from rosbags import typesys

    store = typesys.get_typestore(typesys.Stores.ROS2_KILTED)
    for ty in CUSTOM:
        name = ty.split("/")[-1]
        text = (REPO / "msg" / "msg" / f"{name}.msg").read_text()
        store.register(typesys.get_types_from_msg(text, ty))
    for ty, entry in rust_types.items():
        assert entry["type_hash"] == store.hash_rihs01(ty), ty
