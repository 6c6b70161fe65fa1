<?xml version="1.0"?>
<!-- mmh's mobile manipulator: the base (B = base_link, REP-103: x forward, z up, on the floor
     between the wheels), the 6-DOF arm on its deck, the flange (E), the eye-in-hand camera's
     optical frame (C: z along the optical axis, x along the image's rows) and the gripper's tool
     centre point (G). config/robot.yaml names the links it reads: arm.base_link, arm.tip_link,
     arm.camera_link, gripper.tool_link. Angles in radians, lengths in metres. check_urdf accepts
     it (tests/cli/cli_test.sh). The base's box is documentation: robot.yaml's base: is what the
     footprint checks read. -->
<robot name="mmh">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.40"/>
      <geometry><box size="0.80 0.60 0.80"/></geometry>
    </collision>
  </link>
  <link name="arm_base_link"/>
  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="arm_base_link"/>
    <origin xyz="0.15 0 0.80" rpy="0 0 0"/>
  </joint>
  <link name="link1"/>
  <joint name="waist" type="revolute">
    <parent link="arm_base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.0471975511965976" effort="100"/>
  </joint>
  <link name="link2"/>
  <joint name="shoulder" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.9198621771937625" upper="1.9198621771937625" velocity="1.0471975511965976" effort="100"/>
  </joint>
  <link name="link3"/>
  <joint name="elbow" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.55" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" velocity="1.0471975511965976" effort="100"/>
  </joint>
  <link name="link4"/>
  <joint name="forearm" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.5707963267948966" effort="100"/>
  </joint>
  <link name="link5"/>
  <joint name="wrist" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6179938779914944" upper="2.6179938779914944" velocity="1.5707963267948966" effort="100"/>
  </joint>
  <link name="link6"/>
  <joint name="flange" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" velocity="2.0943951023931953" effort="100"/>
  </joint>
  <link name="flange"/>
  <joint name="flange_fixed" type="fixed">
    <parent link="link6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- The camera 5 cm in front of the flange, image x along -y_E. -->
  <link name="camera_optical"/>
  <joint name="camera_mount" type="fixed">
    <parent link="flange"/>
    <child link="camera_optical"/>
    <origin xyz="0 0 0.05" rpy="0 0 -1.5707963267948966"/>
  </joint>
  <!-- The two-finger gripper's tool centre point between the fingertips: z along the
       fingers, the fingers closing along x. -->
  <link name="tool0"/>
  <joint name="tcp" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.20" rpy="0 0 0"/>
  </joint>
</robot>
