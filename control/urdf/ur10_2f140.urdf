<?xml version="1.0"?>
<!--
  UR10 (CB3) with a Robotiq 2F-140 gripper, written for chairlift from the published
  DH numbers (../shared/DESIGN.md section 2), not copied from ur_description.

  Link frames ARE the standard DH frames: link "base_link" is DH frame 0, the frame of
  link "shoulder_link" is frame 0 rotated by q1 (so joint 2's origin is
  Tz(d1) Rx(alpha1)), ..., link "flange" is DH frame 6. For every joint i the origin
  is F_(i-1) = Tz(d_(i-1)) Tx(a_(i-1)) Rx(alpha_(i-1)) and the axis is z, so
  FK(q) = prod Rz(q_i) F_i, which is the DH model.

  Gripper: palm box + two finger boxes + two pad boxes, open (136 mm between the
  pads' inner faces), with the same dimensions as the grasping crate's gripper
  model (grasping/src/gripper.rs: palm face 75 mm behind the TCP, palm 70 x 170 mm,
  pads 30 mm wide, 7.5 mm thick and 40 mm long along z = the paper's l, fingers
  12 mm thick behind the pads), so a grasp it accepts as collision-free is not
  rejected here for a bigger hand. TCP = flange + 0.20 m along flange z with the flange's
  orientation: TCP z = flange z = approach, TCP y = flange y = closing direction.

  Collision geometry: simple solids (cylinders, boxes) sized after the UR10's
  housings; the upper arm and forearm tubes sit at the real shoulder (0.220941 m)
  and elbow (-0.1719 m) offsets along the joint axes, whose sum with the wrist 1
  offset is d4.
-->
<robot name="ur10_2f140">
  <link name="base_link">
    <collision><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><cylinder radius="0.09" length="0.10"/></geometry></collision>
  </link>
  <link name="shoulder_link">
    <collision><origin xyz="0 0 0.125" rpy="0 0 0"/><geometry><cylinder radius="0.08" length="0.15"/></geometry></collision>
  </link>
  <link name="upper_arm_link">
    <collision><origin xyz="0 0 0.145" rpy="0 0 0"/><geometry><cylinder radius="0.08" length="0.29"/></geometry></collision>
    <collision><origin xyz="-0.306 0 0.220941" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.06" length="0.612"/></geometry></collision>
  </link>
  <link name="forearm_link">
    <collision><origin xyz="0 0 0.13" rpy="0 0 0"/><geometry><cylinder radius="0.065" length="0.26"/></geometry></collision>
    <collision><origin xyz="-0.28615 0 0.049041" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.05" length="0.5723"/></geometry></collision>
  </link>
  <link name="wrist_1_link">
    <collision><origin xyz="0 0 0.1" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision>
  </link>
  <link name="wrist_2_link">
    <collision><origin xyz="0 0 0.058" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.17"/></geometry></collision>
  </link>
  <link name="wrist_3_link">
    <collision><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.12"/></geometry></collision>
  </link>
  <link name="flange"/>
  <link name="gripper_palm">
    <collision><origin xyz="0 0 0.0625" rpy="0 0 0"/><geometry><box size="0.07 0.17 0.125"/></geometry></collision>
  </link>
  <link name="left_finger">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.012 0.095"/></geometry></collision>
  </link>
  <link name="right_finger">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.012 0.095"/></geometry></collision>
  </link>
  <link name="left_pad">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.0075 0.04"/></geometry></collision>
  </link>
  <link name="right_pad">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.0075 0.04"/></geometry></collision>
  </link>
  <link name="tcp"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330" velocity="2.0943951023931953"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.1273" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="330" velocity="2.0943951023931953"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="-0.612 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="-0.5723 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0 0.163941" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.1157" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="56" velocity="3.141592653589793"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="flange"/>
    <origin xyz="0 0 0.0922" rpy="0 0 0"/>
  </joint>
  <joint name="gripper_mount_joint" type="fixed">
    <parent link="flange"/><child link="gripper_palm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- pads open: inner faces at y = +-0.068, centres 0.07175 m off the axis, at TCP height -->
  <joint name="left_pad_joint" type="fixed">
    <parent link="gripper_palm"/><child link="left_pad"/>
    <origin xyz="0 0.07175 0.20" rpy="0 0 0"/>
  </joint>
  <joint name="right_pad_joint" type="fixed">
    <parent link="gripper_palm"/><child link="right_pad"/>
    <origin xyz="0 -0.07175 0.20" rpy="0 0 0"/>
  </joint>
  <!-- fingers behind the pads, from the palm face (z 0.125) to the pad tips (z 0.22) -->
  <joint name="left_finger_joint" type="fixed">
    <parent link="gripper_palm"/><child link="left_finger"/>
    <origin xyz="0 0.0815 0.1725" rpy="0 0 0"/>
  </joint>
  <joint name="right_finger_joint" type="fixed">
    <parent link="gripper_palm"/><child link="right_finger"/>
    <origin xyz="0 -0.0815 0.1725" rpy="0 0 0"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="flange"/><child link="tcp"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
  </joint>
</robot>
