<?xml version="1.0"?>
<!-- Contact creep rig (tests/sim/creep_test.cc): the Bioloid's left foot alone, its inertial and
     both collision boxes copied from worker/models/bioloid.urdf (l_foot), free on the floor.
     The tests load it with a vertical force standing in for the robot above it. Named l_foot so
     World::left_sole() reads it. -->
<robot name="lone_foot">
  <link name="l_foot">
    <inertial>
      <origin xyz="-0.0101989 0 -0.0157801" rpy="0 0 0"/>
      <mass value="0.03575"/>
      <inertia ixx="1.17079e-05" ixy="0" ixz="2.47208e-06" iyy="3.23077e-05" iyz="0" izz="3.18325e-05"/>
    </inertial>
    <collision>
      <origin xyz="-0.016 0 -0.009" rpy="0 0 0"/>
      <geometry><box size="0.083 0.029 0.0405"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.0277" rpy="0 0 0"/>
      <geometry><box size="0.101 0.061 0.009"/></geometry>
    </collision>
  </link>
</robot>
