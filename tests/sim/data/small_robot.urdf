<?xml version="1.0"?>
<!-- A second, non-Bioloid model: a cylinder body on two sphere wheels-that-are-legs, a fixed
     sphere "head" and a horizontal cylinder "tail" that makes it a tripod. Cylinders lie along their local z as in URDF. -->
<robot name="small_robot">
  <link name="body">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="6e-4" iyy="6e-4" izz="4e-4"/>
    </inertial>
    <collision><geometry><cylinder radius="0.04" length="0.1"/></geometry></collision>
  </link>
  <joint name="head_mount" type="fixed">
    <parent link="body"/>
    <child link="head"/>
    <origin xyz="0 0 0.08"/>
  </joint>
  <link name="head">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="4e-5" iyy="4e-5" izz="4e-5"/>
    </inertial>
    <collision><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <joint name="left_hip" type="revolute">
    <parent link="body"/>
    <child link="left_leg"/>
    <origin xyz="0 0.05 -0.05"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1"/>
  </joint>
  <link name="left_leg">
    <inertial>
      <origin xyz="0 0 -0.04"/>
      <mass value="0.1"/>
      <inertia ixx="6e-5" iyy="6e-5" izz="1e-5"/>
    </inertial>
    <collision><origin xyz="0 0 -0.04"/><geometry><cylinder radius="0.01" length="0.08"/></geometry></collision>
    <collision><origin xyz="0 0 -0.08"/><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <joint name="right_hip" type="revolute">
    <parent link="body"/>
    <child link="right_leg"/>
    <origin xyz="0 -0.05 -0.05"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1"/>
  </joint>
  <link name="right_leg">
    <inertial>
      <origin xyz="0 0 -0.04"/>
      <mass value="0.1"/>
      <inertia ixx="6e-5" iyy="6e-5" izz="1e-5"/>
    </inertial>
    <collision><origin xyz="0 0 -0.04"/><geometry><cylinder radius="0.01" length="0.08"/></geometry></collision>
    <collision><origin xyz="0 0 -0.08"/><geometry><sphere radius="0.02"/></geometry></collision>
  </link>
  <joint name="tail_mount" type="fixed">
    <parent link="body"/>
    <child link="tail"/>
    <origin xyz="-0.06 0 -0.14" rpy="0 1.5708 0"/>
  </joint>
  <link name="tail">
    <inertial>
      <mass value="0.05"/>
      <inertia ixx="1e-5" iyy="1e-5" izz="2e-6"/>
    </inertial>
    <collision><geometry><cylinder radius="0.01" length="0.04"/></geometry></collision>
  </link>
</robot>
