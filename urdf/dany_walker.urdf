<?xml version="1.0"?>
<!--
  Dany Walker: the 10-DOF biped of Cuevas, Zaldivar, Perez-Cisneros, Ramirez,
  "Polynomial Trajectory Algorithm for a Biped Robot" (Table 1).

  This file is the single source of truth for geometry and mass: pta_walker's IK, its ZMP model
  and the MuJoCo simulator all read it. Frames follow REP 103 (x forward, y left, z up, SI units).

  From the paper (Table 1), each mass at its link's midpoint:
    m4 = 0.455 kg  pelvis + trunk (base_link), trunk length l4 = 0.10 m, CoM at its midpoint
    m3 = m5 = 0.3 kg thighs, l3 = l5 = 0.11 m;  m2 = m6 = 0.3 kg shanks, l2 = l6 = 0.11 m
      (Table 1 prints l2 as "11m": a typo for 11 cm)
    m1 = m7 = 0.2 kg feet, sole 0.10 m x 0.08 m (l1 = l7 = lfl = 0.10, lfw = 0.08, lf1 = 0.05, lf2 = 0.04)
    hip width lw = 0.112 m (distance between the two hip joints)
    Joints per leg, pelvis to foot: hip roll, hip pitch, knee pitch, ankle pitch, ankle roll
    (motors M1..M5 right leg, M6..M10 left leg).

  Not given by the paper, chosen here:
    * Ankle height: the ankle pitch/roll axes sit 0.030 m above the sole (servo + bracket stack).
    * Hip roll and hip pitch axes intersect at the hip joint; ankle pitch and roll axes intersect at
      the ankle. The brackets between them ("*_hip_link", "*_ankle_link") are servo horns of 2 g
      each, because a physics engine needs a non-zero mass on every body that moves. They add
      0.008 kg: total 2.063 kg against the paper's 2.055 kg (+0.4 %).
    * Inertias are those of solid boxes of the collision sizes below.
    * Servo limits: a 20 kg*cm class hobby servo (e.g. DS3218 at 6.8 V): stall torque ~2.0 N*m,
      no-load speed 0.16 s/60 deg ~ 6.5 rad/s. effort="2.0" velocity="6.5" on every joint.
    * Joint ranges: what the brackets of a small hobby-servo biped allow (comments per joint).
      Sign conventions (REP 103, right-hand rule about the joint axis):
        hip/ankle roll about +x: positive moves the foot towards +y (left)
        hip pitch about +y: negative swings the leg forward (flexion)
        knee about +y: positive bends the knee (shank rotates backwards)
        ankle pitch about +y: positive tips the foot toes-down relative to the shank
    * Force sensors: three per sole in a triangle (two at the toe, one at the heel), fixed frames
      in the sole plane. Their positions in the sole frame (x forward, y left):
        *_fsr_toe_left  ( 0.040,  0.030, 0)
        *_fsr_toe_right ( 0.040, -0.030, 0)
        *_fsr_heel      (-0.040,  0.000, 0)
      The centre of pressure they measure can only lie inside this triangle.
    * Collision geometry: boxes. The foot's collision box is the 0.10 x 0.08 m sole plate
      (0.010 m thick) whose bottom face is the sole frame; pta_walker reads the support polygon
      from it.
