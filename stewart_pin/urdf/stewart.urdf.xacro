<?xml version="1.0"?>
<!-- stewart-pin: a 6-UPS Stewart platform with an optional 3-leg pneumatic weight-
     compensation system, as a kinematic TREE rooted at `world`; the nine spherical
     joints are loop closures listed in the .closures.yaml file beside the generated URDF.
     Processed by stewart_pin.model.generate_urdf(params) with the mapping
     params:=<yaml file of numbers>. -->
<robot name="stewart" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="params" default=""/>
  <xacro:property name="p" value="${xacro.load_yaml(xacro.arg('params'))}"/>
  <xacro:include filename="ups_leg.xacro"/>
  <xacro:include filename="platform.xacro"/>

  <material name="base"><color rgba="0.35 0.35 0.38 1"/></material>
  <material name="platform"><color rgba="0.55 0.6 0.68 1"/></material>
  <material name="payload"><color rgba="0.8 0.8 0.75 0.35"/></material>
  <material name="electric"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="electric_rod"><color rgba="0.75 0.78 0.82 1"/></material>
  <material name="pneumatic"><color rgba="0.9 0.5 0.1 1"/></material>
  <material name="pneumatic_rod"><color rgba="0.95 0.85 0.6 1"/></material>

  <link name="world"/>
  <link name="base">
    <visual>
      <origin xyz="0 0 ${p.plate.base_offset}" rpy="0 0 0"/>
      <geometry><cylinder radius="${p.plate.base_radius}" length="${p.plate.thickness}"/></geometry>
      <material name="base"/>
    </visual>
    <collision>
      <origin xyz="0 0 ${p.plate.base_offset}" rpy="0 0 0"/>
      <geometry><cylinder radius="${p.plate.base_radius}" length="${p.plate.thickness}"/></geometry>
    </collision>
  </link>
  <joint name="base_fixed" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <xacro:platform p="${p}"/>

  <xacro:ups_leg cfg="${p.legs[0]}"/>
  <xacro:ups_leg cfg="${p.legs[1]}"/>
  <xacro:ups_leg cfg="${p.legs[2]}"/>
  <xacro:ups_leg cfg="${p.legs[3]}"/>
  <xacro:ups_leg cfg="${p.legs[4]}"/>
  <xacro:ups_leg cfg="${p.legs[5]}"/>
  <xacro:platform_joint_frame name="${p.legs[0].name}" xyz="${p.legs[0].s_xyz}"/>
  <xacro:platform_joint_frame name="${p.legs[1].name}" xyz="${p.legs[1].s_xyz}"/>
  <xacro:platform_joint_frame name="${p.legs[2].name}" xyz="${p.legs[2].s_xyz}"/>
  <xacro:platform_joint_frame name="${p.legs[3].name}" xyz="${p.legs[3].s_xyz}"/>
  <xacro:platform_joint_frame name="${p.legs[4].name}" xyz="${p.legs[4].s_xyz}"/>
  <xacro:platform_joint_frame name="${p.legs[5].name}" xyz="${p.legs[5].s_xyz}"/>
  <xacro:if value="${p.pwcs}">
    <xacro:ups_leg cfg="${p.legs[6]}"/>
    <xacro:ups_leg cfg="${p.legs[7]}"/>
    <xacro:ups_leg cfg="${p.legs[8]}"/>
    <xacro:platform_joint_frame name="${p.legs[6].name}" xyz="${p.legs[6].s_xyz}"/>
    <xacro:platform_joint_frame name="${p.legs[7].name}" xyz="${p.legs[7].s_xyz}"/>
    <xacro:platform_joint_frame name="${p.legs[8].name}" xyz="${p.legs[8].s_xyz}"/>
  </xacro:if>
</robot>
