<?xml version="1.0"?>
<!-- The Universal Robots UR10, from example-robot-data 6.0.0 (ros-industrial universal_robot, BSD, see LICENSE); mesh geometry removed by python/tools/strip_urdf_meshes.py. -->
<robot name="ur10">
  <gazebo>
    <plugin filename="libgazebo_ros_control.so" name="ros_control">
      
      
    </plugin>
  </gazebo>
  <link name="base_link">
    <inertial>
      <mass value="4.0" />
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0" />
      <inertia ixx="0.0061063308908" ixy="0.0" ixz="0.0" iyy="0.0061063308908" iyz="0.0" izz="0.01125" />
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link" />
    <child link="shoulder_link" />
    <origin rpy="0.0 0.0 0.0" xyz="0.0 0.0 0.1273" />
    <axis xyz="0 0 1" />
    <limit effort="330.0" lower="-6.28318530718" upper="6.28318530718" velocity="2.16" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="shoulder_link">
    <inertial>
      <mass value="7.778" />
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0" />
      <inertia ixx="0.0314743125769" ixy="0.0" ixz="0.0" iyy="0.0314743125769" iyz="0.0" izz="0.021875625" />
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link" />
    <child link="upper_arm_link" />
    <origin rpy="0.0 1.57079632679 0.0" xyz="0.0 0.220941 0.0" />
    <axis xyz="0 1 0" />
    <limit effort="330.0" lower="-6.28318530718" upper="6.28318530718" velocity="2.16" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <mass value="12.93" />
      <origin rpy="0 0 0" xyz="0.0 0.0 0.306" />
      <inertia ixx="0.421753803798" ixy="0.0" ixz="0.0" iyy="0.421753803798" iyz="0.0" izz="0.036365625" />
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link" />
    <child link="forearm_link" />
    <origin rpy="0.0 0.0 0.0" xyz="0.0 -0.1719 0.612" />
    <axis xyz="0 1 0" />
    <limit effort="150.0" lower="-3.14159265359" upper="3.14159265359" velocity="3.15" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="forearm_link">
    <inertial>
      <mass value="3.87" />
      <origin rpy="0 0 0" xyz="0.0 0.0 0.28615" />
      <inertia ixx="0.111069694097" ixy="0.0" ixz="0.0" iyy="0.111069694097" iyz="0.0" izz="0.010884375" />
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link" />
    <child link="wrist_1_link" />
    <origin rpy="0.0 1.57079632679 0.0" xyz="0.0 0.0 0.5723" />
    <axis xyz="0 1 0" />
    <limit effort="54.0" lower="-6.28318530718" upper="6.28318530718" velocity="3.2" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <mass value="1.96" />
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0" />
      <inertia ixx="0.0051082479567" ixy="0.0" ixz="0.0" iyy="0.0051082479567" iyz="0.0" izz="0.0055125" />
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link" />
    <child link="wrist_2_link" />
    <origin rpy="0.0 0.0 0.0" xyz="0.0 0.1149 0.0" />
    <axis xyz="0 0 1" />
    <limit effort="54.0" lower="-6.28318530718" upper="6.28318530718" velocity="3.2" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <mass value="1.96" />
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0" />
      <inertia ixx="0.0051082479567" ixy="0.0" ixz="0.0" iyy="0.0051082479567" iyz="0.0" izz="0.0055125" />
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link" />
    <child link="wrist_3_link" />
    <origin rpy="0.0 0.0 0.0" xyz="0.0 0.0 0.1157" />
    <axis xyz="0 1 0" />
    <limit effort="54.0" lower="-6.28318530718" upper="6.28318530718" velocity="3.2" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <mass value="0.202" />
      <origin rpy="0 0 0" xyz="0.0 0.0 0.0" />
      <inertia ixx="0.000526462289415" ixy="0.0" ixz="0.0" iyy="0.000526462289415" iyz="0.0" izz="0.000568125" />
    </inertial>
  </link>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link" />
    <child link="ee_link" />
    <origin rpy="0.0 0.0 1.57079632679" xyz="0.0 0.0922 0.0" />
  </joint>
  <link name="ee_link">
    <collision>
      <geometry>
        <box size="0.01 0.01 0.01" />
      </geometry>
      <origin rpy="0 0 0" xyz="-0.01 0 0" />
    </collision>
    <inertial>
      <mass value="0.0" />
      <origin rpy="0 0 0" xyz="0 0 0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <transmission name="shoulder_pan_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder_pan_joint">
      <hardwareInterface>hardware_interface/PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="shoulder_pan_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="shoulder_lift_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder_lift_joint">
      <hardwareInterface>hardware_interface/PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="shoulder_lift_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="elbow_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="elbow_joint">
      <hardwareInterface>hardware_interface/PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="elbow_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="wrist_1_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_1_joint">
      <hardwareInterface>hardware_interface/PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="wrist_1_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="wrist_2_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_2_joint">
      <hardwareInterface>hardware_interface/PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="wrist_2_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <transmission name="wrist_3_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wrist_3_joint">
      <hardwareInterface>hardware_interface/PositionJointInterface</hardwareInterface>
    </joint>
    <actuator name="wrist_3_motor">
      <mechanicalReduction>1</mechanicalReduction>
    </actuator>
  </transmission>
  <gazebo reference="shoulder_link">
    <selfCollide>true</selfCollide>
  </gazebo>
  <gazebo reference="upper_arm_link">
    <selfCollide>true</selfCollide>
  </gazebo>
  <gazebo reference="forearm_link">
    <selfCollide>true</selfCollide>
  </gazebo>
  <gazebo reference="wrist_1_link">
    <selfCollide>true</selfCollide>
  </gazebo>
  <gazebo reference="wrist_3_link">
    <selfCollide>true</selfCollide>
  </gazebo>
  <gazebo reference="wrist_2_link">
    <selfCollide>true</selfCollide>
  </gazebo>
  <gazebo reference="ee_link">
    <selfCollide>true</selfCollide>
  </gazebo>
  <link name="base">
    <inertial>
      <mass value="0.0" />
      <origin rpy="0 0 0" xyz="0 0 0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="base_link-base_fixed_joint" type="fixed">
    <origin rpy="0 0 -3.14159265359" xyz="0 0 0" />
    <parent link="base_link" />
    <child link="base" />
  </joint>
  <link name="tool0">
    <inertial>
      <mass value="0.0" />
      <origin rpy="0 0 0" xyz="0 0 0" />
      <inertia ixx="0.0" ixy="0.0" ixz="0.0" iyy="0.0" iyz="0.0" izz="0.0" />
    </inertial>
  </link>
  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <origin rpy="-1.57079632679 0 0" xyz="0 0.0922 0" />
    <parent link="wrist_3_link" />
    <child link="tool0" />
  </joint>
  <link name="world" />
  <joint name="world_joint" type="fixed">
    <parent link="world" />
    <child link="base_link" />
    <origin rpy="0.0 0.0 0.0" xyz="0.0 0.0 0.0" />
  </joint>
</robot>
