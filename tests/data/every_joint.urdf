<?xml version="1.0"?>
<!--
  A robot written by hand for the kinematics tests: every joint type (revolute, continuous,
  prismatic, fixed; floating and planar on side branches), axes along -X, -Y, -Z and in general
  directions (not normalised), rotated origins on moving and fixed joints, a default origin,
  a mimic joint on the chain (multiplier and offset), a mimic joint driven from a side branch,
  and two leaves at the same depth (flange and pinch) so that the default tip needs the
  tie-break. Lengths in metres, angles in radians.
-->
<robot name="every_joint">
  <link name="world"/>
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="l3"/>
  <link name="l4"/>
  <link name="l5"/>
  <link name="l6"/>
  <link name="l7"/>
  <link name="l8"/>
  <link name="flange"/>
  <link name="finger"/>
  <link name="pinch"/>
  <link name="camera"/>
  <link name="slider"/>

  <joint name="mount" type="fixed">
    <origin xyz="0.1 -0.2 0.05" rpy="0.1 0.2 0.3"/>
    <parent link="world"/>
    <child link="base"/>
  </joint>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <origin xyz="0.05 0.02 0.1" rpy="0.3 -0.2 0.1"/>
    <parent link="l1"/>
    <child link="l2"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="j3" type="prismatic">
    <origin xyz="0.4 0 0" rpy="0 0.5 0"/>
    <parent link="l2"/>
    <child link="l3"/>
    <axis xyz="1 2 -2"/>
    <limit lower="-0.1" upper="0.25" effort="10" velocity="1"/>
  </joint>
  <joint name="j4" type="continuous">
    <origin xyz="0 0.1 0"/>
    <parent link="l3"/>
    <child link="l4"/>
    <axis xyz="-1 0 0"/>
  </joint>
  <joint name="wrist_offset" type="fixed">
    <origin xyz="0.02 0 0.03" rpy="-0.4 0 0.7"/>
    <parent link="l4"/>
    <child link="l5"/>
  </joint>
  <joint name="j5_mimic" type="revolute">
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <parent link="l5"/>
    <child link="l6"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
    <mimic joint="j2" multiplier="-1.5" offset="0.2"/>
  </joint>
  <joint name="j6" type="prismatic">
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <parent link="l6"/>
    <child link="l7"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.08" effort="10" velocity="1"/>
  </joint>
  <joint name="j7" type="revolute">
    <origin rpy="1.5707963267948966 0 0"/>
    <parent link="l7"/>
    <child link="l8"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="1"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <origin xyz="0 0 0.06" rpy="0 1.57079632679 0"/>
    <parent link="l8"/>
    <child link="flange"/>
  </joint>

  <!-- Side branches. -->
  <joint name="finger_joint" type="prismatic">
    <origin xyz="0 0.05 0" rpy="0 0 0"/>
    <parent link="l2"/>
    <child link="finger"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="1"/>
  </joint>
  <joint name="pinch_joint" type="prismatic">
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <parent link="l8"/>
    <child link="pinch"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.1" effort="10" velocity="1"/>
    <mimic joint="finger_joint" multiplier="2" offset="0.001"/>
  </joint>
  <joint name="camera_mount" type="floating">
    <parent link="l4"/>
    <child link="camera"/>
  </joint>
  <joint name="base_slider" type="planar">
    <parent link="base"/>
    <child link="slider"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
