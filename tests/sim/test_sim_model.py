"""The MuJoCo model is the URDF: masses, joints, limits, frames, collision boxes."""

import mujoco
import numpy as np
import pytest

from ptasim import model, settings, urdf_info

URDF = urdf_info.load(model.DEFAULT_URDF)


@pytest.fixture(scope="module")
def sm():
    return model.build()


def test_total_mass_matches_urdf(sm):
    assert URDF.total_mass > 0
    assert abs(sm.total_mass - URDF.total_mass) / URDF.total_mass < 0.01
    # every link's mass individually (fusestatic off: every link is a body)
    for link, mass in URDF.links.items():
        b = mujoco.mj_name2id(sm.model, mujoco.mjtObj.mjOBJ_BODY, link)
        assert b >= 0, link
        assert sm.model.body_mass[b] == pytest.approx(mass, abs=1e-9), link


def test_free_base_and_timestep(sm):
    m = sm.model
    assert m.opt.timestep == settings.TIMESTEP_S
    assert m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert m.jnt_bodyid[0] == sm.base_body
    assert m.nq == 7 + len(URDF.actuated)


def test_one_servo_per_urdf_joint_with_urdf_limits(sm):
    m = sm.model
    assert sm.joint_names == [j.name for j in URDF.actuated]
    assert m.nu == len(URDF.actuated)
    for j, act, rng in zip(URDF.actuated, sm.actuator_ids, sm.joint_range):
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, act) == j.name
        jid = m.actuator_trnid[act, 0]
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, jid) == j.name
        assert list(m.actuator_forcerange[act]) == pytest.approx([-j.effort, j.effort])
        assert list(rng) == pytest.approx([j.lower, j.upper])
        assert m.actuator_gainprm[act, 0] == settings.SERVO["kp"]
        assert m.actuator_biasprm[act, 2] == -settings.SERVO["kv"]


def test_sites_at_urdf_sensor_frames(sm):
    m = sm.model
    d = mujoco.MjData(m)
    q = np.random.default_rng(0).uniform(-0.3, 0.3, len(sm.joint_names))
    q = np.clip(q, sm.joint_range[:, 0], sm.joint_range[:, 1])
    d.qpos[sm.qpos_adr] = q
    mujoco.mj_kinematics(m, d)
    for foot in sm.feet.values():
        R = d.site_xmat[foot.sole_site].reshape(3, 3)
        o = d.site_xpos[foot.sole_site]
        for name, site in zip(foot.sensor_frames, foot.sensor_sites):
            expected = URDF.fixed_frame_in(name, foot.sole_frame)[:3, 3]
            got = R.T @ (d.site_xpos[site] - o)
            assert got == pytest.approx(expected, abs=1e-9), name
        # the sole frame sits on the bottom face of the foot's collision box
        g = foot.geoms[0]
        c = R.T @ (d.geom_xpos[g] - o)
        assert c[2] - foot.box_half[2] == pytest.approx(0.0, abs=1e-9)


def test_sensor_order_and_positions(sm):
    for side, foot in sm.feet.items():
        assert foot.sensor_frames == settings.FEET[side]["sensors"]
        # toe_left, toe_right ahead of the heel; toe_left on the +y side
        tl, tr, heel = foot.sensor_xy
        assert tl[0] > heel[0] and tr[0] > heel[0] and tl[1] > tr[1]


def test_bracket_pairs_excluded_and_start_pose_clean(sm):
    pairs = {tuple(sorted(p)) for p in sm.excluded_pairs}
    for side in ("l", "r"):
        assert tuple(sorted(("base_link", f"{side}_thigh"))) in pairs
        assert tuple(sorted((f"{side}_shank", f"{side}_foot"))) in pairs
    d = mujoco.MjData(sm.model)
    model.set_standing(sm, d, {"l_knee": 0.6, "r_knee": 0.6, "l_hip_pitch": -0.3,
                               "r_hip_pitch": -0.3, "l_ankle_pitch": -0.3, "r_ankle_pitch": -0.3})
    foot_geoms = {g for f in sm.feet.values() for g in f.geoms}
    for i in range(d.ncon):
        g1, g2 = d.contact.geom[i]
        # only sole-floor contacts at the start
        assert {int(g1), int(g2)} & foot_geoms and {int(g1), int(g2)} & set(sm.ground_geoms.tolist())


def test_contact_settings_applied_to_every_collision_geom(sm):
    m = sm.model
    c = settings.CONTACT
    for g in list(sm.robot_geoms) + list(sm.ground_geoms):
        assert list(m.geom_solref[g]) == pytest.approx(c["solref"])
        assert list(m.geom_friction[g]) == pytest.approx(c["friction"])
        assert m.geom_condim[g] == c["condim"]
    for g in sm.ground_geoms:
        assert m.geom_margin[g] == c["margin"]
    for g in sm.robot_geoms:
        assert m.geom_margin[g] == 0.0


def test_overrides_and_bad_settings():
    sm = model.build(overrides={"servo": {"kp": 12.0}, "contact": {"solref": [0.01, 1.0]}})
    assert sm.model.actuator_gainprm[0, 0] == 12.0
    assert sm.model.geom_solref[sm.feet["left"].geoms[0], 0] == 0.01
    with pytest.raises(model.ModelError, match="servo.kq"):
        model.build(overrides={"servo": {"kq": 1.0}})


def test_bad_urdf_path(tmp_path):
    with pytest.raises(urdf_info.UrdfError, match="cannot read"):
        model.build(urdf_path=tmp_path / "missing.urdf")
