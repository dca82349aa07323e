"""Every tunable number of the simulator, in one place, with the reason for its value.

Scenario files may override the ``contact``, ``servo``, ``sensors`` and ``fall`` groups (see
``scenario.py``); whatever was used is copied into the run report, because figures such as the
peak impact force depend on the contact softness and mean nothing without it.
"""

from __future__ import annotations

import copy

# Physics step. 1 ms: the stiffest thing in the model is the contact (time constant 5 ms below,
# MuJoCo wants >= 2 steps per time constant) and the position servos (the lightest joint, the
# ankle roll, has a natural frequency of ~30 Hz with the armature below: ~30 steps per period).
TIMESTEP_S = 0.001

# Standard gravity, used for the robot's static weight in force ratios.
GRAVITY = 9.81

# Contact model, applied to every collision geom (robot, floor, terrain) so that MuJoCo's
# mixing rules do not matter.
CONTACT = {
    # solref = (time constant s, damping ratio). MuJoCo's default 0.02 s is a soft, rubbery floor
    # (the 20 N robot sinks ~1 mm and impacts are smeared over ~50 ms). 0.005 s is a hard floor
    # (wood / aluminium sole) while still >= 2 physics steps as MuJoCo requires; critically
    # damped so a foot does not bounce.
    "solref": [0.005, 1.0],
    # solimp = (dmin, dmax, width m, midpoint, power): MuJoCo's defaults.
    "solimp": [0.9, 0.95, 0.001, 0.5, 2.0],
    # Sliding, torsional, rolling friction. 1.0: rubber-padded sole on wood. Torsional and
    # rolling are only used with condim >= 4; they are listed so the report is complete.
    "friction": [1.0, 0.005, 0.0001],
    # 3 = normal + 2D sliding friction. Box-on-plane and box-on-box give several contact points
    # per foot, which already resist yaw, so torsional friction (condim 4) is not needed.
    "condim": 3,
    # Friction cone: "pyramidal" (MuJoCo default) or "elliptic".
    "cone": "pyramidal",
    # Contact margin of the ground geoms (floor, terrain), m. MuJoCo 4 treats a margin as a skin
    # that carries contact force (geom gap no longer cancels it), so the ground geoms are built
    # smaller by the margin (floor lower, boxes shrunk): the contact surfaces stay exactly where
    # the scenario says. Why a margin at all: without it a sole resting on a terrain box's edge
    # chatters at several hundred Hz, because MuJoCo's box-box test returns one or the other
    # end of the edge depending on a 0.01 deg roll and the load jumps between them; with a
    # 3 mm skin both ends stay in the contact set (load std on an edge: 2-3 N -> 0.02 N). In
    # effect the terrain boxes get edges rounded with a 3 mm radius, like real wooden blocks.
    "margin": 0.003,
}

# Position servos, one per URDF joint (a 20 kg*cm class hobby servo; the URDF gives effort
# 2.0 N*m and velocity 6.5 rad/s on every joint).
SERVO = {
    # Proportional gain, N*m/rad. A digital hobby servo reaches its stall torque within a few
    # degrees of position error: 40 N*m/rad gives the URDF's 2.0 N*m at 0.05 rad (2.9 deg).
    # Under the full robot weight on one leg the hip roll needs ~0.7 N*m, i.e. ~1 deg of sag.
    "kp": 40.0,
    # Damping gain, N*m*s/rad, acting on (velocity reference - velocity). 0.4 is close to
    # critical damping for the light distal joints (ankle: 2*sqrt(kp*(I+armature)) ~ 0.43) and
    # close to the motor's own back-EMF damping, stall torque / no-load speed = 2.0/6.5 = 0.31.
    "kv": 0.4,
    # Reflected rotor inertia, kg*m^2: rotor ~5e-8 kg*m^2 times a gear ratio of ~150 squared.
    # Also keeps the 2 g brackets of the URDF from being numerically stiff.
    "armature": 1.0e-3,
    # Joint friction loss, N*m (gear train). 0: not modelled.
    "frictionloss": 0.0,
    # Torque limit: None = the URDF's effort limit of each joint (2.0 N*m for Dany Walker).
    "force_limit": None,
}

# Foot force sensors (three per sole at the URDF's sensor frames).
SENSORS = {
    # Gaussian noise added to each sensor force, N (standard deviation); 0 = noise free.
    # Noisy readings are clamped at 0 (a force-sensing resistor never reads negative).
    "noise_sigma_n": 0.0,
    # Rate at which readings are produced for the controller (and the measured ZMP), Hz.
    "rate_hz": 100.0,
}

