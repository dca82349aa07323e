"""Foot sensors: the split over three sensors, and consistency with MuJoCo's contact forces."""

import mujoco
import numpy as np
import pytest

from sim_helpers import crouch_joints
from ptasim import scenario, sensors
from ptasim.sim import Simulation

TRI = np.array([[0.04, 0.03], [0.04, -0.03], [-0.04, 0.0]])


def test_distribute_inside_triangle_is_exact():
    M = sensors.barycentric_matrix(TRI)
    rng = np.random.default_rng(1)
    for _ in range(200):
        lam = rng.dirichlet([1, 1, 1])
        cop = lam @ TRI
        fn = rng.uniform(0.1, 30)
        f, clipped = sensors.distribute(fn, cop, M)
        assert not clipped
        assert f.sum() == pytest.approx(fn, rel=1e-12)
        assert np.all(f >= 0)
        assert (f @ TRI) / f.sum() == pytest.approx(cop, abs=1e-12)


def test_distribute_outside_triangle_clips_and_keeps_the_sum():
    M = sensors.barycentric_matrix(TRI)
    for cop in ([-0.05, 0.04], [0.05, 0.0], [0.0, 0.035], [-0.05, -0.04]):
        f, clipped = sensors.distribute(10.0, np.array(cop), M)
        assert clipped
        assert np.all(f >= 0)
        assert f.sum() == pytest.approx(10.0)
        # the sensors' CoP is on the triangle's boundary (one weight is zero)
        assert np.min(f) == 0.0


def test_distribute_unloaded():
    M = sensors.barycentric_matrix(TRI)
    f, clipped = sensors.distribute(0.0, np.array([np.nan, np.nan]), M)
    assert np.all(f == 0) and not clipped


def _settled(sc, joints, seconds=1.5):
    sim = Simulation(sc, initial_joints=joints)
    sim.step(int(seconds / sim.m.opt.timestep))
    return sim


def _independent_foot_wrench(sim, side):
    """Normal force and CoP of a foot from MuJoCo's external contact wrench on its body
    (cfrc_ext), not from the per-contact code under test."""
    m, d = sim.m, sim.d
    mujoco.mj_rnePostConstraint(m, d)
    foot = sim.sm.feet[side]
    b = foot.body
    tau, F = d.cfrc_ext[b, :3], d.cfrc_ext[b, 3:]
    c = d.subtree_com[m.body_rootid[b]]
    z0 = d.site_xpos[foot.sole_site][2]
    rz = z0 - c[2]
    rx = (rz * F[0] - tau[1]) / F[2]
    ry = (tau[0] + rz * F[1]) / F[2]
    return F[2], np.array([c[0] + rx, c[1] + ry])


@pytest.mark.parametrize("lean", [0.0, 0.12])
def test_sensor_forces_consistent_with_contact(flat, lean):
    joints = crouch_joints(0.3)
    # lean: shift the pelvis sideways (both hip rolls +lean, ankle rolls -lean: soles stay flat)
    for s in ("l", "r"):
        joints[f"{s}_hip_roll"] += lean
        joints[f"{s}_ankle_roll"] -= lean
    sim = _settled(flat, joints)
    # the next step refreshes contacts and readings for the same state
    sim.step(1)
    contacts = sim.contacts
    readings = sim.sensor_model.read(contacts)
    for side in sim.sides:
        fz, cop_w = _independent_foot_wrench(sim, side)
        c = contacts[side]
        assert c.normal_force == pytest.approx(fz, rel=1e-6)
        foot = sim.sm.feet[side]
        R = sim.d.site_xmat[foot.sole_site].reshape(3, 3)
        o = sim.d.site_xpos[foot.sole_site]
        cop_mine = (o + R @ np.array([*c.cop_sole, 0.0]))[:2]
        assert cop_mine == pytest.approx(cop_w, abs=2e-5)
        r = readings[side]
        assert r.forces.sum() == pytest.approx(c.normal_force, rel=1e-9)
        if not r.clipped:
            cop_sensors = (r.forces @ foot.sensor_xy) / r.forces.sum()
            assert cop_sensors == pytest.approx(c.cop_sole, abs=1e-9)
    if lean:
        # the weight is unevenly shared, so this is not a symmetric special case
        fl, fr = contacts["left"].normal_force, contacts["right"].normal_force
        assert abs(fl - fr) > 1.0


def test_noise_is_seeded_and_non_negative(flat):
    a = _settled(flat, crouch_joints(), 0.2)
    contacts = a.contacts
    noisy1 = sensors.SensorModel(a.sm, noise_sigma=0.5, seed=7)
    noisy2 = sensors.SensorModel(a.sm, noise_sigma=0.5, seed=7)
    other = sensors.SensorModel(a.sm, noise_sigma=0.5, seed=8)
    clean = sensors.SensorModel(a.sm, noise_sigma=0.0, seed=7).read(contacts)
    r1, r2, r3 = noisy1.read(contacts), noisy2.read(contacts), other.read(contacts)
    for s in a.sides:
        assert np.array_equal(r1[s].forces, r2[s].forces)
        assert not np.array_equal(r1[s].forces, r3[s].forces)
        assert not np.array_equal(r1[s].forces, clean[s].forces)
        assert np.all(r1[s].forces >= 0)
    # the noise has the requested spread
    samples = np.array([noisy1.read(contacts)["left"].forces - clean["left"].forces
                        for _ in range(400)])
    assert np.std(samples) == pytest.approx(0.5, rel=0.15)
