<?xml version="1.0"?>
<!-- The project's own PR2: primitive geometry written for this project. Joint names, axes, origins and
     limits follow Drake's pr2_simplified.urdf; masses and shapes are rough approximations of a real PR2
     (0.668 m square base, shoulders at y = +-0.188 m, 1.0 m from shoulder to tool frame).
     The base chain is world -> z -> x -> y -> theta so that the base can ride an elevator car; the
     base drives with at most 1000 N / 300 N m, so it cannot shove furniture out of its way.
     Only the base carries collision geometry: the executive keeps the rest away from obstacles by planning. -->
<robot name="pr2">
  <material name="White"><color rgba="0.92 0.92 0.9 1"/></material>
  <material name="Grey"><color rgba="0.45 0.45 0.48 1"/></material>
  <material name="Dark"><color rgba="0.15 0.15 0.17 1"/></material>
  <material name="Blue"><color rgba="0.2 0.35 0.75 1"/></material>
  <material name="Red"><color rgba="0.75 0.2 0.2 1"/></material>
  <link name="world"/>
  <link name="base_link_z">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00017" ixy="0" ixz="0" iyy="0.00017" iyz="0" izz="0.00017"/>
    </inertial>
  </link>
  <link name="base_link_0">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00017" ixy="0" ixz="0" iyy="0.00017" iyz="0" izz="0.00017"/>
    </inertial>
  </link>
  <link name="base_link_1">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00017" ixy="0" ixz="0" iyy="0.00017" iyz="0" izz="0.00017"/>
    </inertial>
  </link>
  <joint name="z" type="prismatic">
    <parent link="world"/>
    <child link="base_link_z"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-10" upper="100" effort="100000" velocity="2"/>
  </joint>
  <transmission name="z_trans" type="SimpleTransmission">
    <actuator name="z_motor"/>
    <joint name="z"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <joint name="x" type="prismatic">
    <parent link="base_link_z"/>
    <child link="base_link_0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="1000" velocity="1"/>
  </joint>
  <transmission name="x_trans" type="SimpleTransmission">
    <actuator name="x_motor"/>
    <joint name="x"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <joint name="y" type="prismatic">
    <parent link="base_link_0"/>
    <child link="base_link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1000" upper="1000" effort="1000" velocity="1"/>
  </joint>
  <transmission name="y_trans" type="SimpleTransmission">
    <actuator name="y_motor"/>
    <joint name="y"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <joint name="theta" type="continuous">
    <parent link="base_link_1"/>
    <child link="base_footprint"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="300" velocity="2"/>
  </joint>
  <transmission name="theta_trans" type="SimpleTransmission">
    <actuator name="theta_motor"/>
    <joint name="theta"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="base_footprint">
    <inertial>
      <mass value="1.0"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00167" ixy="0" ixz="0" iyy="0.00167" iyz="0" izz="0.00167"/>
    </inertial>
  </link>
  <joint name="base_footprint_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.051" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <inertial>
      <mass value="116.0"/>
      <origin xyz="-0.061 0 0.24"/>
      <inertia ixx="5.36620" ixy="0" ixz="0" iyy="5.36620" iyz="0" izz="8.62700"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.144" rpy="0 0 0"/>
      <geometry><box size="0.668 0.668 0.33"/></geometry>
      <material name="White"/>
    </visual>
    <visual>
      <origin xyz="0.32 0 0.2" rpy="0 0 0"/>
      <geometry><box size="0.05 0.4 0.06"/></geometry>
      <material name="Dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.144" rpy="0 0 0"/>
      <geometry><box size="0.668 0.668 0.33"/></geometry>
    </collision>
  </link>
  <joint name="torso_lift_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="torso_lift_link"/>
    <origin xyz="-0.05 0 0.739675" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.31" effort="10000" velocity="0.013"/>
    <dynamics damping="20000"/>
  </joint>
  <transmission name="torso_lift_trans" type="SimpleTransmission">
    <actuator name="torso_lift_motor"/>
    <joint name="torso_lift_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="torso_lift_link">
    <inertial>
      <mass value="36.4"/>
      <origin xyz="-0.1 0 -0.09"/>
      <inertia ixx="2.31292" ixy="0" ixz="0" iyy="2.21433" iyz="0" izz="0.64458"/>
    </inertial>
    <visual>
      <origin xyz="-0.08 0 -0.3" rpy="0 0 0"/>
      <geometry><box size="0.28 0.3 0.78"/></geometry>
      <material name="Grey"/>
    </visual>
    <visual>
      <origin xyz="-0.05 0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.3 0.46 0.12"/></geometry>
      <material name="White"/>
    </visual>
  </link>
  <joint name="head_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="head_pan_link"/>
    <origin xyz="-0.01707 0.0 0.38145" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.007" upper="3.007" effort="2.645" velocity="6"/>
  </joint>
  <transmission name="head_pan_trans" type="SimpleTransmission">
    <actuator name="head_pan_motor"/>
    <joint name="head_pan_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="head_pan_link">
    <inertial>
      <mass value="1.6"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00267" ixy="0" ixz="0" iyy="0.00267" iyz="0" izz="0.00267"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.2"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="head_tilt_joint" type="revolute">
    <parent link="head_pan_link"/>
    <child link="head_tilt_link"/>
    <origin xyz="0.068 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.471238" upper="1.39626" effort="15" velocity="5"/>
  </joint>
  <transmission name="head_tilt_trans" type="SimpleTransmission">
    <actuator name="head_tilt_motor"/>
    <joint name="head_tilt_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="head_tilt_link">
    <inertial>
      <mass value="1.75"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.01522" ixy="0" ixz="0" iyy="0.00538" iyz="0" izz="0.01641"/>
    </inertial>
    <visual>
      <origin xyz="-0.065 0 0.04" rpy="0 0 0"/>
      <geometry><box size="0.16 0.32 0.1"/></geometry>
      <material name="White"/>
    </visual>
    <visual>
      <origin xyz="0.0 -0.109 0.0995" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.02" length="0.03"/></geometry>
      <material name="Dark"/>
    </visual>
  </link>
  <joint name="high_def_frame_joint" type="fixed">
    <parent link="head_tilt_link"/>
    <child link="high_def_frame"/>
    <origin xyz="0.0232 -0.109 0.0995" rpy="0 0 0"/>
  </joint>
  <link name="high_def_frame">
  </link>
  <joint name="high_def_optical_frame_joint" type="fixed">
    <parent link="high_def_frame"/>
    <child link="high_def_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0.0 -1.57079632679"/>
  </joint>
  <link name="high_def_optical_frame">
  </link>
  <!-- The head plate (as in pr2_simplified.urdf) and the Kinect that TUM's PR2 carried on a mount on top of
       its head: its RGB camera about 0.2 m behind and 0.17 m above the plate, looking along the head. -->
  <joint name="head_plate_frame_joint" type="fixed">
    <parent link="head_tilt_link"/>
    <child link="head_plate_frame"/>
    <origin xyz="0.0232 0 0.0645" rpy="0 0 0"/>
  </joint>
  <link name="head_plate_frame">
  </link>
  <joint name="head_mount_kinect_rgb_joint" type="fixed">
    <parent link="head_plate_frame"/>
    <child link="head_mount_kinect_rgb_link"/>
    <origin xyz="-0.2 0 0.17" rpy="0 0 0"/>
  </joint>
  <link name="head_mount_kinect_rgb_link">
    <visual>
      <origin xyz="-0.02 0.0125 0" rpy="0 0 0"/>
      <geometry><box size="0.038 0.28 0.064"/></geometry>
      <material name="Dark"/>
    </visual>
    <visual>  <!-- the mount, down to the back of the head, out of the camera's view -->
      <origin xyz="0.002 0.0125 -0.0885" rpy="0 0 0"/>
      <geometry><box size="0.08 0.05 0.112"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="head_mount_kinect_rgb_optical_frame_joint" type="fixed">
    <parent link="head_mount_kinect_rgb_link"/>
    <child link="head_mount_kinect_rgb_optical_frame"/>
    <origin xyz="0 0 0" rpy="-1.57079632679 0.0 -1.57079632679"/>
  </joint>
  <link name="head_mount_kinect_rgb_optical_frame">
  </link>
  <joint name="r_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="r_shoulder_pan_link"/>
    <origin xyz="0.0 -0.188 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.2853981634" upper="0.714601836603" effort="30" velocity="2.088"/>
  </joint>
  <transmission name="r_shoulder_pan_trans" type="SimpleTransmission">
    <actuator name="r_shoulder_pan_motor"/>
    <joint name="r_shoulder_pan_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="r_shoulder_pan_link">
    <inertial>
      <mass value="25.8"/>
      <origin xyz="0 0 -0.1"/>
      <inertia ixx="0.27950" ixy="0" ixz="0" iyy="0.27950" iyz="0" izz="0.17200"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.3"/></geometry>
      <material name="White"/>
    </visual>
  </link>
  <joint name="r_shoulder_lift_joint" type="revolute">
    <parent link="r_shoulder_pan_link"/>
    <child link="r_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
  </joint>
  <transmission name="r_shoulder_lift_trans" type="SimpleTransmission">
    <actuator name="r_shoulder_lift_motor"/>
    <joint name="r_shoulder_lift_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="r_shoulder_lift_link">
    <inertial>
      <mass value="2.74"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.01028" ixy="0" ixz="0" iyy="0.01028" iyz="0" izz="0.01028"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.07" length="0.16"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="r_upper_arm_roll_joint" type="revolute">
    <parent link="r_shoulder_lift_link"/>
    <child link="r_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.9" upper="0.8" effort="30" velocity="3.27"/>
  </joint>
  <transmission name="r_upper_arm_roll_trans" type="SimpleTransmission">
    <actuator name="r_upper_arm_roll_motor"/>
    <joint name="r_upper_arm_roll_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="r_upper_arm_roll_link">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00004" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00004"/>
    </inertial>
  </link>
  <joint name="r_upper_arm_joint" type="fixed">
    <parent link="r_upper_arm_roll_link"/>
    <child link="r_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_upper_arm_link">
    <inertial>
      <mass value="6.0"/>
      <origin xyz="0.21 0 0"/>
      <inertia ixx="0.01440" ixy="0" ixz="0" iyy="0.08720" iyz="0" izz="0.08720"/>
    </inertial>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><box size="0.34 0.12 0.12"/></geometry>
      <material name="Blue"/>
    </visual>
  </link>
  <joint name="r_elbow_flex_joint" type="revolute">
    <parent link="r_upper_arm_link"/>
    <child link="r_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0.00" effort="30" velocity="3.3"/>
  </joint>
  <transmission name="r_elbow_flex_trans" type="SimpleTransmission">
    <actuator name="r_elbow_flex_motor"/>
    <joint name="r_elbow_flex_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="r_elbow_flex_link">
    <inertial>
      <mass value="1.9"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00317" ixy="0" ixz="0" iyy="0.00317" iyz="0" izz="0.00317"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="r_forearm_roll_joint" type="continuous">
    <parent link="r_elbow_flex_link"/>
    <child link="r_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <transmission name="r_forearm_roll_trans" type="SimpleTransmission">
    <actuator name="r_forearm_roll_motor"/>
    <joint name="r_forearm_roll_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="r_forearm_roll_link">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00004" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00004"/>
    </inertial>
  </link>
  <joint name="r_forearm_joint" type="fixed">
    <parent link="r_forearm_roll_link"/>
    <child link="r_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_forearm_link">
    <inertial>
      <mass value="2.7"/>
      <origin xyz="0.18 0 0"/>
      <inertia ixx="0.00365" ixy="0" ixz="0" iyy="0.02207" iyz="0" izz="0.02207"/>
    </inertial>
    <visual>
      <origin xyz="0.17 0 0" rpy="0 0 0"/>
      <geometry><box size="0.27 0.09 0.09"/></geometry>
      <material name="White"/>
    </visual>
  </link>
  <joint name="r_wrist_flex_joint" type="revolute">
    <parent link="r_forearm_link"/>
    <child link="r_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="0.0" effort="10" velocity="3.078"/>
  </joint>
  <transmission name="r_wrist_flex_trans" type="SimpleTransmission">
    <actuator name="r_wrist_flex_motor"/>
    <joint name="r_wrist_flex_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="r_wrist_flex_link">
    <inertial>
      <mass value="0.6"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00025" ixy="0" ixz="0" iyy="0.00025" iyz="0" izz="0.00025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.035" length="0.08"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="r_wrist_roll_joint" type="continuous">
    <parent link="r_wrist_flex_link"/>
    <child link="r_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3.6"/>
  </joint>
  <transmission name="r_wrist_roll_trans" type="SimpleTransmission">
    <actuator name="r_wrist_roll_motor"/>
    <joint name="r_wrist_roll_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="r_wrist_roll_link">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00004" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00004"/>
    </inertial>
  </link>
  <joint name="r_gripper_palm_joint" type="fixed">
    <parent link="r_wrist_roll_link"/>
    <child link="r_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_gripper_palm_link">
    <inertial>
      <mass value="0.58"/>
      <origin xyz="0.066 0 0"/>
      <inertia ixx="0.00043" ixy="0" ixz="0" iyy="0.00060" iyz="0" izz="0.00079"/>
    </inertial>
    <visual>
      <origin xyz="0.06 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.05"/></geometry>
      <material name="Dark"/>
    </visual>
  </link>
  <joint name="r_gripper_tool_joint" type="fixed">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <link name="r_gripper_tool_frame">
  </link>
  <joint name="r_gripper_l_finger_joint" type="prismatic">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_l_finger_link"/>
    <origin xyz="0.11 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.06" effort="100" velocity="0.2"/>
  </joint>
  <transmission name="r_gripper_l_finger_trans" type="SimpleTransmission">
    <actuator name="r_gripper_l_finger_motor"/>
    <joint name="r_gripper_l_finger_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="r_gripper_l_finger_link">
    <inertial>
      <mass value="0.17"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00013" iyz="0" izz="0.00012"/>
    </inertial>
    <visual>
      <origin xyz="0.045 0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.01 0.03"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="r_gripper_r_finger_joint" type="prismatic">
    <parent link="r_gripper_palm_link"/>
    <child link="r_gripper_r_finger_link"/>
    <origin xyz="0.11 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.06" effort="100" velocity="0.2"/>
  </joint>
  <transmission name="r_gripper_r_finger_trans" type="SimpleTransmission">
    <actuator name="r_gripper_r_finger_motor"/>
    <joint name="r_gripper_r_finger_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="r_gripper_r_finger_link">
    <inertial>
      <mass value="0.17"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00013" iyz="0" izz="0.00012"/>
    </inertial>
    <visual>
      <origin xyz="0.045 -0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.01 0.03"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="l_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="l_shoulder_pan_link"/>
    <origin xyz="0.0 0.188 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.714601836603" upper="2.2853981634" effort="30" velocity="2.088"/>
  </joint>
  <transmission name="l_shoulder_pan_trans" type="SimpleTransmission">
    <actuator name="l_shoulder_pan_motor"/>
    <joint name="l_shoulder_pan_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="l_shoulder_pan_link">
    <inertial>
      <mass value="25.8"/>
      <origin xyz="0 0 -0.1"/>
      <inertia ixx="0.27950" ixy="0" ixz="0" iyy="0.27950" iyz="0" izz="0.17200"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.3"/></geometry>
      <material name="White"/>
    </visual>
  </link>
  <joint name="l_shoulder_lift_joint" type="revolute">
    <parent link="l_shoulder_pan_link"/>
    <child link="l_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
  </joint>
  <transmission name="l_shoulder_lift_trans" type="SimpleTransmission">
    <actuator name="l_shoulder_lift_motor"/>
    <joint name="l_shoulder_lift_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="l_shoulder_lift_link">
    <inertial>
      <mass value="2.74"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.01028" ixy="0" ixz="0" iyy="0.01028" iyz="0" izz="0.01028"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.07" length="0.16"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="l_upper_arm_roll_joint" type="revolute">
    <parent link="l_shoulder_lift_link"/>
    <child link="l_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="3.9" effort="30" velocity="3.27"/>
  </joint>
  <transmission name="l_upper_arm_roll_trans" type="SimpleTransmission">
    <actuator name="l_upper_arm_roll_motor"/>
    <joint name="l_upper_arm_roll_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="l_upper_arm_roll_link">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00004" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00004"/>
    </inertial>
  </link>
  <joint name="l_upper_arm_joint" type="fixed">
    <parent link="l_upper_arm_roll_link"/>
    <child link="l_upper_arm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_upper_arm_link">
    <inertial>
      <mass value="6.0"/>
      <origin xyz="0.21 0 0"/>
      <inertia ixx="0.01440" ixy="0" ixz="0" iyy="0.08720" iyz="0" izz="0.08720"/>
    </inertial>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><box size="0.34 0.12 0.12"/></geometry>
      <material name="Red"/>
    </visual>
  </link>
  <joint name="l_elbow_flex_joint" type="revolute">
    <parent link="l_upper_arm_link"/>
    <child link="l_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0.00" effort="30" velocity="3.3"/>
  </joint>
  <transmission name="l_elbow_flex_trans" type="SimpleTransmission">
    <actuator name="l_elbow_flex_motor"/>
    <joint name="l_elbow_flex_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="l_elbow_flex_link">
    <inertial>
      <mass value="1.9"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00317" ixy="0" ixz="0" iyy="0.00317" iyz="0" izz="0.00317"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="l_forearm_roll_joint" type="continuous">
    <parent link="l_elbow_flex_link"/>
    <child link="l_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <transmission name="l_forearm_roll_trans" type="SimpleTransmission">
    <actuator name="l_forearm_roll_motor"/>
    <joint name="l_forearm_roll_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="l_forearm_roll_link">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00004" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00004"/>
    </inertial>
  </link>
  <joint name="l_forearm_joint" type="fixed">
    <parent link="l_forearm_roll_link"/>
    <child link="l_forearm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_forearm_link">
    <inertial>
      <mass value="2.7"/>
      <origin xyz="0.18 0 0"/>
      <inertia ixx="0.00365" ixy="0" ixz="0" iyy="0.02207" iyz="0" izz="0.02207"/>
    </inertial>
    <visual>
      <origin xyz="0.17 0 0" rpy="0 0 0"/>
      <geometry><box size="0.27 0.09 0.09"/></geometry>
      <material name="White"/>
    </visual>
  </link>
  <joint name="l_wrist_flex_joint" type="revolute">
    <parent link="l_forearm_link"/>
    <child link="l_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="0.0" effort="10" velocity="3.078"/>
  </joint>
  <transmission name="l_wrist_flex_trans" type="SimpleTransmission">
    <actuator name="l_wrist_flex_motor"/>
    <joint name="l_wrist_flex_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="l_wrist_flex_link">
    <inertial>
      <mass value="0.6"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00025" ixy="0" ixz="0" iyy="0.00025" iyz="0" izz="0.00025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.035" length="0.08"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="l_wrist_roll_joint" type="continuous">
    <parent link="l_wrist_flex_link"/>
    <child link="l_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3.6"/>
  </joint>
  <transmission name="l_wrist_roll_trans" type="SimpleTransmission">
    <actuator name="l_wrist_roll_motor"/>
    <joint name="l_wrist_roll_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="l_wrist_roll_link">
    <inertial>
      <mass value="0.1"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00004" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00004"/>
    </inertial>
  </link>
  <joint name="l_gripper_palm_joint" type="fixed">
    <parent link="l_wrist_roll_link"/>
    <child link="l_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_gripper_palm_link">
    <inertial>
      <mass value="0.58"/>
      <origin xyz="0.066 0 0"/>
      <inertia ixx="0.00043" ixy="0" ixz="0" iyy="0.00060" iyz="0" izz="0.00079"/>
    </inertial>
    <visual>
      <origin xyz="0.06 0 0" rpy="0 0 0"/>
      <geometry><box size="0.1 0.08 0.05"/></geometry>
      <material name="Dark"/>
    </visual>
  </link>
  <joint name="l_gripper_tool_joint" type="fixed">
    <parent link="l_gripper_palm_link"/>
    <child link="l_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_gripper_tool_frame">
  </link>
  <joint name="l_gripper_l_finger_joint" type="prismatic">
    <parent link="l_gripper_palm_link"/>
    <child link="l_gripper_l_finger_link"/>
    <origin xyz="0.11 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.06" effort="100" velocity="0.2"/>
  </joint>
  <transmission name="l_gripper_l_finger_trans" type="SimpleTransmission">
    <actuator name="l_gripper_l_finger_motor"/>
    <joint name="l_gripper_l_finger_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="l_gripper_l_finger_link">
    <inertial>
      <mass value="0.17"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00013" iyz="0" izz="0.00012"/>
    </inertial>
    <visual>
      <origin xyz="0.045 0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.01 0.03"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
  <joint name="l_gripper_r_finger_joint" type="prismatic">
    <parent link="l_gripper_palm_link"/>
    <child link="l_gripper_r_finger_link"/>
    <origin xyz="0.11 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.06" effort="100" velocity="0.2"/>
  </joint>
  <transmission name="l_gripper_r_finger_trans" type="SimpleTransmission">
    <actuator name="l_gripper_r_finger_motor"/>
    <joint name="l_gripper_r_finger_joint"/>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <link name="l_gripper_r_finger_link">
    <inertial>
      <mass value="0.17"/>
      <origin xyz="0 0 0"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00013" iyz="0" izz="0.00012"/>
    </inertial>
    <visual>
      <origin xyz="0.045 -0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.09 0.01 0.03"/></geometry>
      <material name="Grey"/>
    </visual>
  </link>
</robot>
