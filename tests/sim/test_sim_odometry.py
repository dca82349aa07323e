"""Legged odometry against the simulator's true pose (issue 13), on the `flat` run that
test_sim_paper.py makes anyway (20 steps, Ts = 2 s, 10 cm steps): no simulation of its own.

The simulator logs the node's nav_msgs/Odometry by stamp next to its own true pose of the
robot's root link at the same instant (ptasim/rosnode.py, report key "odometry"); both are taken
relative to their first logged pose. The node walks closed loop and gets the simulated
joint_states, so the estimate runs on the measured joints."""

import pytest

import test_sim_paper


@pytest.mark.timeout(600)
def test_flat_20_steps_odometry_drift_under_2_cm_and_2_degrees():
    rep = test_sim_paper.report("flat")
    o = rep["odometry"]
    print(f"odometry after {o['distance_walked_m']:.3f} m: final error "
          f"{o['final_position_error_m'] * 100:.2f} cm, {o['final_yaw_error_deg']:.2f} deg; "
          f"largest {o['max_position_error_m'] * 100:.2f} cm, {o['max_yaw_error_deg']:.2f} deg")
    assert rep["steps_completed"] == 20 and not rep["fell"]
    # an estimate for every tick of the walk (the run stands on for a moment after it)
    assert o["samples"] >= 0.95 * rep["protocol"]["ticks"]
    assert o["distance_walked_m"] > 1.8
    assert o["final_position_error_m"] < 0.02 and o["final_yaw_error_deg"] < 2.0
    assert o["max_position_error_m"] < 0.02 and o["max_yaw_error_deg"] < 2.0
