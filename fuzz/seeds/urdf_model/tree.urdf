<robot name="tree">
  <link name="world"/>
  <link name="base"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <link name="slider"><inertial><origin xyz="0.1 0 0" rpy="0.3 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0 0 0.2" rpy="0 0.2 0"/><mass value="1.5"/>
    <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.005"/></inertial></link>
  <link name="cover"><inertial><mass value="0.2"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="tool0"/>
  <joint name="fix" type="fixed"><parent link="world"/><child link="base"/></joint>
  <joint name="j1" type="continuous"><parent link="world"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="prismatic"><parent link="arm"/><child link="slider"/>
    <origin xyz="0 0 0.3" rpy="0.5 0 0"/><axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="1"/>
    <dynamics damping="0.1" friction="0.2"/></joint>
  <joint name="j3" type="revolute"><parent link="arm"/><child link="cover"/>
    <origin xyz="0.1 0 0.1" rpy="0 0 1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j_tool" type="fixed"><parent link="slider"/><child link="tool0"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/></joint>
</robot>
