<?xml version="1.0"?>
<!--
  Universal Robots UR5e: kinematics only (no meshes, no inertia).

  Where the numbers come from:
  * Geometry: Universal Robots, "DH parameters for calculations of kinematics and dynamics"
    (universal-robots.com, support article, UR5e column), standard DH
    A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i):
      d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333, d5 = 0.0997, d6 = 0.0996 (m),
      alpha1 = pi/2, alpha4 = pi/2, alpha5 = -pi/2, all other a, d, alpha zero.
    Each joint's <origin> below is the previous DH step Tz(d) Tx(a) Rx(alpha), every axis is
    the DH z axis, so link i's frame is DH frame i-1 and tool0 is DH frame 6 (the flange).
    (ur_description's base_link is turned by pi about z against this base; not reproduced.)
  * Joint ranges: +-360 deg for every joint, UR5e technical specification (User Manual, e-Series,
    "Technical specifications": working range +-360 deg on all joints), except the elbow, kept
    to +-180 deg as in ur_description's joint_limits.yaml (beyond it the arm meets itself).
  * Speeds: 180 deg/s = 3.14159 rad/s for every joint, same specification ("Joint ranges and
    speeds": base, shoulder, elbow 180 deg/s; wrists 180 deg/s).
-->
<robot name="ur5e">
  <link name="base_link"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="tool0"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="28"/>
  </joint>
  <joint name="flange" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
</robot>
