<?xml version="1.0"?>
<!--
  Fujitsu HOAP-1 for hoap-evo. Frame: x forward, y left, z up; SI units, radians.
  Joint order (fixed, checked by hoap-models): 0-5 right leg, 6-9 right arm, 10-15 left leg, 16-19 left arm.
  Every non-root link is the child of exactly one joint, listed in that order.

  Where the numbers come from
  * [OSG] robocomp/robocomp-robolab-deprecated, aprendizComp/src/modelo-osg/modeloHOAP.cpp ("robot HOAP-1").
    Its frame: x = robot's left, y = backward, z = up, millimetres (checked: the left leg hangs at +39 in x,
    and its shank/foot CoM offsets point the same way as HOAP-2's forward offsets once y is read as backward).
    Leg link frames are rotated 180 deg about x (z down the leg), the foot again 180 deg about z.
  * [H2] cyberbotics/webots, projects/robots/fujitsu/hoap2/protos/Hoap2.proto (HOAP-2, 7.16 kg).

  Geometry [OSG]: the waist origin is on the hip pitch axes' height, centred; hips at y = +-0.039; thigh 0.097
  (hip pitch axis to knee); shank 0.100 (knee to ankle); the three hip axes meet in one point, as do the two
  ankle axes (yaw-roll-pitch hip, pitch-roll ankle: Kajita's closed-form leg IK applies).
  Ankle axis to sole 0.040, so with all joints at 0 the soles are 0.237 below the waist origin.
  Shoulders: [OSG] chest frame at (0, -2, 30) mm from the waist (OSG axes), shoulders at (+-90, 0, 120) mm in
  the chest frame, so (0.002, +-0.090, 0.150) m here. Upper arm 0.115, forearm 0.072 ([OSG] flags the forearm
  length as uncertain).

  Sole [H2]: 0.094 (x) by 0.062 (y), centred 0.011 forward of the ankle axis (its touch sensor box sits at
  x = 0.0112). The foot's collision box has exactly that rectangle as its bottom face, 0.040 below the ankle axis.

  Masses [OSG] (kg): waist incl. chest and head 2.3674; thigh 0.717; shank 0.286; foot 0.321; upper arm 0.314;
  forearm 0.121. The intermediate links (hip yaw, hip roll, ankle pitch, shoulder pitch, shoulder roll) get
  0.010 kg each, taken from the thigh (2 x), foot (1 x) and upper arm (2 x) of the same limb, so each limb and
  the total keep the source's masses: total 5.8854 kg (source: 5.885).
  Centres of mass [OSG], converted to this frame; the thigh, foot and upper arm CoMs are scaled by
  (source mass / link mass) so that the limb's combined CoM is the source's (the tiny links sit on the joint
  axes). Waist: (0, 27, 114) mm in OSG axes = (-0.027, 0, 0.114) m here (27 mm behind the hip axes); the
  standing CoM then lies about 10 mm behind the ankle axes, inside the soles. Forearm: the source gives
  (0, 0, -22.6) mm in a frame whose sign along the forearm is unclear; taken as 22.6 mm from the elbow
  towards the hand.
  Inertias (about the CoM, link frame): [H2]'s tensors scaled by (HOAP-1 mass / HOAP-2 mass):
  waist from H2's body (2.37622 kg); shank from H2's lower leg (0.285827 kg); thigh: H2 gives its thigh the
  same tensor as its lower leg, so the lower leg's tensor scaled by 0.697/0.285827; foot from H2's foot
  (0.136753 kg); upper arm and forearm from H2's (0.218287 / 0.167592 kg), rotated from H2's arm-forward
  zero pose into this model's arm-down frame (rotation of 90 deg about y); right side mirrored (ixy, iyz
  change sign). Intermediate links: box inertia of a 0.02 m cube of 0.010 kg.
  Collision boxes: the feet as above; the other boxes are rough link envelopes chosen so that no boxes of
  different links touch in the zero pose (our own estimates, not from a source); the intermediate links get
  0.008 m cubes next to their joint point (hip and shoulder: the yaw/pitch link's 5 mm above, the roll link's
  5 mm below).

  Joint limits [OSG] (deg, left side; the right side mirrors yaw and roll): hip yaw [-30, 90],
  hip roll [-20, 30], hip pitch [-115, 70], knee [0, 120], ankle pitch [-60, 60], ankle roll [-18, 18],
  shoulder roll [0, 95], upper-arm yaw [-90, 90], elbow [-90, 1]. Shoulder pitch: the robot's (and [OSG]'s,
  [H2]'s) zero is the arm held horizontally forward with range [-90, 150] about +y; this model's zero pose has
  the arms hanging down, so the same physical range is [-180, 60] here (negative raises the arm forward).
  Axes: yaw +z, roll +x, pitch +y for every joint (positive knee bends the shank backward, positive hip
  roll moves the leg to +y, negative elbow swings the forearm forward).
  Effort 9 N m and velocity 5 rad/s on every joint are [H2]'s simulator servo settings, not a datasheet.
  Zero pose: upright, legs straight, arms down.
-->