-->
<robot name="dany_walker">
  <material name="aluminium"><color rgba="0.75 0.76 0.78 1"/></material>
  <material name="servo"><color rgba="0.12 0.12 0.14 1"/></material>
  <material name="sole"><color rgba="0.85 0.35 0.10 1"/></material>
  <material name="sensor"><color rgba="0.10 0.55 0.90 1"/></material>

  <!-- m4: pelvis + trunk. Origin: the midpoint between the two hip joints. The trunk rises
       l4 = 0.10 m above it; its mass sits at the trunk's midpoint. -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.455"/>
      <inertia ixx="0.00101996" ixy="0" ixz="0" iyy="0.00051567" iyz="0" izz="0.00077729"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.06 0.13 0.09"/></geometry>
      <material name="aluminium"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><box size="0.06 0.13 0.09"/></geometry>
    </collision>
  </link>

  <!-- ===================== left leg ===================== -->
  <!-- l_hip_roll: about +x at the hip joint, lw/2 = 0.056 m to the left.
       Range +-0.60 rad (+-34 deg): the pelvis bracket stops it. -->
  <joint name="l_hip_roll" type="revolute">
    <parent link="base_link"/>
    <child link="l_hip_link"/>
    <origin xyz="0 0.056 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.60" upper="0.60" effort="2.0" velocity="6.5"/>
  </joint>
  <link name="l_hip_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="1.3333e-07" ixy="0" ixz="0" iyy="1.3333e-07" iyz="0" izz="1.3333e-07"/>
    </inertial>
  </link>

  <!-- l_hip_pitch: about +y, same point as the roll axis.
       Range -1.60 (leg forward, 92 deg flexion) .. 1.00 rad (leg backward, 57 deg extension). -->
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.60" upper="1.00" effort="2.0" velocity="6.5"/>
  </joint>
  <!-- m3/m5: thigh, l = 0.11 m, mass at its midpoint. -->
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003425" ixy="0" ixz="0" iyy="0.000325" iyz="0" izz="0.0000625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.11"/></geometry>
      <material name="aluminium"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.08"/></geometry>
    </collision>
  </link>

  <!-- l_knee: about +y, l3 = 0.11 m below the hip.
       Range 0 (straight) .. 2.30 rad (132 deg bent); it never bends backwards. -->
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.110" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.30" effort="2.0" velocity="6.5"/>
  </joint>
  <!-- m2/m6: shank, l = 0.11 m, mass at its midpoint. -->
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003425" ixy="0" ixz="0" iyy="0.000325" iyz="0" izz="0.0000625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.11"/></geometry>
      <material name="servo"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.08"/></geometry>
    </collision>
  </link>

  <!-- l_ankle_pitch: about +y, l2 = 0.11 m below the knee.
       Range -1.40 .. 1.00 rad (-80 .. 57 deg): keeps the foot flat for the knee angles of walking. -->
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_link"/>
    <origin xyz="0 0 -0.110" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.40" upper="1.00" effort="2.0" velocity="6.5"/>
  </joint>
  <link name="l_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="1.3333e-07" ixy="0" ixz="0" iyy="1.3333e-07" iyz="0" izz="1.3333e-07"/>
    </inertial>
  </link>

  <!-- l_ankle_roll: about +x, same point as the ankle pitch axis.
       Range +-0.60 rad (+-34 deg), like the hip roll it mirrors. -->
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.60" upper="0.60" effort="2.0" velocity="6.5"/>
  </joint>
  <!-- m1/m7: foot (ankle servo + sole plate). Its mass sits at the midpoint between the ankle
       axes and the sole; the collision box is the 0.10 x 0.08 m sole plate, bottom face at the
       sole frame 0.030 m below the ankle. -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00012167" ixy="0" ixz="0" iyy="0.00018167" iyz="0" izz="0.00027333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.010" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.03"/></geometry>
      <material name="servo"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.10 0.08 0.010"/></geometry>
      <material name="sole"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.10 0.08 0.010"/></geometry>
    </collision>
  </link>

  <!-- l_sole: the middle of the left sole, on the ground plane of the foot (x_s, y_s, z_s
       in the paper). PTA trajectories of the swing foot are trajectories of this frame. -->
  <joint name="l_sole_joint" type="fixed">
    <parent link="l_foot"/>
    <child link="l_sole"/>
    <origin xyz="0 0 -0.030" rpy="0 0 0"/>
  </joint>
  <link name="l_sole"/>

  <joint name="l_fsr_toe_left_joint" type="fixed">
    <parent link="l_sole"/>
    <child link="l_fsr_toe_left"/>
    <origin xyz="0.040 0.030 0" rpy="0 0 0"/>
  </joint>
  <link name="l_fsr_toe_left"/>

  <joint name="l_fsr_toe_right_joint" type="fixed">
    <parent link="l_sole"/>
    <child link="l_fsr_toe_right"/>
    <origin xyz="0.040 -0.030 0" rpy="0 0 0"/>
  </joint>
  <link name="l_fsr_toe_right"/>

  <joint name="l_fsr_heel_joint" type="fixed">
    <parent link="l_sole"/>
    <child link="l_fsr_heel"/>
    <origin xyz="-0.040 0.000 0" rpy="0 0 0"/>
  </joint>
  <link name="l_fsr_heel"/>

  <!-- ===================== right leg ===================== -->
  <!-- r_hip_roll: about +x at the hip joint, lw/2 = 0.056 m to the right.
       Range +-0.60 rad (+-34 deg): the pelvis bracket stops it. -->
  <joint name="r_hip_roll" type="revolute">
    <parent link="base_link"/>
    <child link="r_hip_link"/>
    <origin xyz="0 -0.056 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.60" upper="0.60" effort="2.0" velocity="6.5"/>
  </joint>
  <link name="r_hip_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="1.3333e-07" ixy="0" ixz="0" iyy="1.3333e-07" iyz="0" izz="1.3333e-07"/>
    </inertial>
  </link>

  <!-- r_hip_pitch: about +y, same point as the roll axis.
       Range -1.60 (leg forward, 92 deg flexion) .. 1.00 rad (leg backward, 57 deg extension). -->
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.60" upper="1.00" effort="2.0" velocity="6.5"/>
  </joint>
  <!-- m3/m5: thigh, l = 0.11 m, mass at its midpoint. -->
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003425" ixy="0" ixz="0" iyy="0.000325" iyz="0" izz="0.0000625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.11"/></geometry>
      <material name="aluminium"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.08"/></geometry>
    </collision>
  </link>

  <!-- r_knee: about +y, l3 = 0.11 m below the hip.
       Range 0 (straight) .. 2.30 rad (132 deg bent); it never bends backwards. -->
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.110" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="2.30" effort="2.0" velocity="6.5"/>
  </joint>
  <!-- m2/m6: shank, l = 0.11 m, mass at its midpoint. -->
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003425" ixy="0" ixz="0" iyy="0.000325" iyz="0" izz="0.0000625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.11"/></geometry>
      <material name="servo"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.055" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.08"/></geometry>
    </collision>
  </link>

  <!-- r_ankle_pitch: about +y, l2 = 0.11 m below the knee.
       Range -1.40 .. 1.00 rad (-80 .. 57 deg): keeps the foot flat for the knee angles of walking. -->
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_link"/>
    <origin xyz="0 0 -0.110" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.40" upper="1.00" effort="2.0" velocity="6.5"/>
  </joint>
  <link name="r_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.002"/>
      <inertia ixx="1.3333e-07" ixy="0" ixz="0" iyy="1.3333e-07" iyz="0" izz="1.3333e-07"/>
    </inertial>
  </link>

  <!-- r_ankle_roll: about +x, same point as the ankle pitch axis.
       Range +-0.60 rad (+-34 deg), like the hip roll it mirrors. -->
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.60" upper="0.60" effort="2.0" velocity="6.5"/>
  </joint>
  <!-- m1/m7: foot (ankle servo + sole plate). Its mass sits at the midpoint between the ankle
       axes and the sole; the collision box is the 0.10 x 0.08 m sole plate, bottom face at the
       sole frame 0.030 m below the ankle. -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00012167" ixy="0" ixz="0" iyy="0.00018167" iyz="0" izz="0.00027333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.010" rpy="0 0 0"/>
      <geometry><box size="0.03 0.04 0.03"/></geometry>
      <material name="servo"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.10 0.08 0.010"/></geometry>
      <material name="sole"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.10 0.08 0.010"/></geometry>
    </collision>
  </link>

  <!-- r_sole: the middle of the right sole, on the ground plane of the foot (x_s, y_s, z_s
       in the paper). PTA trajectories of the swing foot are trajectories of this frame. -->
  <joint name="r_sole_joint" type="fixed">
    <parent link="r_foot"/>
    <child link="r_sole"/>
    <origin xyz="0 0 -0.030" rpy="0 0 0"/>
  </joint>
  <link name="r_sole"/>

  <joint name="r_fsr_toe_left_joint" type="fixed">
    <parent link="r_sole"/>
    <child link="r_fsr_toe_left"/>
    <origin xyz="0.040 0.030 0" rpy="0 0 0"/>
  </joint>
  <link name="r_fsr_toe_left"/>

  <joint name="r_fsr_toe_right_joint" type="fixed">
    <parent link="r_sole"/>
    <child link="r_fsr_toe_right"/>
    <origin xyz="0.040 -0.030 0" rpy="0 0 0"/>
  </joint>
  <link name="r_fsr_toe_right"/>

  <joint name="r_fsr_heel_joint" type="fixed">
    <parent link="r_sole"/>
    <child link="r_fsr_heel"/>
    <origin xyz="-0.040 0.000 0" rpy="0 0 0"/>
  </joint>
  <link name="r_fsr_heel"/>
</robot>
