<?xml version="1.0"?>
<!-- Contact creep rig (tests/sim/creep_test.cc): one free 0.3 kg box the size of a Bioloid sole
     (10 x 6 x 2 cm), no joints, no servos. Inertia of a solid box: m (b^2 + c^2) / 12. -->
<robot name="sole_box">
  <link name="box">
    <inertial>
      <mass value="0.3"/>
      <inertia ixx="1.0e-4" iyy="2.6e-4" izz="3.4e-4"/>
    </inertial>
    <collision><geometry><box size="0.1 0.06 0.02"/></geometry></collision>
  </link>
</robot>