<robot name="hoap1">
  <!-- Visual geometry: every <visual> repeats its <collision> shape (origin and box), so a viewer
       draws exactly what the simulation collides with. Colours are only for viewers. -->
  <material name="hoap_body"><color rgba="0.90 0.91 0.93 1"/></material>
  <material name="hoap_limb"><color rgba="0.78 0.80 0.84 1"/></material>
  <material name="hoap_joint"><color rgba="0.25 0.45 0.85 1"/></material>
  <material name="hoap_dark"><color rgba="0.22 0.24 0.28 1"/></material>
  <link name="waist">
    <inertial>
      <origin xyz="-0.027 0 0.114" rpy="0 0 0"/>
      <mass value="2.3674"/>
      <inertia ixx="8.5701e-03" iyy="1.1230e-02" izz="9.7447e-03" ixy="-1.5941e-05" ixz="4.7623e-04" iyz="-2.9889e-06"/>
    </inertial>
    <visual>
      <origin xyz="-0.005 0.0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.08 0.12 0.07"/></geometry>
      <material name="hoap_body"/>
    </visual>
    <collision>
      <origin xyz="-0.005 0.0 0.045" rpy="0 0 0"/>
      <geometry><box size="0.08 0.12 0.07"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.0 0.125" rpy="0 0 0"/>
      <geometry><box size="0.09 0.14 0.09"/></geometry>
      <material name="hoap_body"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.125" rpy="0 0 0"/>
      <geometry><box size="0.09 0.14 0.09"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.0 0.205" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.07"/></geometry>
      <material name="hoap_body"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.205" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.07"/></geometry>
    </collision>
  </link>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="r_thigh">
    <inertial>
      <origin xyz="0.004382238 -0.0008185321 -0.0494802" rpy="0 0 0"/>
      <mass value="0.697"/>
      <inertia ixx="1.2973e-03" iyy="1.2900e-03" izz="2.7312e-04" ixy="-2.4385e-06" ixz="1.6826e-04" iyz="1.2193e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.0485" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.067"/></geometry>
      <material name="hoap_limb"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.0485" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.067"/></geometry>
    </collision>
  </link>
  <link name="r_shank">
    <inertial>
      <origin xyz="0.0106 0.0004 -0.0426" rpy="0 0 0"/>
      <mass value="0.286"/>
      <inertia ixx="5.3232e-04" iyy="5.2932e-04" izz="1.1207e-04" ixy="-1.0006e-06" ixz="6.9042e-05" iyz="5.0030e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.07"/></geometry>
      <material name="hoap_limb"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.07"/></geometry>
    </collision>
  </link>
  <link name="r_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="r_foot">
    <inertial>
      <origin xyz="0.003199678 -0.0003096463 -0.008670096" rpy="0 0 0"/>
      <mass value="0.311"/>
      <inertia ixx="1.7966e-04" iyy="3.1611e-04" izz="3.5477e-04" ixy="-0.0000e+00" ixz="-1.8193e-05" iyz="-0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.011 0.0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.094 0.062 0.03"/></geometry>
      <material name="hoap_dark"/>
    </visual>
    <collision>
      <origin xyz="0.011 0.0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.094 0.062 0.03"/></geometry>
    </collision>
  </link>
  <link name="r_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="r_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="-0.01730204 0.02883673 -0.007155782" rpy="0 0 0"/>
      <mass value="0.294"/>
      <inertia ixx="1.5758e-04" iyy="1.4142e-04" izz="7.5424e-05" ixy="-0.0000e+00" ixz="0.0000e+00" iyz="2.6937e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.0625" rpy="0 0 0"/>
      <geometry><box size="0.035 0.035 0.085"/></geometry>
      <material name="hoap_limb"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.0625" rpy="0 0 0"/>
      <geometry><box size="0.035 0.035 0.085"/></geometry>
    </collision>
  </link>
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.0226" rpy="0 0 0"/>
      <mass value="0.121"/>
      <inertia ixx="8.6639e-05" iyy="7.5809e-05" izz="3.1046e-05" ixy="2.1660e-06" ixz="-6.4979e-06" iyz="2.8880e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.06"/></geometry>
      <material name="hoap_limb"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.06"/></geometry>
    </collision>
  </link>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="l_thigh">
    <inertial>
      <origin xyz="0.004382238 0.0008185321 -0.0494802" rpy="0 0 0"/>
      <mass value="0.697"/>
      <inertia ixx="1.2973e-03" iyy="1.2900e-03" izz="2.7312e-04" ixy="2.4385e-06" ixz="1.6826e-04" iyz="-1.2193e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.0485" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.067"/></geometry>
      <material name="hoap_limb"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.0485" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.067"/></geometry>
    </collision>
  </link>
  <link name="l_shank">
    <inertial>
      <origin xyz="0.0106 -0.0004 -0.0426" rpy="0 0 0"/>
      <mass value="0.286"/>
      <inertia ixx="5.3232e-04" iyy="5.2932e-04" izz="1.1207e-04" ixy="1.0006e-06" ixz="6.9042e-05" iyz="-5.0030e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.07"/></geometry>
      <material name="hoap_limb"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.05 0.05 0.07"/></geometry>
    </collision>
  </link>
  <link name="l_ankle_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="l_foot">
    <inertial>
      <origin xyz="0.003199678 0.0003096463 -0.008670096" rpy="0 0 0"/>
      <mass value="0.311"/>
      <inertia ixx="1.7966e-04" iyy="3.1611e-04" izz="3.5477e-04" ixy="0.0000e+00" ixz="-1.8193e-05" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.011 0.0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.094 0.062 0.03"/></geometry>
      <material name="hoap_dark"/>
    </visual>
    <collision>
      <origin xyz="0.011 0.0 -0.025" rpy="0 0 0"/>
      <geometry><box size="0.094 0.062 0.03"/></geometry>
    </collision>
  </link>
  <link name="l_shoulder_pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="l_shoulder_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="6.6667e-07" iyy="6.6667e-07" izz="6.6667e-07" ixy="0.0000e+00" ixz="0.0000e+00" iyz="0.0000e+00"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
      <material name="hoap_joint"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.005" rpy="0 0 0"/>
      <geometry><box size="0.008 0.008 0.008"/></geometry>
    </collision>
  </link>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="-0.01730204 -0.02883673 -0.007155782" rpy="0 0 0"/>
      <mass value="0.294"/>
      <inertia ixx="1.5758e-04" iyy="1.4142e-04" izz="7.5424e-05" ixy="0.0000e+00" ixz="0.0000e+00" iyz="-2.6937e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.0625" rpy="0 0 0"/>
      <geometry><box size="0.035 0.035 0.085"/></geometry>
      <material name="hoap_limb"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.0625" rpy="0 0 0"/>
      <geometry><box size="0.035 0.035 0.085"/></geometry>
    </collision>
  </link>
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.0226" rpy="0 0 0"/>
      <mass value="0.121"/>
      <inertia ixx="8.6639e-05" iyy="7.5809e-05" izz="3.1046e-05" ixy="-2.1660e-06" ixz="-6.4979e-06" iyz="-2.8880e-06"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.06"/></geometry>
      <material name="hoap_limb"/>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 -0.045" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.06"/></geometry>
    </collision>
  </link>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="waist"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0.0 -0.039 0.0" rpy="0 0 0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5707963267948966" upper="0.5235987755982988" effort="9" velocity="5"/>
  </joint>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.5235987755982988" upper="0.3490658503988659" effort="9" velocity="5"/>
  </joint>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.007128639793479" upper="1.2217304763960306" effort="9" velocity="5"/>
  </joint>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0.0 0.0 -0.097" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="0.0" upper="2.0943951023931953" effort="9" velocity="5"/>
  </joint>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_pitch_link"/>
    <origin xyz="0.0 0.0 -0.1" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="9" velocity="5"/>
  </joint>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_pitch_link"/>
    <child link="r_foot"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.3141592653589793" upper="0.3141592653589793" effort="9" velocity="5"/>
  </joint>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="waist"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0.002 -0.09 0.15" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.141592653589793" upper="1.0471975511965976" effort="9" velocity="5"/>
  </joint>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-1.6580627893946132" upper="0.0" effort="9" velocity="5"/>
  </joint>
  <joint name="r_upper_arm_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="9" velocity="5"/>
  </joint>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0.0 0.0 -0.115" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.5707963267948966" upper="0.017453292519943295" effort="9" velocity="5"/>
  </joint>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="waist"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0.0 0.039 0.0" rpy="0 0 0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.5235987755982988" upper="1.5707963267948966" effort="9" velocity="5"/>
  </joint>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.3490658503988659" upper="0.5235987755982988" effort="9" velocity="5"/>
  </joint>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-2.007128639793479" upper="1.2217304763960306" effort="9" velocity="5"/>
  </joint>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0.0 0.0 -0.097" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="0.0" upper="2.0943951023931953" effort="9" velocity="5"/>
  </joint>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_pitch_link"/>
    <origin xyz="0.0 0.0 -0.1" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.0471975511965976" upper="1.0471975511965976" effort="9" velocity="5"/>
  </joint>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_pitch_link"/>
    <child link="l_foot"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="-0.3141592653589793" upper="0.3141592653589793" effort="9" velocity="5"/>
  </joint>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="waist"/>
    <child link="l_shoulder_pitch_link"/>
    <origin xyz="0.002 0.09 0.15" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-3.141592653589793" upper="1.0471975511965976" effort="9" velocity="5"/>
  </joint>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_pitch_link"/>
    <child link="l_shoulder_roll_link"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="1.0 0.0 0.0"/>
    <limit lower="0.0" upper="1.6580627893946132" effort="9" velocity="5"/>
  </joint>
  <joint name="l_upper_arm_yaw" type="revolute">
    <parent link="l_shoulder_roll_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="9" velocity="5"/>
  </joint>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0.0 0.0 -0.115" rpy="0 0 0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit lower="-1.5707963267948966" upper="0.017453292519943295" effort="9" velocity="5"/>
  </joint>
</robot>
