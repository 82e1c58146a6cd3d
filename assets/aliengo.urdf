<?xml version="1.0"?>
<!-- glissade's Unitree Aliengo, written by assets/tools/make_aliengo.py from the figures
     of unitreerobotics/unitree_ros robots/aliengo_description (BSD-3-Clause,
     Copyright (c) 2016-2022 HangZhou YuShu TECHNOLOGY CO.,LTD.). Rotors folded into their
     parent links, massless links removed, belly shell added. Units: m, kg, rad, N m. -->
<robot name="aliengo_glissade">
  <link name="trunk">
    <inertial>
      <origin xyz="0.00839019333 0.00365565227 0.000259961727" rpy="0 0 0"/>
      <mass value="12.228"/>
      <inertia ixx="0.0540269213" ixy="0.00168480639" ixz="0.000234603335" iyy="0.25875981" iyz="0.000119200172" izz="0.284296015"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.647 0.15 0.112"/></geometry>
    </collision>
  </link>
  <link name="belly_shell">
    <inertial>
      <origin xyz="0 0 -0.0245267319" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00213593325" ixy="1.25919079e-06" ixz="0" iyy="0.0181359522" iyz="0" izz="0.0195231011"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="belly_shell.obj"/></geometry>
    </collision>
  </link>
  <joint name="belly_shell_fixed" type="fixed">
    <origin xyz="0 0 -0.056" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="belly_shell"/>
  </joint>
  <link name="LF_hip">
    <inertial>
      <origin xyz="-0.0206763268 0.0161443628 -1.39761571e-05" rpy="0 0 0"/>
      <mass value="2.139"/>
      <inertia ixx="0.00255930704" ixy="-0.000642292708" ixz="1.89971884e-06" iyy="0.00413156697" iyz="1.25409415e-06" izz="0.00432770595"/>
    </inertial>
    <collision>
      <origin xyz="0 0.083 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.0418"/></geometry>
    </collision>
  </link>
  <joint name="LF_HAA" type="revolute">
    <origin xyz="0.2407 0.051 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="LF_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2217304763960306" upper="1.2217304763960306" effort="35.278" velocity="20"/>
    <dynamics damping="0.275" friction="0.4" armature="0.00172"/>
  </joint>
  <link name="LF_thigh">
    <inertial>
      <origin xyz="-0.00464704669 -0.0202824942 -0.0399470311" rpy="0 0 0"/>
      <mass value="0.771"/>
      <inertia ixx="0.00557799484" ixy="6.90628021e-05" ixz="-0.000348439756" iyy="0.00473442611" iyz="0.000614508456" izz="0.00149356151"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.043 0.0374 0.25"/></geometry>
    </collision>
  </link>
  <joint name="LF_HFE" type="revolute">
    <origin xyz="0 0.0868 0" rpy="0 0 0"/>
    <parent link="LF_hip"/>
    <child link="LF_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951" upper="4.1887902" effort="35.278" velocity="20"/>
    <dynamics damping="0.241" friction="0.335" armature="0.0139"/>
  </joint>
  <link name="LF_calf">
    <inertial>
      <origin xyz="0.002781 6.3e-05 -0.142518" rpy="0 0 0"/>
      <mass value="0.207"/>
      <inertia ixx="0.002129279" ixy="3.9e-08" ixz="5.757e-06" iyy="0.002141463" iyz="-5.16e-07" izz="3.7583e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.016 0.0208 0.25"/></geometry>
    </collision>
  </link>
  <joint name="LF_KFE" type="revolute">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="LF_thigh"/>
    <child link="LF_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.775073510670984" upper="-0.6457718232379019" effort="44.4" velocity="15.89"/>
    <dynamics damping="0.302" friction="0.429" armature="0.0151"/>
  </joint>
  <link name="LF_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.6854e-05" ixy="0" ixz="0" iyy="1.6854e-05" iyz="0" izz="1.6854e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0265"/></geometry>
    </collision>
  </link>
  <joint name="LF_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="LF_calf"/>
    <child link="LF_foot"/>
  </joint>
  <link name="RF_hip">
    <inertial>
      <origin xyz="-0.0206763268 -0.0161443628 -1.39761571e-05" rpy="0 0 0"/>
      <mass value="2.139"/>
      <inertia ixx="0.00255930704" ixy="0.000642292708" ixz="1.89971884e-06" iyy="0.00413156697" iyz="-1.25409415e-06" izz="0.00432770595"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.083 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.0418"/></geometry>
    </collision>
  </link>
  <joint name="RF_HAA" type="revolute">
    <origin xyz="0.2407 -0.051 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RF_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2217304763960306" upper="1.2217304763960306" effort="35.278" velocity="20"/>
    <dynamics damping="0.269" friction="0.425" armature="0.00267"/>
  </joint>
  <link name="RF_thigh">
    <inertial>
      <origin xyz="-0.00464704669 0.0202824942 -0.0399470311" rpy="0 0 0"/>
      <mass value="0.771"/>
      <inertia ixx="0.00557799484" ixy="-6.90628021e-05" ixz="-0.000348439756" iyy="0.00473442611" iyz="-0.000614508456" izz="0.00149356151"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.043 0.0374 0.25"/></geometry>
    </collision>
  </link>
  <joint name="RF_HFE" type="revolute">
    <origin xyz="0 -0.0868 0" rpy="0 0 0"/>
    <parent link="RF_hip"/>
    <child link="RF_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951" upper="4.1887902" effort="35.278" velocity="20"/>
    <dynamics damping="0.256" friction="0.311" armature="0.0134"/>
  </joint>
  <link name="RF_calf">
    <inertial>
      <origin xyz="0.002781 6.3e-05 -0.142518" rpy="0 0 0"/>
      <mass value="0.207"/>
      <inertia ixx="0.002129279" ixy="3.9e-08" ixz="5.757e-06" iyy="0.002141463" iyz="-5.16e-07" izz="3.7583e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.016 0.0208 0.25"/></geometry>
    </collision>
  </link>
  <joint name="RF_KFE" type="revolute">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="RF_thigh"/>
    <child link="RF_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.775073510670984" upper="-0.6457718232379019" effort="44.4" velocity="15.89"/>
    <dynamics damping="0.304" friction="0.312" armature="0.0152"/>
  </joint>
  <link name="RF_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.6854e-05" ixy="0" ixz="0" iyy="1.6854e-05" iyz="0" izz="1.6854e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0265"/></geometry>
    </collision>
  </link>
  <joint name="RF_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="RF_calf"/>
    <child link="RF_foot"/>
  </joint>
  <link name="LH_hip">
    <inertial>
      <origin xyz="0.0206763268 0.0161443628 -1.39761571e-05" rpy="0 0 0"/>
      <mass value="2.139"/>
      <inertia ixx="0.00255930704" ixy="0.000642292708" ixz="-1.89971884e-06" iyy="0.00413156697" iyz="1.25409415e-06" izz="0.00432770595"/>
    </inertial>
    <collision>
      <origin xyz="0 0.083 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.0418"/></geometry>
    </collision>
  </link>
  <joint name="LH_HAA" type="revolute">
    <origin xyz="-0.2407 0.051 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="LH_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2217304763960306" upper="1.2217304763960306" effort="35.278" velocity="20"/>
    <dynamics damping="0.285" friction="0.366" armature="0.0032"/>
  </joint>
  <link name="LH_thigh">
    <inertial>
      <origin xyz="-0.00464704669 -0.0202824942 -0.0399470311" rpy="0 0 0"/>
      <mass value="0.771"/>
      <inertia ixx="0.00557799484" ixy="6.90628021e-05" ixz="-0.000348439756" iyy="0.00473442611" iyz="0.000614508456" izz="0.00149356151"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.043 0.0374 0.25"/></geometry>
    </collision>
  </link>
  <joint name="LH_HFE" type="revolute">
    <origin xyz="0 0.0868 0" rpy="0 0 0"/>
    <parent link="LH_hip"/>
    <child link="LH_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951" upper="4.1887902" effort="35.278" velocity="20"/>
    <dynamics damping="0.26" friction="0.298" armature="0.0134"/>
  </joint>
  <link name="LH_calf">
    <inertial>
      <origin xyz="0.002781 6.3e-05 -0.142518" rpy="0 0 0"/>
      <mass value="0.207"/>
      <inertia ixx="0.002129279" ixy="3.9e-08" ixz="5.757e-06" iyy="0.002141463" iyz="-5.16e-07" izz="3.7583e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.016 0.0208 0.25"/></geometry>
    </collision>
  </link>
  <joint name="LH_KFE" type="revolute">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="LH_thigh"/>
    <child link="LH_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.775073510670984" upper="-0.6457718232379019" effort="44.4" velocity="15.89"/>
    <dynamics damping="0.306" friction="0.38" armature="0.0144"/>
  </joint>
  <link name="LH_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.6854e-05" ixy="0" ixz="0" iyy="1.6854e-05" iyz="0" izz="1.6854e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0265"/></geometry>
    </collision>
  </link>
  <joint name="LH_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="LH_calf"/>
    <child link="LH_foot"/>
  </joint>
  <link name="RH_hip">
    <inertial>
      <origin xyz="0.0206763268 -0.0161443628 -1.39761571e-05" rpy="0 0 0"/>
      <mass value="2.139"/>
      <inertia ixx="0.00255930704" ixy="-0.000642292708" ixz="-1.89971884e-06" iyy="0.00413156697" iyz="-1.25409415e-06" izz="0.00432770595"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.083 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.046" length="0.0418"/></geometry>
    </collision>
  </link>
  <joint name="RH_HAA" type="revolute">
    <origin xyz="-0.2407 -0.051 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RH_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2217304763960306" upper="1.2217304763960306" effort="35.278" velocity="20"/>
    <dynamics damping="0.312" friction="0.656" armature="0.00177"/>
  </joint>
  <link name="RH_thigh">
    <inertial>
      <origin xyz="-0.00464704669 0.0202824942 -0.0399470311" rpy="0 0 0"/>
      <mass value="0.771"/>
      <inertia ixx="0.00557799484" ixy="-6.90628021e-05" ixz="-0.000348439756" iyy="0.00473442611" iyz="-0.000614508456" izz="0.00149356151"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.043 0.0374 0.25"/></geometry>
    </collision>
  </link>
  <joint name="RH_HFE" type="revolute">
    <origin xyz="0 -0.0868 0" rpy="0 0 0"/>
    <parent link="RH_hip"/>
    <child link="RH_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951" upper="4.1887902" effort="35.278" velocity="20"/>
    <dynamics damping="0.269" friction="0.327" armature="0.0136"/>
  </joint>
  <link name="RH_calf">
    <inertial>
      <origin xyz="0.002781 6.3e-05 -0.142518" rpy="0 0 0"/>
      <mass value="0.207"/>
      <inertia ixx="0.002129279" ixy="3.9e-08" ixz="5.757e-06" iyy="0.002141463" iyz="-5.16e-07" izz="3.7583e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <geometry><box size="0.016 0.0208 0.25"/></geometry>
    </collision>
  </link>
  <joint name="RH_KFE" type="revolute">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="RH_thigh"/>
    <child link="RH_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.775073510670984" upper="-0.6457718232379019" effort="44.4" velocity="15.89"/>
    <dynamics damping="0.291" friction="0.565" armature="0.0145"/>
  </joint>
  <link name="RH_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="1.6854e-05" ixy="0" ixz="0" iyy="1.6854e-05" iyz="0" izz="1.6854e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.0265"/></geometry>
    </collision>
  </link>
  <joint name="RH_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <parent link="RH_calf"/>
    <child link="RH_foot"/>
  </joint>
</robot>
