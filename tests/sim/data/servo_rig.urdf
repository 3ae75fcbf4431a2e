<?xml version="1.0"?>
<!-- Test rig: a base fixed to the world carries two AX-12 servos.
     "turn" swings a 10 cm, 50 g arm about z (gravity does not load it), range +-2.5 rad;
     "lift" holds a 10 cm, 50 g arm horizontal against gravity about y, stops at +-0.5 rad. -->
<robot name="servo_rig">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0 0 0.5"/>
  </joint>
  <link name="base">
    <inertial>
      <mass value="0.2"/>
      <inertia ixx="1e-4" iyy="1e-4" izz="1e-4"/>
    </inertial>
    <collision><geometry><box size="0.04 0.04 0.04"/></geometry></collision>
  </link>
  <joint name="turn" type="revolute">
    <parent link="base"/>
    <child link="turn_arm"/>
    <origin xyz="0 0 0.03"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="1.62" velocity="5.34"/>
  </joint>
  <link name="turn_arm">
    <inertial>
      <origin xyz="0.05 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2e-6" iyy="4.3e-5" izz="4.3e-5"/>
    </inertial>
    <collision><origin xyz="0.05 0 0"/><geometry><box size="0.1 0.02 0.01"/></geometry></collision>
  </link>
  <joint name="lift" type="revolute">
    <parent link="base"/>
    <child link="lift_arm"/>
    <origin xyz="0 0 -0.03"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="1.62" velocity="5.34"/>
  </joint>
  <link name="lift_arm">
    <inertial>
      <origin xyz="0.05 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2e-6" iyy="4.3e-5" izz="4.3e-5"/>
    </inertial>
    <collision><origin xyz="0.05 0 0"/><geometry><box size="0.1 0.02 0.01"/></geometry></collision>
  </link>
  <!-- A board on the base, its x axis pointing up (pitch -90 degrees): at rest it reads +g. -->
  <joint name="accel_base_joint" type="fixed">
    <parent link="base"/>
    <child link="accel_base"/>
    <origin xyz="0.021 0 0" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="accel_base">
    <inertial>
      <mass value="0.008"/>
      <inertia ixx="1e-7" iyy="1e-7" izz="1e-7"/>
    </inertial>
  </link>
</robot>