# Contact state of a foot (for touchdown counting and the support polygon), from the sole's
# total normal contact force, with hysteresis, as a fraction of the robot's static weight.
CONTACT_STATE = {
    "on_fraction": 0.05,     # loaded above 5 % of the weight (~1.0 N for Dany Walker)
    "off_fraction": 0.02,    # unloaded below 2 % (~0.4 N)
    "min_air_s": 0.10,       # an unloaded spell shorter than this is not a new step
    # ... nor is one in which the sole was never this much higher than where it loads again
    # (a landed foot whose load flickers around off_fraction while the weight shifts is one step).
    "min_clearance_m": 0.003,
    # Peak normal force after a touchdown is taken over this window after the first contact.
    "impact_window_s": 0.10,
    # The impact force F_R (comparison tables, issue 11) is the largest normal force within this
    # shorter window after the first contact: 4 contact time constants (solref 5 ms), over
    # which the contact's own transient has died out, while the weight transfer the node begins
    # at touchdown has hardly started (the 0.10 s peak above includes it).
    "impact_transient_s": 0.02,
}

# Fall detection. Either criterion declares a fall at the first physics step where it holds.
FALL = {
    # base_link origin (the midpoint between the hip joints) below this height above z = 0.
    # Dany Walker's hips are 0.25 m up with straight legs and ~0.23 m in a walking crouch; at
    # 0.12 m the legs are folded past anything the gait uses, or the robot is lying down.
    "min_base_height_m": 0.12,
    # Angle between base_link's z axis and the world's z axis. Walking tilts the trunk a few
    # degrees; beyond 0.7 rad (40 deg) the CoM is far outside any support polygon.
    "max_tilt_rad": 0.7,
    # Keep simulating this long after a fall (so renderings show it), then stop.
    "stop_after_s": 0.5,
}

# Simulated IMU at the pelvis (base_link's origin and axes): orientation, angular velocity and
# linear acceleration (specific force: reads +9.81 m/s^2 along the body's up axis at rest), as
# sensor_msgs/msg/Imu. Noise: Gaussian per sample and axis; bias: constant per run and axis,
# uniform in [-b, b] from the scenario's seed. Defaults: a consumer MEMS IMU (MPU-6050 class)
# after the usual start-up calibration.
IMU = {
    "orientation_noise_rad": 0.002,      # per axis, a small rotation applied to the true one
    "gyro_noise_radps": 0.003,
    "gyro_bias_radps": 0.005,
    "accel_noise_mps2": 0.03,
    "accel_bias_mps2": 0.05,
    "dropout": 0.0,                      # probability that one tick's message is not published
}

# Ground truth in the report (report.py defines every figure).
TRUTH = {
    # A counted touchdown is a step when the sole then stays loaded this long without a break
    # (a bounce leaves the ground again sooner) ...
    "step_hold_s": 0.20,
    # ... and it landed at least this far (xy) from where that foot last rested (the start, or
    # its previous step): a foot that bounces back onto its old place has not stepped.
    "step_min_travel_m": 0.02,
    # The sole's supported region is the convex hull of its contact points with the ground; with
    # a value > 0 only of those that carry at least this share of the sole's normal force.
    # 0: every contact point (MuJoCo makes one only where the sole touches the true surface, so
    # a foot flat on the floor is supported over its whole sole even while its CoP sits near one
    # edge and the far corners carry almost nothing; 0.01 made such a foot look edge-loaded).
    "cop_force_fraction": 0.0,
    # A loaded sole's CoP closer than this to the edge of its supported region counts as
    # edge-loaded (tipping about that edge, or about to).
    "edge_margin_m": 0.005,
}

# Foot frames of the robot (URDF frame names). The sole frame's parent link carries the foot's
# collision box, which is read from the URDF: nothing about the geometry is repeated here.
FEET = {
    "left": {
        "sole": "l_sole",
        "sensors": ["l_fsr_toe_left", "l_fsr_toe_right", "l_fsr_heel"],
    },
    "right": {
        "sole": "r_sole",
        "sensors": ["r_fsr_toe_left", "r_fsr_toe_right", "r_fsr_heel"],
    },
}


def defaults() -> dict:
    """A deep copy of the overridable groups, keyed as in scenario files."""
    return {
        "contact": copy.deepcopy(CONTACT),
        "servo": copy.deepcopy(SERVO),
        "sensors": copy.deepcopy(SENSORS),
        "contact_state": copy.deepcopy(CONTACT_STATE),
        "fall": copy.deepcopy(FALL),
        "imu": copy.deepcopy(IMU),
        "truth": copy.deepcopy(TRUTH),
    }
