<?xml version="1.0"?>
<!--
  PUMA 560: the same arm as kb/robots/puma560.json, written as URDF (kinematics only).

  Where the numbers come from: the standard DH table of Corke's Robotics Toolbox (puma560),
  every digit as in puma560.json and docs/motor.md (a2 = 0.4318, a3 = 0.0203, d1 = 0.67183 with
  the pedestal, d3 = 0.15005, d4 = 0.4318 m; twists pi/2, 0, -pi/2, pi/2, -pi/2, 0). Each joint's
  <origin> is the previous DH step Tz(d) Tx(a) Rx(alpha); every axis is the DH z axis, so link i
  is DH frame i-1 and "flange" is DH frame 6. Limits as in puma560.json; the speeds are the
  conservative choices explained there (not from a datasheet). "tcp" is the gripper's tool centre
  point, 0.12 m along the flange z axis.
-->
<robot name="puma560">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="flange"/>
  <link name="tcp"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" velocity="1.0" effort="100"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.0 0 0.67183" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.7853981633974483" upper="3.9269908169872414" velocity="1.0" effort="100"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0.4318 0 0.0" rpy="0.0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" velocity="1.0" effort="100"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.9198621771937625" upper="2.9670597283903604" velocity="2.0" effort="100"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.0 0 0.4318" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" velocity="2.0" effort="100"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0.0 0 0.0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" velocity="2.0" effort="100"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="link_6"/><child link="flange"/>
    <origin xyz="0.0 0 0.0" rpy="0.0 0 0"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="flange"/><child link="tcp"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
</robot>
