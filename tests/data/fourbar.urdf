<?xml version="1.0"?>
<!--
  Planar parallelogram four-bar for the loader tests (tests/closed_chain/).

  All joints are revolute about y; the mechanism moves in the x-z plane and hangs under gravity
  (Pinocchio's default gravity, -9.81 m/s^2 along z).
    crank_joint      ground to crank       at the origin; crank length L = 0.3 m, along -z at q = 0
    coupler_joint    crank to coupler      at the crank tip; coupler length d = 0.5 m, along +x
    rocker_joint     ground to rocker      at x = d; rocker length L = 0.3 m, along -z at q = 0
    rocker_tip_joint rocker to rocker_tip  fixed, at the rocker's tip; rocker_tip is massless and
                                           Pinocchio merges it into the rocker
  The spherical loop makes the coupler's far end coincide with the rocker's tip. Since the ground
  and coupler have the same length d and the crank and rocker the same length L, the closed chain
  is a parallelogram: q_rocker = q_crank and q_coupler = -q_crank (the coupler translates without
  rotating), whatever the masses.
-->
<robot name="fourbar">
  <link name="ground"/>

  <joint name="crank_joint" type="revolute">
    <parent link="ground"/>
    <child link="crank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.2" upper="3.2" effort="10" velocity="10"/>
  </joint>
  <link name="crank">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0075" ixy="0" ixz="0" iyy="0.0075" iyz="0" izz="0.0001"/>
    </inertial>
  </link>

  <joint name="coupler_joint" type="revolute">
    <parent link="crank"/>
    <child link="coupler"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.2" upper="3.2" effort="10" velocity="10"/>
  </joint>
  <link name="coupler">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.042" iyz="0" izz="0.042"/>
    </inertial>
  </link>

  <joint name="rocker_joint" type="revolute">
    <parent link="ground"/>
    <child link="rocker"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.2" upper="3.2" effort="10" velocity="10"/>
  </joint>
  <link name="rocker">
    <inertial>
      <origin xyz="0 0 -0.15" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.011" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.0002"/>
    </inertial>
  </link>

  <joint name="rocker_tip_joint" type="fixed">
    <parent link="rocker"/>
    <child link="rocker_tip"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/>
  </joint>
  <link name="rocker_tip"/>

  <!-- The closure: coupler's far end (x = d in the coupler frame) == rocker tip. -->
  <loop name="fourbar_closure" type="spherical">
    <predecessor link="coupler"><origin xyz="0.5 0 0" rpy="0 0 0"/></predecessor>
    <successor link="rocker_tip"><origin xyz="0 0 0" rpy="0 0 0"/></successor>
    <axis xyz="0 1 0"/>
  </loop>
</robot>
