<?xml version="1.0"?>
<!--
  quadshake's simplified Unitree Go1 for the PyBullet backend: primitive shapes only, no meshes.

  Numbers (joint origins, axes, limits, masses, centres of mass, inertias) are taken from
  unitreerobotics/unitree_ros, robots/go1_description (const.xacro, leg.xacro, go1.urdf; commit d6f13aad,
  BSD-3-Clause, (c) Unitree Robotics), as quoted in quadshake's specs/go1-model.md. Links are lumped the
  way google-deepmind/mujoco_menagerie unitree_go1/go1.xml does (BSD-3-Clause): hip = hip + its rotor
  (0.68 kg), thigh = thigh + its rotor (1.009 kg), calf = calf + foot (0.195862 kg); its principal moments
  are used with the axes taken as the link axes (an approximation). The motors' reflected rotor inertia
  (I_rotor * N^2 with N = 6.33, calf 6.33 * 1.5; go1-model.md section 4) is added to each link's moment
  about its joint axis: 0.0045 kg m^2 (hip, thigh), 0.0101 kg m^2 (calf), since PyBullet has no armature.
  Collision: trunk box, hip cylinders, a knee sphere r 0.013 m at the end of each thigh (the rump sits on
  the rear knees) and a foot sphere r 0.02 m at the end of each calf; the thighs and calves have no other
  collision shape. Thigh and calf boxes (the first version) put the rump on box edges, which cost PyBullet
  ~100 us per step; the knee spheres give the same sitting pose (pitch, roll and trunk position within
  0.1 deg, 0.1 deg, 0.6 mm; same contacts and loads) at ~75 us. A point contact has no torsional grip, so
  the knees carry spinning friction 0.01 m (a small rubbery patch): without it the base turned about
  the knees and slid 4 mm over 33 handshakes instead of the box model's 2 mm (bench/bench_sim.py).
  Lateral friction 1.0 on every link.
  Contacts are compliant (stiffness 3e4 N/m, damping 500 N s/m: about 3 mm of squash under the 80 N on
  the front-left foot, like the Go1's rubber foot). Rigid contacts left PyBullet's iterative solver
  unconverged in the sitting pose (it ran all 50 iterations) and the residual let the base creep ~0.05 mm/s.
  The foot is part of the calf link: foot centre = calf frame origin + (0, 0, -0.213) m.
-->
<robot name="go1">
  <material name="dark"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="silver"><color rgba="0.75 0.75 0.78 1"/></material>
  <material name="orange"><color rgba="0.95 0.45 0.1 1"/></material>
  <link name="trunk">
    <inertial>
      <origin xyz="0.0223 0.002 -0.0005" rpy="0 0 0"/>
      <mass value="5.204"/>
      <inertia ixx="0.0168101" ixy="0" ixz="0" iyy="0.0630105" iyz="0" izz="0.0716565"/>
    </inertial>
    <visual>
      <geometry><box size="0.3762 0.0935 0.114"/></geometry>
      <material name="silver"/>
    </visual>
    <collision>
      <geometry><box size="0.3762 0.0935 0.114"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="FR_hip_joint" type="revolute">
    <origin xyz="0.18810 -0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="-0.0049166 0.00762615 -8.865e-05" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.005234064" ixy="0" ixz="0" iyy="0.000468438" iyz="0" izz="0.000398719"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0400 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0400 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.080 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="-0.00304722 0.019315 -0.0305004" rpy="0 0 0"/>
      <mass value="1.009"/>
      <inertia ixx="0.00478717" ixy="0" ixz="0" iyy="0.00910903" iyz="0" izz="0.000709268"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.213"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.013"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <spinning_friction value="0.01"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0.00429862 0.000976676 -0.146197" rpy="0 0 0"/>
      <mass value="0.195862"/>
      <inertia ixx="0.00149767" ixy="0" ixz="0" iyy="0.01158468" iyz="0" izz="3.58427e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.213"/></geometry>
      <material name="silver"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="FL_hip_joint" type="revolute">
    <origin xyz="0.18810 0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="FL_hip">
    <inertial>
      <origin xyz="-0.0049166 -0.00762615 -8.865e-05" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.005234064" ixy="0" ixz="0" iyy="0.000468438" iyz="0" izz="0.000398719"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0400 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0.0400 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.080 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="-0.00304722 -0.019315 -0.0305004" rpy="0 0 0"/>
      <mass value="1.009"/>
      <inertia ixx="0.00478717" ixy="0" ixz="0" iyy="0.00910903" iyz="0" izz="0.000709268"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.213"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.013"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <spinning_friction value="0.01"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0.00429862 0.000976676 -0.146197" rpy="0 0 0"/>
      <mass value="0.195862"/>
      <inertia ixx="0.00149767" ixy="0" ixz="0" iyy="0.01158468" iyz="0" izz="3.58427e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.213"/></geometry>
      <material name="silver"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="RR_hip_joint" type="revolute">
    <origin xyz="-0.18810 -0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RR_hip">
    <inertial>
      <origin xyz="0.0049166 0.00762615 -8.865e-05" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.005234064" ixy="0" ixz="0" iyy="0.000468438" iyz="0" izz="0.000398719"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.0400 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0400 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.080 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="-0.00304722 0.019315 -0.0305004" rpy="0 0 0"/>
      <mass value="1.009"/>
      <inertia ixx="0.00478717" ixy="0" ixz="0" iyy="0.00910903" iyz="0" izz="0.000709268"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.213"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.013"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <spinning_friction value="0.01"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0.00429862 0.000976676 -0.146197" rpy="0 0 0"/>
      <mass value="0.195862"/>
      <inertia ixx="0.00149767" ixy="0" ixz="0" iyy="0.01158468" iyz="0" izz="3.58427e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.213"/></geometry>
      <material name="silver"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="RL_hip_joint" type="revolute">
    <origin xyz="-0.18810 0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RL_hip">
    <inertial>
      <origin xyz="0.0049166 -0.00762615 -8.865e-05" rpy="0 0 0"/>
      <mass value="0.68"/>
      <inertia ixx="0.005234064" ixy="0" ixz="0" iyy="0.000468438" iyz="0" izz="0.000398719"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0400 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0.0400 0" rpy="1.5707963 0 0"/>
      <geometry><cylinder radius="0.046" length="0.04"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.080 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="-0.00304722 -0.019315 -0.0305004" rpy="0 0 0"/>
      <mass value="1.009"/>
      <inertia ixx="0.00478717" ixy="0" ixz="0" iyy="0.00910903" iyz="0" izz="0.000709268"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry><box size="0.034 0.0245 0.213"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.013"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <spinning_friction value="0.01"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0" friction="0"/>
  </joint>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0.00429862 0.000976676 -0.146197" rpy="0 0 0"/>
      <mass value="0.195862"/>
      <inertia ixx="0.00149767" ixy="0" ixz="0" iyy="0.01158468" iyz="0" izz="3.58427e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry><box size="0.016 0.016 0.213"/></geometry>
      <material name="silver"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.213" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
    <contact>
      <lateral_friction value="1.0"/>
      <stiffness value="30000"/>
      <damping value="500"/>
    </contact>
  </link>
</robot>
