<?xml version="1.0"?>
<!--
  humanoid_upper_body.urdf: an adult-size humanoid upper body (fixed pelvis, 3-joint torso, 7-joint right
  arm) for the memory of motion's humanoid reaching experiment. Written for this project; it is NOT
  NASA's Valkyrie model and contains none of its meshes or inertias (kinematics and collision capsules
  only).

  Where the figures come from:
  - Joint names, axes and order follow the layout of NASA JSC's Valkyrie (val_description): torsoYaw (z),
    torsoPitch (y), torsoRoll (x); rightShoulderPitch (y), rightShoulderRoll (x), rightShoulderYaw (y),
    rightElbowPitch (z), rightForearmYaw (y), rightWristRoll (x), rightWristPitch (z). As in Valkyrie, the
    zero configuration holds the right arm straight out along -y (a T-pose).
  - Joint position limits: Valkyrie's published limits as recalled from val_description, rounded to the
    figures below; they were NOT checked against the file (no copy was at hand), so treat them as
    Valkyrie-like, not authoritative. Velocity and effort limits are rounded, Valkyrie-like figures
    (unused by the kinematics).
  - Link offsets: torsoPitch 0.042 m ahead of torsoYaw, torsoRoll 0.020 m above it, rightShoulderPitch at
    (-0.032, -0.258, 0.289) m in the torso frame and the elbow offset of 0.0254 m are as recalled from
    Valkyrie; the 0.06 m from shoulder pitch to shoulder roll, the upper arm (shoulder to elbow, 0.33 m),
    forearm (elbow to wrist, 0.287 m) and wrist-to-palm-centre (0.08 m) lengths are rounded adult-male
    anthropometric figures scaled to Valkyrie's 1.87 m height (upper arm ~0.18 H, forearm ~0.15 H).
  - Collision capsules (URDF <capsule radius length>, the cylindrical part's length, axis along the
    collision frame's z) are rounded envelopes chosen for this project: pelvis r 0.13, torso r 0.17 (a
    vertical capsule ~0.54 m tall), head r 0.11, upper arm r 0.06, forearm r 0.05, hand r 0.045.

  Frames: x forward, y left, z up; the pelvis frame is the world frame (about 1.0 m above the floor for a
  standing robot of this size). Links: 12; movable joints: 10 (nq = 10); one fixed joint (neck).
-->
<robot name="humanoid_upper_body">
  <link name="pelvis">
    <collision name="pelvis">
      <origin xyz="0 0 -0.08" rpy="1.5708 0 0"/>
      <geometry><capsule radius="0.13" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="torsoYawLink"/>
  <link name="torsoPitchLink"/>
  <link name="torso">
    <collision name="torso">
      <origin xyz="-0.03 0 0.17" rpy="0 0 0"/>
      <geometry><capsule radius="0.17" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="head">
    <collision name="head">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><capsule radius="0.11" length="0.06"/></geometry>
    </collision>
  </link>
  <link name="rightShoulderPitchLink"/>
  <link name="rightShoulderRollLink"/>
  <link name="rightShoulderYawLink">
    <collision name="upper_arm">
      <origin xyz="0 -0.17 0" rpy="1.5708 0 0"/>
      <geometry><capsule radius="0.06" length="0.2"/></geometry>
    </collision>
  </link>
  <link name="rightElbowPitchLink"/>
  <link name="rightForearmLink">
    <collision name="forearm">
      <origin xyz="0 -0.15 0" rpy="1.5708 0 0"/>
      <geometry><capsule radius="0.05" length="0.18"/></geometry>
    </collision>
  </link>
  <link name="rightWristRollLink"/>
  <link name="rightPalm">
    <collision name="hand">
      <origin xyz="0 -0.08 0" rpy="1.5708 0 0"/>
      <geometry><capsule radius="0.045" length="0.08"/></geometry>
    </collision>
  </link>

  <joint name="torsoYaw" type="revolute">
    <parent link="pelvis"/> <child link="torsoYawLink"/>
    <origin xyz="0 0 0" rpy="0 0 0"/> <axis xyz="0 0 1"/>
    <limit lower="-1.329" upper="1.181" velocity="5.89" effort="190"/>
  </joint>
  <joint name="torsoPitch" type="revolute">
    <parent link="torsoYawLink"/> <child link="torsoPitchLink"/>
    <origin xyz="0.042 0 0" rpy="0 0 0"/> <axis xyz="0 1 0"/>
    <limit lower="-0.13" upper="0.666" velocity="9.0" effort="150"/>
  </joint>
  <joint name="torsoRoll" type="revolute">
    <parent link="torsoPitchLink"/> <child link="torso"/>
    <origin xyz="0 0 0.020" rpy="0 0 0"/> <axis xyz="1 0 0"/>
    <limit lower="-0.23" upper="0.255" velocity="9.0" effort="150"/>
  </joint>
  <joint name="neck" type="fixed">
    <parent link="torso"/> <child link="head"/>
    <origin xyz="0 0 0.48" rpy="0 0 0"/>
  </joint>
  <joint name="rightShoulderPitch" type="revolute">
    <parent link="torso"/> <child link="rightShoulderPitchLink"/>
    <origin xyz="-0.032 -0.258 0.289" rpy="0 0 0"/> <axis xyz="0 1 0"/>
    <limit lower="-2.85" upper="2.0" velocity="5.89" effort="190"/>
  </joint>
  <joint name="rightShoulderRoll" type="revolute">
    <parent link="rightShoulderPitchLink"/> <child link="rightShoulderRollLink"/>
    <origin xyz="0 -0.06 0" rpy="0 0 0"/> <axis xyz="1 0 0"/>
    <limit lower="-1.519" upper="1.266" velocity="5.89" effort="190"/>
  </joint>
  <joint name="rightShoulderYaw" type="revolute">
    <parent link="rightShoulderRollLink"/> <child link="rightShoulderYawLink"/>
    <origin xyz="0 0 0" rpy="0 0 0"/> <axis xyz="0 1 0"/>
    <limit lower="-3.1" upper="2.18" velocity="11.5" effort="65"/>
  </joint>
  <joint name="rightElbowPitch" type="revolute">
    <parent link="rightShoulderYawLink"/> <child link="rightElbowPitchLink"/>
    <origin xyz="0.0254 -0.33 0" rpy="0 0 0"/> <axis xyz="0 0 1"/>
    <limit lower="-0.12" upper="2.174" velocity="11.5" effort="65"/>
  </joint>
  <joint name="rightForearmYaw" type="revolute">
    <parent link="rightElbowPitchLink"/> <child link="rightForearmLink"/>
    <origin xyz="-0.0254 0 0" rpy="0 0 0"/> <axis xyz="0 1 0"/>
    <limit lower="-2.019" upper="3.14" velocity="5.0" effort="26"/>
  </joint>
  <joint name="rightWristRoll" type="revolute">
    <parent link="rightForearmLink"/> <child link="rightWristRollLink"/>
    <origin xyz="0 -0.287 0" rpy="0 0 0"/> <axis xyz="1 0 0"/>
    <limit lower="-0.625" upper="0.62" velocity="1.0" effort="14"/>
  </joint>
  <joint name="rightWristPitch" type="revolute">
    <parent link="rightWristRollLink"/> <child link="rightPalm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/> <axis xyz="0 0 1"/>
    <limit lower="-0.36" upper="0.49" velocity="1.0" effort="14"/>
  </joint>
</robot>
