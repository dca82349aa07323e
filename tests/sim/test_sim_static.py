"""Physics truth tests on a robot standing still."""

import numpy as np
import pytest

from sim_helpers import crouch_joints
from ptasim import csvplan, model, openloop, urdf_info
from make_test_csv import crouch as crouch_vector


def test_stands_10_s_in_a_crouch(flat, tmp_path):
    names = [j.name for j in urdf_info.load(model.DEFAULT_URDF).actuated]
    t = np.arange(0.0, 10.0 + 1e-9, 0.01)
    q = np.tile(crouch_vector(names, 0.3), (len(t), 1))
    csvplan.write(tmp_path / "crouch.csv", t, names, q)
    sim, extra = openloop.run(tmp_path / "crouch.csv", flat, duration_s=10.0)
    rep = sim.report(extra)
    assert rep["sim_time_s"] >= 11.0 - 1e-6      # 1 s settle + 10 s
    assert not rep["fell"] and rep["fall_time_s"] is None
    assert rep["steps_completed"] == 0
    a = sim.rec.arrays()
    # the base does not drift or sink
    drift = np.abs(a["base_pos"][-1] - a["base_pos"][1000])
    assert drift.max() < 1e-3
    # the soles rest on the floor's surface, z = 0 (the ground's contact skin is compensated)
    for s in ("left", "right"):
        assert abs(a[f"sole_{s}"][-1, 2]) < 1e-4
    # all sensor forces together carry the weight
    total = a["forces"][-100:].sum(axis=1)
    weight = sim.sm.weight_n
    assert weight == pytest.approx(2.063 * 9.81, rel=1e-3)
    assert np.all(np.abs(total - weight) / weight < 0.02)
    # static: measured CoP (sensors) = ground projection of the CoM
    err = np.linalg.norm(a["zmp"][-100:] - a["com_sensor_t"][-100:], axis=1)
    assert err.max() < 1e-3
    assert rep["zmp_inside_fraction"] == 1.0 and rep["zmp_min_margin_m"] > 0.02
    assert rep["tracking_error"]["max_abs_rad"] < 0.02


@pytest.mark.parametrize("pose", ["lean_left", "lean_forward"])
def test_static_cop_equals_com_projection_off_centre(flat, pose):
    from ptasim.sim import Simulation
    j = crouch_joints(0.3)
    if pose == "lean_left":
        for s in ("l", "r"):
            j[f"{s}_hip_roll"] -= 0.15
            j[f"{s}_ankle_roll"] += 0.15
    else:
        # tilt both shanks forward at the ankles and the trunk back at the hips
        for s in ("l", "r"):
            j[f"{s}_ankle_pitch"] -= 0.12
            j[f"{s}_hip_pitch"] += 0.12
    sim = Simulation(flat, initial_joints=j)
    sim.step(2000)
    com = sim.com_xy()
    zmp = sim.measured_zmp()
    cop = sim.contact_cop_world()
    # the pose really moved the CoM away from between the feet
    assert np.linalg.norm(com - np.array([0.0096, 0.0])) > 0.005
    assert np.linalg.norm(cop - com) < 1e-3
    # both soles' CoPs lie inside their sensor triangles here, so the sensors see it exactly
    assert not any(r.clipped for r in sim.readings.values())
    assert np.linalg.norm(zmp - com) < 1e-3


def test_external_sensor_sampling_changes_no_trajectory(flat):
    """sample_sensors() (the lockstep driver's per-tick reading) runs mj_forward between steps:
    the motion must stay bit-identical to a run without it, and the reading must describe the
    current state (forces sum to the weight when standing)."""
    import numpy as np
    from ptasim.sim import Simulation
    from sim_helpers import crouch_joints
    a = Simulation(flat, initial_joints=crouch_joints())
    b = Simulation(flat, initial_joints=crouch_joints(), sensor_clock="external")
    for k in range(300):
        if k % 5 == 0:
            fp = b.sample_sensors()
            assert set(fp) == {"left", "right"} and all(v[1] == b.t for v in fp.values())
        a.step()
        b.step()
    assert np.array_equal(a.d.qpos, b.d.qpos) and np.array_equal(a.d.qvel, b.d.qvel)
    fp = b.sample_sensors()
    total = sum(sum(v[2]) for v in fp.values())
    assert abs(total - b.sm.weight_n) < 0.01 * b.sm.weight_n
    # internal sampling is off: the recorder only has the explicit samples
    assert len(b.rec.st) == 61
