"""The hand-made test walk: its leg IK agrees with MuJoCo's forward kinematics, and on the
paper's 1 cm rise the swing foot lands on the raised floor."""

import mujoco
import numpy as np
import pytest

from ptasim import csvplan, model, openloop, scenario, testgait, urdf_info

URDF = urdf_info.load(model.DEFAULT_URDF)


def test_leg_ik_matches_forward_kinematics():
    g = testgait.leg_geometry(URDF)
    sm = model.build(fixed_base_height=0.5)
    d = mujoco.MjData(sm.model)
    rng = np.random.default_rng(5)
    for side, sgn in (("l", 1.0), ("r", -1.0)):
        for _ in range(20):
            tgt = np.array([rng.uniform(-0.06, 0.06), sgn * rng.uniform(-0.05, 0.02),
                            -rng.uniform(0.16, 0.21)])
            q = np.zeros(len(sm.joint_names))
            for name, v in zip(("hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"),
                               testgait.leg_ik(g, tgt)):
                q[sm.joint_names.index(f"{side}_{name}")] = v
            d.qpos[sm.qpos_adr] = q
            mujoco.mj_kinematics(sm.model, d)
            hip = d.xpos[sm.model.body(f"{side}_hip_link").id]
            ankle = d.xpos[sm.model.body(f"{side}_ankle_link").id]
            assert ankle - hip == pytest.approx(tgt, abs=1e-9)
            R = d.xmat[sm.model.body(f"{side}_foot").id].reshape(3, 3)
            assert R == pytest.approx(np.eye(3), abs=1e-9)      # sole flat
    with pytest.raises(ValueError, match="out of reach"):
        testgait.leg_ik(g, (0.0, 0.0, -0.3))


def test_walk_onto_the_paper_exp1_rise(tmp_path):
    names = [j.name for j in URDF.actuated]
    t, Q, info = testgait.walk(URDF, names, steps=2, lift=0.03)
    csvplan.write(tmp_path / "w.csv", t, names, Q)
    sc = scenario.load("paper-exp1")
    sim, extra = openloop.run(tmp_path / "w.csv", sc)
    rep = sim.report(extra)
    assert not rep["fell"]
    assert rep["steps_completed"] == 2
    rise = sc.terrain[0]
    top = rise["pos"][2] + rise["size"][2] / 2
    # the feet (landing 5 and 10 cm ahead, across the edge at 6 cm) end up on the raised floor,
    # at least partly: the rise carries load and the soles are lifted by it
    rise_geom = mujoco.mj_name2id(sim.m, mujoco.mjtObj.mjOBJ_GEOM, rise["name"])
    on_rise = set()
    for i in range(sim.d.ncon):
        g1, g2 = (int(x) for x in sim.d.contact.geom[i])
        for side, f in sim.sm.feet.items():
            if {g1, g2} == {rise_geom, f.geoms[0]}:
                on_rise.add(side)
    assert on_rise == {"left", "right"}
    a = sim.rec.arrays()
    for s in ("left", "right"):
        assert a[f"sole_{s}"][-1, 2] > 0.5 * top
    # and the sensors still carry the weight there
    assert a["forces"][-1].sum() == pytest.approx(sim.sm.weight_n, rel=0.03)
